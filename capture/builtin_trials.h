// builtin_trials.h: a trial by its name or path, as the commands take TRIAL: a manifest file, a
// folder holding trial.yaml, a built-in manifest folder (model/data/trials/NAME) or a built-in
// trial synthesised in memory (`demo`, capture/demo_trial.h). It sits above both the manifest
// loader (capture/trial.h) and the synthesised trials, which build a Trial without calling back
// here. Not here: reading a manifest's files (capture/trial.h).
#pragma once

#include "capture/trial.h"

#include <string>

namespace sinew {

/** A built-in trial name (`demo`), a manifest path, or a folder holding trial.yaml; threads
 * synthesise a built-in trial (the same trial for any count). */
Trial loadTrial(const std::string& nameOrPath, const Model& model, const TimeWindow& window = {},
                int threads = 1);

/** Directory of built-in trial folders (model/data/trials). */
std::string builtinTrialDir();

}  // namespace sinew
