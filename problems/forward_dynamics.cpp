// forward_dynamics.cpp: right-hand side through Simbody's O(n) articulated-body forward dynamics.
#include "problems/forward_dynamics.h"

#include "base/errors.h"
#include "model/coordinate_force.h"
#include "model/coupling.h"
#include "model/kinematics.h"

#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>

namespace sinew {

ModelDynamics::ModelDynamics(const Model& model, ForceLaw forces, LoadLaw loads,
                             TrackingGains gains, LoadTerms loadTerms)
    : m_model(model),
      m_ws(model),
      m_forces(std::move(forces)),
      m_loads(std::move(loads)),
      m_gains(gains),
      m_loadTerms(std::move(loadTerms)) {}

bool ModelDynamics::rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                        Eigen::Ref<Eigen::VectorXd> ydot) {
  const int n = m_model.nq();
  if (!recordNonFinite(t, y)) return false;  // CVODES retries with a smaller step
  calcKinematics(m_model, m_ws, y.head(n), y.tail(n));
  const Eigen::VectorXd tau = m_forces(t, m_ws);
  if (!recordNonFinite(t, tau)) return false;
  ydot.head(n) = m_ws.u;  // = y.tail(n) but for dependent coordinates, which follow the couplings
  ydot.tail(n) = m_loads ? calcForwardDynamics(m_model, m_ws, tau, m_loads(t, m_ws))
                         : calcForwardDynamics(m_model, m_ws, tau);
  return recordNonFinite(t, ydot);
}

bool ModelDynamics::recordNonFinite(double t, const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (v.allFinite()) return true;
  if (m_nonFinite < 0) {
    Eigen::Index i = 0;
    while (std::isfinite(v[i])) ++i;
    m_nonFinite = static_cast<int>(i % m_model.nq());
    m_nonFiniteTime = t;
  }
  return false;
}

namespace {

/** The natural quintic spline's first and second derivatives at the knots (each ns x columns) of
 * every column of values. Each interval i (width h) is the quintic Hermite interpolant of the
 * values and first and second derivatives d, e at its ends; d and e follow from S''' and S''''
 * continuous at the interior knots and zero at both ends. On interval i, with Δ = y_i+1 − y_i,
 *   h³ S'''(t_i)    = 3 (h² (−3 e_i + e_i+1) − 4 h (3 d_i + 2 d_i+1) + 20 Δ)
 *   h³ S'''(t_i+1)  = 3 (h² (−e_i + 3 e_i+1) − 4 h (2 d_i + 3 d_i+1) + 20 Δ)
 *   h⁴ S''''(t_i)   = 12 (h² (3 e_i − 2 e_i+1) + 2 h (8 d_i + 7 d_i+1) − 30 Δ)
 *   h⁴ S''''(t_i+1) = 12 (h² (−2 e_i + 3 e_i+1) − 2 h (7 d_i + 8 d_i+1) + 30 Δ).
 * The unknowns, interleaved (d_0, e_0, d_1, ...) so the system is banded and scaled by the mean
 * interval (h̄ d, h̄² e), and the rows, scaled by h̄³ and h̄⁴, are O(1); one pivoting sparse LU
 * serves all columns. */
void solveQuinticKnots(const Eigen::VectorXd& time, const Eigen::MatrixXd& values,
                       Eigen::MatrixXd& first, Eigen::MatrixXd& second) {
  const Eigen::Index n = time.size(), cols = values.cols();
  const double hbar = (time[n - 1] - time[0]) / static_cast<double>(n - 1);
  std::vector<Eigen::Triplet<double>> a;
  a.reserve(static_cast<size_t>(16 * n));
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(2 * n, cols);
  // adds sign · h̄^k S^(k) at the left or right end of interval i to equation `row`
  auto add = [&](Eigen::Index row, Eigen::Index i, int k, bool right, double sign) {
    const double h = time[i + 1] - time[i], r = hbar / h;
    // coefficients of h̄ d_i, h̄² e_i, h̄ d_i+1, h̄² e_i+1 and Δ
    double cd0, ce0, cd1, ce1, cy;
    if (k == 3) {
      cd0 = right ? -24.0 : -36.0;
      cd1 = right ? -36.0 : -24.0;
      ce0 = right ? -3.0 : -9.0;
      ce1 = right ? 9.0 : 3.0;
      cy = 60.0;
    } else {
      cd0 = right ? -168.0 : 192.0;
      cd1 = right ? -192.0 : 168.0;
      ce0 = right ? -24.0 : 36.0;
      ce1 = right ? 36.0 : -24.0;
      cy = right ? 360.0 : -360.0;
    }
    // S^(k) = cd/h^(k−1) d + ce/h^(k−2) e + cy/h^k Δ, times h̄^k
    const double rk = k == 3 ? r * r * r : r * r * r * r;
    a.emplace_back(row, 2 * i, sign * cd0 * rk / r);
    a.emplace_back(row, 2 * i + 1, sign * ce0 * rk / (r * r));
    a.emplace_back(row, 2 * i + 2, sign * cd1 * rk / r);
    a.emplace_back(row, 2 * i + 3, sign * ce1 * rk / (r * r));
    rhs.row(row) -= (sign * cy * rk) * (values.row(i + 1) - values.row(i));
  };
  for (int k : {3, 4}) {
    const Eigen::Index r = k - 3;
    add(r, 0, k, false, 1.0);                   // S^(k)(t_0) = 0
    add(2 * n - 2 + r, n - 2, k, true, 1.0);    // S^(k)(t_n−1) = 0
    for (Eigen::Index j = 1; j + 1 < n; ++j) {  // continuous at t_j
      add(2 * j + r, j - 1, k, true, 1.0);
      add(2 * j + r, j, k, false, -1.0);
    }
  }
  Eigen::SparseMatrix<double> A(2 * n, 2 * n);
  A.setFromTriplets(a.begin(), a.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  SINEW_ASSERT(lu.info() == Eigen::Success);  // unique for 3 or more strictly increasing knots
  const Eigen::MatrixXd x = lu.solve(rhs);
  first.resize(n, cols);
  second.resize(n, cols);
  for (Eigen::Index i = 0; i < n; ++i) {
    first.row(i) = x.row(2 * i) / hbar;
    second.row(i) = x.row(2 * i + 1) / (hbar * hbar);
  }
}

}  // namespace

SplineTable::SplineTable(const Eigen::VectorXd& time, const Eigen::MatrixXd& values,
                         Continuity continuity)
    : m_continuity(continuity) {
  checkSplineSamples("sampled signal", time, values, 1);
  m_time = time;
  m_values = values.transpose();
  if (time.size() == 1) return;
  // two samples: every quadratic through them meets the quintic's end conditions, so take the
  // natural cubic's straight line (the limit of degree-5 natural splines too)
  if (time.size() == 2) m_continuity = Continuity::C2;
  if (m_continuity == Continuity::C4) {
    Eigen::MatrixXd first, second;
    solveQuinticKnots(time, values, first, second);
    m_first = first.transpose();
    m_second = second.transpose();
    return;
  }
  // the natural cubic spline's second derivatives at the knots define each column's spline
  m_second = CubicSpline::solveSecondDerivatives(time, values).transpose();
}

Eigen::VectorXd SplineTable::operator()(double t) const {
  const Eigen::Index ns = m_time.size();
  if (ns == 1) return m_values.col(0);
  // the interval [t_i, t_i+1] holding t, clamped to the samples
  const double tc = std::clamp(t, m_time[0], m_time[ns - 1]);
  const Eigen::Index i =
      std::min<Eigen::Index>(
          std::upper_bound(m_time.data(), m_time.data() + ns, tc) - m_time.data(), ns - 1) -
      1;
  const double h = m_time[i + 1] - m_time[i], s = tc - m_time[i];
  const auto y0 = m_values.col(i), y1 = m_values.col(i + 1);
  const auto m0 = m_second.col(i), m1 = m_second.col(i + 1);
  if (m_continuity == Continuity::C4) {
    // the quintic Hermite basis at x = s / h, shared by all columns
    const double x = s / h, w = 1.0 - x, x3 = x * x * x, w3 = w * w * w;
    const double by0 = w3 * (6.0 * x * x + 3.0 * x + 1.0);
    const double by1 = x3 * (6.0 * x * x - 15.0 * x + 10.0);
    const double bd0 = h * x * w3 * (3.0 * x + 1.0), bd1 = h * x3 * w * (3.0 * x - 4.0);
    const double be0 = 0.5 * h * h * x * x * w3, be1 = 0.5 * h * h * x3 * w * w;
    return by0 * y0 + by1 * y1 + bd0 * m_first.col(i) + bd1 * m_first.col(i + 1) + be0 * m0 +
           be1 * m1;
  }
  // S(t) = y_i + s (b + s (M_i / 2 + s (M_i+1 − M_i) / 6h)), b = (y_i+1 − y_i) / h − h (2 M_i +
  // M_i+1) / 6: CubicSpline::value's form, for all columns at once
  const Eigen::ArrayXd b = (y1 - y0).array() / h - h * (2.0 * m0 + m1).array() / 6.0;
  return (y0.array() + s * (b + s * (0.5 * m0.array() + s * (m1 - m0).array() / (6.0 * h))))
      .matrix();
}

bool ModelDynamics::newtonTerms(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                                Eigen::MatrixXd& M, Eigen::MatrixXd& K, Eigen::MatrixXd& D) {
  const int n = m_model.nq();
  if (!y.allFinite()) return false;
  calcKinematics(m_model, m_ws, y.head(n), y.tail(n));
  M = calcMassMatrix(m_model, m_ws);
  K = m_gains.kp * M;
  D = m_gains.kd * M;
  for (int j = 0; j < n; ++j) {
    K(j, j) += m_model.coordinates()[j].stiffness;
    D(j, j) += m_model.coordinates()[j].damping;
  }
  for (const CoordinateForce& f : m_model.coordinateForces()) {
    const int j = f.coordinate;
    const CoordinateForceValue v = coordinateForce(f, m_ws.q[j], m_ws.u[j]);
    K(j, j) -= v.dq;
    D(j, j) -= v.du;
  }
  if (m_loadTerms) m_loadTerms(t, m_ws, K, D);
  if (!m_model.couplings().empty()) {
    // the reduced system of calcForwardDynamics; dependent rows are passengers (M = 1, K = D = 0)
    const Eigen::MatrixXd J = calcCouplingJacobian(m_model, m_ws.q);
    M = J.transpose() * M * J;
    K = J.transpose() * K * J;
    D = J.transpose() * D * J;
    for (const CoordinateCoupling& c : m_model.couplings()) M(c.dependent, c.dependent) = 1.0;
  }
  return true;
}

ForceLaw interpolatedForces(const Eigen::VectorXd& time, const Eigen::MatrixXd& values) {
  return [table = SplineTable(time, values)](double t, Workspace&) { return table(t); };
}

ReplayResult replay(const Model& model, ForceLaw forces, const Eigen::VectorXd& q0,
                    const Eigen::VectorXd& u0, const Eigen::VectorXd& outputTimes,
                    const IntegratorOptions& options, LoadLaw loads, TrackingGains gains,
                    LoadTerms loadTerms) {
  const int n = model.nq();
  if (q0.size() != n || u0.size() != n)
    throw InputError("replay: initial state has the wrong size");
  if (outputTimes.size() < 1) throw InputError("replay: no output times");
  ModelDynamics system(model, std::move(forces), std::move(loads), gains, std::move(loadTerms));
  Eigen::VectorXd q = q0, u = u0;
  applyCouplings(model, q, u);  // start on the couplings: the integration keeps them
  Eigen::VectorXd y(2 * n);
  y << q, u;
  CvodesIntegrator integrator(system, outputTimes[0], y, options);
  ReplayResult out;
  out.time.resize(outputTimes.size());
  out.q.resize(outputTimes.size(), n);
  out.u.resize(outputTimes.size(), n);
  Eigen::Index reached = 0;
  for (Eigen::Index k = 0; k < outputTimes.size(); ++k) {
    if (k > 0) {
      AdvanceResult r;
      try {
        r = integrator.advance(outputTimes[k], y);
      } catch (const ReplayStop& stop) {
        out.ok = false;
        out.stopTime = stop.time;
        out.stopCoordinate = stop.coordinate;
        out.message = std::string(stop.what()) +
                      (stop.coordinate.empty() ? "" : " (" + stop.coordinate + ")") +
                      " at t = " + std::to_string(stop.time) + " s";
        break;
      }
      if (!r.ok) {
        out.ok = false;
        out.stopTime = r.t;
        out.message = "integration stopped at t = " + std::to_string(r.t) + " s: " + r.message;
        if (system.firstNonFiniteCoordinate() >= 0) {
          out.stopCoordinate = model.coordinates()[system.firstNonFiniteCoordinate()].name;
          out.message += "; the state or its derivative was first not finite at t = " +
                         std::to_string(system.firstNonFiniteTime()) + " s (" + out.stopCoordinate +
                         ")";
        }
        break;
      }
    }
    out.time[k] = outputTimes[k];
    out.q.row(k) = y.head(n).transpose();
    out.u.row(k) = y.tail(n).transpose();
    reached = k + 1;
  }
  out.time.conservativeResize(reached);
  out.q.conservativeResize(reached, n);
  out.u.conservativeResize(reached, n);
  out.stats = integrator.stats();
  return out;
}

}  // namespace sinew
