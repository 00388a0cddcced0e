#include "firmware_host/daemon/signals.hpp"

#include <unistd.h>
#include <atomic>

#include <csignal>

namespace procam::host {
namespace {

// Lock-free atomics are async-signal-safe; sig_atomic_t would do too, but these are also read from
// other threads.
std::atomic<bool> g_stop{false};
std::atomic<bool> g_reload{false};
static_assert(std::atomic<bool>::is_always_lock_free);

// A second stop signal ends the process at once (the first one's clean stop may be stuck in a
// capture or a long computation): _exit is async-signal-safe, 128 + the signal as a shell says.
extern "C" void onStopSignal(int sig) {
  if (g_stop.exchange(true, std::memory_order_relaxed)) _exit(128 + sig);
}
extern "C" void onReloadSignal(int) {
  g_reload.store(true, std::memory_order_relaxed);
}

}  // namespace

void installDaemonSignalHandlers() {
  struct sigaction stop {};
  stop.sa_handler = onStopSignal;
  sigemptyset(&stop.sa_mask);
  sigaction(SIGINT, &stop, nullptr);
  sigaction(SIGTERM, &stop, nullptr);
  struct sigaction reload {};
  reload.sa_handler = onReloadSignal;
  sigemptyset(&reload.sa_mask);
  reload.sa_flags = SA_RESTART;
  sigaction(SIGHUP, &reload, nullptr);
}

bool stopRequested() {
  return g_stop.load(std::memory_order_relaxed);
}
bool takeReloadRequest() {
  return g_reload.exchange(false, std::memory_order_relaxed);
}
void requestStop() {
  g_stop.store(true, std::memory_order_relaxed);
}
void resetSignalFlags() {
  g_stop.store(false, std::memory_order_relaxed);
  g_reload.store(false, std::memory_order_relaxed);
}

}  // namespace procam::host
