#include "core/io/image_file.h"

#include "core/io/input_files.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::WriteAll;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

class ImageFileTest : public calib::testing::TempDirTest {
 protected:
  // A 64x48 gradient encoded as `extension`.
  static std::string Encoded(const std::string& extension) {
    cv::Mat image(48, 64, CV_8U);
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) image.at<uchar>(r, c) = r * 4 + c;
    }
    std::vector<uchar> bytes;
    EXPECT_TRUE(cv::imencode(extension, image, bytes));
    return std::string(bytes.begin(), bytes.end());
  }
  std::string Write(const std::string& name, const std::string& bytes) {
    const std::string path = (folder_ / name).string();
    WriteAll(path, bytes);
    return path;
  }
  // ReadImageFile's message for `path` ("" when it reads).
  static std::string ReadError(const std::string& path) {
    cv::Mat image;
    std::string error;
    if (ReadImageFile(path, cv::IMREAD_GRAYSCALE, &image, &error)) {
      EXPECT_FALSE(image.empty());
      return "";
    }
    EXPECT_TRUE(image.empty());
    return error;
  }
};

TEST_F(ImageFileTest, CompleteFilesOfEachFormatRead) {
  for (const char* extension : {".png", ".jpg", ".bmp", ".pgm", ".tif"}) {
    SCOPED_TRACE(extension);
    const std::string path =
        Write(std::string("a") + extension, Encoded(extension));
    cv::Mat image;
    std::string error;
    ASSERT_TRUE(ReadImageFile(path, cv::IMREAD_GRAYSCALE, &image, &error))
        << error;
    EXPECT_EQ(image.cols, 64);
    EXPECT_EQ(image.rows, 48);
    EXPECT_TRUE(FindInputFile(path).has_value());
  }
}

// Cut anywhere, a JPEG or a PNG is refused (libjpeg would decode a cut
// JPEG partly, grey below the cut).
TEST_F(ImageFileTest, EveryTruncationOfAJpegOrAPngIsRefused) {
  for (const char* extension : {".jpg", ".png"}) {
    const std::string whole = Encoded(extension);
    for (size_t size = 1; size < whole.size(); size += 7) {
      SCOPED_TRACE(std::string(extension) + " cut at " + std::to_string(size));
      const std::string path = Write("cut.img", whole.substr(0, size));
      const std::string error = ReadError(path);
      EXPECT_FALSE(error.empty());
      if (size > 8) {
        EXPECT_THAT(error, HasSubstr("truncated"));
      }
    }
  }
}

TEST_F(ImageFileTest, TruncationMessagesSayWhere) {
  const std::string jpeg = Encoded(".jpg");
  EXPECT_THAT(ReadError(Write("a.jpg", jpeg.substr(0, jpeg.size() - 100))),
              HasSubstr("truncated JPEG: no end-of-image marker after the "
                        "image data (" +
                        std::to_string(jpeg.size() - 100) + " bytes)"));
  const std::string png = Encoded(".png");
  EXPECT_THAT(ReadError(Write("a.png", png.substr(0, 60))),
              HasSubstr("truncated PNG: chunk 'IDAT' at byte"));
}

TEST_F(ImageFileTest, BytesAfterTheEndOfAJpegAreAllowed) {
  EXPECT_EQ(
      ReadError(Write("padded.jpg", Encoded(".jpg") + std::string(64, 0))), "");
}

TEST_F(ImageFileTest, MissingEmptyFolderBrokenLinkAndGarbageAreRefused) {
  EXPECT_THAT(ReadError((folder_ / "none.png").string()),
              HasSubstr("No such file or directory"));
  EXPECT_THAT(ReadError(Write("empty.png", "")), HasSubstr("empty file"));
  fs::create_directory(folder_ / "dir.png");
  EXPECT_THAT(ReadError((folder_ / "dir.png").string()),
              HasSubstr("not a regular file"));
  fs::create_symlink(folder_ / "gone.png", folder_ / "link.png");
  EXPECT_THAT(ReadError((folder_ / "link.png").string()),
              HasSubstr("broken symbolic link to '" +
                        (folder_ / "gone.png").string() + "'"));
  EXPECT_THAT(ReadError(Write("text.png", "not an image at all")),
              HasSubstr("cannot be decoded as an image"));
}

}  // namespace
}  // namespace calib
