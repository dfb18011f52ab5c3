#include "core/io/atomic_file.h"

#include "core/io/input_files.h"
#include "core/io/temporary_files.h"

#include <fcntl.h>
#include <glog/logging.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace calib {
namespace {

// Keeps ".<name>.tmp.XXXXXX" within NAME_MAX (255) for any target name that
// fits itself.
constexpr size_t kMaxNameInTemporary = 200;
// Threads of AtomicFileSet::Commit writing (and fsync-ing) the temporaries:
// the work is waiting for the disk, not computing, so more than the cores.
constexpr size_t kMaxWriteThreads = 8;

std::string Quote(const std::string& text) { return "'" + text + "'"; }

// The process umask. umask() can only be read by setting it, which races with
// other threads creating files; Linux reports it in /proc/self/status
// (since 4.7). 022 when unknown.
mode_t CurrentUmask() {
  mode_t mask = 022;
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) return mask;
  char line[256];
  while (std::fgets(line, sizeof(line), status) != nullptr) {
    unsigned int value = 0;
    if (std::sscanf(line, "Umask: %o", &value) == 1) {
      mask = static_cast<mode_t>(value & 0777);
      break;
    }
  }
  std::fclose(status);
  return mask;
}

// mkstemp creates files readable by the owner only; an output file should get
// the mode of the file it replaces, or the usual 0666 minus umask when it is
// new.
mode_t OutputMode(const std::string& path) {
  struct stat status;
  if (::stat(path.c_str(), &status) == 0 && S_ISREG(status.st_mode)) {
    return status.st_mode & 07777;
  }
  return 0666 & ~CurrentUmask();
}

// Best effort: makes the renames durable. A failure here does not undo a
// finished write.
void SyncFolder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::string FolderOf(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// Writes `content` to a new temporary file next to `path` and flushes it to
// disk; on success *temporary names it. On failure nothing is left behind and
// *error names `path`.
bool WriteTemporary(const std::string& path,
                    std::string_view content,
                    std::unique_ptr<TemporaryFile>* temporary,
                    std::string* error) {
  const std::string name = std::filesystem::path(path).filename().string();
  if (name.empty() || name == "." || name == "..") {
    *error = Quote(path) + ": not a file name";
    return false;
  }
  const std::string folder = FolderOf(path);
  std::string pattern =
      (std::filesystem::path(folder) /
       ("." + name.substr(0, kMaxNameInTemporary) + ".tmp.XXXXXX"))
          .string();
  auto file = std::make_unique<TemporaryFile>(pattern);
  if (!file->ok()) {
    *error = Quote(path) + ": cannot create a temporary file in " +
             Quote(folder) + ": " + std::strerror(errno);
    return false;
  }
  const int fd = file->fd();
  const std::string& temporary_path = file->path();
  const auto fail = [&](const std::string& what) {
    const int saved_errno = errno;
    ::close(fd);
    file->Remove();
    *error = Quote(path) + ": cannot " + what + " " + Quote(temporary_path) +
             ": " + std::strerror(saved_errno);
    return false;
  };
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t count =
        ::write(fd, content.data() + written, content.size() - written);
    if (count < 0) {
      if (errno == EINTR) continue;
      return fail("write");
    }
    written += static_cast<size_t>(count);
  }
  if (::fchmod(fd, OutputMode(path)) != 0)
    return fail("set the permissions of");
  if (::fsync(fd) != 0) return fail("flush");
  if (::close(fd) != 0) {
    const int saved_errno = errno;
    *error = Quote(path) + ": cannot close " + Quote(temporary_path) + ": " +
             std::strerror(saved_errno);
    file->Remove();
    return false;
  }
  *temporary = std::move(file);
  return true;
}

// Renames the temporary over `path` and releases it; on failure removes it.
bool RenameOver(TemporaryFile* temporary,
                const std::string& path,
                std::string* error) {
  if (::rename(temporary->path().c_str(), path.c_str()) != 0) {
    const int saved_errno = errno;
    temporary->Remove();
    *error = Quote(path) + ": cannot rename " + Quote(temporary->path()) +
             " to it: " + std::strerror(saved_errno);
    return false;
  }
  temporary->Release();
  return true;
}

// False, with *error, when `path` is an input of this run (input_files.h).
bool RefuseInput(const std::string& path, std::string* error) {
  const std::optional<std::string> input = FindInputFile(path);
  if (!input) return true;
  *error = Quote(path) + ": is an input of this run" +
           (*input == path ? "" : " (read as " + Quote(*input) + ")") +
           "; not overwritten";
  return false;
}

}  // namespace

bool WriteFileAtomically(const std::string& path,
                         std::string_view content,
                         std::string* error) {
  CHECK(error != nullptr);
  if (!RefuseInput(path, error)) return false;
  std::unique_ptr<TemporaryFile> temporary;
  if (!WriteTemporary(path, content, &temporary, error)) return false;
  if (!RenameOver(temporary.get(), path, error)) return false;
  SyncFolder(FolderOf(path));
  return true;
}

void AtomicFileSet::Add(const std::string& path, std::string content) {
  for (std::pair<std::string, std::string>& file : files_) {
    if (file.first == path) {
      file.second = std::move(content);
      return;
    }
  }
  files_.emplace_back(path, std::move(content));
}

bool AtomicFileSet::Commit(std::string* error) {
  CHECK(error != nullptr);
  // Each removes its file when it goes out of scope unreleased: on every
  // early return below, and (temporary_files.h) when a signal stops us.
  std::vector<std::unique_ptr<TemporaryFile>> temporaries;

  // Phase 1: every file to a temporary next to its target. Nothing visible
  // changes yet. The folders are made and checked first, one file after the
  // other; the writes then run on up to kMaxWriteThreads threads, since each
  // ends in an fsync that mostly waits for the disk (36 files of a
  // calib_camera report: ~160-350 ms one after the other, ~40-60 ms on 8
  // threads on the development machine's ext4).
  for (const auto& [path, content] : files_) {
    const std::filesystem::path parent =
        std::filesystem::path(path).parent_path();
    if (!parent.empty()) {
      std::error_code code;
      std::filesystem::create_directories(parent, code);
      if (code) {
        *error = Quote(path) + ": cannot create the folder " +
                 Quote(parent.string()) + ": " + code.message();
        return false;
      }
    }
    if (!RefuseInput(path, error)) return false;
    // rename() cannot replace a folder; finding out now keeps the renames below
    // from failing half-way for this reason.
    struct stat status;
    if (::stat(path.c_str(), &status) == 0 && S_ISDIR(status.st_mode)) {
      *error = Quote(path) + ": is a folder";
      return false;
    }
  }
  temporaries.resize(files_.size());
  std::vector<std::string> errors(files_.size());
  std::vector<char> written(files_.size(), 0);
  std::atomic<size_t> next{0};
  const auto write = [&]() {
    for (size_t i = next++; i < files_.size(); i = next++) {
      written[i] = WriteTemporary(
          files_[i].first, files_[i].second, &temporaries[i], &errors[i]);
    }
  };
  {
    const size_t workers = std::min<size_t>(files_.size(), kMaxWriteThreads);
    std::vector<std::thread> threads;
    for (size_t t = 1; t < workers; ++t) threads.emplace_back(write);
    write();
    for (std::thread& thread : threads) thread.join();
  }
  for (size_t i = 0; i < files_.size(); ++i) {
    if (written[i]) continue;
    // The first failed file (in the order of Add) is the one reported; the
    // temporaries written go with `temporaries`.
    *error = errors[i];
    return false;
  }

  // Phase 2: the renames. Each temporary is in its target's folder, so rename()
  // is atomic per file and, with the checks above, not expected to fail.
  for (size_t i = 0; i < files_.size(); ++i) {
    if (!RenameOver(temporaries[i].get(), files_[i].first, error)) {
      if (i > 0) {
        std::string replaced;
        for (size_t k = 0; k < i; ++k)
          replaced += (k > 0 ? ", " : "") + Quote(files_[k].first);
        *error += " (already replaced: " + replaced + ")";
      }
      return false;
    }
  }
  std::vector<std::string> folders;
  for (const auto& file : files_) folders.push_back(FolderOf(file.first));
  std::sort(folders.begin(), folders.end());
  folders.erase(std::unique(folders.begin(), folders.end()), folders.end());
  for (const std::string& folder : folders) SyncFolder(folder);
  return true;
}

}  // namespace calib
