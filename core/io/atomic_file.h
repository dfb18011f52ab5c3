#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace calib {

// Writes `content` to `path` so that `path` is either untouched or complete:
// the content goes to a temporary file in the same folder, is flushed, and is
// renamed over `path`. False, with *error naming the path and the reason, when
// any step fails; the temporary is removed and `path` is unchanged. The parent
// folder must exist. The temporary is
// "<folder>/.<name>.tmp.XXXXXX" (mkstemp), flushed with fsync before the
// rename. The new file keeps the permission bits of the file it replaces, else
// gets 0666 minus the umask. A temporary is a TemporaryFile
// (temporary_files.h): a process stopped by SIGINT, SIGTERM, SIGHUP, SIGQUIT
// or SIGABRT while writing removes it before it ends. A `path` that is an
// input of this run (input_files.h: read by ReadTextFile, or noted) is
// refused before anything is written: "'x': is an input of this run; not
// overwritten".
bool WriteFileAtomically(const std::string& path,
                         std::string_view content,
                         std::string* error);

// Several output files written as one: Add() only remembers them; Commit()
// creates the parent folder of each file if needed
// (std::filesystem::create_directories), writes every file to a temporary next
// to it (on up to 8 threads, each file by one thread; the fsyncs overlap), and
// only when all of them are written renames them into place (in the order of
// Add). On failure no temporary is left and no target is changed (the folders
// may remain, empty of our files), and *error names the file and the reason.
// A target that is an input of this run (input_files.h) or a folder is such a
// failure, found before anything is written. The one exception: should a
// rename fail after an earlier one succeeded (not expected, since each
// temporary is in its target's folder), the earlier files stay replaced and
// *error lists them. An empty set commits trivially.
class AtomicFileSet {
 public:
  // `path` is used as given (relative to the working folder or absolute).
  // Adding the same path string again replaces the content remembered for it.
  void Add(const std::string& path, std::string content);
  bool Commit(std::string* error);
  const std::vector<std::pair<std::string, std::string>>& files() const {
    return files_;
  }

 private:
  std::vector<std::pair<std::string, std::string>> files_;
};

}  // namespace calib
