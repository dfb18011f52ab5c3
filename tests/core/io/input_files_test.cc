#include "core/io/input_files.h"

#include "core/io/atomic_file.h"
#include "core/io/text_parsing.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::WriteAll;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

class InputFilesTest : public calib::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ForgetInputFiles();
    input_ = (folder_ / "calibration.txt").string();
    WriteAll(input_, "the input\n");
  }
  void TearDown() override {
    ForgetInputFiles();
    TempDirTest::TearDown();
  }

  void ReadInput() {
    std::string content, error;
    ASSERT_TRUE(ReadTextFile(input_, &content, &error)) << error;
  }

  std::string input_;
};

TEST_F(InputFilesTest, AFileReadIsAnInputUnderTheNameItWasReadBy) {
  EXPECT_FALSE(FindInputFile(input_).has_value());
  ReadInput();
  ASSERT_TRUE(FindInputFile(input_).has_value());
  EXPECT_EQ(*FindInputFile(input_), input_);
  EXPECT_FALSE(FindInputFile((folder_ / "other.txt").string()).has_value());
}

// A symbolic link, a hard link and a path through ".." name the same file.
TEST_F(InputFilesTest, EveryNameOfTheSameFileIsTheInput) {
  ReadInput();
  fs::create_directory(folder_ / "sub");
  fs::create_symlink(input_, folder_ / "link.txt");
  fs::create_hard_link(input_, folder_ / "hard.txt");
  for (const fs::path& other : {folder_ / "link.txt",
                                folder_ / "hard.txt",
                                folder_ / "sub" / ".." / "calibration.txt"}) {
    EXPECT_TRUE(FindInputFile(other.string()).has_value()) << other;
  }
}

TEST_F(InputFilesTest, CommitRefusesToReplaceAnInputAndWritesNothing) {
  ReadInput();
  AtomicFileSet files;
  files.Add((folder_ / "out" / "report.json").string(), "{}\n");
  files.Add((folder_ / "sub" / ".." / "calibration.txt").string(), "output\n");
  std::string error;
  EXPECT_FALSE(files.Commit(&error));
  EXPECT_THAT(error,
              HasSubstr("is an input of this run (read as '" + input_ +
                        "'); not overwritten"));
  EXPECT_EQ(ReadAll(input_), "the input\n");
  EXPECT_FALSE(fs::exists(folder_ / "out" / "report.json"));
}

TEST_F(InputFilesTest, WriteFileAtomicallyRefusesAnInputThroughALink) {
  ReadInput();
  fs::create_symlink(input_, folder_ / "link.txt");
  std::string error;
  EXPECT_FALSE(
      WriteFileAtomically((folder_ / "link.txt").string(), "x", &error));
  EXPECT_THAT(error, HasSubstr("is an input of this run"));
  EXPECT_EQ(ReadAll(input_), "the input\n");
}

TEST_F(InputFilesTest, AFileNotReadIsWrittenAsBefore) {
  std::string error;
  EXPECT_TRUE(WriteFileAtomically(input_, "replaced\n", &error)) << error;
  EXPECT_EQ(ReadAll(input_), "replaced\n");
}

TEST_F(InputFilesTest, NotedImageIsAnInput) {
  const std::string image = (folder_ / "left01.jpg").string();
  WriteAll(image, "jpeg bytes");
  NoteInputFile(image);
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(image, "text", &error));
  EXPECT_EQ(ReadAll(image), "jpeg bytes");
  NoteInputFile((folder_ / "missing.png").string());  // not noted, no crash
  EXPECT_FALSE(FindInputFile((folder_ / "missing.png").string()).has_value());
}

}  // namespace
}  // namespace calib
