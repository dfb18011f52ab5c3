#include "apps/app_util.h"

#include "core/io/camera_file.h"
#include "core/io/input_files.h"
#include "core/io/temporary_files.h"
#include "core/io/text_parsing.h"
#include "core/report/number_format.h"

#include <fcntl.h>
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <thread>
#include <vector>

namespace calib {
namespace {

std::string& MutableAppName() {
  static std::string name = "calib";
  return name;
}

bool IsBoolText(const std::string& v) {
  static const char* kWords[] = {
      "true", "false", "1", "0", "yes", "no", "t", "f", "y", "n"};
  std::string lower = v;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  return std::find(std::begin(kWords), std::end(kWords), lower) !=
         std::end(kWords);
}

// Whether `value` parses as a gflags value of `type` ("int32", "double", ...).
bool ValueFits(const std::string& type, const std::string& value) {
  if (type == "string") return true;
  if (type == "bool") return IsBoolText(value);
  if (value.empty()) return false;
  char* end = nullptr;
  errno = 0;
  if (type == "double") {
    const double d = std::strtod(value.c_str(), &end);
    return *end == '\0' && errno == 0 && std::isfinite(d);
  }
  if (type == "int32" || type == "int64") {
    const long long i = std::strtoll(value.c_str(), &end, 10);
    if (*end != '\0' || errno != 0) return false;
    return type == "int64" || (i >= INT32_MIN && i <= INT32_MAX);
  }
  if (type == "uint32" || type == "uint64") {
    if (value[0] == '-') return false;
    const unsigned long long u = std::strtoull(value.c_str(), &end, 10);
    if (*end != '\0' || errno != 0) return false;
    return type == "uint64" || u <= UINT32_MAX;
  }
  return true;
}

// The app's own flags are those defined under apps/; of gflags' and glog's
// only --v (glog's verbosity, for the timing laps) is also taken.
bool IsAppFlag(const gflags::CommandLineFlagInfo& info) {
  return info.filename.find("apps/") != std::string::npos || info.name == "v";
}

// --threads, in every app that has it: 0 (all cores) to kMaxThreads.
void CheckThreadsFlag() {
  gflags::CommandLineFlagInfo info;
  if (!gflags::GetCommandLineFlagInfo("threads", &info)) return;
  const long long threads = std::atoll(info.current_value.c_str());
  if (threads < 0 || threads > kMaxThreads) {
    std::exit(Fail(kExitUsageError,
                   "--threads must be 0 (all cores) to " +
                       std::to_string(kMaxThreads) + ", got " +
                       info.current_value));
  }
}

// --help: the app's own flags (those defined under apps/), with type, default
// and meaning.
void PrintHelp(const std::string& usage) {
  std::cout << usage << "\n\nFlags (default in brackets):\n";
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const gflags::CommandLineFlagInfo& flag : flags) {
    if (flag.filename.find("apps/") == std::string::npos) continue;
    std::cout << "  --" << flag.name << " (" << flag.type << ") ["
              << flag.default_value << "]\n      " << flag.description << "\n";
  }
  std::cout << "\nExit status: 0 success, 1 the data could not be calibrated, "
               "2 bad usage.\nEach flag is given at most once; --v=1 logs "
               "the time of each step.\n";
}

}  // namespace

const std::string& AppName() { return MutableAppName(); }

int Fail(int status, const std::string& message) {
  std::cerr << AppName() << ": error: " << message << std::endl;
  return status;
}

std::string CommandLineString(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.find_first_of(" \t\"'") != std::string::npos) arg = "'" + arg + "'";
    if (i > 0) line += " ";
    line += arg;
  }
  return line;
}

void ParseAppCommandLine(const std::string& usage,
                         int* argc,
                         char*** argv,
                         const std::vector<std::string>& repeatable) {
  std::string name = (*argc > 0) ? (*argv)[0] : "calib";
  const size_t slash = name.find_last_of('/');
  if (slash != std::string::npos) name = name.substr(slash + 1);
  MutableAppName() = name;
  gflags::SetUsageMessage(usage);

  std::set<std::string> given;
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = (*argv)[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') {
      std::exit(Fail(kExitUsageError,
                     "unexpected argument '" + arg +
                         "' (flags are --name=value; see --help)"));
    }
    const std::string body = arg.substr(arg[1] == '-' ? 2 : 1);
    const size_t eq = body.find('=');
    std::string flag_name = body.substr(0, eq);
    if (flag_name == "help" || flag_name == "h" || flag_name == "helpshort" ||
        flag_name == "helpfull") {
      PrintHelp(usage);
      std::exit(kExitSuccess);
    }
    gflags::CommandLineFlagInfo info;
    bool found = gflags::GetCommandLineFlagInfo(flag_name.c_str(), &info);
    bool negated = false;
    if (!found && eq == std::string::npos && flag_name.rfind("no", 0) == 0) {
      found =
          gflags::GetCommandLineFlagInfo(flag_name.substr(2).c_str(), &info) &&
          info.type == "bool";
      negated = found;
    }
    if (!found) {
      std::exit(Fail(kExitUsageError,
                     "unknown flag --" + flag_name + " (see --help)"));
    }
    // gflags' own --flagfile, --fromenv, --helpxml, ... and glog's flags would
    // bypass the checks here (and --flagfile read flags from a file unseen).
    if (!IsAppFlag(info)) {
      std::exit(Fail(kExitUsageError,
                     "--" + info.name + " is not a flag of " + AppName() +
                         " (gflags' and glog's own flags are not taken; "
                         "see --help)"));
    }
    // gflags keeps the last of a repeated flag: say so rather than drop one.
    const bool may_repeat =
        std::find(repeatable.begin(), repeatable.end(), info.name) !=
        repeatable.end();
    if (!given.insert(info.name).second && !may_repeat) {
      std::exit(Fail(kExitUsageError,
                     "--" + info.name + " is given twice; give it once"));
    }
    if (negated || info.type == "bool") {
      if (eq != std::string::npos && !ValueFits("bool", body.substr(eq + 1))) {
        std::exit(Fail(kExitUsageError,
                       "--" + flag_name + " takes true or false, got '" +
                           body.substr(eq + 1) + "'"));
      }
      continue;
    }
    std::string value;
    if (eq != std::string::npos) {
      value = body.substr(eq + 1);
    } else if (i + 1 < *argc) {
      value = (*argv)[++i];
    } else {
      std::exit(Fail(kExitUsageError,
                     "--" + flag_name + " needs a value (see --help)"));
    }
    if (!ValueFits(info.type, value)) {
      std::exit(Fail(
          kExitUsageError,
          "--" + flag_name + " takes a " +
              (info.type == "double" ? std::string("number") : "whole number") +
              ", got '" + value + "'"));
    }
  }
  gflags::ParseCommandLineFlags(argc, argv, /*remove_flags=*/true);
  if (*argc > 1) {
    std::exit(Fail(kExitUsageError,
                   std::string("unexpected argument '") + (*argv)[1] + "'"));
  }
  CheckThreadsFlag();
  FLAGS_logtostderr = true;
  // Warnings from the library are reasons the app also prints in its own words;
  // show errors only unless --v asks for more.
  if (FLAGS_v == 0) FLAGS_minloglevel = google::GLOG_ERROR;
  google::InitGoogleLogging(MutableAppName().c_str());
}

int CheckRegularFile(const std::string& flag, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return kExitSuccess;
  const char* why = !fs::exists(path, ec)        ? " does not exist"
                    : fs::is_directory(path, ec) ? " is a folder, not a file"
                                                 : " is not a regular file";
  return Fail(kExitUsageError, flag + ": '" + path + "'" + why);
}

int FileFailureStatus(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return kExitUsageError;
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return kExitUsageError;
  close(fd);
  return kExitDataError;
}

int FailOnFile(const std::string& path, const std::string& message) {
  return Fail(FileFailureStatus(path), message);
}

int CheckInputsExist(const std::vector<NamedPath>& inputs) {
  for (const NamedPath& input : inputs) {
    if (input.path.empty()) continue;
    if (const int status = CheckRegularFile(input.what, input.path))
      return status;
  }
  return kExitSuccess;
}

int CheckOutDirWritable(const std::string& flag, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // The folder, or the nearest ancestor that exists (where the folders up to
  // it would be created).
  fs::path probe_dir = dir.empty() ? fs::path(".") : fs::path(dir);
  while (!fs::exists(fs::symlink_status(probe_dir, ec)) &&
         probe_dir.has_relative_path() && probe_dir.has_parent_path()) {
    probe_dir = probe_dir.parent_path();
  }
  if (!fs::exists(probe_dir, ec)) probe_dir = ".";
  if (!fs::is_directory(probe_dir, ec)) {
    const std::string what = fs::is_regular_file(probe_dir, ec)
                                 ? "is a file, not a folder"
                                 : "is not a folder";
    return Fail(
        kExitUsageError,
        flag + ": '" + dir + "' " +
            (probe_dir == fs::path(dir)
                 ? what
                 : "cannot be created: '" + probe_dir.string() + "' " + what));
  }
  TemporaryFile probe((probe_dir / ".calib_write_probe.XXXXXX").string());
  if (!probe.ok()) {
    const std::string why = std::strerror(errno);
    return Fail(
        kExitUsageError,
        flag + ": '" + dir + "' " +
            (probe_dir == fs::path(dir)
                 ? std::string("cannot take files: ")
                 : "cannot be created in '" + probe_dir.string() + "': ") +
            why);
  }
  close(probe.fd());
  probe.Remove();
  return kExitSuccess;
}

int ReadTransformRecordsFile(const std::string& flag,
                             const std::string& path,
                             std::vector<TransformRecord>* records) {
  std::string yaml;
  std::string error;
  if (!ReadTextFile(path, &yaml, &error))
    return FailOnFile(path, flag + ": " + error);
  if (!TransformRecordsFromYaml(yaml, path, records, &error))
    return FailOnFile(path, error);
  return kExitSuccess;
}

bool ReadCameraFile(const std::string& flag,
                    const std::string& path,
                    CameraSpec* camera,
                    std::string* error) {
  if (!ReadCameraSpecFile(path, camera, error)) {
    *error = flag + ": " + *error;
    return false;
  }
  return true;
}

namespace {

double NowSeconds() {
  return std::chrono::duration<double>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

StepTimer::StepTimer() : start_s_(NowSeconds()), last_s_(start_s_) {}

double StepTimer::Lap(const std::string& step) {
  const double now = NowSeconds();
  const double lap = now - last_s_;
  last_s_ = now;
  VLOG(1) << "timing: " << step << " " << FormatFixed(lap * 1e3, 1)
          << " ms (total " << FormatFixed((now - start_s_) * 1e3, 1) << " ms)";
  return lap;
}

namespace {

bool SameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code code;
  if (fs::exists(a, code) && fs::exists(b, code)) {
    const bool same = fs::equivalent(a, b, code);
    return !code && same;
  }
  const fs::path canonical_a = fs::weakly_canonical(a, code);
  if (code) return false;
  const fs::path canonical_b = fs::weakly_canonical(b, code);
  return !code && canonical_a == canonical_b;
}

}  // namespace

std::string OutputClash(const std::vector<NamedPath>& outputs,
                        const std::vector<NamedPath>& inputs) {
  for (const NamedPath& output : outputs) {
    if (output.path.empty()) continue;
    for (const NamedPath& input : inputs) {
      if (input.path.empty() || !SameFile(output.path, input.path)) continue;
      return output.what + " '" + output.path + "' is the input " + input.what +
             " '" + input.path + "'; it would be overwritten";
    }
  }
  return "";
}

int ResolvedThreads(int threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

const std::string& NoteInput(const std::string& path) {
  NoteInputFile(path);
  return path;
}

}  // namespace calib
