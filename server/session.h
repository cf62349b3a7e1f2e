// session.h: the state every viewer client sees and the commands it accepts.
// One shared world (as in a CAVE, everyone looks at the same body): a mode ("replay", "pose",
// "live"), the replay clock, the pose-mode coordinates and, in live mode, the simulation
// (server/live.h). Commands are JSON objects with a "type" (see handleCommand); a malformed or
// unknown one gets an error reply and changes nothing. handleCommand and makeFrame may be called
// from different threads.
#pragma once

#include "model/workspace.h"
#include "server/live.h"
#include "server/replay.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <mutex>
#include <string>

namespace sinew {

class Session {
 public:
  /** replay may be empty (then the session starts in pose mode). */
  Session(const Model& model, ReplayData replay, const LiveOptions& live);

  /** The model message with the replay's time range and the available modes. */
  std::string makeModelMessage() const;
  /** Applies one command (JSON text); returns the reply for the sender: an error, information
   * asked for, or "" for none. */
  std::string handleCommand(const std::string& text);
  /** Advances the world by wallSeconds (replay clock, live simulation) and returns the frame. */
  std::string makeFrame(double wallSeconds);

  const std::string& mode() const { return m_mode; }
  /** True for {"type": "ack"}, what a client sends when it has drawn a frame (flow control,
   * server/web_server.h; not a command). */
  static bool isAcknowledgement(const std::string& text);

 private:
  std::string apply(const nlohmann::json& command);
  std::string inspectMuscle(const std::string& name);

  const Model& m_model;
  ReplayData m_replay;
  LiveOptions m_liveOptions;
  std::unique_ptr<LiveSimulation> m_live;  // made when live mode is first entered
  Workspace m_ws;
  mutable std::mutex m_mutex;  // everything below, and m_ws
  std::string m_mode;
  double m_time = 0.0;
  double m_clock = 0.0;  // wall seconds of makeFrame calls
  bool m_playing = true;
  double m_speed = 1.0;
  Eigen::VectorXd m_pose;  // (nq) pose mode
};

}  // namespace sinew
