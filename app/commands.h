// commands.h: each sub-command registers its options and a runner; main() dispatches.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace sinew::app {

/** Adds every sub-command to app. */
void registerCommands(CLI::App& app);
/** Runs the sub-command that was parsed; returns the exit code. */
int runSelected(const CLI::App& app);
/** Drops the runners of app's sub-commands (an embedding that builds an App per call, as the
 * Python extension does, so the table does not grow with every call). */
void forgetRunners(const CLI::App& app);

/** Registration hooks, one per file in app/. Each returns the runner for its command(s). */
using Runner = std::function<int()>;
void addRunner(const CLI::App* command, Runner runner);
void registerModelCommands(CLI::App& app);
void registerExperimentCommands(CLI::App& app);
void registerSolveCommands(CLI::App& app);
void registerReconstructCommands(CLI::App& app);
void registerIdCommands(CLI::App& app);
void registerEmgCommands(CLI::App& app);
void registerCalibrateCommands(CLI::App& app);
void registerImpedanceCommands(CLI::App& app);
void registerForceHoldingCommands(CLI::App& app);
void registerConvertCommands(CLI::App& app);
void registerOptimalControlCommands(CLI::App& app);
void registerServeCommands(CLI::App& app);

}  // namespace sinew::app
