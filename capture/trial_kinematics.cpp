// trial_kinematics.cpp: source angles, filter, spline derivatives, frame selection, fusion, loads.
#include "capture/trial_kinematics.h"

#include "base/errors.h"
#include "base/parallel.h"
#include "base/text.h"
#include "capture/signal/butterworth.h"
#include "capture/signal/differentiate.h"
#include "model/coupling.h"
#include "model/kinematics.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

namespace sinew {
namespace {

std::string seconds(double t) {
  std::ostringstream s;
  s.precision(10);
  s << t << " s";
  return s.str();
}

/** Row of `data` at time t by linear interpolation; InputError naming `what` outside the samples.
 */
Eigen::VectorXd interpolateRow(const Eigen::VectorXd& time, const Eigen::MatrixXd& data, double t,
                               const std::string& what) {
  const Eigen::Index n = time.size();
  const double tol = 1e-9;
  if (n == 0 || t < time[0] - tol || t > time[n - 1] + tol)
    throw InputError(what + ": no samples around frame t = " + seconds(t) + " (samples span " +
                     seconds(n ? time[0] : 0.0) + " to " + seconds(n ? time[n - 1] : 0.0) + ")");
  if (n == 1 || t <= time[0]) return data.row(0).transpose();
  if (t >= time[n - 1]) return data.row(n - 1).transpose();
  const Eigen::Index k = std::upper_bound(time.data(), time.data() + n, t) - time.data();
  const double s = (t - time[k - 1]) / (time[k] - time[k - 1]);
  return ((1.0 - s) * data.row(k - 1) + s * data.row(k)).transpose();
}

// calcAnglesFromMarkers: a frame's marker RMS above kIkMisfitRms is an error, above kIkWarnRms a
// warning
constexpr double kIkMisfitRms = 0.1, kIkWarnRms = 0.02;  // m

}  // namespace

Eigen::MatrixXd calcAnglesFromMarkers(const Model& model, const MarkerSeries& markers,
                                      const std::string& source, const IkOptions& ik,
                                      double& worstRms, std::vector<std::string>& warnings) {
  const int nk = static_cast<int>(model.markers().size());
  std::vector<int> column(nk);
  for (int k = 0; k < nk; ++k) column[k] = markers.findMarker(model.markers()[k].name);
  Workspace ws(model);
  Eigen::VectorXd q = model.defaultQ();
  Eigen::MatrixXd out(markers.numFrames(), model.nq());
  std::string worstFrame;  // the worst frame above kIkWarnRms
  for (int i = 0; i < markers.numFrames(); ++i) {
    Eigen::Matrix3Xd targets = Eigen::Matrix3Xd::Constant(3, nk, std::nan(""));
    for (int k = 0; k < nk; ++k)
      if (column[k] >= 0)
        targets.col(k) = markers.positions.block<1, 3>(i, 3 * column[k]).transpose();
    if (!(targets.array() == targets.array()).colwise().all().any())
      throw InputError(source + ": frame " + std::to_string(i + 1) +
                       " (t = " + seconds(markers.time[i]) +
                       "): none of the model's markers has a sample, so the pose is unknown");
    const IkResult r = solveInverseKinematics(model, ws, targets, q, ik);
    const std::string where = "inverse kinematics, frame t = " + seconds(markers.time[i]) +
                              ": marker '" + model.markers()[r.worstMarker].name + "' is " +
                              std::to_string(r.worstMarkerError) + " m from the model's (RMS " +
                              std::to_string(r.rmsError) + " m)";
    if (r.rmsError > kIkMisfitRms)
      throw InputError(source + ": " + where +
                       ": the markers do not fit this model (units, lab frame or marker set?)");
    if (r.rmsError > kIkWarnRms && r.rmsError > worstRms) worstFrame = where;
    q = r.q;
    worstRms = std::max(worstRms, r.rmsError);
    out.row(i) = q.transpose();
  }
  if (!worstFrame.empty()) warnings.push_back(source + ": " + worstFrame);
  return out;
}

void TrialKinematicsOptions::validate() const {
  if (!(lowpassHz >= 0.0) || !std::isfinite(lowpassHz))
    throw InputError("trial kinematics: --lowpass must be >= 0 Hz, got " +
                     text::formatDouble(lowpassHz));
  if (filterOrder < 1) throw InputError("trial kinematics: filter order must be >= 1");
  if (threads < 1) throw InputError("trial kinematics: threads must be >= 1");
  if (startTime > endTime)
    throw InputError("trial kinematics: time range start " + seconds(startTime) +
                     " is after its end " + seconds(endTime));
  fusion.validate();
}

TimeWindow TrialKinematicsOptions::readWindow() const {
  // a zero-lag Butterworth's transient falls by e^(-2π fc t ζ) (ζ ≈ 0.5 for order 3): after 10
  // periods below 1e-13; a not-a-knot spline's end effect falls by about 0.27 per knot
  const double margin = std::max(1.0, lowpassHz > 0.0 ? 10.0 / lowpassHz : 0.0);
  TimeWindow w;
  w.rangeMargin = margin;
  if (!std::isnan(startTime)) w.start = startTime - margin;
  if (!std::isnan(endTime)) w.end = endTime + margin;
  return w;
}

TrialKinematics calcTrialKinematics(const Model& model, const Trial& trial,
                                    const TrialKinematicsOptions& options) {
  options.validate();
  const int nq = model.nq();
  TrialKinematics out;

  // source angles at their own sample times
  Eigen::VectorXd time;
  Eigen::MatrixXd q;
  std::string what;
  if (trial.hasCoordinates()) {
    time = trial.coordinates.time;
    q = trial.coordinates.data;
    out.qSource = "coordinates";
    what = trial.source + " coordinates";
  } else if (trial.hasMarkers()) {
    time = trial.markers.time;
    q = calcAnglesFromMarkers(model, trial.markers, trial.source, options.ik, out.worstIkRmsError,
                              out.warnings);
    out.qSource = "markers (inverse kinematics)";
    what = trial.source + " markers";
  } else {
    throw InputError(trial.source + ": the trial has neither coordinates nor markers");
  }
  const Eigen::Index ns = time.size();
  if (ns < 4) throw InputError(what + ": " + std::to_string(ns) + " samples, at least 4 needed");
  for (int j = 0; j < nq; ++j) {
    const Coordinate& c = model.coordinates()[j];
    if (c.locked) q.col(j).setConstant(c.defaultValue);
  }

  // zero-lag low-pass, padded by one cut-off period so the edges keep no start-up transient
  if (options.lowpassHz > 0.0) {
    const Eigen::VectorXd dt = time.tail(ns - 1) - time.head(ns - 1);
    const double mean = (time[ns - 1] - time[0]) / static_cast<double>(ns - 1);
    if ((dt.array() - mean).abs().maxCoeff() > 0.01 * mean)
      throw InputError(what + ": samples are not evenly spaced (steps " + seconds(dt.minCoeff()) +
                       " to " + seconds(dt.maxCoeff()) +
                       "), so they cannot be low-pass filtered; " + "use --lowpass 0 or resample");
    const double fs = 1.0 / mean;
    if (!(options.lowpassHz < 0.5 * fs))
      throw InputError(what + ": --lowpass " + text::formatDouble(options.lowpassHz) +
                       " Hz is not below half the sampling rate (" + text::formatDouble(fs) +
                       " Hz)");
    const int pad = static_cast<int>(std::min<Eigen::Index>(
        ns - 1,
        std::max<Eigen::Index>(3 * (options.filterOrder + 1),
                               static_cast<Eigen::Index>(std::ceil(fs / options.lowpassHz)))));
    for (int j = 0; j < nq; ++j) {
      if (model.coordinates()[j].locked) continue;
      q.col(j) = lowpassZeroLag(q.col(j), fs, options.lowpassHz, options.filterOrder,
                                ZeroLagCutoff::perPass, pad);
    }
  }
  const Eigen::MatrixXd qd = calcDerivativeColumns(time, q, DerivativeMethod::spline);
  const Eigen::MatrixXd qdd = calcSecondDerivativeColumns(time, q, DerivativeMethod::spline);

  // frames inside the time range
  const double t0 = std::isnan(options.startTime) ? trial.startTime : options.startTime;
  const double t1 = std::isnan(options.endTime) ? trial.endTime : options.endTime;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index i = 0; i < ns; ++i)
    if (time[i] >= t0 - 1e-9 && time[i] <= t1 + 1e-9) rows.push_back(i);
  if (rows.empty())
    throw InputError(what + ": no sample inside the time range [" + seconds(t0) + ", " +
                     seconds(t1) + "] (samples span " + seconds(time[0]) + " to " +
                     seconds(time[ns - 1]) + ")");
  const int nf = static_cast<int>(rows.size());
  out.time.resize(nf);
  out.q.resize(nf, nq);
  out.u.resize(nf, nq);
  out.udot.resize(nf, nq);
  for (int f = 0; f < nf; ++f) {
    out.time[f] = time[rows[f]];
    out.q.row(f) = q.row(rows[f]);
    out.u.row(f) = qd.row(rows[f]);
    out.udot.row(f) = qdd.row(rows[f]);
  }
  for (int j = 0; j < nq; ++j) {
    if (!model.coordinates()[j].locked) continue;
    out.u.col(j).setZero();
    out.udot.col(j).setZero();
  }

  // q̈ from the accelerometers, fused with the spline's estimate
  out.udotSource = "spline";
  if (options.useAccelerometers && trial.hasAccelerometers()) {
    out.udotSource = "accelerometers";
    const std::string accWhat = trial.source + " accelerometers";
    std::vector<double> condition(nf, 0.0);
    // only q̈ and the condition number are kept: no variance, no rank
    FusionOptions fusion = options.fusion;
    fusion.diagnostics = false;
    ParallelForOptions po;
    po.threads = options.threads;  // interpolateRow's message names the frame's time
    parallelFor(
        nf, po, [&] { return std::make_unique<Workspace>(model); },
        [&](std::unique_ptr<Workspace>& ws, int f) {
          const Eigen::VectorXd readings = interpolateRow(
              trial.accelerometers.time, trial.accelerometers.data, out.time[f], accWhat);
          calcKinematics(model, *ws, out.q.row(f).transpose(), out.u.row(f).transpose());
          const FusionResult r =
              estimateAccelerations(model, *ws, readings, out.udot.row(f).transpose(), fusion);
          out.udot.row(f) = r.udot.transpose();
          condition[f] = r.conditionNumber;
        });
    for (int j = 0; j < nq; ++j)
      if (model.coordinates()[j].locked) out.udot.col(j).setZero();
    out.worstFusionCondition = *std::max_element(condition.begin(), condition.end());
  }

  // dependent coordinates follow their couplings (accelerations last: they need u)
  if (!model.couplings().empty()) {
    Eigen::VectorXd worst = Eigen::VectorXd::Zero(nq);
    for (int f = 0; f < nf; ++f) {
      Eigen::VectorXd qf = out.q.row(f).transpose(), uf = out.u.row(f).transpose();
      Eigen::VectorXd udotf = out.udot.row(f).transpose();
      const Eigen::VectorXd given = qf;
      applyCouplings(model, qf, uf);
      applyCouplingAccelerations(model, qf, uf, udotf);
      worst = worst.cwiseMax((qf - given).cwiseAbs());
      out.q.row(f) = qf.transpose();
      out.u.row(f) = uf.transpose();
      out.udot.row(f) = udotf.transpose();
    }
    for (const CoordinateCoupling& c : model.couplings()) {
      const int d = c.dependent;
      if (worst[d] > 1e-3)
        out.warnings.push_back(what + ": '" + model.coordinates()[d].name + "' differs from its " +
                               "coupling '" + c.name + "' by up to " + std::to_string(worst[d]) +
                               (model.coordinates()[d].rotational ? " rad" : " m") +
                               "; the coupling's values are used");
    }
  }

  // external loads at the frame times
  out.loads.assign(nf, {});
  for (const TrialLoad& l : trial.externalLoads) {
    const std::string loadWhat = trial.source + " external load '" + l.name + "'";
    for (int f = 0; f < nf; ++f) {
      const Eigen::VectorXd v = interpolateRow(l.time, l.data, out.time[f], loadWhat);
      ExternalLoad e;
      e.segment = l.segment;
      e.force = v.segment<3>(0);
      e.point = v.segment<3>(3);
      e.torque = v.segment<3>(6);
      e.forceFrame = l.forceFrame;
      e.pointFrame = l.pointFrame;
      out.loads[f].push_back(e);
    }
  }
  return out;
}

}  // namespace sinew
