// reconstruction.cpp: the force law, the range watch and the error statistics.
#include "problems/reconstruction.h"
#include "base/units.h"

#include "base/errors.h"
#include "model/kinematics.h"
#include "model/moment_arms.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace sinew {
namespace {

/** Index of the sample interval holding t and the weight of its right end. */
std::pair<Eigen::Index, double> locate(const Eigen::VectorXd& time, double t) {
  const Eigen::Index n = time.size();
  if (n == 1 || t <= time[0]) return {0, 0.0};
  if (t >= time[n - 1]) return {n - 2, 1.0};
  const Eigen::Index k = std::upper_bound(time.data(), time.data() + n, t) - time.data();
  return {k - 1, (t - time[k - 1]) / (time[k] - time[k - 1])};
}

bool sameLoads(const std::vector<ExternalLoad>& a, const std::vector<ExternalLoad>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].segment != b[i].segment || a[i].forceFrame != b[i].forceFrame ||
        a[i].pointFrame != b[i].pointFrame)
      return false;
  return true;
}

/** F = a∘active + passive (nm) at the Workspace's muscle lengths and speeds. */
Eigen::VectorXd muscleTensions(const Model& model, const Workspace& ws, MuscleModel muscleModel,
                               const Eigen::VectorXd& a, Eigen::VectorXd& active,
                               Eigen::VectorXd& passive) {
  calcMuscleForceCoefficients(model, ws, muscleModel, active, passive);
  return a.cwiseProduct(active) + passive;
}

}  // namespace

SampledLoads::SampledLoads(Eigen::VectorXd time, std::vector<std::vector<ExternalLoad>> loads)
    : m_time(std::move(time)), m_loads(std::move(loads)), m_run(m_loads.size()) {
  if (static_cast<size_t>(m_time.size()) != m_loads.size() || m_loads.empty()) {
    throw InputError("reconstruction: " + std::to_string(m_loads.size()) +
                     " frames of external loads for " + std::to_string(m_time.size()) + " times");
  }
  for (size_t first = 0; first < m_loads.size();) {
    size_t end = first + 1;
    while (end < m_loads.size() && sameLoads(m_loads[first], m_loads[end])) ++end;
    const Eigen::Index frames = static_cast<Eigen::Index>(end - first);
    Eigen::MatrixXd values(frames, 9 * static_cast<Eigen::Index>(m_loads[first].size()));
    for (size_t k = first; k < end; ++k) {
      m_run[k] = m_tables.size();
      for (size_t i = 0; i < m_loads[k].size(); ++i) {
        const ExternalLoad& l = m_loads[k][i];
        values.row(static_cast<Eigen::Index>(k - first)).segment<9>(9 * i) << l.force.transpose(),
            l.point.transpose(), l.torque.transpose();
      }
    }
    m_tables.emplace_back(m_time.segment(first, frames), values, SplineTable::Continuity::C4);
    first = end;
  }
}

std::vector<ExternalLoad> SampledLoads::operator()(double t) const {
  const auto [k, w] = locate(m_time, t);
  const size_t a = static_cast<size_t>(k), b = std::min(a + 1, m_loads.size() - 1);
  const size_t frame = m_run[a] == m_run[b] || w < 0.5 ? a : b;
  std::vector<ExternalLoad> out = m_loads[frame];
  const Eigen::VectorXd v = m_tables[m_run[frame]](t);  // constant past the run's frames
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].force = v.segment<3>(9 * i);
    out[i].point = v.segment<3>(9 * i + 3);
    out[i].torque = v.segment<3>(9 * i + 6);
  }
  return out;
}

void addMuscleForceTerms(const Model& model, Workspace& ws, MuscleModel muscleModel,
                         const Eigen::VectorXd& a, Eigen::MatrixXd& K, Eigen::MatrixXd& D) {
  const int nm = model.nm();
  SINEW_ASSERT(a.size() == nm && ws.muscleLength.size() == nm);
  Eigen::VectorXd active, passive;
  // (nm) ∂F/∂l and ∂F/∂l̇ by central differences, steps cbrt(eps)·max(1, |x|)
  auto slope = [&](Eigen::VectorXd& x) {
    const Eigen::VectorXd x0 = x;
    const Eigen::VectorXd h = 6e-6 * x0.cwiseAbs().cwiseMax(1.0);
    x = x0 + h;
    const Eigen::VectorXd up = muscleTensions(model, ws, muscleModel, a, active, passive);
    x = x0 - h;
    const Eigen::VectorXd down = muscleTensions(model, ws, muscleModel, a, active, passive);
    x = x0;
    return Eigen::VectorXd((up - down).cwiseQuotient(2.0 * h));
  };
  const Eigen::VectorXd dFdl = slope(ws.muscleLength), dFdv = slope(ws.muscleSpeed);
  const auto& start = model.crossedStart();
  const auto& crossed = model.crossed();
  const Eigen::VectorXd& r = ws.momentArmValues;
  for (int i = 0; i < nm; ++i)
    for (int x = start[i]; x < start[i + 1]; ++x)
      for (int y = start[i]; y < start[i + 1]; ++y) {
        K(crossed[x], crossed[y]) += dFdl[i] * r[x] * r[y];
        D(crossed[x], crossed[y]) += dFdv[i] * r[x] * r[y];
      }
}

void ReconstructionOptions::validate() const {
  if (!(kp >= 0.0) || !(kd >= 0.0)) throw InputError("reconstruction: feedback gains must be >= 0");
  contactParameters.validate();
  if (!(exceedDeg > 0.0)) throw InputError("reconstruction: the error threshold must be positive");
  integrator.validate();
}

ReconstructionInput makeReconstructionInput(const Model& model, const TrialKinematics& kinematics,
                                            const StaticOptimizationTrialResult& solution) {
  const Eigen::Index nt = kinematics.time.size();
  if (static_cast<Eigen::Index>(solution.frames.size()) != nt)
    throw InputError("reconstruction: " + std::to_string(solution.frames.size()) +
                     " solved frames for " + std::to_string(nt) + " frames of kinematics");
  ReconstructionInput in;
  in.time = kinematics.time;
  in.qRef = kinematics.q;
  in.uRef = kinematics.u;
  in.loads = kinematics.loads;
  in.forces.resize(nt, model.nm());
  in.activations.resize(nt, model.nm());
  in.reserves = Eigen::MatrixXd::Zero(nt, model.nq());
  for (Eigen::Index k = 0; k < nt; ++k) {
    const StaticOptimizationFrameResult& f = solution.frames[k];
    if (std::abs(f.time - in.time[k]) > 1e-9 || f.forces.size() != model.nm() ||
        f.activations.size() != model.nm() ||
        f.reserves.size() != static_cast<Eigen::Index>(solution.reserveCoordinates.size()) ||
        !f.forces.allFinite() || !f.activations.allFinite() || !f.reserves.allFinite())
      throw InputError("reconstruction: the solution has no usable frame at t = " +
                       std::to_string(in.time[k]) + " s");
    in.forces.row(k) = f.forces.transpose();
    in.activations.row(k) = f.activations.transpose();
    for (size_t r = 0; r < solution.reserveCoordinates.size(); ++r)
      in.reserves(k, solution.reserveCoordinates[r]) += f.reserves[static_cast<Eigen::Index>(r)];
  }
  return in;
}

ReconstructionResult reconstruct(const Model& model, const ReconstructionInput& in,
                                 const ReconstructionOptions& options) {
  options.validate();
  const Eigen::Index nt = in.time.size();
  const int nq = model.nq(), nm = model.nm();
  auto requireRows = [&](const Eigen::MatrixXd& m, Eigen::Index cols, const char* what,
                         bool optional) {
    if (optional && m.size() == 0) return;
    if (m.rows() != nt || m.cols() != cols) {
      throw InputError(std::string("reconstruction: ") + what + " is " + std::to_string(m.rows()) +
                       " x " + std::to_string(m.cols()) + ", expected " + std::to_string(nt) +
                       " x " + std::to_string(cols));
    }
  };
  if (nt < 2) throw InputError("reconstruction: needs at least two frames");
  requireRows(in.qRef, nq, "the captured q", false);
  requireRows(in.uRef, nq, "the captured u", false);
  requireRows(in.forces, nm, "the muscle forces", options.recomputeForces);
  requireRows(in.activations, nm, "the activations", !options.recomputeForces);
  requireRows(in.reserves, nq, "the reserves", true);
  if (!in.loads.empty() && static_cast<Eigen::Index>(in.loads.size()) != nt) {
    throw InputError("reconstruction: external loads need one entry per frame");
  }

  Eigen::VectorXd feedbackIntegral = Eigen::VectorXd::Zero(nq),
                  totalIntegral = Eigen::VectorXd::Zero(nq);
  double lastT = in.time[0];
  // C⁴ inputs: with C² ones BDF's error test met their third derivatives' jumps at every sample
  constexpr SplineTable::Continuity kC4 = SplineTable::Continuity::C4;
  const SplineTable muscleInput(in.time, options.recomputeForces ? in.activations : in.forces, kC4);
  const SplineTable reserves =
      in.reserves.size() ? SplineTable(in.time, in.reserves, kC4) : SplineTable();
  const SplineTable qRef(in.time, in.qRef, kC4), uRef(in.time, in.uRef, kC4);
  Eigen::VectorXd active, passive;
  // Not the frame pipeline (problems/frame_pipeline.h, base/parallel.h): --forces recomputed
  // evaluates muscles at the integrator's own times on the reconstructed state, which exists only
  // once the step before it is taken; the replay is sequential by nature, and the integrator has
  // already realised the pose in ws when it calls this law.
  ForceLaw law = [&](double t, Workspace& ws) -> Eigen::VectorXd {
    if (options.stop && options.stop->load()) throw ReplayStop("interrupted", t, "");
    for (int j = 0; j < nq; ++j) {
      const Coordinate& c = model.coordinates()[j];
      if (!std::isfinite(ws.q[j]) || !std::isfinite(ws.u[j])) {
        throw ReplayStop("the state is not finite", t, c.name);
      }
      if (options.stopOutsideRange &&
          (ws.q[j] < c.rangeMin - 1e-9 || ws.q[j] > c.rangeMax + 1e-9)) {
        throw ReplayStop("coordinate left its range", t, c.name);
      }
    }
    // muscle tensions mapped through the moment arms at the reconstructed pose
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(nq);
    if (nm > 0) {
      calcMuscleKinematics(model, ws);
      const Eigen::VectorXd F =
          options.recomputeForces
              ? muscleTensions(model, ws, options.muscleModel, muscleInput(t), active, passive)
              : muscleInput(t);
      const auto& start = model.crossedStart();
      const auto& crossed = model.crossed();
      for (int i = 0; i < nm; ++i)
        for (int e = start[i]; e < start[i + 1]; ++e)
          tau[crossed[e]] += ws.momentArmValues[e] * F[i];
    }
    if (!reserves.empty()) tau += reserves(t);
    Eigen::VectorXd fb = Eigen::VectorXd::Zero(nq);
    if (options.kp > 0.0 || options.kd > 0.0) {
      // computed-torque tracking: the same bandwidth on a fingertip as on the trunk
      fb = calcMassMatrixTimes(model, ws,
                               options.kp * (qRef(t) - ws.q) + options.kd * (uRef(t) - ws.u));
    }
    tau += fb;
    // shares integrate over accepted time only (rhs calls can step back; this is a close estimate)
    if (t > lastT) {
      feedbackIntegral += (t - lastT) * fb.cwiseAbs();
      totalIntegral += (t - lastT) * tau.cwiseAbs();
      lastT = t;
    }
    return tau;
  };
  ReconstructionResult out;
  LoadLaw loads;
  LoadTerms contactTerms;
  if (options.contact) {
    if (in.loads.empty())
      throw InputError(
          "reconstruction: foot-ground contact needs the trial's ground reactions at "
          "the first frame to set the floor, and the trial has no external loads");
    Workspace ws0(model);
    calcKinematics(model, ws0, in.qRef.row(0).transpose(), in.uRef.row(0).transpose());
    out.contactFit = fitGroundContact(model, ws0, in.loads[0], options.contactParameters);
    const GroundContact& contact = out.contactFit.contact;
    loads = [&model, &contact](double, Workspace& ws) {
      return calcGroundContactLoads(model, ws, contact);
    };
    contactTerms = [&model, &contact](double, Workspace& ws, Eigen::MatrixXd& K,
                                      Eigen::MatrixXd& D) {
      addGroundContactTerms(model, ws, contact, K, D);
    };
  } else if (!in.loads.empty()) {
    loads = [table = SampledLoads(in.time, in.loads)](double t, Workspace&) { return table(t); };
  }

  // BDF's Newton matrix gets what is stiff in the force law besides the feedback (which
  // ModelDynamics adds): the contact, and the recomputed muscles' springs and dampers
  LoadTerms newtonTerms;
  if (contactTerms || (options.recomputeForces && nm > 0)) {
    newtonTerms = [&](double t, Workspace& ws, Eigen::MatrixXd& K, Eigen::MatrixXd& D) {
      if (contactTerms) contactTerms(t, ws, K, D);
      if (options.recomputeForces && nm > 0) {
        calcMuscleKinematics(model, ws);
        addMuscleForceTerms(model, ws, options.muscleModel, muscleInput(t), K, D);
      }
    };
  }
  out.replay =
      replay(model, law, in.qRef.row(0).transpose(), in.uRef.row(0).transpose(), in.time,
             options.integrator, loads, TrackingGains{options.kp, options.kd}, newtonTerms);
  if (!out.replay.ok) {
    out.stopReason = out.replay.message;
    out.stopTime = out.replay.stopTime;
    out.stopCoordinate = out.replay.stopCoordinate;
  }
  const Eigen::Index reached = out.replay.q.rows();
  out.rmsError = Eigen::VectorXd::Zero(nq);
  out.maxError = Eigen::VectorXd::Zero(nq);
  double rotSq = 0.0;
  int rotCount = 0;
  for (Eigen::Index k = 0; k < reached; ++k) {
    for (int j = 0; j < nq; ++j) {
      const double e = out.replay.q(k, j) - in.qRef(k, j);
      out.rmsError[j] += e * e;
      out.maxError[j] = std::max(out.maxError[j], std::abs(e));
      if (model.coordinates()[j].rotational) {
        rotSq += e * e;
        ++rotCount;
        if (out.timeToExceed < 0 && std::abs(e) > options.exceedDeg * kDeg)
          out.timeToExceed = in.time[k];
      }
    }
  }
  if (reached > 0) out.rmsError = (out.rmsError / static_cast<double>(reached)).cwiseSqrt();
  out.overallRmsErrorDeg = rotCount ? std::sqrt(rotSq / rotCount) / kDeg : 0.0;
  out.feedbackShare = Eigen::VectorXd::Zero(nq);
  for (int j = 0; j < nq; ++j)
    if (totalIntegral[j] > 0) out.feedbackShare[j] = feedbackIntegral[j] / totalIntegral[j];
  return out;
}

}  // namespace sinew
