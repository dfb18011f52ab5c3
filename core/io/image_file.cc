#include "core/io/image_file.h"

#include "core/io/text_parsing.h"

#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace calib {
namespace {

bool StartsWith(const std::string& bytes, const char* prefix, size_t size) {
  return bytes.size() >= size && std::memcmp(bytes.data(), prefix, size) == 0;
}

// A JPEG's scan data escapes every FF byte (FF 00, or a restart marker FF
// D0..D7), so FF DA and FF D9 in the file are markers: a complete file has
// an FF D9 after its last FF DA. Bytes after the FF D9 (some cameras pad
// files) are allowed.
std::string JpegIncomplete(const std::string& bytes) {
  const size_t last_scan = bytes.rfind("\xFF\xDA", std::string::npos, 2);
  if (last_scan == std::string::npos) {
    return "truncated JPEG: no image data (" + std::to_string(bytes.size()) +
           " bytes)";
  }
  if (bytes.find("\xFF\xD9", last_scan + 2, 2) == std::string::npos) {
    return "truncated JPEG: no end-of-image marker after the image data (" +
           std::to_string(bytes.size()) + " bytes)";
  }
  return "";
}

uint32_t BigEndian32(const std::string& bytes, size_t at) {
  const auto byte = [&](size_t i) {
    return static_cast<uint32_t>(static_cast<unsigned char>(bytes[at + i]));
  };
  return (byte(0) << 24) | (byte(1) << 16) | (byte(2) << 8) | byte(3);
}

// A PNG is the 8-byte signature and chunks of length (4 bytes, big-endian),
// type (4), data (length) and CRC (4), the last one IEND.
std::string PngIncomplete(const std::string& bytes) {
  size_t at = 8;
  while (true) {
    if (at + 8 > bytes.size()) {
      return "truncated PNG: the file ends at byte " +
             std::to_string(bytes.size()) + " before its IEND chunk";
    }
    const uint64_t length = BigEndian32(bytes, at);
    std::string type = bytes.substr(at + 4, 4);
    for (char& c : type) {
      if (!std::isalpha(static_cast<unsigned char>(c))) c = '?';
    }
    const uint64_t needed = 12 + length;
    if (at + needed > bytes.size()) {
      return "truncated PNG: chunk '" + type + "' at byte " +
             std::to_string(at) + " needs " + std::to_string(needed) +
             " bytes, the file ends at " + std::to_string(bytes.size());
    }
    if (type == "IEND") return "";
    at += needed;
  }
}

}  // namespace

std::string ImageBytesIncomplete(const std::string& bytes) {
  if (bytes.empty()) return "empty file";
  if (StartsWith(bytes, "\xFF\xD8\xFF", 3)) return JpegIncomplete(bytes);
  if (StartsWith(bytes, "\x89PNG\r\n\x1A\n", 8)) return PngIncomplete(bytes);
  return "";
}

bool ReadImageFile(const std::string& path,
                   int imread_flags,
                   cv::Mat* image,
                   std::string* error) {
  image->release();
  const auto fail = [&](const std::string& what) {
    *error = what;
    return false;
  };
  struct stat status;
  if (::stat(path.c_str(), &status) != 0) {
    const int saved_errno = errno;
    struct stat link_status;
    if (::lstat(path.c_str(), &link_status) == 0 &&
        S_ISLNK(link_status.st_mode)) {
      std::vector<char> target(4096);
      const ssize_t size = ::readlink(path.c_str(), target.data(), 4095);
      return fail("broken symbolic link to '" +
                  std::string(target.data(), size > 0 ? size : 0) + "'");
    }
    return fail(std::strerror(saved_errno));
  }
  if (!S_ISREG(status.st_mode)) return fail("not a regular file");
  std::string bytes, read_error;
  if (!ReadTextFile(path, &bytes, &read_error)) {
    // "<path>: <reason>": the reason only.
    return fail(
        read_error.substr(std::min(read_error.size(), path.size() + 2)));
  }
  const std::string incomplete = ImageBytesIncomplete(bytes);
  if (!incomplete.empty()) return fail(incomplete);
  try {
    const cv::Mat buffer(1,
                         static_cast<int>(bytes.size()),
                         CV_8U,
                         const_cast<char*>(bytes.data()));
    *image = cv::imdecode(buffer, imread_flags);
  } catch (const cv::Exception&) {
    image->release();
  }
  if (image->empty()) {
    return fail(
        "cannot be decoded as an image (a PNG, JPEG, BMP, TIFF or PNM file)");
  }
  return true;
}

}  // namespace calib
