// moment_arms.cpp: see moment_arms.h for the formula. Per pose, each path is first resolved into
// nodes: its active points (a ConditionalPathPoint outside its range is skipped; a MovingPathPoint
// is placed by its functions) and, for each wrap that engages, two tangent points on the wrap
// object's segment joined by an arc over its surface, placed as OpenSim places them. OpenSim's
// wrapped paths are not shortest paths, so the length's change with the pose comes from the
// wrap's exact length gradient at the segment's two ends (model/wrap_path.h), the reaction on
// the wrap body at the same points.
#include "model/moment_arms.h"

#include "base/errors.h"
#include "model/functions.h"
#include "model/path_force.h"
#include "model/wrap_path.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace sinew {
namespace {

struct Node {
  Eigen::Vector3d p;  // ground
  int segment = -1;
  int point = -1;              // index into Muscles::points, -1 for a wrap tangent point
  int local = 0;               // local index of the path point at or before this node
  int wrap = -1;               // a wrap tangent point: which of the muscle's wraps placed it
  bool gradientPiece = false;  // its straight parts are in that wrap's length gradient
  Eigen::Vector3d f = Eigen::Vector3d::Zero();  // force per unit tension
};

/** A wrap placed on the path: its result on the segment a -> b (ground) it was computed on. */
struct Placed {
  WrapPath path;
  Eigen::Matrix3d R_GW = Eigen::Matrix3d::Identity();
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  int segment = -1;
};

bool isDescendant(const std::vector<int>& parent, int segment, int ancestor) {
  for (int cur = segment; cur >= 0; cur = parent[cur])
    if (cur == ancestor) return true;
  return false;
}

}  // namespace

void calcMuscleKinematics(const Model& model, Workspace& ws) {
  const Muscles& m = model.muscles();
  const auto& owner = model.coordinateSegment();
  const auto& parent = model.parentSegment();
  const auto& crossedStart = model.crossedStart();
  const auto& crossed = model.crossed();
  const auto& distalStart = model.distalStart();
  const auto& distal = model.distal();
  const bool hasWraps = !m.wrapStart.empty();
  // point positions: moving points follow their coordinates
  for (size_t p = 0; p < m.points.size(); ++p) {
    const PathPoint& pp = m.points[p];
    ws.pointPositions.col(p) =
        ws.R_GB[pp.segment] * pathPointLocation(model, pp, ws.q) + ws.p_GB[pp.segment];
  }
  ws.pointForces.setZero();
  static thread_local std::vector<Node> nodes, reactions;  // reused: no allocation per call
  static thread_local std::vector<Placed> placed;
  for (int i = 0; i < m.size(); ++i) {
    // active points
    nodes.clear();
    bool hasMoving = false, hasTangents = false;
    for (int p = m.pathStart[i]; p < m.pathStart[i + 1]; ++p) {
      const PathPoint& pp = m.points[p];
      if (pp.conditionCoordinate >= 0) {
        const double q = ws.q[pp.conditionCoordinate];
        if (q < pp.conditionMin || q > pp.conditionMax) continue;
      }
      Node n;
      n.p = ws.pointPositions.col(p);
      n.segment = pp.segment;
      n.point = p;
      n.local = p - m.pathStart[i];
      nodes.push_back(n);
      hasMoving = hasMoving || pp.movingCoordinate[0] >= 0 || pp.movingCoordinate[1] >= 0 ||
                  pp.movingCoordinate[2] >= 0;
    }
    if (nodes.size() < 2) {
      throw InputError("muscle '" + m.names[i] +
                       "': fewer than 2 path points are active at this pose");
    }
    // wraps as OpenSim's GeometryPath::applyWrapObjects applies them: each in turn over the
    // segments of its range in the current path (other wraps' tangent points included, never
    // along an arc), taking the first segment the straight line cuts ("mandatory") or else the
    // one it lengthens least; with several wraps the pass repeats (each wrap taken out and
    // placed again on the path the others leave) until the length moves less than 0.5 mm, at
    // most 8 passes, the first two swapped after a first pass where the first missed and the
    // second had an end inside
    const int w0 = hasWraps ? m.wrapStart[i] : 0, nw = hasWraps ? m.wrapStart[i + 1] - w0 : 0;
    placed.assign(nw, Placed());
    const auto pathLength = [&] {
      double L = 0.0;
      for (size_t k = 0; k + 1 < nodes.size(); ++k) {
        const bool arc = nodes[k].wrap >= 0 && nodes[k + 1].wrap == nodes[k].wrap;
        L += arc ? placed[nodes[k].wrap].path.arc : (nodes[k + 1].p - nodes[k].p).norm();
      }
      return L;
    };
    int order[2] = {0, 1};
    double lastLength = INFINITY;
    for (int pass = 0; pass < (nw < 2 ? 1 : 8) && nw > 0; ++pass) {
      int outcome[2] = {0, 0};  // 1: an end inside, 2: wrapped (of the last segment tried)
      for (int slot = 0; slot < nw; ++slot) {
        const int wi = slot < 2 ? order[slot] : slot;
        const PathWrap& pw = m.wraps[w0 + wi];
        const WrapObject& obj = model.wrapObjects()[pw.object];
        nodes.erase(
            std::remove_if(nodes.begin(), nodes.end(), [&](const Node& n) { return n.wrap == wi; }),
            nodes.end());
        const Eigen::Matrix3d R_GW = ws.R_GB[obj.segment] * obj.frame.rotation;
        const Eigen::Vector3d p_GW =
            ws.R_GB[obj.segment] * obj.frame.position + ws.p_GB[obj.segment];
        const int last = pw.last < 0 ? m.pathStart[i + 1] - m.pathStart[i] - 1 : pw.last;
        int start = -1, end = -1;
        for (size_t k = 0; k < nodes.size(); ++k) {
          if (nodes[k].point < 0 || nodes[k].local < pw.first || nodes[k].local > last) continue;
          if (start < 0) start = static_cast<int>(k);
          end = static_cast<int>(k);
        }
        int bestAt = -1;
        double bestIncrease = INFINITY;
        WrapPath best;
        for (int k = start; k >= 0 && k < end; ++k) {
          if (nodes[k].wrap >= 0 && nodes[k + 1].wrap == nodes[k].wrap) continue;  // an arc
          const Eigen::Vector3d a = R_GW.transpose() * (nodes[k].p - p_GW);
          const Eigen::Vector3d b = R_GW.transpose() * (nodes[k + 1].p - p_GW);
          const WrapPath r = calcWrapPath(obj, a, b);
          if (slot < 2) outcome[slot] = r.wrapped ? 2 : r.inside ? 1 : 0;
          if (!r.wrapped) continue;
          const double increase = r.length - (b - a).norm();
          if (r.mandatory || increase < bestIncrease) {
            bestIncrease = increase;
            bestAt = k;
            best = r;
          }
          if (r.mandatory) break;
        }
        if (bestAt < 0) continue;
        Placed& pl = placed[wi];
        pl.path = best;
        pl.R_GW = R_GW;
        pl.segment = obj.segment;
        pl.a = nodes[bestAt].p;
        pl.b = nodes[bestAt + 1].p;
        Node t1, t2;
        t1.segment = t2.segment = obj.segment;
        t1.local = t2.local = nodes[bestAt].local;
        t1.wrap = t2.wrap = wi;
        t1.p = R_GW * best.t1 + p_GW;
        t2.p = R_GW * best.t2 + p_GW;
        nodes.insert(nodes.begin() + bestAt + 1, {t1, t2});
        hasTangents = true;
      }
      if (nw < 2) break;
      const double L = pathLength();
      if (std::abs(L - lastLength) < 0.0005) break;
      lastLength = L;
      if (pass == 0 && outcome[0] == 0 && outcome[1] == 1) {
        order[0] = 1;
        order[1] = 0;
        nodes.erase(
            std::remove_if(nodes.begin(), nodes.end(), [&](const Node& n) { return n.wrap == 0; }),
            nodes.end());
      }
    }
    // length: OpenSim's sum over the final path; forces per unit tension: a wrap whose
    // neighbours are still the ends it was computed between pulls them by its length's exact
    // gradient (its reaction on the wrap body at the same points); straight parts elsewhere
    // pull their nodes along themselves (a tangent point fixed on its wrap body, as OpenSim
    // takes it)
    double length = 0.0;
    reactions.clear();
    for (size_t k = 0; k + 1 < nodes.size(); ++k) {
      Node& n = nodes[k];
      if (n.wrap >= 0 && nodes[k + 1].wrap == n.wrap) {
        const Placed& pl = placed[n.wrap];
        length += pl.path.arc;
        if (k >= 1 && k + 2 < nodes.size() && (nodes[k - 1].p - pl.a).norm() == 0.0 &&
            (nodes[k + 2].p - pl.b).norm() == 0.0) {
          const Eigen::Vector3d g1 = pl.R_GW * pl.path.grad1, g2 = pl.R_GW * pl.path.grad2;
          nodes[k - 1].f -= g1;
          nodes[k + 2].f -= g2;
          Node r1, r2;
          r1.segment = r2.segment = pl.segment;
          r1.p = pl.a;
          r2.p = pl.b;
          r1.f = g1;
          r2.f = g2;
          reactions.push_back(r1);
          reactions.push_back(r2);
          n.gradientPiece = nodes[k + 1].gradientPiece = true;
        }
        continue;
      }
      const Eigen::Vector3d d = nodes[k + 1].p - n.p;
      const double len = d.norm();
      if (!(len > 1e-12)) {
        throw InputError("muscle '" + m.names[i] + "': path nodes " + std::to_string(k + 1) +
                         " and " + std::to_string(k + 2) + " coincide at this pose");
      }
      length += len;
    }
    for (size_t k = 0; k + 1 < nodes.size(); ++k) {
      if (nodes[k].wrap >= 0 && nodes[k + 1].wrap == nodes[k].wrap) continue;
      if (nodes[k].gradientPiece || nodes[k + 1].gradientPiece) continue;  // in the gradient
      const Eigen::Vector3d e = (nodes[k + 1].p - nodes[k].p).normalized();
      nodes[k].f += e;
      nodes[k + 1].f -= e;
    }
    for (const Node& r : reactions) nodes.push_back(r);
    for (const Node& n : nodes)
      if (n.point >= 0) ws.pointForces.col(n.point) = n.f;
    ws.muscleLength[i] = length;
    // moment arms: rigid motion of each node with its segment, plus a moving point's own motion.
    // Path points come from the Model's precomputed distal lists (an inactive conditional point
    // has zero force there); only wrap tangent points need the walk up the parent chain.
    for (int e = crossedStart[i]; e < crossedStart[i + 1]; ++e) {
      const int j = crossed[e];
      const Eigen::Vector3d& o = ws.p_GB[owner[j]];
      Eigen::Vector3d moment = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();
      for (int d = distalStart[e]; d < distalStart[e + 1]; ++d) {
        const int p = distal[d];
        const Eigen::Vector3d f = ws.pointForces.col(p);
        moment += (ws.pointPositions.col(p) - o).cross(f);
        force += f;
      }
      double own = 0.0;
      if (hasTangents || hasMoving) {
        for (const Node& n : nodes) {
          if (n.point < 0) {
            if (isDescendant(parent, n.segment, owner[j])) {
              moment += (n.p - o).cross(n.f);
              force += n.f;
            }
            continue;
          }
          const PathPoint& pp = m.points[n.point];
          for (int k = 0; k < 3; ++k) {
            if (pp.movingCoordinate[k] != j) continue;
            own += n.f.dot(ws.R_GB[pp.segment].col(k)) * movingPointDerivative(pp, k, ws.q);
          }
        }
      }
      ws.momentArmValues[e] =
          ws.hingeAngular.col(j).dot(moment) + ws.hingeLinear.col(j).dot(force) + own;
    }
    // along the couplings: r_i += f' r_d, r_d = 0 (model/coupling.h), so r = −dl/dq_i in total
    for (int e = crossedStart[i]; e < crossedStart[i + 1]; ++e) {
      const int ie = model.crossedIndependent()[e];
      if (ie < 0) continue;
      const CoordinateCoupling& c = model.couplings()[model.couplingOf(crossed[e])];
      ws.momentArmValues[ie] +=
          c.function->derivative(ws.q[c.independent], 1) * ws.momentArmValues[e];
      ws.momentArmValues[e] = 0.0;
    }
    double speed = 0.0;
    for (int e = crossedStart[i]; e < crossedStart[i + 1]; ++e)
      speed -= ws.momentArmValues[e] * ws.u[crossed[e]];
    ws.muscleSpeed[i] = speed;
  }
}

}  // namespace sinew
