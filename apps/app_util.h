#pragma once

#include "core/camera/camera_model.h"
#include "core/io/transform_yaml.h"

#include <string>
#include <vector>

namespace calib {

// Exit statuses shared by every app (docs/conventions.md, "Exit status of
// every app"): 0 success, 1 the data could not be calibrated (a malformed file
// given by a flag, degenerate data, a failed solve), 2 bad usage (unknown
// flag, bad flag value, a path that is not the file or folder it should be).
// FileFailureStatus says which of 1 and 2 a file that could not be used is.
constexpr int kExitSuccess = 0;
constexpr int kExitDataError = 1;
constexpr int kExitUsageError = 2;

// --threads of every app that has one: 0 = all cores, else at most this many
// (ParseAppCommandLine refuses others: exit 2).
constexpr int kMaxThreads = 1024;

// The end of every --threads flag's help text, the same words in every app:
// DEFINE_int32(threads, 0, "Threads for ...; " CALIB_THREADS_HELP).
#define CALIB_THREADS_HELP "0 = all cores, at most 1024."

// A --threads value as a thread count: itself, or the cores for 0.
int ResolvedThreads(int threads);

// Parses the command line with gflags, after checking it ourselves so that
// every usage error exits with status 2 and a one-line message naming the flag
// (gflags alone exits with 1): unknown flags, a non-bool flag without a value,
// values that do not parse as the flag's type, positional arguments, a flag
// given twice, gflags' and glog's own flags (--flagfile, --fromenv, --helpxml,
// --logtostderr, ...: all but --v), and --threads outside 0..kMaxThreads.
// `usage` is the text --help prints above the flags. Also sets up glog for an
// app (messages to stderr, warnings and above).
// `repeatable` names the flags that may be given more than once (the app reads
// every value from argv itself, e.g. calib_thermal's --frames).
void ParseAppCommandLine(const std::string& usage,
                         int* argc,
                         char*** argv,
                         const std::vector<std::string>& repeatable = {});

// Prints "<app>: error: <message>" to stderr and returns `status`, for
// `return Fail(kExitUsageError, "...")` in main().
int Fail(int status, const std::string& message);

// The program name set by ParseAppCommandLine ("calib_handeye").
const std::string& AppName();

// argv joined with spaces (each argument quoted when it holds a space), for
// reports.
std::string CommandLineString(int argc, char** argv);

// Reads a camera file given to `flag`: a ROS camera_info YAML (ost.yaml) or an
// OpenCV FileStorage camera.yaml (what calib_camera writes), or the lab's
// intrinsics text (rgb_intrinsic.txt: pinhole; thermal_intrinsic.txt or
// camera_model.txt: radtan5), which has no image size (image_size is then 0x0).
// The lab's reader is used when the text parses as `key: [numbers]` lines or
// the file name ends in .txt; the YAML readers otherwise.
// False with *error = "<flag>: <path>[:line]: <what>" otherwise.
bool ReadCameraFile(const std::string& flag,
                    const std::string& path,
                    CameraSpec* camera,
                    std::string* error);

// kExitSuccess when `path`, given by `flag` ("--input"), is a regular file;
// else the usage error "<flag>: '<path>' does not exist", "... is a folder,
// not a file" or "... is not a regular file", printed.
int CheckRegularFile(const std::string& flag, const std::string& path);

// The exit status of a file given by a flag that could not be used, the rule
// of every app written once: kExitUsageError when `path` does not name a
// regular file that can be opened for reading (missing, a folder, a broken
// link, a device, unreadable): the command line is wrong; kExitDataError when
// it does and its content is what is wrong (malformed YAML, a corners file, a
// point cloud, too few rows): the data is. A path named inside such a file (a
// frame list's images) is that file's data.
int FileFailureStatus(const std::string& path);

// Fail(FileFailureStatus(path), message): for a reader's error about the file
// `path`, `return FailOnFile(FLAGS_input, error)`.
int FailOnFile(const std::string& path, const std::string& message);

// The transform records of the YAML file `path` given by `flag`
// ("--ground_truth"): kExitSuccess, or the failure (FileFailureStatus: usage
// when it is not a readable file, data when it is not a transforms YAML),
// printed.
int ReadTransformRecordsFile(const std::string& flag,
                             const std::string& path,
                             std::vector<TransformRecord>* records);

// Wall-clock laps of an app's steps, for --v=1: Lap("calibrate") logs (glog
// INFO, verbose level 1) "timing: calibrate <ms> ms (total <ms> ms)", the time
// since the previous lap (or the construction) and since the construction,
// and returns the lap in seconds. Logs nothing unless VLOG_IS_ON(1).
class StepTimer {
 public:
  StepTimer();
  double Lap(const std::string& step);

 private:
  double start_s_;
  double last_s_;
};

// One file the run reads or writes, for OutputClash: what names it in a
// message ("--source", "--out_dir's report.json") and its path.
struct NamedPath {
  std::string what;
  std::string path;
};

// Before any work: kExitSuccess when every input with a non-empty path is a
// regular file (CheckRegularFile), else the first one's usage error, printed.
int CheckInputsExist(const std::vector<NamedPath>& inputs);

// Before any work: kExitSuccess when the output folder `dir` given by `flag`
// ("--out_dir") can take files: a temporary file (temporary_files.h) is
// created in it and removed. A folder that does not exist yet is not created
// here (AtomicFileSet creates it when the outputs are written, so a run that
// fails leaves no empty folder); the probe goes into its nearest existing
// ancestor instead. Else the usage error "<flag>: '<dir>' <why>", printed:
// a regular file (or a path through one), or a folder where no file can be
// created (read-only, /proc, permissions).
int CheckOutDirWritable(const std::string& flag, const std::string& dir);

// Before any work: the message of a usage error when an output would replace
// an input, "--out_dir's source_aligned.ply 'out/source_aligned.ply' is the
// input --source 'out/source_aligned.ply'; it would be overwritten", else "".
// Two paths clash when they are the same file (std::filesystem::equivalent:
// symbolic links, hard links and ".." followed) or, for an output that does not
// exist yet, the same weakly canonical path. Outputs or inputs with an empty
// path are skipped. AtomicFileSet refuses such a target too (input_files.h),
// but only when it comes to write; this finds the clash up front.
std::string OutputClash(const std::vector<NamedPath>& outputs,
                        const std::vector<NamedPath>& inputs);

// Notes `path` as an input of the run (input_files.h) and returns it, for
// cv::imread(NoteInput(path), ...): no output may replace an image or a video
// that was read.
const std::string& NoteInput(const std::string& path);

}  // namespace calib
