// interrupt.cpp: see interrupt.h. The handler touches only a lock-free atomic and a sig_atomic_t
// and calls sigaction, which are async-signal-safe.
#include "app/interrupt.h"

#include <csignal>
#include <iostream>

namespace sinew::app {
namespace {

std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_previous[2];
constexpr int kSignals[2] = {SIGINT, SIGTERM};

void onSignal(int sig) {
  g_signal = sig;
  g_stop.store(true);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);  // a second one ends the process
}

}  // namespace

InterruptScope::InterruptScope() {
  static_assert(std::atomic<bool>::is_always_lock_free,
                "the signal handler needs a lock-free flag");
  g_stop.store(false);
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // the writes and waits in progress carry on
  for (int k = 0; k < 2; ++k) sigaction(kSignals[k], &sa, &g_previous[k]);
}

InterruptScope::~InterruptScope() {
  for (int k = 0; k < 2; ++k) sigaction(kSignals[k], &g_previous[k], nullptr);
}

const std::atomic<bool>& InterruptScope::stopFlag() const { return g_stop; }

int InterruptScope::signal() const { return g_signal; }

int reportInterrupted(const InterruptScope& scope, int done, int total, const std::string& out,
                      const std::string& what) {
  std::cerr << "sinew: interrupted by signal " << scope.signal() << " after " << done;
  if (total > 0) std::cerr << " of " << total;
  std::cerr << " " << what << "; their results are in " << out
            << " (summary.json says \"interrupted\": true)\n";
  return scope.exitCode();
}

}  // namespace sinew::app
