#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace calib {

// Tar archives (POSIX ustar), gzip'd or not, read and written in memory: what
// ROS camera_calibration saves (/tmp/calibrationdata.tar.gz, Python's tarfile;
// docs/formats.md) and what calib_camera reads with --tarfile and writes with
// --tarfile_out (ros_archive.h).

// One regular file of an archive.
struct TarMember {
  std::string name;     // relative path inside the archive, '/'-separated
  std::string data;     // the file's bytes
  int mode = 0644;      // permission bits
  int64_t mtime_s = 0;  // modification time, seconds since 1970
  std::string uname;    // owner's user name ("calibrator" for ROS)
};

// At most this many bytes of archive content are read (after gunzip): a ROS
// archive of a few hundred 640x480 PNGs is ~100 MB. Larger is refused.
inline constexpr int64_t kMaxTarBytes = int64_t{2} << 30;  // 2 GiB
// At most this many members.
inline constexpr int kMaxTarMembers = 100000;

// The archive of `members`, in the layout of Python's tarfile (what ROS writes):
// one 512-byte ustar header per member ("ustar\0" "00", uid and gid 0, gname
// empty, octal fields NUL-terminated, the checksum "%06o\0 "), its data padded
// to 512 bytes, two zero blocks, and zeros up to a multiple of 10240 bytes.
// Names longer than 100 bytes go into the ustar prefix when they split at a
// '/'. False with *error when a member cannot be written in ustar: an empty
// name, or one that is too long, absolute, has a ".." component or a NUL, a
// member of 8 GiB or more.
bool MakeTar(const std::vector<TarMember>& members,
             std::string* archive,
             std::string* error);

// `data` gzip-compressed (RFC 1952; no file name, mtime 0, so the same input
// gives the same bytes). False with *error only when zlib fails.
bool GzipCompress(std::string_view data,
                  std::string* gzipped,
                  std::string* error);

// Whether `bytes` starts with the gzip magic (1f 8b).
bool IsGzip(std::string_view bytes);

// Reads an archive: `bytes` is the whole file, gzip'd (IsGzip; concatenated
// gzip members are read one after the other, as gunzip does) or a plain tar.
// *members gets its regular files in archive order; folders, links and
// devices are skipped (never followed), and pax ('x') and GNU long-name ('L')
// headers are applied to the member they precede. `path` is used only in
// messages. False, with *error = "'<path>': <what>" and *members empty, when
//   - it is neither gzip nor tar ("not a tar archive (nor gzip): ..."), empty,
//     or the gzip data is corrupt or truncated;
//   - a header's checksum is wrong ("bad checksum in the header of member 3,
//     at byte 1536"; members count from 1);
//   - a member's data runs past the end ("truncated member 'left-0002.png':
//     needs 4096 bytes, 100 left") or a header is cut off;
//   - a member's name is absolute or has a ".." component ("member 2
//     '../x': refused: a path outside the archive's folder");
//   - a numeric field does not parse, or a limit (kMaxTarBytes,
//     kMaxTarMembers) is passed.
// The end of the archive is two zero blocks, or the end of the data at a
// block boundary (Python's tarfile and GNU tar accept that too). Never throws.
bool ReadTar(std::string_view bytes,
             const std::string& path,
             std::vector<TarMember>* members,
             std::string* error);

// Whether `name` is a relative member path that stays inside a folder: not
// empty, no leading '/', no ".." component, no NUL.
bool IsSafeMemberName(std::string_view name);

// Writes each member as a file under the existing folder `dir` (sub-folders
// of a name are created), each a new file (O_EXCL, not following links), so
// nothing is written outside `dir`; *paths (may be null) gets the files'
// paths in member order. False with *error = "<dir>/<name>: <reason>" on the
// first failure (an unsafe name, a file that exists, a write error); the
// files written before it are left for the caller (a temporary folder).
bool WriteTarMembers(const std::vector<TarMember>& members,
                     const std::string& dir,
                     std::vector<std::string>* paths,
                     std::string* error);

}  // namespace calib
