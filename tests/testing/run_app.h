#pragma once

// Runs a built app as a user would from a shell and captures what it printed,
// for the end-to-end tests of tests/apps.

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

namespace calib::testing {

struct RunResult {
  // The exit status of the command; -1 when it did not exit normally (killed
  // by a signal) or could not be run.
  int status = -1;
  std::string out;  // everything written to stdout
  std::string err;  // everything written to stderr
};

// `text` as one shell word: single-quoted, with each ' written as '\''. Safe
// for any byte string without NUL (spaces, $, `, ", \, *, newlines).
inline std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  quoted += "'";
  return quoted;
}

namespace internal {

inline std::string ReadAndRemove(const std::string& path) {
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  std::remove(path.c_str());
  return text;
}

// A new empty file under the system's temporary folder; "" on failure.
inline std::string MakeTempFile(const char* what) {
  std::string pattern = (std::filesystem::temp_directory_path() /
                         (std::string("calib_run_app_") + what + "_XXXXXX"))
                            .string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) return "";
  ::close(fd);
  return pattern;
}

}  // namespace internal

// Runs `command_line`, shell text as typed at a prompt (the caller quotes
// what needs quoting, e.g. with ShellQuote), by /bin/sh, in `working_dir`
// when not empty, with stdin from /dev/null and both output streams captured.
inline RunResult RunApp(const std::string& command_line,
                        const std::string& working_dir = "") {
  RunResult result;
  const std::string out = internal::MakeTempFile("out");
  const std::string err = internal::MakeTempFile("err");
  if (out.empty() || err.empty()) {
    result.err = "RunApp: cannot make a temporary file";
    return result;
  }
  std::string command = "(";
  if (!working_dir.empty()) command += "cd " + ShellQuote(working_dir) + " && ";
  command += command_line + "\n) </dev/null >" + ShellQuote(out) + " 2>" +
             ShellQuote(err);
  const int raw = std::system(command.c_str());
  result.status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = internal::ReadAndRemove(out);
  result.err = internal::ReadAndRemove(err);
  return result;
}

// Runs the program args[0] with the arguments args[1...], each passed to it
// exactly as given (no globbing, splitting or expansion).
inline RunResult RunApp(const std::vector<std::string>& args,
                        const std::string& working_dir = "") {
  std::string command_line;
  for (const std::string& arg : args) {
    if (!command_line.empty()) command_line += ' ';
    command_line += ShellQuote(arg);
  }
  return RunApp(command_line, working_dir);
}

// RunApp({binary, "--flag=x"}): without this overload a braced list of two
// string literals would be ambiguous with std::string's iterator-pair
// constructor.
inline RunResult RunApp(std::initializer_list<std::string> args,
                        const std::string& working_dir = "") {
  return RunApp(std::vector<std::string>(args), working_dir);
}

}  // namespace calib::testing
