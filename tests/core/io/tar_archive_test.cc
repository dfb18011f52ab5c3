#include "core/io/tar_archive.h"

#include "tests/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ReadAll;
using calib::testing::WriteAll;

std::vector<TarMember> SampleMembers() {
  std::vector<TarMember> members(3);
  members[0].name = "left-0000.png";
  members[0].data = std::string("\x89PNG\r\n\x1a\n", 8) + std::string(700, 'a');
  members[1].name = "ost.yaml";
  members[1].data = "image_width: 640\n";
  members[2].name = "empty.txt";
  for (TarMember& member : members) {
    member.mtime_s = 1766400000;
    member.uname = "calibrator";
  }
  return members;
}

std::string Tar(const std::vector<TarMember>& members) {
  std::string tar, error;
  EXPECT_TRUE(MakeTar(members, &tar, &error)) << error;
  return tar;
}

std::string Gzip(const std::string& data) {
  std::string gz, error;
  EXPECT_TRUE(GzipCompress(data, &gz, &error)) << error;
  return gz;
}

void ExpectSameMembers(const std::vector<TarMember>& read,
                       const std::vector<TarMember>& written) {
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].name, written[i].name);
    EXPECT_EQ(read[i].data, written[i].data);
    EXPECT_EQ(read[i].mode, 0644);
    EXPECT_EQ(read[i].mtime_s, written[i].mtime_s);
    EXPECT_EQ(read[i].uname, "calibrator");
  }
}

// The failure message of ReadTar on `bytes` (and that it fails).
std::string ReadError(const std::string& bytes) {
  std::vector<TarMember> members;
  std::string error;
  EXPECT_FALSE(ReadTar(bytes, "in.tar", &members, &error));
  EXPECT_TRUE(members.empty());
  EXPECT_EQ(error.rfind("'in.tar': ", 0), 0u) << error;
  return error;
}

TEST(TarArchiveTest, RoundTripsPlainAndGzip) {
  const std::vector<TarMember> members = SampleMembers();
  const std::string tar = Tar(members);
  EXPECT_EQ(tar.size() % 10240, 0u);  // Python's record size
  for (const std::string& bytes : {tar, Gzip(tar)}) {
    std::vector<TarMember> read;
    std::string error;
    ASSERT_TRUE(ReadTar(bytes, "in.tar", &read, &error)) << error;
    ExpectSameMembers(read, members);
  }
  EXPECT_TRUE(IsGzip(Gzip(tar)));
  EXPECT_FALSE(IsGzip(tar));
  EXPECT_EQ(Gzip(tar), Gzip(tar));  // deterministic
}

TEST(TarArchiveTest, HeaderIsPythonTarfilesLayout) {
  const std::string tar = Tar(SampleMembers());
  EXPECT_EQ(tar.substr(0, 14), std::string("left-0000.png\0", 14));
  EXPECT_EQ(tar.substr(100, 8), std::string("0000644\0", 8));
  EXPECT_EQ(tar.substr(108, 16),
            std::string("0000000\0"
                        "0000000\0",
                        16));
  EXPECT_EQ(tar.substr(124, 12), std::string("00000001304\0", 12));  // 708
  EXPECT_EQ(tar[156], '0');
  EXPECT_EQ(tar.substr(257, 8),
            std::string("ustar\0"
                        "00",
                        8));
  EXPECT_EQ(tar.substr(265, 11), std::string("calibrator\0", 11));
  EXPECT_EQ(tar.substr(154, 2), std::string("\0 ", 2));  // "%06o\0 "
}

TEST(TarArchiveTest, LongNamesUseThePrefix) {
  std::vector<TarMember> members(1);
  members[0].name = std::string(120, 'd') + "/" + std::string(90, 'f');
  members[0].data = "x";
  std::vector<TarMember> read;
  std::string error;
  ASSERT_TRUE(ReadTar(Tar(members), "in.tar", &read, &error)) << error;
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].name, members[0].name);
  members[0].name = std::string(300, 'f');
  std::string tar;
  EXPECT_FALSE(MakeTar(members, &tar, &error));
  EXPECT_NE(error.find("does not fit"), std::string::npos) << error;
}

TEST(TarArchiveTest, EmptyArchiveHasNoMembers) {
  std::vector<TarMember> read(1);
  std::string error;
  EXPECT_TRUE(ReadTar(Tar({}), "in.tar", &read, &error)) << error;
  EXPECT_TRUE(read.empty());
}

TEST(TarArchiveTest, RefusesTruncatedArchives) {
  const std::string tar = Tar(SampleMembers());
  // Cut inside the first member's data, inside the second header, and a
  // gzip stream cut short.
  EXPECT_NE(ReadError(tar.substr(0, 700))
                .find("truncated member 'left-0000.png': needs 708 bytes, 188 "
                      "left"),
            std::string::npos);
  EXPECT_NE(ReadError(tar.substr(0, 512 + 1024 + 100))
                .find("the header of member 2 at byte 1536"),
            std::string::npos);
  const std::string gz = Gzip(tar);
  EXPECT_NE(ReadError(gz.substr(0, gz.size() / 2)).find("truncated gzip"),
            std::string::npos);
}

TEST(TarArchiveTest, RefusesABadChecksum) {
  std::string tar = Tar(SampleMembers());
  tar[1536 + 3] ^= 1;  // the name of member 2
  EXPECT_NE(ReadError(tar).find("bad checksum in the header of member 2, at "
                                "byte 1536"),
            std::string::npos);
  std::string gz = Gzip(Tar(SampleMembers()));
  gz[gz.size() / 2] ^= 0x55;
  EXPECT_NE(ReadError(gz).find("gzip"), std::string::npos);
}

TEST(TarArchiveTest, RefusesWhatIsNoArchive) {
  EXPECT_NE(ReadError("").find("empty file"), std::string::npos);
  EXPECT_NE(ReadError("hello\n").find("not a tar archive"), std::string::npos);
  EXPECT_NE(ReadError(std::string(2048, 'x')).find("not a tar archive"),
            std::string::npos);
  EXPECT_NE(ReadError(Gzip(std::string(2048, 'x'))).find("not a tar archive"),
            std::string::npos);
}

TEST(TarArchiveTest, RefusesPathsOutsideTheFolder) {
  for (const char* name : {"../x", "a/../../x", "/etc/passwd", "a/.."}) {
    std::vector<TarMember> members = SampleMembers();
    // MakeTar refuses them; patch a written header instead.
    std::string tar = Tar(members);
    std::string header = tar.substr(0, 512);
    std::fill(header.begin(), header.begin() + 100, '\0');
    std::copy(name, name + std::strlen(name), header.begin());
    std::fill(header.begin() + 148, header.begin() + 156, ' ');
    unsigned sum = 0;
    for (char c : header) sum += static_cast<unsigned char>(c);
    char checksum[8];
    std::snprintf(checksum, sizeof(checksum), "%06o", sum);
    std::copy(checksum, checksum + 7, header.begin() + 148);
    tar.replace(0, 512, header);
    const std::string error = ReadError(tar);
    EXPECT_NE(error.find("member 1 '" + std::string(name) + "': refused"),
              std::string::npos)
        << error;
    std::string made, make_error;
    members[0].name = name;
    EXPECT_FALSE(MakeTar(members, &made, &make_error));
  }
  EXPECT_TRUE(IsSafeMemberName("a/b..c/..d"));
  EXPECT_FALSE(IsSafeMemberName(""));
}

TEST(TarArchiveTest, ReadsPaxAndGnuLongNamesAndSkipsFolders) {
  // Seeds of the fuzz corpus, written by Python's tarfile (PAX and GNU
  // formats, a folder entry and "./" names).
  const fs::path corpus =
      fs::path(CALIB_SOURCE_DIR) / "tests/fuzz/corpus/tar_archive";
  const struct {
    const char* file;
    std::string name;
  } cases[] = {
      {"pax_long_name.tar",
       [] {
         std::string n;
         for (int i = 0; i < 60; ++i) n += "d/";
         return n + "left-0001.png";
       }()},
      {"gnu_long_name.tar", std::string(120, 'e') + "/left-0002.png"},
      {"folder_and_dot_slash.tar", "left-0000.png"},
  };
  for (const auto& c : cases) {
    std::vector<TarMember> read;
    std::string error;
    ASSERT_TRUE(ReadTar(ReadAll(corpus / c.file), c.file, &read, &error))
        << error;
    ASSERT_EQ(read.size(), 1u) << c.file;
    EXPECT_EQ(read[0].name, c.name);
  }
}

class TarMembersTest : public calib::testing::TempDirTest {};

TEST_F(TarMembersTest, WritesMembersInsideTheFolderOnly) {
  std::vector<TarMember> members = SampleMembers();
  members[2].name = "sub/dir/file.txt";
  std::vector<std::string> paths;
  std::string error;
  ASSERT_TRUE(WriteTarMembers(members, folder_.string(), &paths, &error))
      << error;
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(ReadAll(folder_ / "left-0000.png"), members[0].data);
  EXPECT_TRUE(fs::is_regular_file(folder_ / "sub/dir/file.txt"));
  // Again: the files exist, nothing is replaced.
  EXPECT_FALSE(WriteTarMembers(members, folder_.string(), nullptr, &error));
  EXPECT_NE(error.find("left-0000.png: File exists"), std::string::npos)
      << error;

  const fs::path inside = folder_ / "inside";
  fs::create_directory(inside);
  std::vector<TarMember> bad(1);
  bad[0].name = "../escaped.txt";
  EXPECT_FALSE(WriteTarMembers(bad, inside.string(), nullptr, &error));
  EXPECT_FALSE(fs::exists(folder_ / "escaped.txt"));
  // A link in the folder is not followed.
  fs::create_symlink(folder_ / "target", inside / "link");
  bad[0].name = "link";
  EXPECT_FALSE(WriteTarMembers(bad, inside.string(), nullptr, &error));
  EXPECT_FALSE(fs::exists(folder_ / "target"));
}

TEST_F(TarMembersTest, ReadsWhatSystemTarWrites) {
  // GNU tar, when it is there: "./" names, a folder entry, a gzip file.
  if (std::system("command -v tar >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no tar";
  fs::create_directory(folder_ / "in");
  WriteAll(folder_ / "in" / "left-0000.png", "png bytes");
  WriteAll(folder_ / "in" / "ost.txt", std::string(3000, 'o'));
  const std::string archive = (folder_ / "a.tar.gz").string();
  ASSERT_EQ(std::system(("tar -C '" + (folder_ / "in").string() + "' -czf '" +
                         archive + "' .")
                            .c_str()),
            0);
  std::vector<TarMember> read;
  std::string error;
  ASSERT_TRUE(ReadTar(ReadAll(archive), archive, &read, &error)) << error;
  ASSERT_EQ(read.size(), 2u);
  for (const TarMember& member : read) {
    EXPECT_EQ(member.data, ReadAll(folder_ / "in" / member.name))
        << member.name;
  }
}

}  // namespace
}  // namespace calib
