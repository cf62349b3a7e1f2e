// interrupt.h: SIGINT and SIGTERM during a command's long loop. While an InterruptScope lives, the
// first such signal only sets a flag that the loop polls (StaticOptimizationRunOptions::stop):
// the frame in hand finishes, the rows written so far are put in place, summary.json says
// "interrupted": true, and the command exits 128 + the signal number (130, 143), as shells do. A
// second signal kills at once (default action restored). Outside a scope signals act as usual.
#pragma once

#include <atomic>
#include <string>

namespace sinew::app {

class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  /** Set by the first SIGINT or SIGTERM inside the scope. */
  const std::atomic<bool>& stopFlag() const;
  /** The signal received (SIGINT or SIGTERM), or 0. */
  int signal() const;
  /** 128 + signal(): the exit code of an interrupted command. */
  int exitCode() const { return 128 + signal(); }
};

/** Says on stderr that the command was interrupted after `done` of `total` steps (frames,
 * evaluations, iterations: `what`) with its results in `out`; returns scope.exitCode(). */
int reportInterrupted(const InterruptScope& scope, int done, int total, const std::string& out,
                      const std::string& what = "frames");

}  // namespace sinew::app
