// spline.cpp: cubic spline in the second-derivative form S''(x_i) = M_i (de Boor, "A Practical
// Guide to Splines", ch. IV). The end conditions make the system non-tridiagonal (not-a-knot
// couples M_0..M_2) and a uniform grid makes the eliminated tridiagonal form singular without
// pivoting, so we solve the n x n system with a pivoting sparse LU: n is at most a few thousand
// samples.
#include "base/spline.h"

#include "base/errors.h"

#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

namespace sinew {

void checkSplineSamples(const std::string& what, const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                        Eigen::Index minKnots) {
  const Eigen::Index n = x.size();
  if (n < minKnots)
    throw InputError(what + ": needs at least " + std::to_string(minKnots) + " knots, got " +
                     std::to_string(n));
  if (y.rows() != n) {
    throw InputError(what + ": " + std::to_string(n) + " knots but " + std::to_string(y.rows()) +
                     " values");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < y.cols(); ++j) {
      if (!std::isfinite(x(i)) || !std::isfinite(y(i, j))) {
        std::ostringstream msg;
        msg << what << ": non-finite knot " << i << " (x=" << x(i) << ", y=" << y(i, j) << ")";
        throw InputError(msg.str());
      }
    }
    if (i > 0 && !(x(i) > x(i - 1))) {
      std::ostringstream msg;
      msg.precision(17);
      msg << what << ": knots not strictly increasing at " << i << " (x=" << x(i - 1) << " then "
          << x(i) << ")";
      throw InputError(msg.str());
    }
  }
}

CubicSpline::CubicSpline(Eigen::VectorXd x, Eigen::VectorXd y, SplineEnd end, double slopeStart,
                         double slopeEnd)
    : m_x(std::move(x)), m_y(std::move(y)) {
  checkSplineSamples("cubic spline", m_x, m_y, 2);
  m_m = solveSecondDerivatives(m_x, m_y, end, slopeStart, slopeEnd);
}

std::vector<CubicSpline> CubicSpline::columns(const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                                              SplineEnd end, double slopeStart, double slopeEnd) {
  checkSplineSamples("cubic spline", x, y, 2);
  const Eigen::MatrixXd m = solveSecondDerivatives(x, y, end, slopeStart, slopeEnd);
  std::vector<CubicSpline> out;
  out.reserve(static_cast<size_t>(y.cols()));
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    CubicSpline s;
    s.m_x = x;
    s.m_y = y.col(j);
    s.m_m = m.col(j);
    out.push_back(std::move(s));
  }
  return out;
}

Eigen::MatrixXd CubicSpline::solveSecondDerivatives(const Eigen::VectorXd& x,
                                                    const Eigen::MatrixXd& y, SplineEnd end,
                                                    double slopeStart, double slopeEnd) {
  const Eigen::Index n = x.size();
  SINEW_ASSERT(n >= 2 && y.rows() == n);                               // checkSplineSamples
  if (end == SplineEnd::notAKnot && n == 2) end = SplineEnd::natural;  // both give the line

  const Eigen::VectorXd h = x.tail(n - 1) - x.head(n - 1);  // (n-1) interval widths
  // (n-1 x k) slopes of the chords
  const Eigen::MatrixXd slope =
      h.cwiseInverse().asDiagonal() * (y.bottomRows(n - 1) - y.topRows(n - 1));
  std::vector<Eigen::Triplet<double>> a;
  a.reserve(3 * n);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, y.cols());
  // Interior rows: continuity of S' at x_i.
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    a.emplace_back(i, i - 1, h(i - 1));
    a.emplace_back(i, i, 2.0 * (h(i - 1) + h(i)));
    a.emplace_back(i, i + 1, h(i));
    rhs.row(i) = 6.0 * (slope.row(i) - slope.row(i - 1));
  }
  const Eigen::Index l = n - 1;
  switch (end) {
    case SplineEnd::natural:
      a.emplace_back(0, 0, 1.0);
      a.emplace_back(l, l, 1.0);
      break;
    case SplineEnd::clamped:
      a.emplace_back(0, 0, 2.0 * h(0));
      a.emplace_back(0, 1, h(0));
      rhs.row(0) = 6.0 * (slope.row(0).array() - slopeStart).matrix();
      a.emplace_back(l, l - 1, h(l - 1));
      a.emplace_back(l, l, 2.0 * h(l - 1));
      rhs.row(l) = 6.0 * (slopeEnd - slope.row(l - 1).array()).matrix();
      break;
    case SplineEnd::notAKnot:
      if (n == 3) {  // one interior knot: the single condition makes the spline a parabola
        a.emplace_back(0, 0, 1.0);
        a.emplace_back(0, 1, -1.0);
        a.emplace_back(l, l, 1.0);
        a.emplace_back(l, l - 1, -1.0);
      } else {  // S''' equal on both sides of x_1 and of x_{n-2}
        a.emplace_back(0, 0, -h(1));
        a.emplace_back(0, 1, h(0) + h(1));
        a.emplace_back(0, 2, -h(0));
        a.emplace_back(l, l - 2, -h(l - 1));
        a.emplace_back(l, l - 1, h(l - 1) + h(l - 2));
        a.emplace_back(l, l, -h(l - 2));
      }
      break;
  }
  Eigen::SparseMatrix<double> mat(n, n);
  mat.setFromTriplets(a.begin(), a.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(mat);
  SINEW_ASSERT(lu.info() == Eigen::Success);  // the system is non-singular for increasing knots
  return lu.solve(rhs);
}

int CubicSpline::findInterval(double x) const {
  const Eigen::Index n = m_x.size();
  if (!(x >= m_x(0) && x <= m_x(n - 1))) {  // also rejects NaN
    std::ostringstream msg;
    msg.precision(17);
    msg << "cubic spline: x=" << x << " outside the knot range [" << m_x(0) << ", " << m_x(n - 1)
        << "]";
    throw InputError(msg.str());
  }
  const double* begin = m_x.data();
  const double* it = std::upper_bound(begin, begin + n, x);
  return static_cast<int>(std::min<Eigen::Index>(it - begin - 1, n - 2));
}

double CubicSpline::value(double x) const {
  const int i = findInterval(x);
  const double h = m_x(i + 1) - m_x(i), t = x - m_x(i);
  const double b = (m_y(i + 1) - m_y(i)) / h - h * (2.0 * m_m(i) + m_m(i + 1)) / 6.0;
  return m_y(i) + t * (b + t * (0.5 * m_m(i) + t * (m_m(i + 1) - m_m(i)) / (6.0 * h)));
}

double CubicSpline::firstDerivative(double x) const {
  const int i = findInterval(x);
  const double h = m_x(i + 1) - m_x(i), t = x - m_x(i);
  const double b = (m_y(i + 1) - m_y(i)) / h - h * (2.0 * m_m(i) + m_m(i + 1)) / 6.0;
  return b + t * (m_m(i) + t * (m_m(i + 1) - m_m(i)) / (2.0 * h));
}

double CubicSpline::secondDerivative(double x) const {
  const int i = findInterval(x);
  const double h = m_x(i + 1) - m_x(i), t = x - m_x(i);
  return m_m(i) + t * (m_m(i + 1) - m_m(i)) / h;
}

Eigen::VectorXd CubicSpline::value(const Eigen::VectorXd& x) const {
  return x.unaryExpr([this](double xi) { return value(xi); });
}

Eigen::VectorXd CubicSpline::firstDerivative(const Eigen::VectorXd& x) const {
  return x.unaryExpr([this](double xi) { return firstDerivative(xi); });
}

Eigen::VectorXd CubicSpline::secondDerivative(const Eigen::VectorXd& x) const {
  return x.unaryExpr([this](double xi) { return secondDerivative(xi); });
}

}  // namespace sinew
