// libFuzzer harness for the tar reader (ReadTar, core/io/tar_archive.h) and
// ROS's INI camera layout (CameraInfoFromRosIni, core/io/ros_archive.h): the
// input is an archive, gzip'd or not, or an ost.txt. Whatever the bytes,
// neither may crash; an archive read has only safe member names (never
// outside a folder) and, written again by MakeTar (when it can be), reads
// back the same; a refusal leaves no members and is one line naming the
// file. The INI reader also runs on each member named ost.txt.
#include "core/io/ros_archive.h"
#include "core/io/tar_archive.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

void CheckIni(const std::string& text) {
  calib::CameraInfo info;
  std::string error;
  if (calib::CameraInfoFromRosIni(text, "ost.txt", &info, &error)) {
    Require(info.image_width > 0 && info.image_height > 0,
            "an INI camera has a size");
    std::string why;
    Require(calib::CheckCameraInfo(info, &why), "an INI camera is valid");
  } else {
    Require(error.rfind("ost.txt", 0) == 0, "an INI error names the file");
    Require(error.find('\n') == std::string::npos, "an INI error is one line");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 65536) return 0;
  const std::string input(reinterpret_cast<const char*>(data), size);
  CheckIni(input);

  std::vector<calib::TarMember> members;
  std::string error;
  if (!calib::ReadTar(input, "fuzz.tar", &members, &error)) {
    Require(members.empty(), "a refusal reads no members");
    Require(error.rfind("'fuzz.tar': ", 0) == 0, "a refusal names the file");
    Require(error.find('\n') == std::string::npos, "a refusal is one line");
    return 0;
  }
  for (const calib::TarMember& member : members) {
    Require(calib::IsSafeMemberName(member.name), "member names are safe");
    if (member.name == "ost.txt") CheckIni(member.data);
  }
  std::string tar;
  if (calib::MakeTar(members, &tar, &error)) {
    std::vector<calib::TarMember> again;
    Require(calib::ReadTar(tar, "again.tar", &again, &error),
            "what MakeTar writes reads back");
    Require(again.size() == members.size(), "the same number of members");
    for (size_t i = 0; i < again.size(); ++i) {
      Require(again[i].name == members[i].name, "the same names");
      Require(again[i].data == members[i].data, "the same data");
      Require(again[i].mode == members[i].mode, "the same modes");
    }
  }
  return 0;
}
