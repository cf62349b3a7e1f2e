// accelerometers.cpp: sensor model and its weighted least-squares inversion.
#include "capture/accelerometers.h"

#include "base/errors.h"
#include "model/kinematics.h"
#include "model/simbody_convert.h"

#include <Eigen/Dense>

#include <algorithm>
#include <vector>

namespace sinew {
namespace {

const char* axisName(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

/** Each sensor's station on the Simbody body that carries its segment. */
SimTK::Vec3 sensorStation(const Model& model, const Accelerometer& s) {
  const Transform& X_CB = model.carrierPose(s.segment);
  return toSim(Eigen::Vector3d(X_CB.rotation * s.frame.position + X_CB.position));
}

/** Rows A (channels x nu) and offsets c with readings = A·udot + c. A sensor's station Jacobian
 * column for coordinate j on its chain to the root is ω_j × (P − o_j) + v_j (the hinge columns
 * at the origin o_j of the segment j moves, model/workspace.h), zero off the chain; the bias
 * J̇u of all sensors is one Simbody pass. Simbody's calcStationJacobian per sensor (three O(n)
 * passes and a fresh 3 x nu matrix each) was most of a frame's fusion. */
void linearSensorModel(const Model& model, const Workspace& ws, Eigen::MatrixXd& A,
                       Eigen::VectorXd& c) {
  const int n = accelerometerChannelCount(model), nu = model.nu();
  A.setZero(n, nu);
  c.resize(n);
  SimTK::Array_<SimTK::MobilizedBodyIndex> bodies;
  SimTK::Array_<SimTK::Vec3> stations;
  for (const Accelerometer& s : model.accelerometers()) {
    bodies.push_back(model.mobod(s.segment).getMobilizedBodyIndex());
    stations.push_back(sensorStation(model, s));
  }
  SimTK::Vector_<SimTK::Vec3> bias;
  model.matter().calcBiasForStationJacobian(*ws.state, bodies, stations, bias);
  const std::vector<int>& parent = model.parentSegment();
  const std::vector<int>& owner = model.coordinateSegment();
  std::vector<char> onChain(parent.size());
  int row = 0, k = 0;
  for (const Accelerometer& s : model.accelerometers()) {
    std::fill(onChain.begin(), onChain.end(), 0);
    for (int b = s.segment; b >= 0; b = parent[b]) onChain[b] = 1;
    const Eigen::Vector3d P = calcPointPosition(ws, s.segment, s.frame.position);
    const Eigen::Matrix3d R_GS = ws.R_GB[s.segment] * s.frame.rotation;
    const Eigen::Vector3d b = toEigen(bias[k++]) - model.gravity();
    for (int j = 0; j < nu; ++j) {
      if (!onChain[owner[j]]) continue;
      const Eigen::Vector3d Jj =
          ws.hingeAngular.col(j).cross(P - ws.p_GB[owner[j]]) + ws.hingeLinear.col(j);
      for (size_t a = 0; a < s.axes.size(); ++a) A(row + a, j) = R_GS.col(s.axes[a]).dot(Jj);
    }
    for (int axis : s.axes) c[row++] = R_GS.col(axis).dot(b);
  }
}

}  // namespace

int accelerometerChannelCount(const Model& model) {
  int n = 0;
  for (const Accelerometer& s : model.accelerometers()) n += static_cast<int>(s.axes.size());
  return n;
}

std::vector<std::string> accelerometerChannelNames(const Model& model) {
  std::vector<std::string> names;
  for (const Accelerometer& s : model.accelerometers())
    for (int axis : s.axes) names.push_back(s.name + "_" + axisName(axis));
  return names;
}

Eigen::VectorXd calcAccelerometerReadings(const Model& model, const Workspace& ws,
                                          const Eigen::VectorXd& udot) {
  // a_P = a_B + α_B × r + ω_B × (ω_B × r) (r from the body origin to the station), with every
  // body's spatial acceleration A_GB from one O(n) pass at these accelerations (Simbody's
  // calcBodyAccelerationFromUDot, velocity terms included) instead of two passes per sensor: a
  // synthetic capture evaluates the readings at every sample
  SINEW_ASSERT(udot.size() == model.nu());
  SimTK::Vector udotS(model.nu());
  for (int j = 0; j < model.nu(); ++j) udotS[j] = udot[j];
  SimTK::Vector_<SimTK::SpatialVec> A_GB;
  model.matter().calcBodyAccelerationFromUDot(*ws.state, udotS, A_GB);
  Eigen::VectorXd f(accelerometerChannelCount(model));
  int row = 0;
  for (const Accelerometer& s : model.accelerometers()) {
    const SimTK::MobilizedBody& body = model.mobod(s.segment);
    const SimTK::Vec3 r = body.getBodyRotation(*ws.state) * sensorStation(model, s);
    const SimTK::Vec3& w = body.getBodyAngularVelocity(*ws.state);
    const SimTK::SpatialVec& A = A_GB[body.getMobilizedBodyIndex()];
    const Eigen::Vector3d a_P = toEigen(SimTK::Vec3(A[1] + A[0] % r + w % (w % r)));
    const Eigen::Matrix3d R_GS = ws.R_GB[s.segment] * s.frame.rotation;
    for (int axis : s.axes) f[row++] = R_GS.col(axis).dot(a_P - model.gravity());
  }
  return f;
}

void FusionOptions::validate() const {
  if (!(priorStd > 0.0)) throw InputError("accelerometer fusion: priorStd must be positive");
}

FusionResult estimateAccelerations(const Model& model, const Workspace& ws,
                                   const Eigen::VectorXd& readings,
                                   const Eigen::VectorXd& udotKinematic,
                                   const FusionOptions& options) {
  options.validate();
  const int n = accelerometerChannelCount(model);
  if (readings.size() != n || udotKinematic.size() != model.nu()) {
    throw InputError("accelerometer fusion: model '" + model.name() + "' has " + std::to_string(n) +
                     " accelerometer channels and " + std::to_string(model.nu()) +
                     " coordinates, the frame gives " + std::to_string(readings.size()) +
                     " readings and " + std::to_string(udotKinematic.size()) + " accelerations");
  }
  Eigen::MatrixXd A;
  Eigen::VectorXd c;
  linearSensorModel(model, ws, A, c);
  // whiten each channel by its sensor's noise
  int row = 0;
  for (const Accelerometer& s : model.accelerometers()) {
    for (size_t k = 0; k < s.axes.size(); ++k, ++row) {
      A.row(row) /= s.noise;
      c[row] /= s.noise;
    }
  }
  Eigen::VectorXd rhs(n);
  row = 0;
  for (const Accelerometer& s : model.accelerometers())
    for (size_t k = 0; k < s.axes.size(); ++k, ++row) rhs[row] = readings[row] / s.noise - c[row];

  // Coordinates no sensor depends on (outside every sensor's chain to the root: fingers, the
  // other leg, ...) are zero columns of A: the sensors say nothing there, the estimate is the
  // prior's. The factorisations run over the other columns (41 of the whole body's 114).
  FusionResult out;
  const int nu = model.nu();
  std::vector<Eigen::Index> seen;
  for (Eigen::Index j = 0; j < nu; ++j)
    if ((A.col(j).array() != 0.0).any()) seen.push_back(j);
  const Eigen::Index ns = static_cast<Eigen::Index>(seen.size());
  Eigen::MatrixXd As(n, ns);
  for (Eigen::Index k = 0; k < ns; ++k) As.col(k) = A.col(seen[k]);

  // rank and condition from a Householder QR with column pivoting, As P = Q R: |r_kk| decrease,
  // r_11 is the largest column norm (≤ σ_max) and the last kept |r_kk| bounds σ_min from above,
  // so the count of |r_kk| > 1e-8 |r_11| is the numerical rank and |r_11| / |r_nn| a lower
  // estimate of σ_max / σ_min (the exact ratio from the singular values on request). The thin
  // SVD this replaces was most of a frame's fusion (estimateAccelerations 1000 -> 275 µs of CPU
  // in trial_kinematics_bench, issue 15). Fewer channels or seen columns than nu make A rank
  // deficient whatever its values: the condition is then infinite without a factorisation, and
  // the QR runs only for a caller that wants the rank or for the sensors-only solve.
  const double priorWeight = std::isinf(options.priorStd) ? 0.0 : 1.0 / options.priorStd;
  const bool shapeDeficient = n < nu || ns < nu;
  const bool needQr = ns > 0 && (!shapeDeficient || priorWeight == 0.0 || options.diagnostics);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  bool fullRank = false;
  if (needQr) {
    qr.compute(As);
    const Eigen::Index m = std::min<Eigen::Index>(n, ns);
    const double r11 = std::abs(qr.matrixR()(0, 0));
    while (out.observedDirections < m &&
           std::abs(qr.matrixR()(out.observedDirections, out.observedDirections)) > 1e-8 * r11)
      ++out.observedDirections;
    fullRank = out.observedDirections == nu;
    if (fullRank && options.exactCondition) {
      const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(As).singularValues();
      out.conditionNumber = sv[0] / sv[sv.size() - 1];
    } else if (fullRank) {
      out.conditionNumber = r11 / std::abs(qr.matrixR()(nu - 1, nu - 1));
    }
  } else if (ns > 0) {
    out.observedDirections = -1;
  }
  if (!fullRank) out.conditionNumber = std::numeric_limits<double>::infinity();

  if (priorWeight == 0.0 && !fullRank) {
    throw InputError(
        "the accelerometers observe " + std::to_string(out.observedDirections) + " of " +
        std::to_string(nu) +
        " acceleration directions here; a kinematic prior (finite priorStd) is needed");
  }
  // minimise |A q̈ − rhs|² + w²|q̈ − q̈_kin|²: with d = q̈ − q̈_kin on the seen columns,
  //   (AsᵀAs + w²I) d = Asᵀ (rhs − A q̈_kin),
  // and the posterior covariance is (AᵀA + w²I)⁻¹: N⁻¹ on the seen columns, 1/w² on the others.
  const Eigen::VectorXd b = rhs - A * udotKinematic;
  out.udot = udotKinematic;
  if (options.diagnostics)
    out.variance =
        Eigen::VectorXd::Constant(nu, priorWeight > 0.0 ? 1.0 / (priorWeight * priorWeight)
                                                        : std::numeric_limits<double>::infinity());
  if (ns == 0) return out;
  Eigen::VectorXd d(ns), varianceSeen;
  if (priorWeight == 0.0) {
    // sensors only, full column rank: the QR's solve, and (AᵀA)⁻¹ = P R⁻¹ R⁻ᵀ Pᵀ
    d = qr.solve(b);
    if (options.diagnostics) {
      const Eigen::MatrixXd Rinv =
          qr.matrixR().topLeftCorner(ns, ns).triangularView<Eigen::Upper>().solve(
              Eigen::MatrixXd::Identity(ns, ns));
      varianceSeen.resize(ns);
      for (Eigen::Index k = 0; k < ns; ++k)
        varianceSeen[qr.colsPermutation().indices()[k]] = Rinv.row(k).squaredNorm();
    }
  } else {
    // N = AsᵀAs + w²I is positive definite: its Cholesky factor L gives the solve and
    // diag(N⁻¹) = the column norms² of L⁻¹. Its condition is at most (σ_max² + w²) / w² (the
    // prior bounds it), so the normal equations lose nothing a caller sees (tested against the
    // SVD's solution in tests/capture/accelerometers_test.cpp).
    Eigen::MatrixXd N(ns, ns);
    N.setZero();
    N.selfadjointView<Eigen::Lower>().rankUpdate(As.transpose());
    N.diagonal().array() += priorWeight * priorWeight;
    const Eigen::LLT<Eigen::MatrixXd> llt(N);
    SINEW_ASSERT(llt.info() == Eigen::Success);
    d = llt.solve(As.transpose() * b);
    if (options.diagnostics) {
      const Eigen::MatrixXd Linv = llt.matrixL().solve(Eigen::MatrixXd::Identity(ns, ns));
      varianceSeen = Linv.colwise().squaredNorm().transpose();
    }
  }
  for (Eigen::Index k = 0; k < ns; ++k) out.udot[seen[k]] += d[k];
  if (options.diagnostics)
    for (Eigen::Index k = 0; k < ns; ++k) out.variance[seen[k]] = varianceSeen[k];
  return out;
}

}  // namespace sinew
