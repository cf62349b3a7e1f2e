// commands.cpp: the table of sub-commands and their runners.
#include "app/commands.h"

#include <map>

namespace sinew::app {
namespace {

std::map<const CLI::App*, Runner>& runners() {
  static std::map<const CLI::App*, Runner> table;
  return table;
}

}  // namespace

void addRunner(const CLI::App* command, Runner runner) { runners()[command] = std::move(runner); }

void registerCommands(CLI::App& app) {
  registerModelCommands(app);
  registerExperimentCommands(app);
  registerSolveCommands(app);
  registerReconstructCommands(app);
  registerIdCommands(app);
  registerEmgCommands(app);
  registerCalibrateCommands(app);
  registerImpedanceCommands(app);
  registerServeCommands(app);
}

int runSelected(const CLI::App& app) {
  // the deepest parsed sub-command owns the runner
  const CLI::App* cur = &app;
  for (;;) {
    const auto subs = cur->get_subcommands();
    if (subs.empty()) break;
    cur = subs.front();
  }
  auto it = runners().find(cur);
  if (it == runners().end()) throw CLI::CallForHelp();
  return it->second();
}

}  // namespace sinew::app
