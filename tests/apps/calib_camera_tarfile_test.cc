// calib_camera --tarfile and --tarfile_out end to end: ROS camera_calibration's
// archive (calibrationdata.tar.gz) made here from 6 calib_synth board views
// (about 1 s to render, once for the binary), in ROS's layout with a
// ROS-written ost.yaml and ost.txt; --tarfile must give what --images gives
// on the same PNGs, --tarfile_out must write ROS's layout, and a bad archive
// must fail with a message naming it and nothing written.
#include "core/io/camera_yaml.h"
#include "core/io/ros_archive.h"
#include "core/io/tar_archive.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ReadAll;
using calib::testing::RunApp;
using calib::testing::RunResult;
using calib::testing::WriteAll;
using ::testing::HasSubstr;

constexpr char kBoard[] = "--board=chessboard:9x6:0.025";

// What ROS camera_calibration's lryaml writes (numpy's array2string with 5
// decimals, "%8f" for the distortion), for a 640x480 camera.
constexpr char kRosYaml[] =
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_name: narrow_stereo\n"
    "camera_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [521.12345,   0.     , 319.5    ,\n"
    "           0.     , 520.98765, 240.1    ,\n"
    "           0.     ,   0.     ,   1.     ]\n"
    "distortion_model: plumb_bob\n"
    "distortion_coefficients:\n"
    "  rows: 1\n"
    "  cols: 5\n"
    "  data: [-0.250000, 0.080000, 0.000000, 0.000000, 0.000000]\n"
    "rectification_matrix:\n"
    "  rows: 3\n"
    "  cols: 3\n"
    "  data: [1., 0., 0.,\n"
    "         0., 1., 0.,\n"
    "         0., 0., 1.]\n"
    "projection_matrix:\n"
    "  rows: 3\n"
    "  cols: 4\n"
    "  data: [521.12345,   0.     , 319.5    ,   0.     ,\n"
    "           0.     , 520.98765, 240.1    ,   0.     ,\n"
    "           0.     ,   0.     ,   1.     ,   0.     ]\n";

// One thread: calib_camera's numbers are the same to the last bit from run
// to run only then (with more, Ceres' sums may differ in the 14th digit), and
// the tests compare files byte for byte. No view pictures: faster.
RunResult RunCamera(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_CAMERA_BIN);
  args.push_back("--threads=1");
  args.push_back("--max_view_pictures=0");
  return RunApp(args);
}

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

bool NoFilesIn(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

TarMember Member(const std::string& name, const std::string& data) {
  TarMember member;
  member.name = name;
  member.data = data;
  member.mtime_s = 1766400000;
  member.uname = "calibrator";
  return member;
}

// The views, rendered once: views/left-0000.png ... (ROS's names) and the
// ROS-layout archive of them.
struct Shared {
  fs::path dir;
  fs::path views;
  std::vector<TarMember> members;  // the archive's, in ROS's order
  std::string error;
};

const Shared& SharedViews() {
  static const Shared* shared = [] {
    auto* s = new Shared;
    std::string pattern =
        (fs::temp_directory_path() / "calib_tarfile_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      s->error = "mkdtemp failed";
      return s;
    }
    s->dir = pattern;
    // Removed when the test binary ends.
    static fs::path shared_dir;
    shared_dir = s->dir;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(shared_dir, ec);
    });
    const fs::path rendered = s->dir / "rendered";
    const RunResult synth = RunApp({CALIB_SYNTH_BIN,
                                    "--kind=board_images",
                                    "--num_views=6",
                                    "--seed=5",
                                    Flag("out_dir", rendered)});
    if (synth.status != 0) {
      s->error = "calib_synth failed: " + synth.err;
      return s;
    }
    s->views = s->dir / "views";
    fs::create_directory(s->views);
    for (int i = 0; i < 6; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "left-%04d.png", i);
      const std::string png =
          ReadAll(rendered / ("view_00" + std::to_string(i) + ".png"));
      WriteAll(s->views / name, png);
      s->members.push_back(Member(name, png));
    }
    CameraInfo info;
    std::string error;
    if (!CameraInfoFromRosYaml(kRosYaml, "ost.yaml", &info, &error)) {
      s->error = error;
      return s;
    }
    s->members.push_back(Member("ost.yaml", kRosYaml));
    s->members.push_back(Member("ost.txt", CameraInfoToRosIni(info)));
    return s;
  }();
  return *shared;
}

class TarfileTest : public calib::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_TRUE(SharedViews().error.empty()) << SharedViews().error;
  }
  // The archive of `members` written to `name` in the test's folder.
  fs::path WriteArchive(const std::string& name,
                        const std::vector<TarMember>& members,
                        bool gzip) {
    std::string tar, error;
    EXPECT_TRUE(MakeTar(members, &tar, &error)) << error;
    std::string gz;
    if (gzip) {
      EXPECT_TRUE(GzipCompress(tar, &gz, &error)) << error;
    }
    WriteAll(folder_ / name, gzip ? gz : tar);
    return folder_ / name;
  }
};

TEST_F(TarfileTest, SameResultAsImagesAndRosBesideIt) {
  const Shared& s = SharedViews();
  const fs::path images_out = folder_ / "images_out";
  const RunResult images =
      RunCamera({Flag("images", s.views), kBoard, Flag("out_dir", images_out)});
  ASSERT_EQ(images.status, 0) << images.err;
  {
    const fs::path archive =
        WriteArchive("calibrationdata.tar.gz", s.members, /*gzip=*/true);
    const fs::path out = folder_ / "gz_out";
    const RunResult r =
        RunCamera({Flag("tarfile", archive), kBoard, Flag("out_dir", out)});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(ReadAll(out / "ost.yaml"), ReadAll(images_out / "ost.yaml"));
    EXPECT_EQ(ReadAll(out / "camera.yaml"),
              ReadAll(images_out / "camera.yaml"));
    EXPECT_THAT(r.out,
                HasSubstr("ROS camera_calibration's calibration in the "
                          "archive (ost.yaml) next to calib's:"));
    EXPECT_THAT(r.out, HasSubstr("calib - ROS\n  fx             521.123"));
    const nlohmann::json report =
        nlohmann::json::parse(ReadAll(out / "report.json"));
    EXPECT_THAT(report.dump(), HasSubstr("ros_archive"));
    EXPECT_THAT(report.dump(), HasSubstr("--tarfile=" + archive.string()));
  }
  // A plain tar the same; the extracted images go into $TMPDIR and are
  // removed: nothing is left there.
  const fs::path tmp = folder_ / "tmp";
  fs::create_directory(tmp);
  const fs::path plain =
      WriteArchive("calibrationdata.tar", s.members, /*gzip=*/false);
  const RunResult r = RunApp({"env",
                              "TMPDIR=" + tmp.string(),
                              CALIB_CAMERA_BIN,
                              Flag("tarfile", plain),
                              kBoard,
                              "--threads=1",
                              "--max_view_pictures=0",
                              Flag("out_dir", folder_ / "tar_out")});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadAll(folder_ / "tar_out" / "ost.yaml"),
            ReadAll(images_out / "ost.yaml"));
  EXPECT_TRUE(NoFilesIn(tmp));
}

TEST_F(TarfileTest, TarfileOutWritesRosLayout) {
  const Shared& s = SharedViews();
  const fs::path out = folder_ / "out";
  const fs::path written = folder_ / "sub" / "calibrationdata.tar.gz";
  fs::create_directory(folder_ / "sub");
  const RunResult r = RunCamera({Flag("images", s.views),
                                 kBoard,
                                 Flag("out_dir", out),
                                 Flag("tarfile_out", written)});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote " + written.string()));
  std::vector<TarMember> members;
  std::string error;
  ASSERT_TRUE(ReadTar(ReadAll(written), written.string(), &members, &error))
      << error;
  ASSERT_EQ(members.size(), 8u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(members[i].name, s.members[i].name);
    EXPECT_EQ(members[i].data, s.members[i].data);  // the PNG files as read
    EXPECT_EQ(members[i].mode, 0644);
    EXPECT_EQ(members[i].uname, "calibrator");
  }
  EXPECT_EQ(members[6].name, "ost.yaml");
  EXPECT_EQ(members[6].data, ReadAll(out / "ost.yaml"));
  EXPECT_EQ(members[7].name, "ost.txt");
  CameraInfo yaml, ini;
  ASSERT_TRUE(CameraInfoFromRosYaml(members[6].data, "y", &yaml, &error));
  ASSERT_TRUE(CameraInfoFromRosIni(members[7].data, "t", &ini, &error))
      << error;
  EXPECT_EQ(ini.camera_name, "camera");
  EXPECT_LT((ini.camera_matrix - yaml.camera_matrix).cwiseAbs().maxCoeff(),
            5.1e-7);
  // And read back by --tarfile: the same calibration.
  const fs::path again = folder_ / "again";
  const RunResult back =
      RunCamera({Flag("tarfile", written), kBoard, Flag("out_dir", again)});
  ASSERT_EQ(back.status, 0) << back.err;
  EXPECT_EQ(ReadAll(again / "ost.yaml"), ReadAll(out / "ost.yaml"));
  EXPECT_THAT(back.out, HasSubstr("calib - ROS"));
}

TEST_F(TarfileTest, BadArchivesFailNamingTheFile) {
  const Shared& s = SharedViews();
  const fs::path out = folder_ / "out";
  const fs::path good = WriteArchive("good.tar.gz", s.members, true);
  const std::string bytes = ReadAll(good);
  WriteAll(folder_ / "cut.tar.gz", bytes.substr(0, bytes.size() / 2));
  WriteAll(folder_ / "text.tar.gz", "not an archive\n");
  WriteArchive("right_only.tar", {Member("right-0000.png", "x")}, false);
  WriteArchive("bad_png.tar",
               {s.members[0], Member("left-0001.png", "not a PNG")},
               false);
  WriteArchive(
      "escape.tar", {Member("left-0000.png", s.members[0].data)}, false);
  {
    // A member "../escaped.png" (MakeTar refuses to write one; patch it).
    std::string tar = ReadAll(folder_ / "escape.tar");
    const std::string name = "../left-0000.png";
    std::fill(tar.begin(), tar.begin() + 100, '\0');
    std::copy(name.begin(), name.end(), tar.begin());
    std::fill(tar.begin() + 148, tar.begin() + 156, ' ');
    unsigned sum = 0;
    for (int i = 0; i < 512; ++i) sum += static_cast<unsigned char>(tar[i]);
    char checksum[8];
    std::snprintf(checksum, sizeof(checksum), "%06o", sum);
    std::copy(checksum, checksum + 7, tar.begin() + 148);
    WriteAll(folder_ / "escape.tar", tar);
  }
  const struct {
    std::string file;
    int status;
    std::string message;
  } cases[] = {
      {"missing.tar.gz", 2, "' does not exist"},
      {"cut.tar.gz", 1, "truncated gzip data"},
      {"text.tar.gz", 1, "not a tar archive (nor gzip)"},
      {"right_only.tar", 1, "no left-NNNN.png (or .pgm) image in the archive"},
      {"escape.tar", 1, "'../left-0000.png': refused"},
      {"bad_png.tar", 1, ": left-0001.png: cannot be read as an image"},
  };
  for (const auto& c : cases) {
    const fs::path path = folder_ / c.file;
    const RunResult r =
        RunCamera({Flag("tarfile", path),
                   kBoard,
                   Flag("out_dir", out),
                   Flag("tarfile_out", folder_ / "new.tar.gz")});
    EXPECT_EQ(r.status, c.status) << c.file << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(path.string())) << c.file;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.file;
    EXPECT_TRUE(NoFilesIn(out)) << c.file;
    EXPECT_FALSE(fs::exists(folder_ / "new.tar.gz")) << c.file;
    EXPECT_FALSE(fs::exists(folder_.parent_path() / "left-0000.png"));
  }
}

TEST_F(TarfileTest, UsageErrors) {
  const Shared& s = SharedViews();
  const fs::path archive = WriteArchive("a.tar.gz", s.members, true);
  const fs::path out = folder_ / "out";
  const struct {
    std::vector<std::string> args;
    std::string message;
  } cases[] = {
      {{Flag("tarfile", archive), Flag("images", s.views)},
       "give exactly one of --images, --video, --corners, --bag, --tarfile "
       "(got 2)"},
      {{Flag("tarfile", folder_)},
       "--tarfile: '" + folder_.string() + "' is a folder"},
      {{Flag("tarfile", archive), Flag("tarfile_out", archive)},
       "is the input --tarfile"},
      {{Flag("images", s.views), Flag("tarfile_out", folder_)},
       "--tarfile_out: '" + folder_.string() + "' is a folder, not a file"},
      {{Flag("images", s.views),
        "--model=double_sphere",
        Flag("tarfile_out", folder_ / "x.tar.gz")},
       "--tarfile_out: ROS camera_info has no distortion_model"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = c.args;
    args.push_back(kBoard);
    args.push_back(Flag("out_dir", out));
    const RunResult r = RunCamera(args);
    EXPECT_EQ(r.status, 2) << c.message << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message));
    EXPECT_TRUE(NoFilesIn(out));
  }
}

}  // namespace
}  // namespace calib
