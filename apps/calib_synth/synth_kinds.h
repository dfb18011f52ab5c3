#pragma once

// The kinds of calib_synth --kind (one file each under apps/calib_synth/) and
// the helpers more than one of them uses (synth_common.cc). Every Run* reads
// its gflags (defined once, in apps/calib_synth_main.cc, declared where read),
// expects --out_dir to be non-empty (main checks it), writes its files
// atomically into --out_dir and returns the app's exit status (kExitSuccess,
// or kExitUsageError / kExitDataError after printing the reason with Fail).

#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/geometry/rigid3.h"
#include "core/io/atomic_file.h"
#include "core/synthetic/board_images.h"

#include <opencv2/core.hpp>

#include <cstddef>
#include <initializer_list>
#include <string>

namespace calib {
namespace synth {

// --kind=point_pairs (synth_point_pairs.cc).
int RunPointPairs();
// --kind=board_images (synth_board_images.cc).
int RunBoardImages();
// --kind=thermal_frames (synth_thermal_frames.cc).
int RunThermalFrames();
// --kind=robot_motions (synth_robot_motions.cc).
int RunRobotMotions();
// --kind=clouds (synth_clouds.cc).
int RunClouds();

// Each kind's part of --help: its command line and the files it writes (no
// trailing newline).
extern const char kPointPairsUsage[];
extern const char kBoardImagesUsage[];
extern const char kThermalFramesUsage[];
extern const char kRobotMotionsUsage[];
extern const char kCloudsUsage[];

// --truth: x,y,z,qx,qy,qz,qw (the quaternion normalised) or x,y,z,rx,ry,rz
// (a rotation vector in degrees). kExitSuccess, or the usage error printed.
int TruthFromFlag(Rigid3* truth);

// "[a, b, c]" with the shortest round-trip numbers (FormatDouble).
std::string FormatList(const double* values, size_t n);

// The camera of --model, --intrinsics and --image_size (board_images,
// robot_motions --board_images): kExitSuccess, or the status of Fail() after
// its message.
int CameraFromFlags(CameraSpec* camera);

// The board of `board_text` (--board, or a kind's default), which must be a
// chessboard: only those are rendered. kExitSuccess, or the usage error
// printed ("--board: ...").
int ChessboardFromFlag(const std::string& board_text, BoardSpec* spec);

// The range checks of the rendering flags --noise ([0, 100] grey levels) and
// --blur_px ([0, 20] px), in that order: kExitSuccess, or the usage error
// printed.
int CheckNoiseAndBlurFlags();

// What a kind that renders board images checks first, in this order: the
// board of `board_text` (ChessboardFromFlag), CheckNoiseAndBlurFlags and
// --supersampling ([1, 16]). kExitSuccess, or the first usage error printed.
int CheckBoardRenderingFlags(const std::string& board_text, BoardSpec* spec);

// The rendering options of `spec`'s board with --supersampling, --blur_px and
// --noise (checked beforehand), other fields at their defaults.
BoardImageOptions BoardImageOptionsFromFlags(const BoardSpec& spec);

// Whether the flag `name` was given on the command line (dies on an unknown
// name: a programming error).
bool FlagGiven(const char* name);

// Refuses the flags of another kind: kExitSuccess when none of `names` was
// given, else the usage error "--<name><why>" for the first one given,
// printed (why: " is not used by --kind=clouds (see --num_points)").
int RefuseGivenFlags(std::initializer_list<const char*> names,
                     const std::string& why);

// `image` encoded as a PNG added to `files` as `path` (dir / name): true, or
// false when OpenCV cannot encode it (the caller says which image).
bool AddPng(const cv::Mat& image,
            const std::string& path,
            AtomicFileSet* files);

}  // namespace synth
}  // namespace calib
