#include "core/io/image_file.h"

#include "core/io/text_parsing.h"

#include <opencv2/imgcodecs.hpp>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <mutex>
#include <sstream>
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

// Runs `decode` with file descriptor 2 pointing at an anonymous in-memory
// file, and returns what was written there (at most 64 KiB of it). Without
// the capture (memfd_create or dup failing: no descriptors left), `decode`
// runs as it is and "" is returned.
std::string CaptureStandardError(const std::function<void()>& decode) {
  std::lock_guard<std::mutex> lock(StandardErrorMutex());
  std::fflush(stderr);
  std::cerr.flush();
  const int sink = ::memfd_create("calib-decoder-messages", MFD_CLOEXEC);
  const int saved = sink >= 0 ? ::dup(STDERR_FILENO) : -1;
  if (saved < 0 || ::dup2(sink, STDERR_FILENO) < 0) {
    if (saved >= 0) ::close(saved);
    if (sink >= 0) ::close(sink);
    decode();
    return "";
  }
  decode();
  std::fflush(stderr);
  std::cerr.flush();
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  std::string text;
  char buffer[4096];
  ::lseek(sink, 0, SEEK_SET);
  while (text.size() < 65536) {
    const ssize_t count = ::read(sink, buffer, sizeof(buffer));
    if (count <= 0) break;
    text.append(buffer, static_cast<size_t>(count));
  }
  ::close(sink);
  return text;
}

bool Contains(const std::string& text, const char* part) {
  return text.find(part) != std::string::npos;
}

// libjpeg's warnings that some image data was lost (jerror.h: JWRN_HIT_MARKER,
// JWRN_HUFF_BAD_CODE, JWRN_ARITH_BAD_CODE, JWRN_MUST_RESYNC, JWRN_JPEG_EOF,
// JWRN_BOGUS_PROGRESSION, JWRN_EXTRANEOUS_DATA before a restart marker), and
// libpng's errors. Extraneous bytes before the end-of-image marker (0xd9)
// come after the last image data: the image is whole.
bool SaysDataCorrupt(const std::string& line) {
  if (Contains(line, "extraneous bytes before marker 0xd9")) return false;
  return Contains(line, "Corrupt JPEG data") ||
         Contains(line, "Premature end of JPEG file") ||
         Contains(line, "Inconsistent progression sequence") ||
         Contains(line, "libpng error");
}

}  // namespace

std::mutex& StandardErrorMutex() {
  static std::mutex mutex;
  return mutex;
}

void SortDecoderMessages(const std::string& text,
                         std::string* corrupt,
                         std::string* other) {
  corrupt->clear();
  other->clear();
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    for (char& c : line) {
      if (static_cast<unsigned char>(c) < 0x20 ||
          static_cast<unsigned char>(c) >= 0x7f)
        c = c == '\t' ? ' ' : '?';
    }
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos) continue;
    line = line.substr(first, line.find_last_not_of(' ') - first + 1);
    std::string* into = SaysDataCorrupt(line) ? corrupt : other;
    if (!into->empty()) *into += "; ";
    *into += line;
  }
}

std::string ImageBytesIncomplete(const std::string& bytes) {
  if (bytes.empty()) return "empty file";
  if (StartsWith(bytes, "\xFF\xD8\xFF", 3)) return JpegIncomplete(bytes);
  if (StartsWith(bytes, "\x89PNG\r\n\x1A\n", 8)) return PngIncomplete(bytes);
  return "";
}

bool ReadImageFile(const std::string& path,
                   int imread_flags,
                   cv::Mat* image,
                   std::string* error,
                   std::string* warning) {
  image->release();
  if (warning != nullptr) warning->clear();
  const auto fail = [&](const std::string& what) {
    image->release();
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
  std::string bytes;
  ParseError read_error;
  if (!ReadTextFile(path, &bytes, &read_error)) return fail(read_error.message);
  const std::string incomplete = ImageBytesIncomplete(bytes);
  if (!incomplete.empty()) return fail(incomplete);
  const std::string messages = CaptureStandardError([&]() {
    try {
      const cv::Mat buffer(1,
                           static_cast<int>(bytes.size()),
                           CV_8U,
                           const_cast<char*>(bytes.data()));
      *image = cv::imdecode(buffer, imread_flags);
    } catch (const cv::Exception&) {
      image->release();
    }
  });
  std::string corrupt, other;
  SortDecoderMessages(messages, &corrupt, &other);
  if (image->empty()) {
    std::string what =
        "cannot be decoded as an image (a PNG, JPEG, BMP, TIFF or PNM file)";
    if (!corrupt.empty() || !other.empty()) {
      what += "; the decoder reports: " + corrupt +
              (corrupt.empty() || other.empty() ? "" : "; ") + other;
    }
    return fail(what);
  }
  if (!corrupt.empty()) return fail("the decoder reports: " + corrupt);
  if (!other.empty()) {
    if (warning != nullptr) {
      *warning = other;
    } else {
      std::lock_guard<std::mutex> lock(StandardErrorMutex());
      std::cerr << "warning: " << path << ": " << other << "\n";
    }
  }
  return true;
}

}  // namespace calib
