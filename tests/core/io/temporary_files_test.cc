#include "core/io/temporary_files.h"

#include "tests/testing/temp_dir.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;

// Exit statuses of the child that mean "a step failed before the signal".
constexpr int kChildSetupFailed = 90;

class TemporaryFilesTest : public calib::testing::TempDirTest {
 protected:
  std::string Pattern() const {
    return (folder_ / ".out.txt.tmp.XXXXXX").string();
  }

  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder_)) {
      names.push_back(entry.path().filename().string());
    }
    return names;
  }

  // Runs `body` in a child process (no core dumps) and returns its wait
  // status.
  static int RunInChild(const std::function<void()>& body) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      struct rlimit no_core = {0, 0};
      ::setrlimit(RLIMIT_CORE, &no_core);
      body();
      ::_exit(0);
    }
    int status = 0;
    EXPECT_EQ(::waitpid(pid, &status, 0), pid);
    return status;
  }
};

TEST_F(TemporaryFilesTest, CreatesAFileFromThePattern) {
  TemporaryFile file(Pattern());
  ASSERT_TRUE(file.ok()) << std::strerror(errno);
  EXPECT_GE(file.fd(), 0);
  EXPECT_TRUE(fs::exists(file.path()));
  EXPECT_EQ(fs::path(file.path()).parent_path(), folder_);
  EXPECT_EQ(file.path().find("XXXXXX"), std::string::npos) << file.path();
  ::close(file.fd());
}

TEST_F(TemporaryFilesTest, KeepsASuffixAfterTheXs) {
  std::string path;
  {
    TemporaryFile file((folder_ / ".video.tmp.XXXXXX.mp4").string(), 4);
    ASSERT_TRUE(file.ok()) << std::strerror(errno);
    ::close(file.fd());
    path = file.path();
    EXPECT_TRUE(fs::exists(path));
    EXPECT_EQ(fs::path(path).extension(), ".mp4") << path;
    EXPECT_EQ(path.find("XXXXXX"), std::string::npos) << path;
  }
  EXPECT_FALSE(fs::exists(path));  // removed as any other
}

TEST_F(TemporaryFilesTest, DestructorRemovesAFileNotReleased) {
  std::string path;
  {
    TemporaryFile file(Pattern());
    ASSERT_TRUE(file.ok());
    ::close(file.fd());
    path = file.path();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(Entries().empty());
}

TEST_F(TemporaryFilesTest, ReleasedFileIsKept) {
  std::string path;
  {
    TemporaryFile file(Pattern());
    ASSERT_TRUE(file.ok());
    ::close(file.fd());
    file.Release();
    path = file.path();
  }
  EXPECT_TRUE(fs::exists(path));
}

TEST_F(TemporaryFilesTest, MissingFolderFailsWithErrno) {
  TemporaryFile file((folder_ / "no_such_folder" / "x.tmp.XXXXXX").string());
  EXPECT_FALSE(file.ok());
  EXPECT_EQ(errno, ENOENT);
  EXPECT_TRUE(Entries().empty());
}

// More files than the registry holds still work; each is removed by its
// destructor.
TEST_F(TemporaryFilesTest, MoreFilesThanTheRegistryHolds) {
  std::vector<std::unique_ptr<TemporaryFile>> files;
  for (int i = 0; i < kMaxTemporaryFiles + 8; ++i) {
    files.push_back(std::make_unique<TemporaryFile>(Pattern()));
    ASSERT_TRUE(files.back()->ok()) << i << ": " << std::strerror(errno);
    ::close(files.back()->fd());
  }
  EXPECT_EQ(Entries().size(), files.size());
  files.clear();
  EXPECT_TRUE(Entries().empty());
}

// The stopping signals remove the registered file, and the process still ends
// by the signal (the status a shell turns into 128 + signal).
TEST_F(TemporaryFilesTest, EachStoppingSignalRemovesTheFileAndEndsTheProcess) {
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGABRT}) {
    SCOPED_TRACE(strsignal(signal_number));
    const int status = RunInChild([&] {
      TemporaryFile file(Pattern());
      if (!file.ok()) ::_exit(kChildSetupFailed);
      ::raise(signal_number);
      ::_exit(0);  // not reached: the signal ends the process
    });
    ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
    EXPECT_EQ(WTERMSIG(status), signal_number);
    EXPECT_TRUE(Entries().empty());
  }
}

TEST_F(TemporaryFilesTest, SignalLeavesAReleasedFile) {
  const int status = RunInChild([&] {
    TemporaryFile file(Pattern());
    if (!file.ok()) ::_exit(kChildSetupFailed);
    file.Release();
    ::raise(SIGTERM);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(Entries().size(), 1u);
}

void ExitWith42(int) { ::_exit(42); }

// A handler the program had before runs after ours.
TEST_F(TemporaryFilesTest, ProgramsOwnHandlerRunsAfterTheRemoval) {
  const int status = RunInChild([&] {
    struct sigaction action;
    std::memset(&action, 0, sizeof(action));
    action.sa_handler = ExitWith42;
    sigemptyset(&action.sa_mask);
    if (::sigaction(SIGTERM, &action, nullptr) != 0) {
      ::_exit(kChildSetupFailed);
    }
    TemporaryFile file(Pattern());
    if (!file.ok()) ::_exit(kChildSetupFailed);
    ::raise(SIGTERM);
  });
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 42);
  EXPECT_TRUE(Entries().empty());
}

// nohup's SIGHUP stays ignored: the process goes on and keeps its file.
TEST_F(TemporaryFilesTest, IgnoredSignalStaysIgnored) {
  const int status = RunInChild([&] {
    ::signal(SIGHUP, SIG_IGN);
    TemporaryFile file(Pattern());
    if (!file.ok()) ::_exit(kChildSetupFailed);
    ::raise(SIGHUP);
    file.Release();
    ::_exit(7);
  });
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 7);
  EXPECT_EQ(Entries().size(), 1u);
}

}  // namespace
}  // namespace calib
