#pragma once

#include <string>

namespace calib {

// Temporary files that a stopped process removes: while a TemporaryFile
// exists, the file it names is unlinked should the process be stopped by
// SIGINT (Ctrl-C), SIGTERM, SIGHUP, SIGQUIT or SIGABRT (a failed CHECK), so
// that no ".name.tmp.XXXXXX" is left behind in an output folder; and the
// destructor removes a file not released, so an early return or an exception
// leaves nothing either. The handlers are installed on the first
// TemporaryFile, for each of those signals that is not ignored (nohup's
// SIGHUP stays ignored). On a signal the handler unlinks every registered
// file (unlink is async-signal-safe), puts back the handler it replaced and
// raises the signal again, so the process then ends as it would have without
// us (killed by the signal: shells see status 128 + signal) or the program's
// own handler runs. Up to kMaxTemporaryFiles files are registered at once;
// files past that still work, but a signal would leave them.
inline constexpr int kMaxTemporaryFiles = 1024;

class TemporaryFile {
 public:
  // Creates a new file from `pattern`, mkstemp's template (ends in "XXXXXX"),
  // registered from before it exists until Release() or Remove(). On success ok() is true, fd() is the open descriptor (O_RDWR,
  // mode 0600; the caller closes it) and path() names the file; on failure
  // ok() is false and errno is mkstemp's.
  // suffix_length > 0: the pattern ends in "XXXXXX" and then that many
  // characters (mkstemps), for a name that must keep its extension
  // (".combined.tmp.XXXXXX.mp4": a video writer picks the container by it).
  explicit TemporaryFile(const std::string& pattern, int suffix_length = 0);
  ~TemporaryFile();  // Remove(), unless released.
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  bool ok() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

  // The file is kept: no longer removed on a signal nor by the destructor
  // (call it once the file has been renamed into place).
  void Release();
  // Unlinks the file and releases it.
  void Remove();

 private:
  int slot_ = -1;  // the registration, -1 when none
  int fd_ = -1;
  bool kept_ = false;  // released, or never created
  std::string path_;
};

}  // namespace calib
