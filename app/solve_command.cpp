// solve_command.cpp: `sinew solve MODEL TRIAL --out DIR`, static optimisation of every frame.
// Loads the model and the trial (capture/trial.h), computes the frames' kinematics
// (capture/trial_kinematics.h), solves them (problems/static_optimization.h) and writes
// activations.sto, forces.sto, reserves.sto and torques.sto row by row as frames finish (so an
// interrupted run keeps every finished frame; nRows is written at the end), then summary.json.
// Exit code 3 when some frame has no usable solution.
#include "app/solve_command.h"
#include "app/calibration_file.h"
#include "app/commands.h"
#include "app/interrupt.h"
#include "app/output.h"
#include "app/progress.h"
#include "capture/opensim_setup.h"

#include "base/errors.h"
#include "capture/builtin_trials.h"
#include "capture/emg.h"
#include "capture/opensim_data.h"
#include "capture/solution_folder.h"
#include "capture/trial_kinematics.h"
#include "model/functions.h"
#include "model/model_yaml.h"
#include "problems/calibration.h"
#include "problems/reserve_statistics.h"
#include "problems/static_optimization.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <set>

namespace sinew::app {

const Choices<Formulation>& formulations() {
  static const Choices<Formulation> choices = {{"sinew", Formulation::Sinew},
                                               {"opensim", Formulation::OpenSim}};
  return choices;
}

StaticOptimizationRunOptions makeRunOptions(const SolveCommandOptions& o) {
  StaticOptimizationRunOptions r;
  r.threads = o.threads;
  r.problem.activationExponent = o.cost;
  r.problem.weighting = o.weighting;
  r.problem.muscleModel = o.muscle;
  r.problem.reserves = o.reserves;
  r.problem.reserveStrength = o.reserveStrength;
  r.problem.emgWeight = o.emgWeight;
  r.solver = o.solver;
  const std::string refusal = explainRefusal(r.problem.programAttributes(), r.solver);
  if (!refusal.empty()) throw InputError("--solver " + o.solver.name() + ": " + refusal);
  return r;
}

void warnActuatorsUnused(const Model& model, const std::string& command) {
  if (model.actuators().empty() && model.bodyActuators().empty()) return;
  std::string names;
  for (const CoordinateActuator& a : model.actuators())
    names += (names.empty() ? "" : ", ") + a.name;
  for (const BodyActuator& a : model.bodyActuators()) names += (names.empty() ? "" : ", ") + a.name;
  std::cerr << "warning: " << command << " does not use the model's actuators (" << names
            << "): sinew's reserves on every coordinate (--reserves) take their place"
            << (command == "sinew solve" ? "; --formulation opensim uses them" : "") << "\n";
}

TrialKinematicsOptions makeKinematicsOptions(const SolveCommandOptions& o) {
  return toKinematicsOptions(o, o.threads);
}

namespace {

/** --opensim-setup: the setup's model, data, time range, cut-off, exponent and physiology. */
std::vector<SetupActuator> applyOpenSimSetup(SolveCommandOptions& o) {
  const OpenSimSetup s = readOpenSimSetup(o.opensimSetup);
  if (s.analysis != "StaticOptimization")
    throw InputError(o.opensimSetup +
                     ": sinew solve runs an AnalyzeTool with a "
                     "StaticOptimization analysis, this setup has " +
                     s.analysis + " (use sinew id --opensim-setup)");
  for (const std::string& w : s.warnings) std::cerr << "warning: " << w << "\n";
  if (o.given.count("--formulation") && o.formulation != Formulation::OpenSim)
    throw InputError("--formulation " + choiceName(formulations(), o.formulation) +
                     " contradicts --opensim-setup " + o.opensimSetup +
                     ", which runs OpenSim's formulation");
  for (const char* file : {"MODEL", "TRIAL", "--external-loads"})
    if (o.given.count(file))
      throw InputError(std::string(file) + " goes in place of --opensim-setup, not with it (" +
                       o.opensimSetup + " names its own)");
  // a command-line value the setup also states wins, said in a notice
  auto keep = [&](const char* option, const std::string& ours, const std::string& setup,
                  const char* property) {
    if (!o.given.count(option) || ours == setup) return false;
    std::cerr << "notice: " << option << " " << ours << " overrides the setup's " << property << " "
              << setup << "\n";
    return true;
  };
  auto str = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  o.model = s.modelFile;
  o.trial = s.coordinatesFile;
  o.externalLoads = s.externalLoadsFile;
  if (!keep("--lowpass", str(o.lowpass), str(s.lowpassHz),
            "lowpass_cutoff_frequency_for_coordinates"))
    o.lowpass = std::max(0.0, s.lowpassHz);
  if (!keep("--cost", str(o.cost), str(s.activationExponent), "activation_exponent"))
    o.cost = s.activationExponent;
  if (!keep("--muscle-physiology", choiceName(onOff(), o.musclePhysiology),
            choiceName(onOff(), s.useMusclePhysiology), "use_muscle_physiology"))
    o.musclePhysiology = s.useMusclePhysiology;
  o.formulation = Formulation::OpenSim;
  o.stepInterval = s.stepInterval;
  if (!o.timeRange.empty() && std::isfinite(s.startTime) && std::isfinite(s.endTime))
    std::cerr << "notice: --time " << o.timeRange << " overrides the setup's time range "
              << s.startTime << "," << s.endTime << "\n";
  if (o.timeRange.empty() && std::isfinite(s.startTime) && std::isfinite(s.endTime)) {
    std::ostringstream range;
    range.precision(17);
    range << s.startTime << "," << s.endTime;
    o.timeRange = range.str();
  }
  return s.actuators;
}

/** --formulation opensim: OpenSim's muscle force, no passive force, its reserves only. */
void applyOpenSimFormulation(const SolveCommandOptions& o, const Model& model,
                             const std::vector<SetupActuator>& actuators,
                             StaticOptimizationOptions& p) {
  p.muscleModel = o.musclePhysiology ? MuscleModel::OpenSim : MuscleModel::MaxIsometric;
  // imported from an .osim file (or without muscles, when curves do not matter)
  const bool osim = !model.muscles().opensim.empty() || model.muscles().size() == 0;
  if (!o.muscleClass.empty() && !osim)
    throw InputError("--muscle-class needs an .osim model, got " + o.model);
  if (p.muscleModel == MuscleModel::OpenSim && !osim)
    std::cerr << "warning: " << o.model
              << " is not an .osim file: Thelen2003Muscle default curve shapes used\n";
  if (p.muscleModel == MuscleModel::OpenSim && osim) {
    OsimMuscleCurves c = openSimMuscleCurves(model, o.muscleClass);
    for (const std::string& w : c.warnings) std::cerr << "warning: " << w << "\n";
    bool pennate = false;
    for (int i = 0; i < model.nm(); ++i)
      pennate = pennate ||
                (c.curves[i].normalizedLengthPennation && model.muscles().pennationAngle[i] > 0.0);
    if (pennate)
      std::cerr << "notice: --formulation opensim takes each Millard2012EquilibriumMuscle's "
                   "pennation from its normalised fibre length, as OpenSim 4.x's static "
                   "optimisation does (cos(pennation) about 1); the sinew formulation keeps the "
                   "true pennation\n";
    p.opensimCurves = std::move(c.curves);
  }
  applyOpenSimActuators(model, actuators, p);
}

}  // namespace

BodyActuator bodyActuatorOf(const SetupActuator& s, const Model& model) {
  auto segment = [&](const std::string& path) {
    // a 4.x socket path (/bodyset/pelvis) or a body name; ground takes forces without moving
    const std::string name = path.substr(path.find_last_of('/') + 1);
    if (name == "ground" || name.empty()) return -1;
    const int k = model.findSegment(name);
    if (k < 0)
      throw InputError(s.where + ": " + s.type + " '" + s.name + "': body '" + path +
                       "' is not in model '" + model.name() + "'");
    return k;
  };
  BodyActuator a;
  a.name = s.name;
  a.type = s.type == "PointActuator" ? BodyActuator::Type::Point : BodyActuator::Type::Torque;
  a.segment = segment(s.body);
  a.segmentB = s.bodyB.empty() ? -1 : segment(s.bodyB);
  a.point = s.point;
  a.direction = s.direction.normalized();
  a.pointIsGlobal = s.pointIsGlobal;
  a.globalDirection = s.globalDirection;
  a.optimalForce = s.optimalForce;
  a.minControl = s.minControl;
  a.maxControl = s.maxControl;
  return a;
}

void applyOpenSimActuators(const Model& model, const std::vector<SetupActuator>& actuators,
                           StaticOptimizationOptions& p) {
  // reserves: the model's and the setup's CoordinateActuators, each with cost c^2 and its control
  // bounds; two unbounded ones on one coordinate act as one of strength sqrt(s1^2 + s2^2) (same
  // optimum for p = 2), bounded ones cannot be merged so and are refused
  const int nu = model.nu();
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd strength2 = Eigen::VectorXd::Zero(nu);
  p.coordinateReserveMin = Eigen::VectorXd::Constant(nu, -inf);
  p.coordinateReserveMax = Eigen::VectorXd::Constant(nu, inf);
  std::vector<std::string> names(nu);
  auto add = [&](const std::string& name, int j, double force, double lo, double hi) {
    const bool bounded = lo > -inf || hi < inf;
    const bool boundedBefore = p.coordinateReserveMin[j] > -inf || p.coordinateReserveMax[j] < inf;
    if (!names[j].empty() && (bounded || boundedBefore))
      throw InputError("CoordinateActuators '" + names[j] + "' and '" + name +
                       "' both act on coordinate '" + model.coordinates()[j].name +
                       "' and one has control bounds: sinew takes one bounded reserve per "
                       "coordinate");
    strength2[j] += force * force;
    p.coordinateReserveMin[j] = lo;
    p.coordinateReserveMax[j] = hi;
    names[j] = name;
  };
  for (const CoordinateActuator& a : model.actuators())
    if (a.coordinate >= 0) add(a.name, a.coordinate, a.optimalForce, a.minControl, a.maxControl);
  p.bodyActuators = model.bodyActuators();
  // a setup actuator named as one of the model's forces is not added again: OpenSim's force set
  // keeps the model's object of that name
  std::set<std::string> taken(model.muscles().names.begin(), model.muscles().names.end());
  for (const CoordinateActuator& a : model.actuators()) taken.insert(a.name);
  for (const BodyActuator& a : model.bodyActuators()) taken.insert(a.name);
  for (const SetupActuator& a : actuators) {
    if (!taken.insert(a.name).second) {
      std::cerr << "warning: " << a.where << ": " << a.type << " '" << a.name
                << "' has the name of a force already in the model or an earlier force set; "
                   "skipped, as OpenSim keeps the first\n";
      continue;
    }
    if (a.type != "CoordinateActuator") {
      p.bodyActuators.push_back(bodyActuatorOf(a, model));
      continue;
    }
    const int j = model.findCoordinate(a.coordinate);
    if (j < 0)
      throw InputError("CoordinateActuator '" + a.name + "': coordinate '" + a.coordinate +
                       "' is not in model '" + model.name() + "'");
    add(a.name, j, a.optimalForce, a.minControl, a.maxControl);
  }
  p.coordinateReserveStrength = strength2.cwiseSqrt();
  p.weighting = ActivationWeighting::Uniform;
  p.reserveWeight = 1.0;
}

namespace {

/** What a solve runs on and what it gave. */
struct SolveRun {
  std::unique_ptr<Model> model;
  StaticOptimizationRunOptions run;
  Trial trial;
  TrialKinematics kin;
  double kinematicsSeconds = 0.0;
  std::vector<StaticOptimizationFrame> frames;
  std::vector<int> reserveCoordinates;  ///< the reserves' columns, in reserves.sto's order
  StaticOptimizationTrialResult result;
  double solveSeconds = 0.0;
};

/** Load: the setup, the model, the calibration, the trial, its kinematics and the frames (every
 * option error before the slow parts). */
void loadSolve(SolveCommandOptions& o, SolveRun& sr) {
  std::vector<SetupActuator> setupActuators;
  if (!o.opensimSetup.empty()) setupActuators = applyOpenSimSetup(o);
  if (o.model.empty() || o.trial.empty())
    throw InputError("sinew solve needs MODEL and TRIAL, or --opensim-setup SETUP.xml");
  if (!o.muscleClass.empty() && (o.formulation != Formulation::OpenSim || !o.musclePhysiology))
    throw InputError("--muscle-class goes with --formulation opensim and muscle physiology on");
  sr.run = makeRunOptions(o);
  StaticOptimizationRunOptions& run = sr.run;
  const TrialKinematicsOptions ko = makeKinematicsOptions(o);
  sr.model = loadModel(o.model);
  const auto& model = sr.model;
  if (o.formulation == Formulation::OpenSim)
    applyOpenSimFormulation(o, *model, setupActuators, run.problem);
  else
    warnActuatorsUnused(*model, "sinew solve");
  EmgCalibration calibration;
  if (!o.calibration.empty()) {
    calibration = readCalibrationFile(o.calibration, *model);
    run.problem.forceScale = calibration.forceScale;
  }
  run.problem.validate(*model);  // option errors before the slow parts
  std::vector<std::string> dataWarnings;
  const bool bare = isOpenSimDataFile(o.trial);
  if (!bare && !o.externalLoads.empty())
    throw InputError(
        "--external-loads goes with a bare .mot/.sto/.trc/.c3d; a trial manifest names "
        "its own loads");
  // only the rows --time needs are read, unless the whole trial is to be exported
  const TimeWindow window = o.exportTrial.empty() ? ko.readWindow() : TimeWindow{};
  sr.trial = bare ? loadOpenSimTrial(o.trial, o.externalLoads, *model, &dataWarnings, window)
                  : loadTrial(o.trial, *model, window, o.threads);
  const Trial& trial = sr.trial;
  dataWarnings.insert(dataWarnings.end(), trial.warnings.begin(), trial.warnings.end());
  for (const std::string& w : dataWarnings) std::cerr << "warning: " << w << "\n";
  makeDirectory(o.out);
  if (!o.exportTrial.empty())
    std::cout << "trial written to " << writeTrial(o.exportTrial, trial, *model) << "\n";
  const auto start = std::chrono::steady_clock::now();
  sr.kin = o.formulation == Formulation::OpenSim && (trial.hasCoordinates() || trial.hasMarkers())
               ? calcOpenSimTrialKinematics(*model, trial, ko)
               : calcTrialKinematics(*model, trial, ko);
  const TrialKinematics& kin = sr.kin;
  for (const std::string& w : kin.warnings) std::cerr << "warning: " << w << "\n";
  sr.kinematicsSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int nf = kin.numFrames();
  sr.frames = makeFrames(kin);
  std::vector<StaticOptimizationFrame>& frames = sr.frames;
  // EMG tracking: the trial's envelopes mapped to muscles at the frame times (through the
  // calibrated gains and activation dynamics with --calibration)
  if (o.emgWeight > 0.0) {
    const Eigen::MatrixXd targets =
        o.calibration.empty()
            ? calcEmgTargets(trial, *model, kin.time, run.problem.emgMask)
            : calcCalibratedEmgTargets(trial, *model, kin.time, calibration, run.problem.emgMask);
    for (int f = 0; f < nf; ++f) frames[f].emgTarget = targets.row(f).transpose();
  }
  if (o.stepInterval > 1) {
    // OpenSim's analyses act on every step_interval-th step, the first included
    std::vector<StaticOptimizationFrame> kept;
    for (size_t f = 0; f < frames.size(); f += static_cast<size_t>(o.stepInterval))
      kept.push_back(std::move(frames[f]));
    frames = std::move(kept);
  }
}

/** Compute: the frames solved, each written to the solution folder as it finishes. */
void computeSolve(const SolveCommandOptions& o, SolveRun& sr, InterruptScope& interrupt) {
  const auto& model = sr.model;
  StaticOptimizationRunOptions& run = sr.run;
  const std::vector<StaticOptimizationFrame>& frames = sr.frames;
  // the reserves' columns, from the model and the options
  std::vector<int>& reserveCoordinates = sr.reserveCoordinates;
  reserveCoordinates = calcStaticOptimizationLayout(*model, run.problem).reserveCoordinates;
  // results written as frames finish, in frame order; the actuators on bodies after the reserves,
  // by their own names as OpenSim's force files have them
  SolutionWriter solution(o.out, *model, reserveCoordinates, run.problem.bodyActuators);
  ProgressBar progress(static_cast<int>(frames.size()), "solve",
                       !o.noProgress && ProgressBar::stderrIsTerminal(), std::cerr);
  run.onFrame = [&](int index, const StaticOptimizationFrameResult& r) {
    Eigen::VectorXd controls(r.reserves.size() + r.bodyActuators.size());
    controls << r.reserves, r.bodyActuators;
    solution.append(r.time, r.activations, r.forces, controls, r.tau);
    progress.update(index + 1);
  };
  const auto solveStart = std::chrono::steady_clock::now();
  run.stop = &interrupt.stopFlag();
  sr.result = solveStaticOptimization(*model, frames, run);
  sr.solveSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solveStart).count();
  progress.finish();
  solution.finish();
}

/** Write: summary.json's statistics of the solve. */
nlohmann::json solveSummary(const SolveCommandOptions& o, const SolveRun& sr) {
  const auto& model = sr.model;
  const StaticOptimizationRunOptions& run = sr.run;
  const Trial& trial = sr.trial;
  const TrialKinematics& kin = sr.kin;
  const std::vector<StaticOptimizationFrame>& frames = sr.frames;
  const std::vector<int>& reserveCoordinates = sr.reserveCoordinates;
  const StaticOptimizationTrialResult& result = sr.result;
  const double kinematicsSeconds = sr.kinematicsSeconds, solveSeconds = sr.solveSeconds;
  std::vector<double> iterations, frameMs, failed;
  std::map<std::string, int> statusCounts;
  double maxResidual = 0.0, maxUnactuated = 0.0;
  for (const StaticOptimizationFrameResult& r : result.frames) {
    iterations.push_back(r.iterations);
    frameMs.push_back(1e3 * r.frameSeconds);
    ++statusCounts[toString(r.status)];
    const bool usable = r.status == Status::Solved || r.status == Status::SolvedAcceptable;
    if (!usable) failed.push_back(r.time);
    maxResidual = std::max(maxResidual, r.torqueResidual);
    maxUnactuated = std::max(maxUnactuated, r.unactuatedTorque);
  }
  const ReserveStatistics reserves =
      calcReserveStatistics(*model, frames, result, reserveCoordinates, run.problem.bodyActuators);
  const double rootForce = reserves.rootForce, rootMoment = reserves.rootMoment;
  nlohmann::json ratio = nlohmann::json::object(), unactuated = nlohmann::json::array();
  for (size_t k = 0; k < reserveCoordinates.size(); ++k)
    ratio[model->coordinates()[reserveCoordinates[k]].name] = reserves.peakRatio[k];
  for (int j : result.unactuatedCoordinates) unactuated.push_back(model->coordinates()[j].name);
  nlohmann::json s;
  s["model"] = model->name();
  s["trial"] = trial.name;
  s["trial_source"] = trial.source;
  s["frames"] = result.frames.size();
  s["interrupted"] = result.interrupted;
  if (result.interrupted) s["frames_requested"] = frames.size();
  s["time_range_s"] = {frames.front().time, frames.back().time};
  s["solver"] = result.solver;
  s["cost_exponent"] = o.cost;
  s["weighting"] = toString(o.weighting);
  s["muscle_model"] = toString(o.muscle);
  s["reserves"] = o.formulation == Formulation::OpenSim ? "model and setup actuators"
                                                        : choiceName(onOff(), o.reserves);
  s["reserve_strength"] = o.reserveStrength;
  s["threads"] = o.threads;
  s["formulation"] = choiceName(formulations(), o.formulation);
  if (o.formulation == Formulation::OpenSim)
    s["muscle_physiology"] = choiceName(onOff(), o.musclePhysiology);
  if (!o.muscleClass.empty()) s["muscle_class"] = o.muscleClass;
  s["emg_weight"] = o.emgWeight;
  if (!o.calibration.empty()) s["calibration"] = o.calibration;
  s["kinematics"] = {{"q_source", kin.qSource},
                     {"udot_source", kin.udotSource},
                     {"lowpass_hz", o.lowpass},
                     {"worst_fusion_condition", kin.worstFusionCondition},
                     {"seconds", kinematicsSeconds}};
  if (kin.qSource != "coordinates") s["kinematics"]["worst_ik_rms_error_m"] = kin.worstIkRmsError;
  s["iterations_median"] = median(iterations);
  s["time_per_frame_ms_median"] = median(frameMs);
  s["solve_seconds"] = solveSeconds;
  s["frames_per_second"] =
      solveSeconds > 0 ? static_cast<double>(result.frames.size()) / solveSeconds : 0.0;
  s["max_torque_residual_Nm"] = maxResidual;
  s["max_unactuated_torque_Nm"] = maxUnactuated;
  s["unactuated_coordinates"] = unactuated;
  s["reserve_peak_ratio"] = ratio;
  s["root_residuals"] = {{"max_force_N", rootForce},
                         {"max_moment_Nm", rootMoment},
                         {"body_weight_N", model->totalMass() * model->gravity().norm()}};
  // the times of the frames muscles alone cannot match; per such frame its ||shortfall|| (proven
  // at least lower_bound) and the coordinates where muscles fall short (τ minus the nearest torque
  // they can make, N·m or N); and per coordinate the peak shortfall over the trial
  nlohmann::json infeasible = nlohmann::json::array(), shortfalls = nlohmann::json::array();
  nlohmann::json peakShortfall = nlohmann::json::object();
  const std::vector<int>& rows = result.rowCoordinates;
  const double shortfallTol = 1e-6;
  for (const StaticOptimizationFrameResult& r : result.frames) {
    if (r.feasibleWithoutReserves || r.feasibilityUndetermined) continue;
    nlohmann::json coords = nlohmann::json::object();
    for (Eigen::Index k = 0; k < r.shortfall.size(); ++k) {
      if (std::abs(r.shortfall[k]) <= shortfallTol) continue;
      const std::string& name = model->coordinates()[rows[k]].name;
      coords[name] = r.shortfall[k];
      const double peak = peakShortfall.value(name, 0.0);
      peakShortfall[name] = std::max(peak, std::abs(r.shortfall[k]));
    }
    infeasible.push_back(r.time);
    shortfalls.push_back({{"time", r.time},
                          {"shortfall_norm", r.shortfall.norm()},
                          {"lower_bound", r.shortfallLowerBound},
                          {"shortfall", coords}});
  }
  // the check's screen: with reserves, frames within this ||shortfall|| are not reported
  s["shortfall_tolerance_Nm"] = run.shortfallTolerance;
  s["infeasible_without_reserves"] = infeasible;
  s["shortfall_without_reserves"] = shortfalls;
  s["peak_shortfall_without_reserves"] = peakShortfall;
  s["feasibility_undetermined"] = result.feasibilityUndetermined;
  s["status_counts"] = statusCounts;
  s["failed_frames"] = failed;
  return s;
}

/** Write: what the solve gave, on the terminal; the exit code. */
int reportSolve(const SolveCommandOptions& o, const SolveRun& sr, const nlohmann::json& s) {
  const auto& model = sr.model;
  const StaticOptimizationTrialResult& result = sr.result;
  const double solveSeconds = sr.solveSeconds;
  const double maxResidual = s["max_torque_residual_Nm"],
               maxUnactuated = s["max_unactuated_torque_Nm"];
  const double rootForce = s["root_residuals"]["max_force_N"];
  const double rootMoment = s["root_residuals"]["max_moment_Nm"];
  const size_t failedFrames = s["failed_frames"].size();
  std::vector<double> frameMs;
  for (const StaticOptimizationFrameResult& f : result.frames)
    frameMs.push_back(1e3 * f.frameSeconds);
  const Trial& trial = sr.trial;

  std::cout << "solved " << result.frames.size() << " frames of trial '" << trial.name
            << "' on model '" << model->name() << "' with " << result.solver << " (" << o.threads
            << " thread" << (o.threads > 1 ? "s" : "") << "): " << std::setprecision(3)
            << median(frameMs) << " ms per frame (median), "
            << static_cast<double>(result.frames.size()) / std::max(solveSeconds, 1e-9)
            << " frames/s\n"
            << "  max torque residual " << maxResidual << " N·m; root residuals up to " << rootForce
            << " N and " << rootMoment << " N·m\n";
  // coordinates nothing acts on have no row: their torques are left unmatched, which the residual
  // above does not show
  if (maxUnactuated > 0.0) {
    std::cout << "  " << result.unactuatedCoordinates.size()
              << " coordinates have no muscle or actuator and their torques (up to "
              << maxUnactuated << " N·m or N) are not matched:";
    for (int j : result.unactuatedCoordinates) std::cout << " " << model->coordinates()[j].name;
    std::cout << (o.formulation == Formulation::OpenSim
                      ? " (add CoordinateActuators to the model or a setup's force_set_files)\n"
                      : " (--reserves on puts a reserve on each)\n");
  }
  if (!result.infeasibleWithoutReserves.empty())
    std::cout << "  " << result.infeasibleWithoutReserves.size()
              << " frames need reserves (muscles alone cannot match them)\n";
  if (!result.feasibilityUndetermined.empty())
    std::cout << "  " << result.feasibilityUndetermined.size()
              << " frames: the reserve-free check reached its iteration limit without deciding "
                 "(feasibility_undetermined in summary.json)\n";
  if (failedFrames > 0) {
    std::cout << "  " << failedFrames << " frames failed (failed_frames in summary.json)\n";
    if (o.formulation == Formulation::OpenSim && !result.infeasibleWithoutReserves.empty())
      std::cout << "  --formulation opensim has only the model's and the setup's actuators as "
                   "reserves, as OpenSim: add CoordinateActuators to the model or a setup "
                   "force_set_files (the shortfall per coordinate is in summary.json)\n";
  }
  std::cout << "results in " << o.out << "\n";
  return failedFrames == 0 ? 0 : 3;
}

}  // namespace

int runSolve(SolveCommandOptions o) {
  SolveRun sr;
  loadSolve(o, sr);
  InterruptScope interrupt;
  computeSolve(o, sr, interrupt);
  const nlohmann::json s = solveSummary(o, sr);
  writeJson(o.out + "/summary.json", s);
  if (sr.result.interrupted)
    return reportInterrupted(interrupt, static_cast<int>(sr.result.frames.size()),
                             static_cast<int>(sr.frames.size()), o.out);
  return reportSolve(o, sr, s);
}

void addProblemOptions(CLI::App* cmd, SolveCommandOptions& o) {
  cmd->add_option("--cost", o.cost,
                  "activation exponent p of the effort sum w_i a_i^p (default 2)");
  Choices<ActivationWeighting> weightings;
  for (const char* w : {"uniform", "force", "volume"})
    weightings.emplace_back(w, parseActivationWeighting(w));
  addChoice(cmd, "--weighting", o.weighting, weightings, "uniform|force|volume (default uniform)");
  addMuscleOption(cmd, o.muscle, {"linear", "hill", "degroote", "opensim", "max-isometric"},
                  "linear (the paper's), hill (rigid tendon, Thelen 2003) or degroote (rigid "
                  "tendon, DeGrooteFregly2016)");
  addSolverOptions(cmd, o.solver, {"fast", "ipopt", "nlopt"},
                   "fast (exact QP, --cost 2 --muscle linear), ipopt or nlopt (default fast)",
                   &o.threads);
  cmd->add_option("--reserve-strength", o.reserveStrength,
                  "reserve strength, N·m (or N) per unit control (default 1)");
  addTrialKinematicsOptions(cmd, o);
  addProgressOption(cmd, o.noProgress);
}

void registerSolveCommands(CLI::App& app) {
  auto o = std::make_shared<SolveCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "solve", "Static optimisation of a trial: muscle activations and forces, frame by frame");
  cmd->add_option("MODEL", o->model, "built-in model name or model file");
  cmd->add_option(
      "TRIAL", o->trial,
      "built-in trial (demo), trial manifest or its folder, or a bare .mot/.sto/.trc/.c3d");
  addOutputOption(cmd, o->out);
  addProblemOptions(cmd, *o);
  addReservesOption(cmd, o->reserves, "on|off: reserve actuators on every coordinate");
  cmd->add_option("--export-trial", o->exportTrial,
                  "also write the trial (e.g. the built-in demo) as files to this folder");
  cmd->add_option("--emg-weight", o->emgWeight,
                  "W of the EMG-tracking term W sum (a_i - e_i)^2 over muscles with EMG in the "
                  "trial (default 0: off)");
  addChoice(cmd, "--formulation", o->formulation, formulations(),
            "sinew (default) or opensim: OpenSim's SO (F = a F0 fl fv cos(pennation), no "
            "passive force, its reserves only, its coordinate filter)");
  addChoice(cmd, "--muscle-physiology", o->musclePhysiology, onOff(),
            "on|off with --formulation opensim: off gives F = a F0 (default on)");
  cmd->add_option("--muscle-class", o->muscleClass,
                  "with --formulation opensim: read every .osim muscle as this OpenSim class "
                  "(Thelen2003Muscle or Millard2012EquilibriumMuscle) and use its curves, as "
                  "OpenSim's tests rename the arm26 muscles (default: each muscle's own class)");
  cmd->add_option("--external-loads", o->externalLoads,
                  "OpenSim ExternalLoads .xml for a bare .mot/.sto TRIAL");
  cmd->add_option("--opensim-setup", o->opensimSetup,
                  "OpenSim AnalyzeTool StaticOptimization setup .xml in place of MODEL and TRIAL");
  cmd->add_option("--calibration", o->calibration,
                  "calibration.json of `sinew calibrate`: its force scales, and with --emg-weight "
                  "its EMG gains and activation dynamics");
  addRunner(cmd, [o, cmd] {
    for (const CLI::Option* option : cmd->get_options())
      if (option->count() > 0) o->given.insert(option->get_name());
    return runSolve(*o);
  });
}

}  // namespace sinew::app
