// optimal_control.cpp: structure (built once), values, and the exact derivatives of the
// collocation NLP of optimal_control.h.
#include "problems/optimal_control.h"

#include "base/errors.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

namespace sinew {

namespace {

/** The leading n x n block of H (lower triangle read, n = 2 or 4) replaced by its nearest
 * positive semidefinite matrix, V max(Λ, 0) Vᵀ; nothing to do when it already is one. */
void projectOnSemidefinite(Eigen::Matrix4d& H, int n) {
  if (n == 2) {
    const Eigen::Matrix2d S = H.topLeftCorner<2, 2>().selfadjointView<Eigen::Lower>();
    if (S(0, 0) >= 0.0 && S(1, 1) >= 0.0 && S.determinant() >= 0.0) return;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
    es.computeDirect(S);
    const Eigen::Vector2d lambda = es.eigenvalues().cwiseMax(0.0);
    H.topLeftCorner<2, 2>() =
        es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
    return;
  }
  const Eigen::Matrix4d S = H.selfadjointView<Eigen::Lower>();
  if (Eigen::LLT<Eigen::Matrix4d>(S).info() == Eigen::Success) return;  // positive definite
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(S);
  const Eigen::Vector4d lambda = es.eigenvalues().cwiseMax(0.0);
  H = es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

const char* toString(TranscriptionScheme scheme) {
  return scheme == TranscriptionScheme::Trapezoidal ? "trapezoidal" : "hermite-simpson";
}

TranscriptionScheme parseTranscriptionScheme(const std::string& name) {
  if (name == "trapezoidal") return TranscriptionScheme::Trapezoidal;
  if (name == "hermite-simpson") return TranscriptionScheme::HermiteSimpson;
  throw InputError("unknown transcription scheme '" + name +
                   "', expected 'trapezoidal' or 'hermite-simpson'");
}

void OptimalControlOptions::validate(int numReserves) const {
  activation.validate();
  const int nm = static_cast<int>(muscles.size());
  auto requireSize = [](const char* what, Eigen::Index got, int expected) {
    if (got != expected)
      throw InputError(std::string("optimal control: ") + what + " has size " +
                       std::to_string(got) + ", expected " + std::to_string(expected));
  };
  requireSize("compliant", static_cast<Eigen::Index>(compliant.size()), nm);
  requireSize("minActivation", minActivation.size(), nm);
  requireSize("maxActivation", maxActivation.size(), nm);
  requireSize("reserveMin", reserveMin.size(), numReserves);
  requireSize("reserveMax", reserveMax.size(), numReserves);
  if (emgMask.size()) requireSize("emgMask", emgMask.size(), nm);
  for (double w : {reserveWeight, tendonForceRateWeight, emgWeight})
    if (!(w >= 0.0) || !std::isfinite(w))
      throw InputError("optimal control: weights must be finite and >= 0, got " +
                       std::to_string(w));
  if (!(maxNormTendonForce > 0.0) || !(maxNormTendonForceRate > 0.0))
    throw InputError("optimal control: tendon force bounds must be > 0");
  for (int i = 0; i < nm; ++i) {
    const DeGrooteFreglyMuscle& m = muscles[i];
    if (!(m.maxIsometricForce > 0.0) || !(m.optimalFiberLength > 0.0) ||
        !(m.maxContractionVelocity > 0.0) || !(m.tendonStiffness > 0.0) ||
        !(m.tendonSlackLength >= 0.0) || !(m.fiberDamping >= 0.0))
      throw InputError("optimal control: muscle " + std::to_string(i) +
                       " has a non-positive force, optimal length, velocity or stiffness");
    if (compliant[i] && !(m.tendonSlackLength > 0.0))
      throw InputError("optimal control: muscle " + std::to_string(i) +
                       " has a compliant tendon but no tendon slack length");
    if (!(0.0 <= minActivation[i] && minActivation[i] <= maxActivation[i] &&
          maxActivation[i] <= 1.0))
      throw InputError("optimal control: activation bounds of muscle " + std::to_string(i) +
                       " must satisfy 0 <= min <= max <= 1");
  }
}

OptimalControlProblem::OptimalControlProblem(const OptimalControlOptions& options,
                                             const TorqueRows& torqueRows,
                                             std::vector<CollocationPoint> points)
    : m_options(options), m_torque(torqueRows), m_points(std::move(points)) {
  m_nm = static_cast<int>(options.muscles.size());
  m_nres = static_cast<int>(options.reserveMin.size());
  options.validate(m_nres);
  m_nr = torqueRows.numRows;
  const int P = numPoints();
  const bool hs = options.scheme == TranscriptionScheme::HermiteSimpson;
  if (P < 2 || (hs && (P < 3 || P % 2 == 0)))
    throw InputError("optimal control: " + std::to_string(P) + " collocation points for " +
                     toString(options.scheme) +
                     " (needs at least two mesh nodes; Hermite-Simpson an odd count)");
  for (int p = 0; p < P; ++p) {
    const CollocationPoint& c = m_points[p];
    if (c.pathLength.size() != m_nm || c.pathSpeed.size() != m_nm ||
        c.torqueCoefficients.size() != static_cast<Eigen::Index>(torqueRows.rows.size()) ||
        c.target.size() != m_nr || (options.emgWeight > 0.0 && c.emgTarget.size() != m_nm))
      throw InputError("optimal control: point at t = " + std::to_string(c.time) +
                       " has data of the wrong size");
    if (!c.pathLength.allFinite() || !c.pathSpeed.allFinite() ||
        !c.torqueCoefficients.allFinite() || !c.target.allFinite())
      throw InputError("optimal control: point at t = " + std::to_string(c.time) +
                       " has non-finite kinematics or torques");
    if (p > 0 && !(c.time > m_points[p - 1].time))
      throw InputError("optimal control: point times must increase, t = " + std::to_string(c.time));
  }
  m_compliantIndex.assign(m_nm, -1);
  for (int i = 0; i < m_nm; ++i) {
    if (!options.compliant[i]) continue;
    m_compliantIndex[i] = m_nc++;
    m_compliantMuscle.push_back(i);
  }
  eliminateReserves();
  const int keptReserves = static_cast<int>(
      std::count_if(m_reserveSlot.begin(), m_reserveSlot.end(), [](int s) { return s >= 0; }));
  const int keptRows = static_cast<int>(
      std::count_if(m_rowSlot.begin(), m_rowSlot.end(), [](int s) { return s >= 0; }));
  m_nv = 2 * (m_nm + m_nc) + keptReserves;
  m_np = m_nc + keptRows;
  m_emgMask = options.emgMask.size() ? options.emgMask : Eigen::VectorXd::Ones(m_nm);
  m_emgMask *= options.emgWeight;

  // rigid muscles: F_T = a A + P at each point, P moved to the torque targets
  m_rigidActive.setZero(P, m_nm);
  m_rigidPassive.setZero(P, m_nm);
  m_targetRows.resize(P, m_nr);
  for (int p = 0; p < P; ++p) {
    for (int i = 0; i < m_nm; ++i) {
      if (options.compliant[i]) continue;
      const RigidTendonForce f = calcRigidTendonForce(options.muscles[i], m_points[p].pathLength[i],
                                                      m_points[p].pathSpeed[i]);
      m_rigidActive(p, i) = f.active;
      m_rigidPassive(p, i) = f.passive;
    }
    m_targetRows.row(p) = m_points[p].target.transpose();
    for (size_t e = 0; e < m_torque.rows.size(); ++e) {
      const int i = m_torque.cols[e];
      if (i >= m_nm || options.compliant[i]) continue;
      m_targetRows(p, m_torque.rows[e]) -= m_points[p].torqueCoefficients[e] *
                                           m_rigidPassive(p, i) /
                                           options.muscles[i].maxIsometricForce;
    }
  }
  buildDefects();
  m_numConstraints = P * m_np + static_cast<int>(m_defects.size()) * (m_nm + m_nc);
  if (options.initialActivationFromExcitation) {
    m_initialRow = m_numConstraints;
    m_numConstraints += m_nm;
  }
  buildJacobianStructure();
  buildHessianStructure();
}

void OptimalControlProblem::eliminateReserves() {
  // reserve k may be eliminated when free, on one torque entry, alone among reserves on that row,
  // and of non-zero strength at every point (so the row solves for it)
  std::vector<int> entries(m_nres, 0), reservesOnRow(m_nr, 0), entryOf(m_nres, -1);
  for (size_t e = 0; e < m_torque.cols.size(); ++e) {
    const int k = m_torque.cols[e] - m_nm;
    if (k < 0) continue;
    ++entries[k];
    ++reservesOnRow[m_torque.rows[e]];
    entryOf[k] = static_cast<int>(e);
  }
  m_reserveEntry.assign(m_nres, -1);
  m_reserveSlot.assign(m_nres, -1);
  m_rowSlot.assign(m_nr, 0);
  m_rowMuscleEntries.assign(m_nres, {});
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<int> candidates;
  std::vector<std::vector<int>> rowEntries(m_nres);
  for (int k = 0; k < m_nres; ++k) {
    const int e = entryOf[k];
    bool eliminate = m_options.eliminateReserves && e >= 0 && entries[k] == 1 &&
                     reservesOnRow[m_torque.rows[e]] == 1 && m_options.reserveMin[k] == -inf &&
                     m_options.reserveMax[k] == inf;
    for (const CollocationPoint& pt : m_points)
      eliminate = eliminate && pt.torqueCoefficients[e] != 0.0;
    if (!eliminate) continue;
    candidates.push_back(k);
    for (size_t f = 0; f < m_torque.cols.size(); ++f)
      if (m_torque.rows[f] == m_torque.rows[e] && m_torque.cols[f] < m_nm)
        rowEntries[k].push_back(static_cast<int>(f));
  }
  // Eliminating a row's reserve removes the row's n + 1 Jacobian entries and the reserve's
  // Hessian diagonal from the KKT system but puts the reserve's cost on every pair of the row's
  // muscles: up to n(n − 1)/2 new Hessian entries, and a dense clique in the factorisation. So a
  // reserve is eliminated only when the pairs it adds (those no row eliminated before made) are
  // no more than the entries it removes, rows with the fewest muscles first: the walking trial's
  // rows of 0 to 4 muscles go, the whole body's spine and shoulder rows of up to 46 stay (as
  // constraints their muscles couple only through the few rows they share).
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](int a, int b) { return rowEntries[a].size() < rowEntries[b].size(); });
  std::set<std::pair<int, int>> pairs;  // muscles already coupled by an eliminated row
  for (int k : candidates) {
    std::vector<std::pair<int, int>> added;
    const std::vector<int>& row = rowEntries[k];
    for (size_t a = 0; a < row.size(); ++a)
      for (size_t b = 0; b < a; ++b) {
        const int i = m_torque.cols[row[a]], j = m_torque.cols[row[b]];
        const std::pair<int, int> pair(std::min(i, j), std::max(i, j));
        if (i != j && !pairs.count(pair) &&
            std::find(added.begin(), added.end(), pair) == added.end())
          added.push_back(pair);
      }
    if (added.size() > row.size() + 2) continue;
    pairs.insert(added.begin(), added.end());
    m_reserveEntry[k] = entryOf[k];
    m_rowSlot[m_torque.rows[entryOf[k]]] = -1;
    m_rowMuscleEntries[k] = row;
  }
  int slot = 0;
  for (int k = 0; k < m_nres; ++k)
    if (m_reserveEntry[k] < 0) m_reserveSlot[k] = slot++;
  slot = 0;
  for (int r = 0; r < m_nr; ++r)
    if (m_rowSlot[r] == 0) m_rowSlot[r] = slot++;
}

void OptimalControlProblem::buildDefects() {
  const int P = numPoints();
  const int first = P * m_np, block = m_nm + m_nc;
  m_weights.setZero(P);
  auto add = [&](std::initializer_list<int> pts, std::initializer_list<double> alpha,
                 std::initializer_list<double> beta) {
    Defect d;
    d.row0 = first + static_cast<int>(m_defects.size()) * block;
    d.n = static_cast<int>(pts.size());
    std::copy(pts.begin(), pts.end(), d.point);
    std::copy(alpha.begin(), alpha.end(), d.alpha);
    std::copy(beta.begin(), beta.end(), d.beta);
    m_defects.push_back(d);
  };
  if (m_options.scheme == TranscriptionScheme::Trapezoidal) {
    for (int k = 0; k + 1 < P; ++k) {
      const double h = m_points[k + 1].time - m_points[k].time;
      add({k, k + 1}, {-1.0 / h, 1.0 / h}, {-0.5, -0.5});
      m_weights[k] += 0.5 * h;
      m_weights[k + 1] += 0.5 * h;
    }
    return;
  }
  for (int k = 0; k + 2 < P; k += 2) {
    const double h = m_points[k + 2].time - m_points[k].time;
    // Simpson quadrature of the derivative, then the Hermite cubic through the midpoint
    add({k, k + 1, k + 2}, {-1.0 / h, 0.0, 1.0 / h}, {-1.0 / 6.0, -4.0 / 6.0, -1.0 / 6.0});
    add({k, k + 1, k + 2}, {-0.5 / h, 1.0 / h, -0.5 / h}, {-1.0 / 8.0, 0.0, 1.0 / 8.0});
    m_weights[k] += h / 6.0;
    m_weights[k + 1] += 4.0 * h / 6.0;
    m_weights[k + 2] += h / 6.0;
  }
}

int OptimalControlProblem::torqueVariable(int p, int e) const {
  const int col = m_torque.cols[e];
  if (col >= m_nm) return reserve(p, col - m_nm);
  return m_options.compliant[col] ? tendonForce(p, col) : activation(p, col);
}

double OptimalControlProblem::torqueCoefficient(int p, int e) const {
  const int col = m_torque.cols[e];
  const double c = m_points[p].torqueCoefficients[e];
  if (col >= m_nm || m_options.compliant[col]) return c;
  return c * m_rigidActive(p, col) / m_options.muscles[col].maxIsometricForce;
}

void OptimalControlProblem::buildJacobianStructure() {
  const int P = numPoints();
  auto push = [&](int row, int col) {
    m_jac.rows.push_back(row);
    m_jac.cols.push_back(col);
  };
  for (int p = 0; p < P; ++p) {
    for (int i : m_compliantMuscle) {
      const int row = equilibriumRow(p, i);
      push(row, activation(p, i));
      push(row, tendonForce(p, i));
      push(row, tendonForceRate(p, i));
    }
    for (size_t e = 0; e < m_torque.rows.size(); ++e)
      if (m_rowSlot[m_torque.rows[e]] >= 0)
        push(torqueRow(p, m_torque.rows[e]), torqueVariable(p, static_cast<int>(e)));
  }
  for (const Defect& d : m_defects) {
    for (int i = 0; i < m_nm; ++i)
      for (int t = 0; t < d.n; ++t) {
        push(d.row0 + i, activation(d.point[t], i));
        push(d.row0 + i, excitation(d.point[t], i));
      }
    for (int c = 0; c < m_nc; ++c)
      for (int t = 0; t < d.n; ++t) {
        const int i = m_compliantMuscle[c];
        push(d.row0 + m_nm + c, tendonForce(d.point[t], i));
        push(d.row0 + m_nm + c, tendonForceRate(d.point[t], i));
      }
  }
  if (m_initialRow >= 0)
    for (int i = 0; i < m_nm; ++i) {
      push(m_initialRow + i, activation(0, i));
      push(m_initialRow + i, excitation(0, i));
    }
}

void OptimalControlProblem::buildHessianStructure() {
  // The per-point pattern is the same at every point, offset by p·nv: built once at point 0 as
  // the raw entries hessianValuesImpl computes (per muscle its block, the kept reserves, per
  // eliminated reserve the lower triangle over its row's muscle entries), then merged so each
  // (row, col) is one entry: a muscle on several eliminated rows, or on one row twice (coupled
  // coordinates), would otherwise give Ipopt and MUMPS the same entry many times.
  std::vector<std::pair<int, int>> raw;
  auto push = [&](int r, int c) { raw.emplace_back(std::max(r, c), std::min(r, c)); };
  for (int i = 0; i < m_nm; ++i) {
    // lower triangle of the block over (a, F̃_T, e, dF̃_T/dt), ascending variable indices
    std::vector<int> v = {activation(0, i), excitation(0, i)};
    if (m_options.compliant[i])
      v = {activation(0, i), tendonForce(0, i), excitation(0, i), tendonForceRate(0, i)};
    for (size_t r = 0; r < v.size(); ++r)
      for (size_t c = 0; c <= r; ++c) push(v[r], v[c]);
  }
  for (int k = 0; k < m_nres; ++k)
    if (!isEliminated(k)) push(reserve(0, k), reserve(0, k));
  for (int k = 0; k < m_nres; ++k) {
    const std::vector<int>& row = m_rowMuscleEntries[k];
    for (size_t a = 0; a < row.size(); ++a)
      for (size_t b = 0; b <= a; ++b) push(torqueVariable(0, row[a]), torqueVariable(0, row[b]));
  }
  std::map<std::pair<int, int>, int> unique;
  std::vector<std::pair<int, int>> entries;
  m_hessSlot.resize(raw.size());
  for (size_t e = 0; e < raw.size(); ++e) {
    const auto it = unique.emplace(raw[e], static_cast<int>(entries.size())).first;
    if (it->second == static_cast<int>(entries.size())) entries.push_back(raw[e]);
    m_hessSlot[e] = it->second;
  }
  m_hessPerPoint = static_cast<int>(entries.size());
  for (int p = 0; p < numPoints(); ++p)
    for (const auto& [r, c] : entries) {
      m_hess.rows.push_back(r + p * m_nv);
      m_hess.cols.push_back(c + p * m_nv);
    }
}

void OptimalControlProblem::boundsImpl(VecRef xl, VecRef xu, VecRef cl, VecRef cu) const {
  const OptimalControlOptions& o = m_options;
  for (int p = 0; p < numPoints(); ++p) {
    for (int i = 0; i < m_nm; ++i) {
      xl[activation(p, i)] = xl[excitation(p, i)] = o.minActivation[i];
      xu[activation(p, i)] = xu[excitation(p, i)] = o.maxActivation[i];
      if (!o.compliant[i]) continue;
      xl[tendonForce(p, i)] = 0.0;
      xu[tendonForce(p, i)] = o.maxNormTendonForce;
      xl[tendonForceRate(p, i)] = -o.maxNormTendonForceRate;
      xu[tendonForceRate(p, i)] = o.maxNormTendonForceRate;
    }
    for (int k = 0; k < m_nres; ++k) {
      if (isEliminated(k)) continue;
      xl[reserve(p, k)] = o.reserveMin[k];
      xu[reserve(p, k)] = o.reserveMax[k];
    }
    for (int r = 0; r < m_nr; ++r)
      if (m_rowSlot[r] >= 0) cl[torqueRow(p, r)] = cu[torqueRow(p, r)] = m_targetRows(p, r);
  }
  // equilibria, defects and a(t0) = e(t0) are equalities to zero
  for (int p = 0; p < numPoints(); ++p)
    for (int i : m_compliantMuscle) cl[equilibriumRow(p, i)] = cu[equilibriumRow(p, i)] = 0.0;
  const int first = numPoints() * m_np;
  cl.tail(m_numConstraints - first).setZero();
  cu.tail(m_numConstraints - first).setZero();
}

OptimalControlObjective OptimalControlProblem::calcObjectiveParts(const ConstVecRef& x) const {
  OptimalControlObjective f;
  for (int p = 0; p < numPoints(); ++p) {
    const double w = m_weights[p];
    for (int i = 0; i < m_nm; ++i) {
      const double e = x[excitation(p, i)];
      f.excitation += w * e * e;
      if (m_options.emgWeight > 0.0) {
        const double d = x[activation(p, i)] - m_points[p].emgTarget[i];
        f.emg += w * m_emgMask[i] * d * d;
      }
      if (m_options.compliant[i]) {
        const double r = x[tendonForceRate(p, i)];
        f.tendonForceRate += w * m_options.tendonForceRateWeight * r * r;
      }
    }
    for (int k = 0; k < m_nres; ++k) {
      const double c = calcReserve(x, p, k);
      f.reserves += w * m_options.reserveWeight * c * c;
    }
  }
  return f;
}

double OptimalControlProblem::objectiveImpl(const ConstVecRef& x) const {
  return calcObjectiveParts(x).total();
}

void OptimalControlProblem::gradientImpl(const ConstVecRef& x, VecRef g) const {
  g.setZero();
  for (int p = 0; p < numPoints(); ++p) {
    const double w = m_weights[p];
    for (int i = 0; i < m_nm; ++i) {
      g[excitation(p, i)] = 2.0 * w * x[excitation(p, i)];
      if (m_options.emgWeight > 0.0)
        g[activation(p, i)] =
            2.0 * w * m_emgMask[i] * (x[activation(p, i)] - m_points[p].emgTarget[i]);
      if (m_options.compliant[i])
        g[tendonForceRate(p, i)] =
            2.0 * w * m_options.tendonForceRateWeight * x[tendonForceRate(p, i)];
    }
    for (int k = 0; k < m_nres; ++k) {
      // an eliminated reserve's cost through c = (τ − Σ coef y)/s
      const double dc = 2.0 * w * m_options.reserveWeight * calcReserve(x, p, k);
      if (!isEliminated(k)) {
        g[reserve(p, k)] = dc;
        continue;
      }
      const double s = torqueCoefficient(p, m_reserveEntry[k]);
      for (int e : m_rowMuscleEntries[k])
        g[torqueVariable(p, e)] -= dc * torqueCoefficient(p, e) / s;
    }
  }
}

void OptimalControlProblem::constraintsImpl(const ConstVecRef& x, VecRef c) const {
  const OptimalControlOptions& o = m_options;
  for (int p = 0; p < numPoints(); ++p) {
    const CollocationPoint& pt = m_points[p];
    for (int i : m_compliantMuscle)
      c[equilibriumRow(p, i)] =
          calcTendonEquilibrium(o.muscles[i], pt.pathLength[i], pt.pathSpeed[i],
                                x[activation(p, i)], x[tendonForce(p, i)], x[tendonForceRate(p, i)])
              .residual;
    for (int r = 0; r < m_nr; ++r)
      if (m_rowSlot[r] >= 0) c[torqueRow(p, r)] = 0.0;
    for (size_t e = 0; e < m_torque.rows.size(); ++e) {
      const int k = static_cast<int>(e);
      if (m_rowSlot[m_torque.rows[e]] >= 0)
        c[torqueRow(p, m_torque.rows[e])] += torqueCoefficient(p, k) * x[torqueVariable(p, k)];
    }
  }
  for (const Defect& d : m_defects) {
    for (int i = 0; i < m_nm; ++i) {
      double v = 0.0;
      for (int t = 0; t < d.n; ++t) {
        const int p = d.point[t];
        v += d.alpha[t] * x[activation(p, i)];
        if (d.beta[t] != 0.0)
          v += d.beta[t] *
               calcActivationRate(x[activation(p, i)], x[excitation(p, i)], o.activation).value;
      }
      c[d.row0 + i] = v;
    }
    for (int cc = 0; cc < m_nc; ++cc) {
      const int i = m_compliantMuscle[cc];
      double v = 0.0;
      for (int t = 0; t < d.n; ++t)
        v += d.alpha[t] * x[tendonForce(d.point[t], i)] +
             d.beta[t] * x[tendonForceRate(d.point[t], i)];
      c[d.row0 + m_nm + cc] = v;
    }
  }
  if (m_initialRow >= 0)
    for (int i = 0; i < m_nm; ++i) c[m_initialRow + i] = x[activation(0, i)] - x[excitation(0, i)];
}

void OptimalControlProblem::jacobianValuesImpl(const ConstVecRef& x, VecRef values) const {
  const OptimalControlOptions& o = m_options;
  int k = 0;
  for (int p = 0; p < numPoints(); ++p) {
    const CollocationPoint& pt = m_points[p];
    for (int i : m_compliantMuscle) {
      const TendonEquilibrium eq = calcTendonEquilibrium(
          o.muscles[i], pt.pathLength[i], pt.pathSpeed[i], x[activation(p, i)],
          x[tendonForce(p, i)], x[tendonForceRate(p, i)]);
      values[k++] = eq.gradient[0];
      values[k++] = eq.gradient[1];
      values[k++] = eq.gradient[2];
    }
    for (size_t e = 0; e < m_torque.rows.size(); ++e)
      if (m_rowSlot[m_torque.rows[e]] >= 0) values[k++] = torqueCoefficient(p, static_cast<int>(e));
  }
  for (const Defect& d : m_defects) {
    for (int i = 0; i < m_nm; ++i)
      for (int t = 0; t < d.n; ++t) {
        const int p = d.point[t];
        double da = 0.0, de = 0.0;
        if (d.beta[t] != 0.0) {
          const ActivationRate r =
              calcActivationRate(x[activation(p, i)], x[excitation(p, i)], o.activation);
          da = r.da;
          de = r.de;
        }
        values[k++] = d.alpha[t] + d.beta[t] * da;
        values[k++] = d.beta[t] * de;
      }
    for (int c = 0; c < m_nc; ++c)
      for (int t = 0; t < d.n; ++t) {
        values[k++] = d.alpha[t];
        values[k++] = d.beta[t];
      }
  }
  if (m_initialRow >= 0)
    for (int i = 0; i < m_nm; ++i) {
      values[k++] = 1.0;
      values[k++] = -1.0;
    }
  SINEW_ASSERT(k == m_jac.size());
}

void OptimalControlProblem::hessianValuesImpl(const ConstVecRef& x, double objFactor,
                                              const ConstVecRef& lambda, VecRef values) const {
  const OptimalControlOptions& o = m_options;
  const int P = numPoints();
  // γ(p, i): the activation-rate terms' multiplier sum Σ λ_row β_t at each point
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(P, m_nm);
  for (const Defect& d : m_defects)
    for (int i = 0; i < m_nm; ++i)
      for (int t = 0; t < d.n; ++t) gamma(d.point[t], i) += lambda[d.row0 + i] * d.beta[t];
  values.setZero();
  for (int p = 0; p < P; ++p) {
    // raw entries of this point in buildHessianStructure's order, added into their merged slots
    int k = 0;
    auto add = [&](double v) { values[p * m_hessPerPoint + m_hessSlot[k++]] += v; };
    const CollocationPoint& pt = m_points[p];
    const double w = objFactor * m_weights[p];
    for (int i = 0; i < m_nm; ++i) {
      const ActivationRate r =
          calcActivationRate(x[activation(p, i)], x[excitation(p, i)], o.activation);
      // local block over (a, F̃_T, e, dF̃_T/dt) or (a, e)
      const bool compliant = o.compliant[i];
      const int ia = 0, iF = 1, ie = compliant ? 2 : 1, iD = 3;
      Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
      H(ia, ia) += gamma(p, i) * r.daa + 2.0 * w * m_emgMask[i];
      H(ie, ia) += gamma(p, i) * r.dae;
      H(ie, ie) += gamma(p, i) * r.dee + 2.0 * w;
      if (compliant) {
        const double l = lambda[equilibriumRow(p, i)];
        const TendonEquilibrium eq = calcTendonEquilibrium(
            o.muscles[i], pt.pathLength[i], pt.pathSpeed[i], x[activation(p, i)],
            x[tendonForce(p, i)], x[tendonForceRate(p, i)]);
        const int map[3] = {ia, iF, iD};
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (map[a] >= map[b]) H(map[a], map[b]) += l * eq.hessian(a, b);
        H(iD, iD) += 2.0 * w * o.tendonForceRateWeight;
      }
      const int n = compliant ? 4 : 2;
      if (m_hessianMode == HessianMode::ConvexBlocks) projectOnSemidefinite(H, n);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b <= a; ++b) add(H(a, b));
    }
    for (int j = 0; j < m_nres; ++j)
      if (!isEliminated(j)) add(2.0 * w * o.reserveWeight);
    for (int j = 0; j < m_nres; ++j) {
      const std::vector<int>& row = m_rowMuscleEntries[j];
      if (row.empty()) continue;
      const double s = torqueCoefficient(p, m_reserveEntry[j]);
      const double scale = 2.0 * w * o.reserveWeight / (s * s);
      for (size_t a = 0; a < row.size(); ++a)
        for (size_t b = 0; b <= a; ++b) {
          // two entries on one variable meet on the diagonal, where the square has both orders
          const bool same = a != b && torqueVariable(p, row[a]) == torqueVariable(p, row[b]);
          add((same ? 2.0 : 1.0) * scale * torqueCoefficient(p, row[a]) *
              torqueCoefficient(p, row[b]));
        }
    }
    SINEW_ASSERT(k == static_cast<int>(m_hessSlot.size()));
  }
}

Eigen::VectorXd OptimalControlProblem::calcTendonForces(const ConstVecRef& x, int p) const {
  Eigen::VectorXd f(m_nm);
  for (int i = 0; i < m_nm; ++i) {
    const double fmax = m_options.muscles[i].maxIsometricForce;
    f[i] = m_options.compliant[i]
               ? fmax * x[tendonForce(p, i)]
               : x[activation(p, i)] * m_rigidActive(p, i) + m_rigidPassive(p, i);
  }
  return f;
}

std::vector<FiberState> OptimalControlProblem::calcFibers(const ConstVecRef& x, int p) const {
  std::vector<FiberState> out(m_nm);
  const CollocationPoint& pt = m_points[p];
  for (int i = 0; i < m_nm; ++i) {
    const DeGrooteFreglyMuscle& m = m_options.muscles[i];
    out[i] = m_options.compliant[i]
                 ? calcTendonEquilibrium(m, pt.pathLength[i], pt.pathSpeed[i], x[activation(p, i)],
                                         x[tendonForce(p, i)], x[tendonForceRate(p, i)])
                       .fiber
                 : calcRigidTendonForce(m, pt.pathLength[i], pt.pathSpeed[i]).fiber;
  }
  return out;
}

double OptimalControlProblem::calcMaxEquilibriumResidual(const ConstVecRef& x) const {
  double worst = 0.0;
  for (int p = 0; p < numPoints(); ++p)
    for (int i : m_compliantMuscle)
      worst = std::max(
          worst, std::abs(calcTendonEquilibrium(m_options.muscles[i], m_points[p].pathLength[i],
                                                m_points[p].pathSpeed[i], x[activation(p, i)],
                                                x[tendonForce(p, i)], x[tendonForceRate(p, i)])
                              .residual));
  return worst;
}

double OptimalControlProblem::calcReserve(const ConstVecRef& x, int p, int k) const {
  if (!isEliminated(k)) return x[reserve(p, k)];
  double rest = m_targetRows(p, m_torque.rows[m_reserveEntry[k]]);
  for (int e : m_rowMuscleEntries[k]) rest -= torqueCoefficient(p, e) * x[torqueVariable(p, e)];
  return rest / torqueCoefficient(p, m_reserveEntry[k]);
}

Eigen::VectorXd OptimalControlProblem::calcTorqueResiduals(const ConstVecRef& x, int p) const {
  Eigen::VectorXd r = -m_targetRows.row(p).transpose();
  for (size_t e = 0; e < m_torque.rows.size(); ++e) {
    const int k = static_cast<int>(e), col = m_torque.cols[e];
    const double v = col >= m_nm ? calcReserve(x, p, col - m_nm) : x[torqueVariable(p, k)];
    r[m_torque.rows[e]] += torqueCoefficient(p, k) * v;
  }
  return r;
}

}  // namespace sinew
