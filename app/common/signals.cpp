// The termination-signal handler of signals.h.
#include "signals.h"

#include <signal.h>

#include <atomic>

namespace bmd::app {

namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

std::atomic<void (*)() noexcept> g_cleanup{nullptr};
static_assert(std::atomic<void (*)() noexcept>::is_always_lock_free, "read in a signal handler");

extern "C" void on_signal(int sig) {
  if (auto f = g_cleanup.load()) f();
  // SA_RESETHAND has put the default action back and SA_NODEFER left the
  // signal unblocked, so this ends the process, with the signal's status.
  ::raise(sig);
}

}  // namespace

void on_termination_signals(void (*cleanup)() noexcept) {
  g_cleanup = cleanup;
  for (int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    // The other two wait while the handler runs (a second Ctrl+C must not
    // cut the cleanup short); its own signal is re-raised, so not blocked.
    sigemptyset(&sa.sa_mask);
    for (int other : kSignals)
      if (other != sig) sigaddset(&sa.sa_mask, other);
    sa.sa_flags = SA_RESETHAND | SA_NODEFER;
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace bmd::app
