// scene.cpp: the viewer's JSON messages (scene.h).
#include "server/scene.h"

#include "model/kinematics.h"
#include "model/self_collision.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>

namespace sinew {
namespace {

bool isSided(const std::string& name) {
  return name.size() > 2 && name[name.size() - 2] == '_' &&
         (name.back() == 'r' || name.back() == 'l');
}

void appendNumber(std::string& out, double v) {
  char buf[32];
  const int n = std::isfinite(v) ? std::snprintf(buf, sizeof(buf), "%.5g", v)
                                 : std::snprintf(buf, sizeof(buf), "null");
  out.append(buf, static_cast<size_t>(n));
}

template <class Vector>
void appendArray(std::string& out, const char* key, const Vector& v) {
  out += ",\"";
  out += key;
  out += "\":[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ',';
    appendNumber(out, v[i]);
  }
  out += ']';
}

}  // namespace

std::vector<std::string> calcSegmentRegions(const Model& model) {
  const int ns = static_cast<int>(model.segments().size());
  std::vector<std::string> region(ns, "axial");
  for (int s = 0; s < ns; ++s) {
    for (int a = s; a >= 0; a = model.parentSegment()[a]) {
      if (isSided(model.segments()[a].name)) region[s] = model.segments()[a].name;
    }
  }
  return region;
}

nlohmann::json makeModelJson(const Model& model) {
  using nlohmann::json;
  const std::vector<std::string> region = calcSegmentRegions(model);
  json j;
  j["type"] = "model";
  j["name"] = model.name();
  const Eigen::Vector3d up = -model.gravity().normalized();
  j["up"] = {up[0], up[1], up[2]};
  j["segments"] = json::array();
  for (size_t s = 0; s < model.segments().size(); ++s) {
    const Segment& seg = model.segments()[s];
    json outline = json::array();
    for (const Eigen::Vector3d& p : seg.geometry) outline.push_back({p[0], p[1], p[2]});
    // the capsules self-collision uses: what is drawn is what collides
    const double radius = calcSegmentRadius(seg);
    json com = {seg.com[0], seg.com[1], seg.com[2]};
    j["segments"].push_back({{"name", seg.name},
                             {"parent", model.parentSegment()[s]},
                             {"region", region[s]},
                             {"mass", seg.mass},
                             {"com", com},
                             {"geometry", outline},
                             {"radius", radius}});
  }
  const Muscles& m = model.muscles();
  j["muscles"] = json::array();
  for (int i = 0; i < m.size(); ++i) {
    const int last = m.points[m.pathStart[i + 1] - 1].segment;
    const int first = m.points[m.pathStart[i]].segment;
    std::string r = region[last];
    if (r == "axial") r = region[first];
    j["muscles"].push_back({{"name", m.names[i]},
                            {"group", m.groups.empty() ? "" : m.groups[i]},
                            {"region", r},
                            {"points", m.pathStart[i + 1] - m.pathStart[i]},
                            {"max_force", m.maxIsometricForce[i]}});
  }
  j["coordinates"] = json::array();
  for (int k = 0; k < model.nq(); ++k) {
    const Coordinate& c = model.coordinates()[k];
    const int seg = model.coordinateSegment()[k];
    j["coordinates"].push_back({{"name", c.name},
                                {"segment", seg >= 0 ? model.segments()[seg].name : ""},
                                {"min", c.rangeMin},
                                {"max", c.rangeMax},
                                {"default", c.defaultValue},
                                {"rotational", c.rotational},
                                {"locked", c.locked}});
  }
  return j;
}

std::string makeFrameMessage(const Model& model, const Workspace& ws, const FrameValues& values) {
  std::string out;
  out.reserve(64 * 1024);
  out += "{\"type\":\"frame\",\"mode\":\"" + values.mode + "\",\"t\":";
  appendNumber(out, values.time);
  out += ",\"clock\":";
  char clock[32];
  out.append(clock, static_cast<size_t>(std::snprintf(clock, sizeof(clock), "%.4f", values.clock)));
  if (!values.extra.empty()) out += "," + values.extra;
  appendArray(out, "q", ws.q);
  // poses: position then quaternion (x, y, z, w) per segment
  Eigen::VectorXd seg(7 * static_cast<Eigen::Index>(model.segments().size()));
  for (size_t s = 0; s < model.segments().size(); ++s) {
    const Eigen::Quaterniond r(ws.R_GB[s]);
    seg.segment<7>(7 * static_cast<Eigen::Index>(s)) << ws.p_GB[s], r.x(), r.y(), r.z(), r.w();
  }
  appendArray(out, "seg", seg);
  appendArray(
      out, "pts",
      Eigen::Map<const Eigen::VectorXd>(ws.pointPositions.data(), ws.pointPositions.size()));
  appendArray(out, "act", values.activations);
  appendArray(out, "force", values.forces);
  appendArray(out, "len", ws.muscleLength);
  // loads in ground: point, then force
  Eigen::VectorXd loads(6 * static_cast<Eigen::Index>(values.loads.size()));
  for (size_t k = 0; k < values.loads.size(); ++k) {
    const ExternalLoad& l = values.loads[k];
    const Eigen::Vector3d p =
        l.pointFrame < 0 ? l.point : calcPointPosition(ws, l.pointFrame, l.point);
    const Eigen::Vector3d f = l.forceFrame < 0 ? l.force : ws.R_GB[l.forceFrame] * l.force;
    loads.segment<6>(6 * static_cast<Eigen::Index>(k)) << p, f;
  }
  appendArray(out, "loads", loads);
  out += '}';
  return out;
}

std::string makeErrorMessage(const std::string& message) {
  return nlohmann::json{{"type", "error"}, {"message", message}}.dump();
}

}  // namespace sinew
