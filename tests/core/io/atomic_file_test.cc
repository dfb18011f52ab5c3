#include "core/io/atomic_file.h"

#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::UnorderedElementsAre;

namespace fs = std::filesystem;

class AtomicFileTest : public calib::testing::TempDirTest {
 protected:
  std::string PathOf(const std::string& name) const {
    return (folder_ / name).string();
  }

  // Every entry below the test folder, relative to it: shows stray temporaries.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const fs::directory_entry& entry :
         fs::recursive_directory_iterator(folder_)) {
      names.push_back(fs::relative(entry.path(), folder_).string());
    }
    return names;
  }

  static std::string Read(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    std::ostringstream content;
    content << file.rdbuf();
    return content.str();
  }

  static void Write(const std::string& path, const std::string& content) {
    std::ofstream(path, std::ios::binary) << content;
  }
};

TEST_F(AtomicFileTest, WritesContent) {
  const std::string path = PathOf("out.yaml");
  const std::string content("a: 1\nbinary\0byte\n", 17);
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, content, &error)) << error;
  EXPECT_EQ(Read(path), content);
  EXPECT_THAT(Entries(), UnorderedElementsAre("out.yaml"));
}

TEST_F(AtomicFileTest, WritesEmptyContent) {
  const std::string path = PathOf("empty.txt");
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, "", &error)) << error;
  EXPECT_TRUE(fs::exists(path));
  EXPECT_EQ(fs::file_size(path), 0u);
}

TEST_F(AtomicFileTest, ReplacesExistingFileAndKeepsItsMode) {
  const std::string path = PathOf("out.txt");
  Write(path, "old content that is longer than the new one");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, "new", &error)) << error;
  EXPECT_EQ(Read(path), "new");
  struct stat status;
  ASSERT_EQ(::stat(path.c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0640u);
  EXPECT_THAT(Entries(), UnorderedElementsAre("out.txt"));
}

TEST_F(AtomicFileTest, NewFileGetsModeFromUmask) {
  const mode_t previous = ::umask(027);
  const std::string path = PathOf("new.txt");
  std::string error;
  const bool written = WriteFileAtomically(path, "x", &error);
  ::umask(previous);
  ASSERT_TRUE(written) << error;
  struct stat status;
  ASSERT_EQ(::stat(path.c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0640u)
      << "0666 minus umask 027, not mkstemp's 0600";
}

TEST_F(AtomicFileTest, RelativePathInWorkingFolder) {
  const fs::path previous = fs::current_path();
  fs::current_path(folder_);
  std::string error;
  const bool written = WriteFileAtomically("relative.txt", "r", &error);
  fs::current_path(previous);
  ASSERT_TRUE(written) << error;
  EXPECT_EQ(Read(PathOf("relative.txt")), "r");
  EXPECT_THAT(Entries(), UnorderedElementsAre("relative.txt"));
}

TEST_F(AtomicFileTest, MissingFolderFailsAndLeavesNothing) {
  const std::string path = PathOf("no/such/folder/out.txt");
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(path, "content", &error));
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(error, HasSubstr("No such file or directory"));
  EXPECT_THAT(Entries(), IsEmpty());
}

TEST_F(AtomicFileTest, ParentIsARegularFileFailsAndLeavesNothing) {
  // The tests run as root, which ignores a read-only folder; a file as parent
  // stops anyone.
  const std::string blocker = PathOf("blocker");
  Write(blocker, "not a folder");
  const std::string path = blocker + "/out.txt";
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(path, "content", &error));
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(error, HasSubstr("Not a directory"));
  EXPECT_THAT(Entries(), UnorderedElementsAre("blocker"));
  EXPECT_EQ(Read(blocker), "not a folder");
}

TEST_F(AtomicFileTest, TargetIsAFolderFailsAndLeavesNoTemporary) {
  fs::create_directory(folder_ / "taken");
  const std::string path = PathOf("taken");
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(path, "content", &error));
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(Entries(), UnorderedElementsAre("taken"));
}

TEST_F(AtomicFileTest, PathWithoutFileNameFails) {
  const std::string path = folder_.string() + "/";
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(path, "content", &error));
  EXPECT_THAT(error, HasSubstr(path));
  EXPECT_THAT(Entries(), IsEmpty());
}

TEST_F(AtomicFileTest, LongFileNameStillGetsATemporary) {
  const std::string name(
      250, 'n');  // the temporary's name would pass NAME_MAX if not cut
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(PathOf(name), "long", &error)) << error;
  EXPECT_THAT(Entries(), UnorderedElementsAre(name));
}

TEST_F(AtomicFileTest, FileSetCreatesFolderAndWritesAll) {
  AtomicFileSet files;
  files.Add(PathOf("out/a.yaml"), "a");
  files.Add(PathOf("out/b.json"), "b");
  files.Add(PathOf("out/images/c.png"), "c");
  std::string error;
  ASSERT_TRUE(files.Commit(&error)) << error;
  EXPECT_EQ(Read(PathOf("out/a.yaml")), "a");
  EXPECT_EQ(Read(PathOf("out/b.json")), "b");
  EXPECT_EQ(Read(PathOf("out/images/c.png")), "c");
  EXPECT_THAT(
      Entries(),
      UnorderedElementsAre(
          "out", "out/a.yaml", "out/b.json", "out/images", "out/images/c.png"));
}

TEST_F(AtomicFileTest, FileSetAddSamePathReplacesContent) {
  AtomicFileSet files;
  files.Add(PathOf("a.txt"), "first");
  files.Add(PathOf("a.txt"), "second");
  ASSERT_EQ(files.files().size(), 1u);
  std::string error;
  ASSERT_TRUE(files.Commit(&error)) << error;
  EXPECT_EQ(Read(PathOf("a.txt")), "second");
}

TEST_F(AtomicFileTest, EmptyFileSetCommits) {
  AtomicFileSet files;
  std::string error;
  EXPECT_TRUE(files.Commit(&error)) << error;
  EXPECT_THAT(Entries(), IsEmpty());
}

TEST_F(AtomicFileTest, FileSetIsAllOrNothing) {
  // Two existing outputs, then a set whose last file cannot be written: by then
  // the first two temporaries exist, and they must go while the old outputs
  // stay as they were.
  Write(PathOf("a.yaml"), "old a");
  Write(PathOf("b.json"), "old b");
  const std::string blocker = PathOf("blocker");
  Write(blocker, "file");
  AtomicFileSet files;
  files.Add(PathOf("a.yaml"), "new a");
  files.Add(PathOf("b.json"), "new b");
  files.Add(PathOf("new.txt"), "new file");
  files.Add(blocker + "/sub/c.png", "c");
  std::string error;
  EXPECT_FALSE(files.Commit(&error));
  EXPECT_THAT(error, HasSubstr(blocker + "/sub/c.png"));
  EXPECT_THAT(error, HasSubstr("Not a directory"));
  EXPECT_EQ(Read(PathOf("a.yaml")), "old a");
  EXPECT_EQ(Read(PathOf("b.json")), "old b");
  EXPECT_THAT(Entries(), UnorderedElementsAre("a.yaml", "b.json", "blocker"));
}

TEST_F(AtomicFileTest, FileSetRefusesAFolderTargetBeforeRenaming) {
  Write(PathOf("a.yaml"), "old a");
  fs::create_directory(folder_ / "taken");
  AtomicFileSet files;
  files.Add(PathOf("a.yaml"), "new a");
  files.Add(PathOf("taken"), "x");
  std::string error;
  EXPECT_FALSE(files.Commit(&error));
  EXPECT_THAT(error, HasSubstr(PathOf("taken")));
  EXPECT_EQ(Read(PathOf("a.yaml")), "old a");
  EXPECT_THAT(Entries(), UnorderedElementsAre("a.yaml", "taken"));
}

}  // namespace
}  // namespace calib
