// synthetic.cpp: sampling the truth and adding the sensors' noise.
#include "capture/synthetic.h"

#include "base/errors.h"
#include "base/parallel.h"
#include "base/text.h"
#include "capture/accelerometers.h"
#include "model/dynamics.h"
#include "model/kinematics.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>

namespace sinew {

MinimumJerkMotion::MinimumJerkMotion(std::vector<Waypoint> waypoints)
    : m_waypoints(std::move(waypoints)) {
  if (m_waypoints.empty()) throw InputError("a motion needs at least one waypoint");
  for (size_t k = 1; k < m_waypoints.size(); ++k) {
    if (!(m_waypoints[k].time > m_waypoints[k - 1].time)) {
      throw InputError("motion waypoints must have increasing times (waypoint " +
                       std::to_string(k) + ")");
    }
    if (m_waypoints[k].q.size() != m_waypoints[0].q.size()) {
      throw InputError("motion waypoint " + std::to_string(k) +
                       " has the wrong number of coordinates");
    }
  }
}

void MinimumJerkMotion::evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                                 Eigen::VectorXd& qdd) const {
  const auto n = m_waypoints.front().q.size();
  qd = Eigen::VectorXd::Zero(n);
  qdd = Eigen::VectorXd::Zero(n);
  if (t <= m_waypoints.front().time) {
    q = m_waypoints.front().q;
    return;
  }
  if (t >= m_waypoints.back().time) {
    q = m_waypoints.back().q;
    return;
  }
  size_t k = 1;
  while (m_waypoints[k].time < t) ++k;
  const Waypoint& a = m_waypoints[k - 1];
  const Waypoint& b = m_waypoints[k];
  const double T = b.time - a.time, s = (t - a.time) / T;
  // s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its derivatives
  const double p = ((6 * s - 15) * s + 10) * s * s * s;
  const double dp = ((30 * s - 60) * s + 30) * s * s / T;
  const double ddp = ((120 * s - 180) * s + 60) * s / (T * T);
  const Eigen::VectorXd d = b.q - a.q;
  q = a.q + p * d;
  qd = dp * d;
  qdd = ddp * d;
}

void CaptureOptions::validate() const {
  if (!(endTime > startTime) || !std::isfinite(endTime - startTime))
    throw InputError("synthetic capture: the end time must exceed the start time");
  if (!(markerRate > 0.0) || !(accelRate > 0.0))
    throw InputError("synthetic capture: the marker and accelerometer rates must be positive");
  // the signals are held in memory, one row per sample: 1e7 samples (2.8 h at 1 kHz) is far
  // beyond any experiment and still a few hundred MB; more is a typo, not a capture
  const double kMaxSamples = 1e7;
  const double samples = (endTime - startTime) * std::max(accelRate, markerRate);
  if (!(samples <= kMaxSamples)) {
    std::ostringstream os;
    os << "synthetic capture: " << std::max(accelRate, markerRate) << " Hz over "
       << endTime - startTime << " s is " << samples << " samples, more than the " << kMaxSamples
       << " sinew holds";
    throw InputError(os.str());
  }
  const double ratio = accelRate / markerRate;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0) {
    throw InputError("synthetic capture: the accelerometer rate (" + text::formatDouble(accelRate) +
                     " Hz) must be a whole multiple of the marker rate (" +
                     text::formatDouble(markerRate) + " Hz)");
  }
  if (markerNoise < 0.0 || accelNoiseScale < 0.0 || accelBiasStd < 0.0) {
    throw InputError("synthetic capture: noise levels must be >= 0");
  }
  if (threads < 1) throw InputError("synthetic capture: threads must be >= 1");
}

Capture synthesizeCapture(const Model& model, const MinimumJerkMotion& motion,
                          const CaptureOptions& options, const SampleLoads& loads) {
  options.validate();
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int nq = model.nq();
  const int na =
      static_cast<int>(std::llround((options.endTime - options.startTime) * options.accelRate)) + 1;
  const int stride = static_cast<int>(std::llround(options.accelRate / options.markerRate));
  const int nm = (na - 1) / stride + 1;

  Capture cap;
  cap.truth.name = "truth";
  for (const char* suffix : {"", "_speed", "_accel", "_torque"})
    for (const Coordinate& c : model.coordinates()) cap.truth.labels.push_back(c.name + suffix);
  cap.truth.time.resize(na);
  cap.truth.data.resize(na, 4 * nq);

  const std::vector<std::string> channels = accelerometerChannelNames(model);
  cap.accelerometers.name = "accelerometers";
  cap.accelerometers.labels = channels;
  cap.accelerometers.time.resize(na);
  cap.accelerometers.data.resize(na, static_cast<Eigen::Index>(channels.size()));
  Eigen::VectorXd noise(channels.size()), bias(channels.size());
  int ch = 0;
  for (const Accelerometer& s : model.accelerometers()) {
    for (size_t k = 0; k < s.axes.size(); ++k, ++ch) {
      noise[ch] = s.noise * options.accelNoiseScale;
      bias[ch] = options.accelBiasStd * normal(rng);
    }
  }

  const int nk = static_cast<int>(model.markers().size());
  for (const Marker& m : model.markers()) cap.markers.names.push_back(m.name);
  cap.markers.rate = options.markerRate;
  cap.markers.time.resize(nm);
  cap.markers.positions.resize(nm, 3 * nk);

  // the noise-free signals, sample by sample on the workers: each sample's realisation is
  // independent of the others (its own Workspace), so the thread count changes nothing
  if (loads) cap.loads.resize(na);
  ParallelForOptions po;
  po.threads = options.threads;
  parallelFor(
      na, po, [&] { return std::make_unique<Workspace>(model); },
      [&](std::unique_ptr<Workspace>& ws, int i) {
        const double t = options.startTime + i / options.accelRate;
        Eigen::VectorXd q, qd, qdd;
        motion.evaluate(t, q, qd, qdd);
        calcKinematics(model, *ws, q, qd);
        // with loads, inverse dynamics is linear in them: τ = τ₀ − Σ J_Pᵀ F, one O(n) pass at
        // the state realised here instead of a second realisation and inverse dynamics by the
        // caller
        Eigen::VectorXd tau = calcInverseDynamics(model, *ws, qdd);
        if (loads) {
          cap.loads[i] = loads(i, *ws, qdd, tau);
          if (!cap.loads[i].empty()) tau -= calcLoadGeneralizedForces(model, *ws, cap.loads[i]);
        }
        cap.truth.time[i] = t;
        cap.truth.data.row(i) << q.transpose(), qd.transpose(), qdd.transpose(), tau.transpose();
        cap.accelerometers.time[i] = t;
        cap.accelerometers.data.row(i) = calcAccelerometerReadings(model, *ws, qdd).transpose();
        if (i % stride == 0) {
          const int m = i / stride;
          cap.markers.time[m] = t;
          const Eigen::Matrix3Xd p = calcMarkerPositions(model, *ws);
          for (int k = 0; k < nk; ++k)
            for (int a = 0; a < 3; ++a) cap.markers.positions(m, 3 * k + a) = p(a, k);
        }
      });
  // the noise, drawn in the order of a one-pass recording: each sample's channels, then its
  // markers when it is a marker sample
  for (int i = 0; i < na; ++i) {
    for (Eigen::Index c = 0; c < cap.accelerometers.data.cols(); ++c) {
      double& f = cap.accelerometers.data(i, c);
      f = f + bias[c] + noise[c] * normal(rng);
    }
    if (i % stride == 0) {
      const int m = i / stride;
      for (int k = 0; k < nk; ++k)
        for (int a = 0; a < 3; ++a) {
          double& p = cap.markers.positions(m, 3 * k + a);
          p = p + options.markerNoise * normal(rng);
        }
    }
  }
  return cap;
}

}  // namespace sinew
