#include "core/io/input_files.h"

#include <sys/stat.h>

#include <mutex>
#include <vector>

namespace calib {
namespace {

struct Input {
  dev_t device;
  ino_t inode;
  std::string path;
};

std::mutex g_mutex;
std::vector<Input>& Inputs() {
  static std::vector<Input>* inputs = new std::vector<Input>();
  return *inputs;
}

}  // namespace

void NoteInputFile(const std::string& path) {
  struct stat status;
  if (::stat(path.c_str(), &status) != 0) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const Input& input : Inputs()) {
    if (input.device == status.st_dev && input.inode == status.st_ino) return;
  }
  Inputs().push_back({status.st_dev, status.st_ino, path});
}

std::optional<std::string> FindInputFile(const std::string& path) {
  struct stat status;
  if (::stat(path.c_str(), &status) != 0) return std::nullopt;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const Input& input : Inputs()) {
    if (input.device == status.st_dev && input.inode == status.st_ino)
      return input.path;
  }
  return std::nullopt;
}

void ForgetInputFiles() {
  std::lock_guard<std::mutex> lock(g_mutex);
  Inputs().clear();
}

}  // namespace calib
