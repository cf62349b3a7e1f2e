// spline.h: interpolating cubic spline through (x_i, y_i), with value, first and second derivative.
// Used to resample angles to other sample times and to get q, qdot, qddot at arbitrary times.
// Knots x must be finite and strictly increasing (n >= 2); evaluation outside [x_0, x_{n-1}] is an
// InputError (no silent extrapolation). End conditions: natural (S'' = 0 at both ends), not-a-knot
// (S''' continuous at x_1 and x_{n-2}; reproduces any cubic exactly) and clamped (given S' at the
// ends). With n = 2 natural and not-a-knot give the straight line, with n = 3 not-a-knot gives the
// parabola. Units are the caller's; derivatives are per unit of x.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sinew {

/** The input check of every spline through samples (CubicSpline, and problems/forward_dynamics.h's
 * SplineTable in its cubic, quintic and one-sample forms): throws InputError, naming the knot,
 * unless x holds at least minKnots finite, strictly increasing knots and y (n x k) one finite row
 * per knot. `what` starts the message ("cubic spline"). */
void checkSplineSamples(const std::string& what, const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                        Eigen::Index minKnots);

enum class SplineEnd { natural, notAKnot, clamped };

class CubicSpline {
 public:
  // Throws InputError on fewer than 2 knots, size mismatch, non-finite values or x not increasing.
  // slopeStart and slopeEnd are used only with SplineEnd::clamped.
  CubicSpline(Eigen::VectorXd x, Eigen::VectorXd y, SplineEnd end = SplineEnd::natural,
              double slopeStart = 0.0, double slopeEnd = 0.0);

  double value(double x) const;
  double firstDerivative(double x) const;
  double secondDerivative(double x) const;
  // Vectorised forms: one result per entry of x.
  Eigen::VectorXd value(const Eigen::VectorXd& x) const;
  Eigen::VectorXd firstDerivative(const Eigen::VectorXd& x) const;
  Eigen::VectorXd secondDerivative(const Eigen::VectorXd& x) const;

  /** S''(x_i) at the knots (n), which with the knots and values define the spline: for a
   * representation of one's own (model/functions.h keeps per-piece coefficients). */
  const Eigen::VectorXd& knotSecondDerivatives() const { return m_m; }

  double xMin() const { return m_x(0); }
  double xMax() const { return m_x(m_x.size() - 1); }

  /** The splines through each column of y (n x k) at the same knots, as CubicSpline(x, y.col(j),
   * ...) gives them (same checks and messages), with one factorisation of the system (it depends
   * on the knots only) for all columns: a trial's coordinates are a hundred columns over the same
   * sample times. */
  static std::vector<CubicSpline> columns(const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                                          SplineEnd end = SplineEnd::natural,
                                          double slopeStart = 0.0, double slopeEnd = 0.0);

  /** The knots' second derivatives (n x k) of the splines through each column of y, for samples
   * that passed checkSplineSamples (n >= 2): for a representation of one's own that keeps only
   * these (SplineTable), without building the splines. */
  static Eigen::MatrixXd solveSecondDerivatives(const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                                                SplineEnd end = SplineEnd::natural,
                                                double slopeStart = 0.0, double slopeEnd = 0.0);

 private:
  CubicSpline() = default;

  // Index i of the interval [x_i, x_{i+1}] holding x; throws InputError outside the knot range.
  int findInterval(double x) const;

  Eigen::VectorXd m_x;  // (n) knots
  Eigen::VectorXd m_y;  // (n) values at the knots
  Eigen::VectorXd m_m;  // (n) second derivatives S''(x_i), which define the spline
};

}  // namespace sinew
