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

// The offset of a JPEG's entropy-coded data (after its last SOS header) and of
// its end-of-image marker.
void JpegScanData(const std::string& jpeg, size_t* data, size_t* end) {
  const size_t sos = jpeg.rfind("\xFF\xDA", std::string::npos, 2);
  ASSERT_NE(sos, std::string::npos);
  const size_t length = (static_cast<unsigned char>(jpeg[sos + 2]) << 8) |
                        static_cast<unsigned char>(jpeg[sos + 3]);
  *data = sos + 2 + length;
  *end = jpeg.rfind("\xFF\xD9", std::string::npos, 2);
  ASSERT_LT(*data + 20, *end);
}

// A PNG with `chunk` (type and data; length and a wrong CRC added) before its
// first IDAT.
std::string PngWithBadChunk(const std::string& png, const std::string& chunk) {
  const size_t idat = png.find("IDAT");
  EXPECT_NE(idat, std::string::npos);
  const size_t length = chunk.size() - 4;
  std::string bytes = png;
  bytes.insert(idat - 4,
               std::string{0, 0, 0, static_cast<char>(length)} + chunk +
                   std::string(4, '\0'));
  return bytes;
}

// A JPEG whose markers are all there but whose image data is zeroed: libjpeg
// decodes it, fills the image from the damage on grey and prints "Corrupt
// JPEG data: premature end of data segment" naming no file. The read fails
// with that message, and nothing reaches stderr.
TEST_F(ImageFileTest,
       ACompleteJpegWithCorruptDataIsRefusedWithTheDecodersWords) {
  std::string jpeg = Encoded(".jpg");
  size_t data = 0, end = 0;
  JpegScanData(jpeg, &data, &end);
  for (size_t i = data + 10; i < end - 5; ++i) jpeg[i] = 0;
  ASSERT_EQ(ImageBytesIncomplete(jpeg), "");  // complete by its markers
  const std::string path = Write("corrupt.jpg", jpeg);
  ::testing::internal::CaptureStderr();
  const std::string error = ReadError(path);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(error,
            "the decoder reports: Corrupt JPEG data: premature end of data "
            "segment");
}

// Bytes between the image data and the end-of-image marker: libjpeg may
// warn, the image is whole.
TEST_F(ImageFileTest, BytesBeforeTheEndOfImageMarkerLeaveTheImageGood) {
  std::string jpeg = Encoded(".jpg");
  size_t data = 0, end = 0;
  JpegScanData(jpeg, &data, &end);
  jpeg.insert(end, "abc");
  EXPECT_EQ(ReadError(Write("extra.jpg", jpeg)), "");
}

// A PNG whose image data fails its CRC: libpng's error is part of the
// message, not printed by libpng.
TEST_F(ImageFileTest, APngWithABadImageChunkNamesLibpngsError) {
  std::string png = Encoded(".png");
  const size_t idat = png.find("IDAT");
  const size_t length = (static_cast<unsigned char>(png[idat - 2]) << 8) |
                        static_cast<unsigned char>(png[idat - 1]);
  png[idat + 4 + length] ^= 0x55;  // the IDAT's CRC
  ::testing::internal::CaptureStderr();
  const std::string error = ReadError(Write("bad_crc.png", png));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_THAT(error, HasSubstr("cannot be decoded as an image"));
  EXPECT_THAT(error,
              HasSubstr("the decoder reports: libpng error: IDAT: CRC error"));
}

// An ancillary chunk with a bad CRC: libpng warns and decodes the image. The
// warning goes to the caller, or to stderr as one line naming the file.
TEST_F(ImageFileTest, ADecoderWarningIsAttributedToTheFile) {
  const std::string path =
      Write("text.png",
            PngWithBadChunk(Encoded(".png"), std::string("tEXta\0bcd", 9)));
  cv::Mat image;
  std::string error, warning;
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(
      ReadImageFile(path, cv::IMREAD_GRAYSCALE, &image, &error, &warning))
      << error;
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(image.cols, 64);
  EXPECT_EQ(warning, "libpng warning: tEXt: CRC error");

  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(ReadImageFile(path, cv::IMREAD_GRAYSCALE, &image, &error));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "warning: " + path + ": libpng warning: tEXt: CRC error\n");
}

TEST(SortDecoderMessagesTest, CorruptDataAndOtherMessagesApart) {
  std::string corrupt, other;
  SortDecoderMessages(
      "Corrupt JPEG data: bad Huffman code\n"
      "  Corrupt JPEG data: 3 extraneous bytes before marker 0xd9\n"
      "\n"
      "libpng warning: iCCP: known incorrect sRGB profile\n"
      "Premature end of JPEG file\n"
      "Corrupt JPEG data: 2 extraneous bytes before marker 0xd3\x01",
      &corrupt,
      &other);
  EXPECT_EQ(corrupt,
            "Corrupt JPEG data: bad Huffman code; Premature end of JPEG file; "
            "Corrupt JPEG data: 2 extraneous bytes before marker 0xd3?");
  EXPECT_EQ(other,
            "Corrupt JPEG data: 3 extraneous bytes before marker 0xd9; "
            "libpng warning: iCCP: known incorrect sRGB profile");
  SortDecoderMessages("libpng error: IDAT: CRC error", &corrupt, &other);
  EXPECT_EQ(corrupt, "libpng error: IDAT: CRC error");
  EXPECT_EQ(other, "");
}

}  // namespace
}  // namespace calib
