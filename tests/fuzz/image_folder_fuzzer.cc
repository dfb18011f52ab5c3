// libFuzzer harness for the image-folder reader (ListImages,
// core/io/image_file.h): the input describes a folder and a spec, the harness
// makes the folder in a fresh temporary directory and lists it. Whatever the
// names (any bytes but '/' and NUL, upper-case extensions, names like globs),
// ListImages must not crash; what it lists is sorted, inside the folder, and
// each an image name that is a regular file or (folder mode) a broken link;
// a refusal is one line starting "--images: ".
//
// Input: the first line is the spec, relative to the folder ("" or "." for
// the folder itself, else a name or a glob such as "*.PNG"); each further
// line is an entry: its first byte the kind ('f' file, 'd' folder, 'l' link
// to a missing file, 'g' link to the entry before it), the rest its name.
#include "core/io/image_file.h"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

bool HasImageExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* e :
       {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"}) {
    if (ext == e) return true;
  }
  return false;
}

// A usable entry name: no '/', no NUL, not "." or "..", at most 64 bytes.
bool UsableName(const std::string& name) {
  return !name.empty() && name.size() <= 64 && name != "." && name != ".." &&
         name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::istringstream lines(input);
  std::string spec_part;
  std::getline(lines, spec_part);
  // The spec stays inside the folder: no '/', no "..".
  if (spec_part.find('\0') != std::string::npos ||
      spec_part.find('/') != std::string::npos || spec_part == "..")
    return 0;

  char pattern[] = "/tmp/calib-image-folder-fuzz.XXXXXX";
  const char* made = ::mkdtemp(pattern);
  Require(made != nullptr, "a temporary folder can be made");
  const fs::path folder(made);
  std::error_code ec;
  fs::path last;
  std::string line;
  int entries = 0;
  while (std::getline(lines, line) && entries < 32) {
    if (line.size() < 2) continue;
    const char kind = line[0];
    const std::string name = line.substr(1);
    if (!UsableName(name)) continue;
    const fs::path path = folder / name;
    if (fs::symlink_status(path, ec).type() != fs::file_type::not_found)
      continue;
    ++entries;
    if (kind == 'f') {
      std::ofstream(path) << "x";
    } else if (kind == 'd') {
      fs::create_directory(path, ec);
    } else if (kind == 'l') {
      fs::create_symlink(folder / "missing-target", path, ec);
    } else if (kind == 'g' && !last.empty()) {
      fs::create_symlink(last, path, ec);
    }
    last = path;
  }

  const std::string spec = spec_part.empty() || spec_part == "."
                               ? folder.string()
                               : (folder / spec_part).string();
  const bool folder_mode = fs::is_directory(spec, ec);
  std::vector<std::string> paths;
  std::string error;
  if (calib::ListImages(spec, &paths, &error)) {
    Require(!paths.empty(), "a listing is not empty");
    Require(std::is_sorted(paths.begin(), paths.end()), "paths are sorted");
    for (const std::string& p : paths) {
      Require(p.rfind(folder.string() + "/", 0) == 0,
              "paths are inside the folder");
      const fs::file_status status = fs::status(p, ec);
      const bool broken_link =
          fs::is_symlink(fs::symlink_status(p, ec)) && !fs::exists(status);
      Require(fs::is_regular_file(status) || (folder_mode && broken_link),
              "paths are files (or, in a folder, broken links)");
      if (folder_mode) {
        Require(HasImageExtension(p), "a folder lists image names only");
      }
    }
  } else {
    Require(paths.empty(), "a refusal lists nothing");
    Require(error.rfind("--images: ", 0) == 0, "a refusal names --images");
    Require(error.find('\n') == std::string::npos, "the reason is one line");
  }
  fs::remove_all(folder, ec);
  return 0;
}
