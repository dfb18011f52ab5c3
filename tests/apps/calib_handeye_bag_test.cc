// End-to-end tests of calib_handeye --mode=axxb --bag: a hand-eye bag with
// known truth (tf at 100 Hz, the arm stopping at 12 stations and moving
// between them, board images at 10 Hz throughout, rendered at the
// interpolated poses with motion blur while moving, the camera's clock 30 ms
// ahead of the robot's) is written with calib_test_write_bag and calibrated
// by the built binary.
#include "core/camera/camera_model.h"
#include "core/geometry/rigid3.h"
#include "core/geometry/transform_buffer.h"
#include "core/io/camera_yaml.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/robot_motions.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::RunResult;
using calib::testing::ShellQuote;
using calib::testing::WriteAll;
using ::testing::HasSubstr;

constexpr int kNumStations = 12;
constexpr double kT0 = 1700000000.0;    // robot time of the first stop
constexpr double kStopS = 1.0;          // the arm stands still this long
constexpr double kMoveS = 0.6;          // then moves to the next stop
constexpr double kClockOffsetS = 0.03;  // camera stamp - robot time
constexpr double kTfRateHz = 100.0;
constexpr double kImageRateHz = 10.0;
constexpr char kImageTopic[] = "/camera/image_raw";
constexpr char kInfoTopic[] = "/camera/camera_info";
constexpr char kBoard[] = "chessboard:9x6:0.025";
// tf: base_link -> link0 on /tf_static, link0 -> tool0 on /tf.
const Rigid3 kBaseFromLink0(
    Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
    Eigen::Vector3d(0.0, 0.0, 0.2));

std::string Number(double v) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.9f", v);
  return text;
}

std::string PoseWords(const Rigid3& p) {
  const Eigen::Quaterniond& q = p.rotation;
  return Number(p.translation.x()) + " " + Number(p.translation.y()) + " " +
         Number(p.translation.z()) + " " + Number(q.x()) + " " + Number(q.y()) +
         " " + Number(q.z()) + " " + Number(q.w());
}

// The synthetic rig: 12 stations of calib's robot motions (a small camera so
// that rendering ~190 images takes a moment), the arm's trajectory, and the
// bags made of them, written once for all the tests into their own folder.
class Rig {
 public:
  bool Make(std::string* error) {
    std::string pattern =
        (fs::temp_directory_path() / "calib_test_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      *error = "cannot make a temporary folder";
      return false;
    }
    dir_ = pattern;
    camera_.type = CameraModelType::kPinhole;
    camera_.params = {300.0, 300.0, 159.5, 119.5};
    camera_.image_size = Eigen::Vector2i(320, 240);
    RobotMotionOptions options;
    options.num_stations = kNumStations;
    options.camera = camera_;
    options.board = PlanarBoard{9, 6, 0.025};
    options.min_distance_m = 0.35;
    options.max_distance_m = 0.55;
    options.border_margin_px = 12.0;
    std::mt19937_64 rng(7);
    const auto motions = SynthesizeRobotMotions(options, &rng, error);
    if (!motions) return false;
    motions_ = *motions;
    WriteCameraInfo();
    return WriteBag("robot", /*omit_tf=*/false, error) &&
           WriteBag("static_only", /*omit_tf=*/true, error);
  }
  ~Rig() {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  const fs::path& dir() const { return dir_; }
  fs::path Bag(const std::string& name) const { return dir_ / (name + ".bag"); }
  const RobotMotions& motions() const { return motions_; }

  static double StopBegin(int i) { return kT0 + i * (kStopS + kMoveS); }
  static double EndS() { return StopBegin(kNumStations - 1) + kStopS; }

  // The stop whose [begin, end] holds robot time t, or -1.
  static int StopAt(double t) {
    for (int i = 0; i < kNumStations; ++i)
      if (t >= StopBegin(i) && t <= StopBegin(i) + kStopS) return i;
    return -1;
  }

 private:
  // base_from_gripper at robot time t: still at a stop, else on the way to
  // the next along slerp + lerp, eased in and out.
  Rigid3 BaseFromGripper(double t) const {
    const auto& stops = motions_.true_base_from_gripper;
    int i = static_cast<int>(std::floor((t - kT0) / (kStopS + kMoveS)));
    i = std::max(0, std::min(kNumStations - 1, i));
    const double into = t - StopBegin(i);
    if (into <= kStopS || i == kNumStations - 1) return stops[i];
    const double w = std::min(1.0, (into - kStopS) / kMoveS);
    const double s = 0.5 - 0.5 * std::cos(M_PI * w);
    return Rigid3(
        stops[i].rotation.slerp(s, stops[i + 1].rotation),
        (1 - s) * stops[i].translation + s * stops[i + 1].translation);
  }

  void WriteCameraInfo() const {
    CameraInfo info;
    info.camera_name = "synthetic";
    info.image_width = camera_.image_size.x();
    info.image_height = camera_.image_size.y();
    info.distortion_model = RosDistortionModelName(camera_.type);
    info.camera_matrix = K(camera_.params.data());
    info.distortion_coefficients =
        OpenCVDistortion(camera_.type, camera_.params.data());
    info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
    WriteAll(dir_ / "ost.yaml", CameraInfoToRosYaml(info));
  }

  // Renders the images (once), writes the spec and the bag `name`.bag;
  // `omit_tf` leaves /tf out.
  bool WriteBag(const std::string& name, bool omit_tf, std::string* error) {
    const fs::path images = dir_ / "images";
    const bool render = !fs::exists(images);
    fs::create_directories(images);
    BoardImageOptions image_options;
    image_options.board = PlanarBoard{9, 6, 0.025};
    image_options.supersampling = 2;
    image_options.noise_sigma = 1.0;
    const BoardRenderer renderer(
        camera_.type, camera_.params, camera_.image_size, image_options);
    std::mt19937_64 rng(11);

    std::ostringstream spec;
    spec << "tf_static " << Number(kT0 - 1) << " base_link link0 "
         << PoseWords(kBaseFromLink0) << "\n";
    spec << "camera_info " << kInfoTopic << " " << Number(kT0 - 0.5)
         << " camera " << (dir_ / "ost.yaml").string() << "\n";
    const int num_tf = static_cast<int>((EndS() - kT0) * kTfRateHz + 0.5);
    for (int k = 0; !omit_tf && k <= num_tf; ++k) {
      const double t = kT0 + k / kTfRateHz;
      spec << "tf " << Number(t) << " link0 tool0 "
           << PoseWords(kBaseFromLink0.Inverse() * BaseFromGripper(t)) << "\n";
    }
    // Images from the first stop's start to the last one's end, stamped by
    // the camera's clock; blurred while the arm moves.
    const int num_images = static_cast<int>((EndS() - kT0) * kImageRateHz);
    for (int k = 0; k < num_images; ++k) {
      const double robot_t = kT0 + 0.05 + k / kImageRateHz;
      const fs::path png = images / ("image_" + std::to_string(k) + ".png");
      if (render) {
        const Rigid3 camera_from_target =
            (BaseFromGripper(robot_t) * motions_.x).Inverse() * motions_.y;
        if (!cv::imwrite(png.string(),
                         renderer.Render(camera_from_target, &rng))) {
          *error = "cannot write " + png.string();
          return false;
        }
      }
      spec << "image " << kImageTopic << " " << Number(robot_t + kClockOffsetS)
           << " camera mono8 " << png.string()
           << (StopAt(robot_t) < 0 ? " blur=8" : "") << "\n";
    }
    const fs::path spec_path = dir_ / (name + ".spec");
    WriteAll(spec_path, spec.str());
    const RunResult r = calib::testing::RunApp(
        ShellQuote(CALIB_WRITE_BAG_BIN) + " " + ShellQuote(spec_path.string()) +
            " " + ShellQuote(Bag(name).string()),
        dir_.string());
    if (r.status != 0) {
      *error = "write_bag: " + r.err;
      return false;
    }
    return true;
  }

  fs::path dir_;
  CameraSpec camera_;
  RobotMotions motions_;
};

class HandeyeBag : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() {
    rig_ = new Rig;
    std::string error;
    if (!rig_->Make(&error)) ADD_FAILURE() << error;
  }
  static void TearDownTestSuite() {
    delete rig_;
    rig_ = nullptr;
  }

  RunResult Handeye(const fs::path& bag, const std::string& args) {
    return calib::testing::RunApp(
        ShellQuote(CALIB_HANDEYE_BIN) + " --mode=axxb --bag=" +
            ShellQuote(bag.string()) + " --board=" + kBoard + " " + args,
        folder_.string());
  }

  static std::string Frames() {
    return "--base_frame=base_link --gripper_frame=tool0";
  }
  static std::string OstYaml() {
    return ShellQuote((rig_->dir() / "ost.yaml").string());
  }

  static Rig* rig_;
};

Rig* HandeyeBag::rig_ = nullptr;

std::map<std::string, TransformRecord> ReadRecords(const fs::path& path) {
  std::string yaml, error;
  std::vector<TransformRecord> records;
  EXPECT_TRUE(ReadTextFile(path.string(), &yaml, &error)) << error;
  EXPECT_TRUE(TransformRecordsFromYaml(yaml, path.string(), &records, &error))
      << error;
  std::map<std::string, TransformRecord> by_name;
  for (const TransformRecord& r : records) by_name[r.name] = r;
  return by_name;
}

Eigen::Matrix<double, 6, 1> ErrorVector(const Rigid3& estimate,
                                        const Rigid3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                             truth.rotation.conjugate());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

// The stamps of "  station N: image K at STAMP s" lines on stderr.
std::vector<double> ListedStationStamps(const std::string& err) {
  std::vector<double> stamps;
  const std::regex line(R"(station \d+: image \d+ at ([0-9.]+) s)");
  for (auto it = std::sregex_iterator(err.begin(), err.end(), line);
       it != std::sregex_iterator();
       ++it)
    stamps.push_back(std::stod((*it)[1].str()));
  return stamps;
}

// The whole path: one station per stop, each listed stamp inside its stop
// (never a moving-arm image), gripper_from_camera within 4 of its reported
// sigmas per axis of the truth.
TEST_F(HandeyeBag, StillStationsGiveTheTruth) {
  const fs::path bag = rig_->Bag("robot");
  ASSERT_TRUE(fs::is_regular_file(bag));
  const fs::path out_dir = folder_ / "out";
  const RunResult r = Handeye(bag,
                              Frames() + " --image_topic=" + kImageTopic +
                                  " --camera_info_topic=" + kInfoTopic +
                                  " --out_dir=" + ShellQuote(out_dir.string()));
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  EXPECT_THAT(r.err, HasSubstr("12 stations (still images)"));
  const std::vector<double> stamps = ListedStationStamps(r.err);
  ASSERT_EQ(stamps.size(), static_cast<size_t>(kNumStations)) << r.err;
  for (int i = 0; i < kNumStations; ++i) {
    // The image's robot time, with the camera's clock offset taken off.
    EXPECT_EQ(Rig::StopAt(stamps[i] - kClockOffsetS), i) << r.err;
  }
  const auto records = ReadRecords(out_dir / "handeye.yaml");
  ASSERT_EQ(records.count("gripper_from_camera"), 1u);
  const TransformRecord& x = records.at("gripper_from_camera");
  ASSERT_TRUE(x.covariance.has_value());
  const Eigen::Matrix<double, 6, 1> sigma =
      x.covariance->diagonal().cwiseSqrt();
  const Eigen::Matrix<double, 6, 1> error =
      ErrorVector(x.transform, rig_->motions().x);
  for (int k = 0; k < 6; ++k) {
    EXPECT_GT(sigma(k), 0.0);
    EXPECT_LT(std::abs(error(k)), 4 * sigma(k))
        << "axis " << k << ": error " << error.transpose() << " sigma "
        << sigma.transpose();
  }
  // The report says which images were used.
  EXPECT_THAT(r.out, HasSubstr("--bag: 12 stops of the arm"));
  EXPECT_THAT(r.out, HasSubstr(StampText(stamps[0])));

  // --intrinsics instead of the camera_info topic: the same stations.
  const RunResult with_file =
      Handeye(bag,
              Frames() + " --image_topic=" + kImageTopic +
                  " --intrinsics=" + OstYaml());
  ASSERT_EQ(with_file.status, 0) << with_file.err;
  EXPECT_EQ(ListedStationStamps(with_file.err), stamps);
}

// Bad inputs: exit 1 with a message naming what is missing, nothing written.
TEST_F(HandeyeBag, BadInputsAreRefusedWithAMessage) {
  const fs::path bag = rig_->Bag("robot");
  ASSERT_TRUE(fs::is_regular_file(bag));
  const fs::path out_dir = folder_ / "out";
  const std::string out = " --out_dir=" + ShellQuote(out_dir.string());
  const std::string topics = std::string(" --image_topic=") + kImageTopic +
                             " --camera_info_topic=" + kInfoTopic;
  {
    SCOPED_TRACE("a frame missing from tf");
    const RunResult r = Handeye(
        bag, "--base_frame=base_link --gripper_frame=tool9" + topics + out);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr(bag.string()));
    EXPECT_THAT(r.err, HasSubstr("frame 'tool9' is not in the tf data"));
    EXPECT_THAT(r.err, HasSubstr("at 1700000000.080 s"));
    EXPECT_FALSE(fs::exists(out_dir));
  }
  {
    SCOPED_TRACE("a topic missing");
    const RunResult r =
        Handeye(bag,
                Frames() + " --image_topic=/camera/nope --camera_info_topic=" +
                    kInfoTopic + out);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("/camera/nope"));
    EXPECT_THAT(r.err, HasSubstr(kImageTopic));  // the bag's topics listed
    EXPECT_FALSE(fs::exists(out_dir));
  }
  {
    SCOPED_TRACE("flag misuse");
    RunResult r = Handeye(bag, "--base_frame=base_link" + topics);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--bag needs --gripper_frame"));
    r = Handeye(bag, Frames() + topics + " --intrinsics=" + OstYaml());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_THAT(r.err,
                HasSubstr("one of --camera_info_topic and --intrinsics"));
    r = Handeye(bag, Frames() + topics + " --still_window_s=0");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_FALSE(fs::exists(out_dir));
  }
}

// A bag whose tf has no moving transform for the gripper: the frame is
// missing, named with the bag and the first image's stamp.
TEST_F(HandeyeBag, NoTfForTheGripper) {
  const fs::path bag = rig_->Bag("static_only");
  ASSERT_TRUE(fs::is_regular_file(bag));
  const RunResult r = Handeye(bag,
                              Frames() + " --image_topic=" + kImageTopic +
                                  " --camera_info_topic=" + kInfoTopic);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(bag.string()));
  EXPECT_THAT(r.err, HasSubstr("'tool0'"));
}

}  // namespace
}  // namespace calib
