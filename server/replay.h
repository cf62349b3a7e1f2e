// replay.h: a motion to play back in the viewer: poses over time and, from a solution, each
// muscle's activation and tension, with the trial's external loads (force plates).
// Poses come from a trial's own kinematics (capture/trial_kinematics.h) or a coordinates file (a
// `reconstruct` output's reconstructed.sto, an inverse-kinematics .mot); muscle values from a
// `solve` or `optimal-control` output folder (activations.sto, forces.sto, one column per model
// muscle in model order). Frames are interpolated linearly between samples. SI units.
#pragma once

#include "capture/trial_kinematics.h"
#include "model/dynamics.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sinew {

struct ReplayData {
  Eigen::VectorXd time;                          ///< (nt) s, increasing
  Eigen::MatrixXd q;                             ///< (nt x nq)
  Eigen::MatrixXd activations;                   ///< (nt x nm), or empty (no solution)
  Eigen::MatrixXd forces;                        ///< (nt x nm) N, or empty
  std::vector<std::vector<ExternalLoad>> loads;  ///< (nt) ground-frame loads, or empty
  std::string source;                            ///< what the poses and forces came from
  bool empty() const { return time.size() == 0; }
};

/** One instant of a replay, interpolated. */
struct ReplayFrame {
  double time = 0.0;
  Eigen::VectorXd q;                    ///< (nq)
  Eigen::VectorXd activations, forces;  ///< (nm), zero without a solution
  std::vector<ExternalLoad> loads;
};

/** The trial's kinematics as a replay (no muscle values). */
ReplayData makeTrialReplay(const TrialKinematics& kinematics, const std::string& source);

/** Poses from a .sto/.mot with a column per model coordinate (any order, more columns allowed;
 * degrees converted when its header says inDegrees=yes). InputError naming the first model
 * coordinate it lacks. */
ReplayData readPoses(const Model& model, const std::string& file);

/** Reads a solution folder for the model and adds its activations and tensions to poses, over
 * the times both cover. InputError naming the file and the first column that does not match the
 * model's muscles, a missing file, empty poses, or times that do not overlap. */
ReplayData addSolution(const Model& model, const ReplayData& poses, const std::string& dir);

/** The replay at time t (clamped to its range). */
ReplayFrame calcReplayFrame(const Model& model, const ReplayData& replay, double t);

}  // namespace sinew
