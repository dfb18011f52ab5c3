#include "core/io/temporary_files.h"

#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <vector>

namespace calib {
namespace {

// A slot is free (kFree), taken by a thread that is filling its path
// (kClaimed), or holds a path the handler removes (kActive). The paths are
// fixed buffers so that the handler reads no memory that another thread may
// free. 1024 x 4096 bytes of zero-initialised static storage: only the pages
// of slots in use are ever touched.
enum SlotState : int { kFree = 0, kClaimed = 1, kActive = 2 };
std::atomic<int> g_state[kMaxTemporaryFiles];
char g_path[kMaxTemporaryFiles][PATH_MAX];

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGABRT};
constexpr int kNumSignals = sizeof(kSignals) / sizeof(kSignals[0]);
// The handler ours replaced, per signal.
struct sigaction g_previous[kNumSignals];
std::mutex g_install_mutex;

void RemoveTemporariesAndReraise(int signal_number) {
  const int saved_errno = errno;
  for (int i = 0; i < kMaxTemporaryFiles; ++i) {
    if (g_state[i].load(std::memory_order_acquire) == kActive) {
      ::unlink(g_path[i]);
    }
  }
  for (int s = 0; s < kNumSignals; ++s) {
    if (kSignals[s] == signal_number) {
      ::sigaction(signal_number, &g_previous[s], nullptr);
    }
  }
  errno = saved_errno;
  // Blocked while this handler runs: delivered, to the previous handler or
  // the default action, once it returns.
  ::raise(signal_number);
}

// Installs the handler for each signal that is neither ignored nor already
// ours. Asked each time (five sigaction calls beside an mkstemp and an
// fsync): a handler the program set since replaced ours, or ours put back the
// previous one after a signal the program's own handler survived.
void InstallHandlers() {
  std::lock_guard<std::mutex> lock(g_install_mutex);
  for (int s = 0; s < kNumSignals; ++s) {
    struct sigaction current;
    if (::sigaction(kSignals[s], nullptr, &current) != 0) continue;
    const bool has_siginfo = (current.sa_flags & SA_SIGINFO) != 0;
    if (!has_siginfo && (current.sa_handler == SIG_IGN ||
                         current.sa_handler == RemoveTemporariesAndReraise)) {
      continue;
    }
    struct sigaction ours;
    std::memset(&ours, 0, sizeof(ours));
    ours.sa_handler = RemoveTemporariesAndReraise;
    sigemptyset(&ours.sa_mask);
    for (int signal_number : kSignals) sigaddset(&ours.sa_mask, signal_number);
    ours.sa_flags = SA_RESTART;
    ::sigaction(kSignals[s], &ours, &g_previous[s]);
  }
}

int ClaimSlot() {
  for (int i = 0; i < kMaxTemporaryFiles; ++i) {
    int expected = kFree;
    if (g_state[i].compare_exchange_strong(expected, kClaimed)) return i;
  }
  return -1;
}

void FreeSlot(int slot) {
  if (slot >= 0) g_state[slot].store(kFree, std::memory_order_release);
}

}  // namespace

TemporaryFile::TemporaryFile(const std::string& pattern, int suffix_length) {
  InstallHandlers();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (buffer.size() <= PATH_MAX) slot_ = ClaimSlot();
  if (slot_ >= 0) {
    // mkstemp fills the slot's own buffer, which the handler already
    // removes: no moment exists in which the file is there but unregistered
    // (a signal during mkstemp may unlink a name not yet created: harmless).
    std::memcpy(g_path[slot_], buffer.data(), buffer.size());
    g_state[slot_].store(kActive, std::memory_order_release);
    fd_ = ::mkstemps(g_path[slot_], suffix_length);
    path_ = g_path[slot_];
  } else {
    fd_ = ::mkstemps(buffer.data(), suffix_length);
    path_ = buffer.data();
  }
  if (fd_ < 0) {
    const int saved_errno = errno;
    kept_ = true;
    FreeSlot(slot_);
    slot_ = -1;
    errno = saved_errno;
  }
}

TemporaryFile::~TemporaryFile() {
  if (!kept_) Remove();
}

void TemporaryFile::Release() {
  kept_ = true;
  FreeSlot(slot_);
  slot_ = -1;
}

void TemporaryFile::Remove() {
  if (!kept_) ::unlink(path_.c_str());
  Release();
}

}  // namespace calib
