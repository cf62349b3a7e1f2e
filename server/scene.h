// scene.h: what the viewer draws, as JSON text for the WebSocket.
// The model message (once per client): segments with their outline (the model's geometry, drawn
// as capsules) and a radius from their mass, muscles with their path point counts, coordinates
// with ranges, and the body region of each segment and muscle for hiding groups. A frame message
// (every display frame): segment poses, muscle path points, activations, tensions, lengths,
// ground-frame load vectors and q. Frames are written by hand with 5 significant digits: at 60
// frames a second of 300 muscles nlohmann's full-precision output would be four times larger.
#pragma once

#include "model/dynamics.h"
#include "model/workspace.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sinew {

/** Body region of each segment: its top-most ancestor whose name ends in _r or _l (e.g.
 * "femur_r" for the right leg), or "axial". */
std::vector<std::string> calcSegmentRegions(const Model& model);

/** The static description of the model (see the file comment). */
nlohmann::json makeModelJson(const Model& model);

/** What a frame shows besides the pose. */
struct FrameValues {
  std::string mode;
  double time = 0.0;   ///< of the motion shown (replay or simulated time)
  double clock = 0.0;  ///< s of wall time the session has run, to measure rates against
  Eigen::VectorXd activations, forces;  ///< (nm)
  std::vector<ExternalLoad> loads;      ///< drawn as arrows from their point
  /** Extra JSON members written verbatim, e.g. "\"playing\":true" (comma separated, no braces). */
  std::string extra;
};

/** The frame message at the Workspace's pose (after calcPositionKinematics and
 * calcMuscleKinematics). */
std::string makeFrameMessage(const Model& model, const Workspace& ws, const FrameValues& values);

/** {"type":"error","message":...} */
std::string makeErrorMessage(const std::string& message);

}  // namespace sinew
