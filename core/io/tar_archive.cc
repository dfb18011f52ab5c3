#include "core/io/tar_archive.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

namespace calib {
namespace {

constexpr size_t kBlock = 512;
constexpr size_t kRecord = 20 * kBlock;  // Python's tarfile.RECORDSIZE
// The ustar limit of an octal size field (11 digits): 8 GiB - 1.
constexpr uint64_t kMaxUstarSize = (uint64_t{1} << 33) - 1;

// Field offsets and sizes of a ustar header.
struct Field {
  size_t offset;
  size_t size;
};
constexpr Field kName{0, 100}, kMode{100, 8}, kUid{108, 8}, kGid{116, 8},
    kSize{124, 12}, kMtime{136, 12}, kChecksum{148, 8}, kType{156, 1},
    kMagic{257, 6}, kVersion{263, 2}, kUname{265, 32}, kDevMajor{329, 8},
    kDevMinor{337, 8}, kPrefix{345, 155};

std::string_view FieldText(std::string_view header, Field field) {
  std::string_view text = header.substr(field.offset, field.size);
  const size_t nul = text.find('\0');
  return nul == std::string_view::npos ? text : text.substr(0, nul);
}

// An octal field ("0000644\0", leading spaces, NUL- or space-terminated,
// empty = 0) or GNU's base-256 (first byte 0x80, big-endian). False when it
// does not parse or does not fit in 63 bits.
bool ParseNumber(std::string_view header, Field field, uint64_t* value) {
  const std::string_view raw = header.substr(field.offset, field.size);
  const auto first = static_cast<unsigned char>(raw[0]);
  uint64_t v = 0;
  if (first & 0x80) {
    if (first != 0x80) return false;  // negative or too wide
    for (size_t i = 1; i < raw.size(); ++i) {
      if (v >> 55) return false;
      v = (v << 8) | static_cast<unsigned char>(raw[i]);
    }
    *value = v;
    return true;
  }
  size_t i = 0;
  while (i < raw.size() && raw[i] == ' ') ++i;
  bool digits = false;
  for (; i < raw.size() && raw[i] >= '0' && raw[i] <= '7'; ++i) {
    if (v >> 60) return false;
    v = v * 8 + static_cast<uint64_t>(raw[i] - '0');
    digits = true;
  }
  // The rest is terminators only.
  for (; i < raw.size(); ++i) {
    if (raw[i] != '\0' && raw[i] != ' ') return false;
  }
  if (!digits && field.offset == kChecksum.offset) return false;
  *value = v;
  return true;
}

// The header's checksum as stored matches the sum of its bytes (the checksum
// field counted as spaces), unsigned or (old tars) signed.
bool ChecksumMatches(std::string_view header) {
  uint64_t stored = 0;
  if (!ParseNumber(header, kChecksum, &stored)) return false;
  int64_t unsigned_sum = 0, signed_sum = 0;
  for (size_t i = 0; i < kBlock; ++i) {
    const bool in_field =
        i >= kChecksum.offset && i < kChecksum.offset + kChecksum.size;
    const char c = in_field ? ' ' : header[i];
    unsigned_sum += static_cast<unsigned char>(c);
    signed_sum += static_cast<signed char>(c);
  }
  return static_cast<int64_t>(stored) == unsigned_sum ||
         static_cast<int64_t>(stored) == signed_sum;
}

bool AllZero(std::string_view bytes) {
  return std::all_of(
      bytes.begin(), bytes.end(), [](char c) { return c == '\0'; });
}

// "left-0000.png" for "./left-0000.png" (what `tar -C dir .` writes).
std::string_view StripDotSlash(std::string_view name) {
  while (name.size() >= 2 && name[0] == '.' && name[1] == '/') {
    name.remove_prefix(2);
    while (!name.empty() && name[0] == '/') name.remove_prefix(1);
  }
  return name;
}

// Printable member name for messages (control bytes as '?'), at most 120.
std::string Printable(std::string_view name) {
  std::string out;
  for (char c : name.substr(0, 120)) {
    out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? '?' : c;
  }
  if (name.size() > 120) out += "...";
  return out;
}

// The "path" record of a pax extended header ("<len> path=<value>\n" ...),
// if any; false when the records are malformed.
bool PaxPath(std::string_view data, std::string* path, bool* has_path) {
  *has_path = false;
  while (!data.empty()) {
    size_t i = 0;
    size_t length = 0;
    while (i < data.size() && data[i] >= '0' && data[i] <= '9' && i < 12) {
      length = length * 10 + static_cast<size_t>(data[i] - '0');
      ++i;
    }
    if (i == 0 || i >= data.size() || data[i] != ' ' || length <= i + 1 ||
        length > data.size() || data[length - 1] != '\n') {
      return false;
    }
    const std::string_view record = data.substr(i + 1, length - i - 2);
    const size_t equals = record.find('=');
    if (equals == std::string_view::npos) return false;
    if (record.substr(0, equals) == "path") {
      *path = std::string(record.substr(equals + 1));
      *has_path = true;
    }
    data.remove_prefix(length);
  }
  return true;
}

// gunzip of `bytes` (one or more gzip members, then optionally zero
// padding; at most kMaxTarBytes of it) into *out, at most kMaxTarBytes.
bool Gunzip(std::string_view bytes, std::string* out, std::string* what) {
  const std::string limit =
      std::to_string(kMaxTarBytes >> 20) + " MiB of tar data";
  if (static_cast<int64_t>(bytes.size()) > kMaxTarBytes) {
    *what = "more than " + limit + " (gzip'd)";
    return false;
  }
  z_stream stream{};
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK) {
    *what = "zlib cannot start inflating";
    return false;
  }
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  std::string chunk(1 << 16, '\0');
  bool ok = true;
  while (true) {
    stream.next_out = reinterpret_cast<Bytef*>(chunk.data());
    stream.avail_out = static_cast<uInt>(chunk.size());
    const int status = inflate(&stream, Z_NO_FLUSH);
    out->append(chunk.data(), chunk.size() - stream.avail_out);
    if (static_cast<int64_t>(out->size()) > kMaxTarBytes) {
      *what = "more than " + limit + " after gunzip";
      ok = false;
      break;
    }
    if (status == Z_STREAM_END) {
      const std::string_view rest =
          bytes.substr(bytes.size() - stream.avail_in);
      if (rest.empty() || AllZero(rest)) break;
      if (!IsGzip(rest)) {
        *what = "corrupt gzip data: " + std::to_string(rest.size()) +
                " bytes after the end of the compressed data";
        ok = false;
        break;
      }
      inflateReset(&stream);  // the next gzip member
      continue;
    }
    if (status == Z_OK) continue;
    if (status == Z_BUF_ERROR && stream.avail_in == 0) {
      *what = "truncated gzip data (the compressed stream ends early)";
    } else {
      *what = std::string("corrupt gzip data: ") +
              (stream.msg != nullptr ? stream.msg : "inflate failed");
    }
    ok = false;
    break;
  }
  inflateEnd(&stream);
  return ok;
}

void PutText(std::string_view text, Field field, char* header) {
  // An empty view may have a null data(): memcpy must not be given one.
  if (text.empty()) return;
  std::memcpy(
      header + field.offset, text.data(), std::min(text.size(), field.size));
}

// `value` as `digits` octal digits and a NUL.
void PutOctal(uint64_t value, int digits, Field field, char* header) {
  char text[32];
  std::snprintf(text,
                sizeof(text),
                "%0*llo",
                digits,
                static_cast<unsigned long long>(value));
  std::memcpy(header + field.offset, text, static_cast<size_t>(digits));
  header[field.offset + static_cast<size_t>(digits)] = '\0';
}

}  // namespace

bool IsSafeMemberName(std::string_view name) {
  if (name.empty() || name[0] == '/' ||
      name.find('\0') != std::string_view::npos) {
    return false;
  }
  size_t start = 0;
  while (start <= name.size()) {
    size_t end = name.find('/', start);
    if (end == std::string_view::npos) end = name.size();
    if (name.substr(start, end - start) == "..") return false;
    start = end + 1;
  }
  return true;
}

bool IsGzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

bool MakeTar(const std::vector<TarMember>& members,
             std::string* archive,
             std::string* error) {
  std::string out;
  for (size_t m = 0; m < members.size(); ++m) {
    const TarMember& member = members[m];
    const std::string what =
        "member " + std::to_string(m + 1) + " '" + Printable(member.name) + "'";
    if (!IsSafeMemberName(member.name) || member.name.back() == '/') {
      *error = what + ": not a relative file path inside the archive";
      return false;
    }
    if (member.data.size() > kMaxUstarSize) {
      *error = what + ": 8 GiB or more, too large for a ustar archive";
      return false;
    }
    std::string_view name = member.name, prefix;
    if (name.size() > kName.size) {
      // A prefix (at most 155 bytes) and a name (at most 100), split at a
      // '/': the first '/' that leaves at most 100 bytes after it.
      const size_t slash = name.find('/', name.size() - kName.size - 1);
      if (slash == std::string_view::npos || slash == 0 ||
          slash > kPrefix.size) {
        *error = what + ": a name this long does not fit in a ustar header";
        return false;
      }
      prefix = name.substr(0, slash);
      name = name.substr(slash + 1);
    }
    char header[kBlock] = {};
    PutText(name, kName, header);
    PutOctal(static_cast<uint64_t>(member.mode & 07777), 7, kMode, header);
    PutOctal(0, 7, kUid, header);
    PutOctal(0, 7, kGid, header);
    PutOctal(member.data.size(), 11, kSize, header);
    PutOctal(static_cast<uint64_t>(std::max<int64_t>(0, member.mtime_s)),
             11,
             kMtime,
             header);
    header[kType.offset] = '0';
    PutText(std::string_view("ustar\0", 6), kMagic, header);
    PutText("00", kVersion, header);
    PutText(member.uname, kUname, header);
    PutOctal(0, 7, kDevMajor, header);
    PutOctal(0, 7, kDevMinor, header);
    PutText(prefix, kPrefix, header);
    std::memset(header + kChecksum.offset, ' ', kChecksum.size);
    unsigned sum = 0;
    for (char c : header) sum += static_cast<unsigned char>(c);
    char checksum[16];
    std::snprintf(checksum, sizeof(checksum), "%06o", sum);
    std::memcpy(header + kChecksum.offset, checksum, 6);
    header[kChecksum.offset + 6] = '\0';
    header[kChecksum.offset + 7] = ' ';
    out.append(header, kBlock);
    out += member.data;
    out.append((kBlock - member.data.size() % kBlock) % kBlock, '\0');
  }
  out.append(2 * kBlock, '\0');
  out.append((kRecord - out.size() % kRecord) % kRecord, '\0');
  *archive = std::move(out);
  return true;
}

bool GzipCompress(std::string_view data,
                  std::string* gzipped,
                  std::string* error) {
  z_stream stream{};
  // 16 + MAX_WBITS: a gzip wrapper with a zeroed header (no name, mtime 0).
  if (deflateInit2(&stream,
                   Z_DEFAULT_COMPRESSION,
                   Z_DEFLATED,
                   16 + MAX_WBITS,
                   8,
                   Z_DEFAULT_STRATEGY) != Z_OK) {
    *error = "zlib cannot start deflating";
    return false;
  }
  std::string out;
  std::string chunk(1 << 16, '\0');
  size_t offset = 0;
  int status = Z_OK;
  do {
    const size_t part = std::min<size_t>(data.size() - offset,
                                         std::numeric_limits<uInt>::max());
    stream.next_in =
        reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + offset));
    stream.avail_in = static_cast<uInt>(part);
    offset += part;
    const int flush = offset == data.size() ? Z_FINISH : Z_NO_FLUSH;
    do {
      stream.next_out = reinterpret_cast<Bytef*>(chunk.data());
      stream.avail_out = static_cast<uInt>(chunk.size());
      status = deflate(&stream, flush);
      if (status == Z_STREAM_ERROR) {
        deflateEnd(&stream);
        *error = "zlib failed to compress";
        return false;
      }
      out.append(chunk.data(), chunk.size() - stream.avail_out);
    } while (stream.avail_out == 0);
  } while (status != Z_STREAM_END);
  deflateEnd(&stream);
  *gzipped = std::move(out);
  return true;
}

bool ReadTar(std::string_view bytes,
             const std::string& path,
             std::vector<TarMember>* members,
             std::string* error) {
  members->clear();
  const std::string where = "'" + path + "': ";
  auto fail = [&](const std::string& what) {
    members->clear();
    *error = where + what;
    return false;
  };
  if (bytes.empty()) return fail("empty file, not a tar archive");
  std::string gunzipped;
  if (IsGzip(bytes)) {
    std::string what;
    if (!Gunzip(bytes, &gunzipped, &what)) return fail(what);
    bytes = gunzipped;
    if (bytes.empty()) return fail("gzip data of an empty file, not a tar");
  } else if (static_cast<int64_t>(bytes.size()) > kMaxTarBytes) {
    return fail("more than " + std::to_string(kMaxTarBytes >> 20) +
                " MiB, more than a tar archive may have here");
  }
  const std::string gz = gunzipped.empty() ? "" : " (after gunzip)";
  std::string long_name;  // of a GNU 'L' or pax 'x' header, for the next one
  bool has_long_name = false;
  size_t offset = 0;
  int number = 0;  // members counted from 1, every header but the end
  while (true) {
    const std::string_view rest = bytes.substr(offset);
    if (rest.empty()) break;  // the end without zero blocks
    ++number;
    if (rest.size() < kBlock) {
      if (AllZero(rest)) break;
      if (number == 1) {
        return fail(
            "not a tar archive (nor gzip): " + std::to_string(rest.size()) +
            " bytes, less than one 512-byte header" + gz);
      }
      return fail("truncated archive: the header of member " +
                  std::to_string(number) + " at byte " +
                  std::to_string(offset) + gz + " is cut off (" +
                  std::to_string(rest.size()) + " of 512 bytes)");
    }
    const std::string_view header = rest.substr(0, kBlock);
    if (AllZero(header)) break;  // the end
    if (!ChecksumMatches(header)) {
      if (number == 1 && FieldText(header, kMagic).substr(0, 5) != "ustar") {
        return fail(std::string("not a tar archive (nor gzip): ") +
                    (gz.empty() ? "" : "the gzip'd data is not a tar: ") +
                    "no valid tar header at its start");
      }
      return fail("bad checksum in the header of member " +
                  std::to_string(number) + ", at byte " +
                  std::to_string(offset) + gz);
    }
    if (number > kMaxTarMembers) {
      return fail("more than " + std::to_string(kMaxTarMembers) + " members");
    }
    std::string name(FieldText(header, kName));
    const std::string_view prefix = FieldText(header, kPrefix);
    if (FieldText(header, kMagic).substr(0, 5) == "ustar" && !prefix.empty())
      name = std::string(prefix) + "/" + name;
    if (has_long_name) name = long_name;
    has_long_name = false;
    name = std::string(StripDotSlash(name));
    uint64_t size = 0, mode = 0, mtime = 0;
    if (!ParseNumber(header, kSize, &size) ||
        !ParseNumber(header, kMode, &mode) ||
        !ParseNumber(header, kMtime, &mtime)) {
      return fail("member " + std::to_string(number) + " '" + Printable(name) +
                  "': a size, mode or mtime field that is not a number");
    }
    const size_t data_offset = offset + kBlock;
    const size_t available = bytes.size() - data_offset;
    if (size > available) {
      return fail("truncated member '" + Printable(name) + "': needs " +
                  std::to_string(size) + " bytes, " +
                  std::to_string(available) + " left" + gz);
    }
    const std::string_view data = bytes.substr(data_offset, size);
    const uint64_t padded = (size + kBlock - 1) / kBlock * kBlock;
    offset = data_offset +
             static_cast<size_t>(std::min<uint64_t>(padded, available));
    const char type = header[kType.offset];
    if (type == 'x') {  // pax extended header of the next member
      if (!PaxPath(data, &long_name, &has_long_name)) {
        return fail("member " + std::to_string(number) +
                    ": malformed pax extended header");
      }
      continue;
    }
    if (type == 'L') {  // GNU long name of the next member
      const size_t nul = data.find('\0');
      long_name = std::string(data.substr(0, nul));
      has_long_name = true;
      continue;
    }
    if (type == 'g' || type == 'K') continue;  // global pax, GNU long link
    const bool is_file = type == '0' || type == '\0' || type == '7';
    const bool is_folder = type == '5' || name.empty() || name == "." ||
                           (is_file && name.back() == '/');
    if (!is_folder && !IsSafeMemberName(name)) {
      return fail("member " + std::to_string(number) + " '" + Printable(name) +
                  "': refused: a path outside the archive's folder "
                  "(absolute, or with '..')");
    }
    if (!is_file || is_folder) continue;  // folders, links, devices, FIFOs
    TarMember member;
    member.name = name;
    member.data = std::string(data);
    member.mode = static_cast<int>(mode & 07777);
    member.mtime_s = static_cast<int64_t>(mtime);
    member.uname = std::string(FieldText(header, kUname));
    members->push_back(std::move(member));
  }
  if (has_long_name) {
    return fail(
        "truncated archive: a long-name header with no member after it");
  }
  return true;
}

bool WriteTarMembers(const std::vector<TarMember>& members,
                     const std::string& dir,
                     std::vector<std::string>* paths,
                     std::string* error) {
  for (const TarMember& member : members) {
    const std::string path = dir + "/" + member.name;
    if (!IsSafeMemberName(member.name) || member.name.back() == '/') {
      *error = path + ": refused: not a file path inside the folder";
      return false;
    }
    // The sub-folders, each made here (a link in their place is refused).
    for (size_t slash = member.name.find('/'); slash != std::string::npos;
         slash = member.name.find('/', slash + 1)) {
      const std::string folder = dir + "/" + member.name.substr(0, slash);
      struct stat info;
      if (::mkdir(folder.c_str(), 0755) != 0 &&
          (errno != EEXIST || ::lstat(folder.c_str(), &info) != 0 ||
           !S_ISDIR(info.st_mode))) {
        *error = folder + ": cannot make the folder: " +
                 (errno == EEXIST ? "exists and is not a folder"
                                  : std::strerror(errno));
        return false;
      }
    }
    const int fd = ::open(path.c_str(),
                          O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                          0644);
    if (fd < 0) {
      *error = path + ": " + std::strerror(errno);
      return false;
    }
    size_t done = 0;
    while (done < member.data.size()) {
      const ssize_t n =
          ::write(fd, member.data.data() + done, member.data.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        *error = path + ": " + std::strerror(errno);
        ::close(fd);
        return false;
      }
      done += static_cast<size_t>(n);
    }
    if (::close(fd) != 0) {
      *error = path + ": " + std::strerror(errno);
      return false;
    }
    if (paths != nullptr) paths->push_back(path);
  }
  return true;
}

}  // namespace calib
