#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace calib {

// Writes `content` to `path` so that `path` is either untouched or complete: the content goes
// to a temporary file in the same folder, is flushed, and is renamed over `path`. False, with
// *error naming the path and the reason, when any step fails; the temporary is removed and
// `path` is unchanged. The parent folder must exist.
bool WriteFileAtomically(const std::string& path, std::string_view content, std::string* error);

// Several output files written as one: Add() only remembers them; Commit() creates `folder`
// if needed, writes every file to a temporary, and only when all of them are written renames
// them into place. On failure no temporary is left and no target is changed (the folder may
// remain, empty of our files).
class AtomicFileSet {
 public:
  // `path` is used as given (relative to the working folder or absolute).
  void Add(const std::string& path, std::string content);
  bool Commit(std::string* error);
  const std::vector<std::pair<std::string, std::string>>& files() const { return files_; }

 private:
  std::vector<std::pair<std::string, std::string>> files_;
};

}  // namespace calib
