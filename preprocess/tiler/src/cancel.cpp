#include "cfdtiles/tiler/cancel.hpp"

#include <signal.h>

#include <atomic>

namespace cfdtiles::build {
namespace {
std::atomic<bool> g_cancel{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int sig) {
  g_cancel.store(true, std::memory_order_relaxed);
  ::signal(sig, SIG_DFL);
}
}  // namespace

void install_cancel_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool cancel_requested() { return g_cancel.load(std::memory_order_relaxed); }
void request_cancel() { g_cancel.store(true, std::memory_order_relaxed); }
void reset_cancel() { g_cancel.store(false, std::memory_order_relaxed); }

}  // namespace cfdtiles::build
