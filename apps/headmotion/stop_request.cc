#include "stop_request.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>

namespace headmotion::cli {
namespace {

std::atomic<bool> g_stop{false};
int g_wake[2] = {-1, -1};
constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGPIPE};
constexpr int kStopSignalCount = 3;
struct sigaction g_previous[kStopSignalCount];
bool g_replaced[kStopSignalCount] = {false, false, false};

extern "C" void OnStopSignal(int) {
  const int saved = errno;
  g_stop.store(true);
  if (g_wake[1] >= 0) {
    const char byte = 1;
    [[maybe_unused]] const ssize_t ignored = write(g_wake[1], &byte, 1);
  }
  errno = saved;
}

}  // namespace

void InstallStopHandler() {
  if (g_wake[0] < 0 && pipe2(g_wake, O_CLOEXEC | O_NONBLOCK) != 0) g_wake[0] = g_wake[1] = -1;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // No SA_RESTART: a blocking call returns EINTR.
  for (int i = 0; i < kStopSignalCount; ++i) {
    struct sigaction current {};
    sigaction(kStopSignals[i], nullptr, &current);
    if (current.sa_handler == SIG_IGN) continue;
    sigaction(kStopSignals[i], &action, &g_previous[i]);
    g_replaced[i] = true;
  }
}

void RestoreSignalHandlers() {
  for (int i = 0; i < kStopSignalCount; ++i) {
    if (g_replaced[i]) sigaction(kStopSignals[i], &g_previous[i], nullptr);
    g_replaced[i] = false;
  }
}

bool StopRequested() { return g_stop.load(); }

const std::atomic<bool>* StopFlag() { return &g_stop; }

int StopWakeFd() { return g_wake[0]; }

}  // namespace headmotion::cli
