#include "core/io/image_file.h"

#include "core/io/text_parsing.h"

#include <glob.h>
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
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <regex>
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

std::string AsciiLower(std::string text) {
  for (char& c : text)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

bool IsImageFile(const std::filesystem::path& path) {
  static const char* kExtensions[] = {
      ".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
  const std::string ext = AsciiLower(path.extension().string());
  return std::any_of(std::begin(kExtensions),
                     std::end(kExtensions),
                     [&](const char* e) { return ext == e; });
}

}  // namespace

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

std::string OneLineDecoderMessages(const std::string& text) {
  // OpenCV's log prefix: "[ WARN:0@0.011] global ./modules/videoio/src/
  // cap_ffmpeg_impl.hpp (1140) open " (level, thread and time; "global",
  // the source file, its line and the function).
  static const std::regex kOpenCvPrefix(
      R"(^\[\s*[A-Z]+:[^\]]*\]\s*(global\s+)?\S+\s+\(\d+\)\s+\S+\s+)");
  std::string corrupt, other;
  SortDecoderMessages(text, &corrupt, &other);
  std::string all =
      corrupt + (corrupt.empty() || other.empty() ? "" : "; ") + other;
  std::string out;
  size_t start = 0;
  while (start <= all.size()) {
    size_t end = all.find("; ", start);
    if (end == std::string::npos) end = all.size();
    std::string part =
        std::regex_replace(all.substr(start, end - start), kOpenCvPrefix, "");
    if (!part.empty() && part.rfind("OpenCV(", 0) != 0) {
      if (!out.empty()) out += "; ";
      out += part;
    }
    start = end + 2;
  }
  constexpr size_t kMaxChars = 400;
  if (out.size() > kMaxChars) out = out.substr(0, kMaxChars - 3) + "...";
  return out;
}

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

bool ListImages(const std::string& spec,
                std::vector<std::string>* paths,
                std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(spec, ec)) {
    for (const auto& entry : fs::directory_iterator(spec, ec)) {
      // A broken link named like an image is listed too: reading it then
      // fails naming it, rather than the image going missing unsaid.
      std::error_code entry_ec;
      const bool broken_link =
          entry.is_symlink(entry_ec) && !fs::exists(entry.path(), entry_ec);
      if ((entry.is_regular_file(entry_ec) || broken_link) &&
          IsImageFile(entry.path())) {
        paths->push_back(entry.path().string());
      }
    }
    if (ec) {
      *error = "--images: cannot list folder '" + spec + "': " + ec.message();
      return false;
    }
    if (paths->empty()) {
      *error = "--images: no image files in folder '" + spec +
               "' (looked for .png .jpg .jpeg .bmp .tif .tiff .pgm .ppm)";
      return false;
    }
  } else {
    glob_t matches;
    const int status = glob(spec.c_str(), 0, nullptr, &matches);
    if (status == 0) {
      for (size_t i = 0; i < matches.gl_pathc; ++i) {
        if (fs::is_regular_file(matches.gl_pathv[i], ec)) {
          paths->push_back(matches.gl_pathv[i]);
        }
      }
    }
    globfree(&matches);
    if (paths->empty()) {
      *error = spec.find_first_of("*?[") == std::string::npos
                   ? "--images: '" + spec + "' is neither a folder nor a file"
                   : "--images: no file matches '" + spec + "'";
      return false;
    }
  }
  std::sort(paths->begin(), paths->end());
  return true;
}

}  // namespace calib
