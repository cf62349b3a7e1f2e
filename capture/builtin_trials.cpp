// builtin_trials.cpp: see builtin_trials.h.
#include "capture/builtin_trials.h"

#include "base/errors.h"
#include "capture/demo_trial.h"
#include "model/model_yaml.h"

#include <filesystem>
#include <system_error>

namespace sinew {

namespace fs = std::filesystem;

std::string builtinTrialDir() { return builtinModelDir() + "/trials"; }

Trial loadTrial(const std::string& nameOrPath, const Model& model, const TimeWindow& window,
                int threads) {
  fs::path p(nameOrPath);
  std::error_code ec;  // (a symlink loop or an over-long name: no such trial, not an exception)
  if (fs::is_directory(p, ec)) p /= "trial.yaml";
  if (fs::is_regular_file(p, ec)) return loadTrial(readTrialManifest(p.string()), model, window);
  const fs::path builtin = fs::path(builtinTrialDir()) / nameOrPath / "trial.yaml";
  if (fs::is_regular_file(builtin, ec))
    return loadTrial(readTrialManifest(builtin.string()), model, window);
  if (nameOrPath == kDemoTrialName) {
    DemoTrialOptions demo;
    demo.threads = threads;
    return makeDemoTrial(model, demo);
  }
  throw InputError("no trial manifest '" + nameOrPath +
                   "' and no built-in trial of that name; built-in: " + kDemoTrialName);
}

}  // namespace sinew
