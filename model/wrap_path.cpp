// wrap_path.cpp: see wrap_path.h. Each shape follows the construction of OpenSim 4.3's
// WrapCylinder::wrapLine/_make_spiral_path, WrapSphere::wrapLine and WrapEllipsoid::wrapLine
// (hybrid method)/calcTangentPoint/CalcDistanceOnEllipsoid, with Eberly's closest point on an
// ellipse/ellipsoid (Graphics Gems IV) as OpenSim uses it; written for sinew, step by step where
// a step decides the result (thresholds, sample counts, which candidate is taken). One
// deliberate difference: OpenSim finds the ellipsoid's tangent points by a damped Gauss-Newton
// iteration stopped at a residual of 1e-4; here the same point (the plane, the ellipsoid and
// the polar plane of the end point meet there) comes in closed form, the root nearer OpenSim's
// starting point. Everything is written once over a scalar type and evaluated with forward-mode
// derivatives in the six coordinates of p1 and p2; the branches are taken on the values. The
// iterations run in plain doubles: the cylinder's tangent slides (their derivatives by a reverse
// sweep, each slide being affine in the two heights) and the ellipsoid's fan and chord sum.
#include "model/wrap_path.h"

#include <unsupported/Eigen/AutoDiff>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace sinew {
namespace {

using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

inline double val(double x) { return x; }
inline double val(const AD& x) { return x.value(); }
template <class T>
Eigen::Vector3d value(const V3<T>& x) {
  return Eigen::Vector3d(val(x[0]), val(x[1]), val(x[2]));
}

// OpenSim's SimmMacros: ROUNDOFF_ERROR and DSIGN (0 counts as positive)
constexpr double kRoundoff = 2e-13;
inline int dsign(double x) { return x >= 0.0 ? 1 : -1; }

template <class T>
V3<T> normalizedOrZero(const V3<T>& v) {
  const T n = v.norm();
  return val(n) > 0 ? V3<T>(v / n) : V3<T>(V3<T>::Zero());
}

template <class T>
struct Result {
  bool wrapped = false, mandatory = false, inside = false;
  V3<T> r1 = V3<T>::Zero(), r2 = V3<T>::Zero();
  T arc = T(0.0);
};

// ---------------------------------------------------------------------------------------------
// Closest points (Eberly): the point x on the ellipse (x/a)² + (y/b)² = 1 closest to (u, v) is
// x = a²u/(t+a²), y = b²v/(t+b²) with t the root of P²Q² − a²u²Q² − b²v²P² (P = t+a², Q = t+b²),
// by Newton from 0 inside, from max(a, b)·|(u, v)| outside; points on an axis are closed forms.

template <class T>
void closestOnEllipse(double a, double b, const T& u, const T& v, T& x, T& y) {
  using std::abs;
  using std::sqrt;
  const bool nearX = std::abs(val(u)) <= kRoundoff, nearY = std::abs(val(v)) <= kRoundoff;
  const double a2 = a * a, b2 = b * b;
  if (nearX && nearY) {
    if (a < b) {
      x = T(val(u) < 0 ? -a : a);
      y = v;
    } else {
      x = u;
      y = T(val(v) < 0 ? -b : b);
    }
    return;
  }
  if (nearX) {
    if (a >= b || std::abs(val(v)) >= b - a2 / b) {
      x = u;
      y = T(val(v) >= 0 ? b : -b);
    } else {
      y = b2 * v / (b2 - a2);
      x = a * sqrt(abs(1.0 - (y / b) * (y / b)));
    }
    return;
  }
  if (nearY) {
    if (b >= a || std::abs(val(u)) >= a - b2 / a) {
      x = T(val(u) >= 0 ? a : -a);
      y = v;
    } else {
      x = a2 * u / (a2 - b2);
      y = b * sqrt(abs(1.0 - (x / a) * (x / a)));
    }
    return;
  }
  // Newton with the iterate's derivatives in (u, v) alone (OpenSim's length is a function of
  // the iterate it stops at, a little off the root, so the root's implicit derivative would be
  // a little off too); the six-coordinate derivatives follow by the chain rule
  using D2 = Eigen::AutoDiffScalar<Eigen::Vector2d>;
  const D2 uu(val(u), 2, 0), vv(val(v), 2, 1);
  const D2 a2u2 = a2 * uu * uu, b2v2 = b2 * vv * vv;
  D2 t = (val(u) / a) * (val(u) / a) + (val(v) / b) * (val(v) / b) < 1.0
             ? D2(0.0, Eigen::Vector2d::Zero())
             : D2(std::max(a, b) * sqrt(uu * uu + vv * vv));
  D2 P = t + a2, Q = t + b2;
  for (int i = 0; i < 64; ++i) {
    P = t + a2;
    Q = t + b2;
    const D2 f = P * P * Q * Q - a2u2 * Q * Q - b2v2 * P * P;
    if (std::abs(f.value()) < 1e-9) break;
    t -= f / (2.0 * (P * Q * (P + Q) - a2u2 * Q - b2v2 * P));
  }
  const D2 xd = a2 * uu / P, yd = b2 * vv / Q;
  x = xd.value() + xd.derivatives()[0] * (u - val(u)) + xd.derivatives()[1] * (v - val(v));
  y = yd.value() + yd.derivatives()[0] * (u - val(u)) + yd.derivatives()[1] * (v - val(v));
}

/** The point of the ellipsoid with semi-axes `a` closest to `p`; `axis` >= 0 reduces it to the
 * ellipse in the plane where that coordinate is p's (OpenSim passes it when p lies in that
 * coordinate plane), -1 lets a coordinate within round-off of 0 choose it (the narrowest such
 * cross-section when several do). */
template <class T>
V3<T> closestOnEllipsoid(const Eigen::Vector3d& a, const V3<T>& p, int axis) {
  using std::sqrt;
  if (axis < 0) {
    double narrowest = INFINITY;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(val(p[i])) > kRoundoff) continue;
      const double sum = a.sum() - a[i];
      if (sum < narrowest) {
        narrowest = sum;
        axis = i;
      }
    }
  }
  V3<T> x = p;
  if (axis == 0) {
    closestOnEllipse(a[1], a[2], p[1], p[2], x[1], x[2]);
    return x;
  }
  if (axis == 1) {
    closestOnEllipse(a[2], a[0], p[2], p[0], x[2], x[0]);
    return x;
  }
  if (axis == 2) {
    closestOnEllipse(a[0], a[1], p[0], p[1], x[0], x[1]);
    return x;
  }
  // as for the ellipse: Newton with the iterate's derivatives in p alone, then the chain rule
  using D3 = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  const Eigen::Vector3d a2 = a.cwiseProduct(a), pv = value(p);
  const D3 u(pv[0], 3, 0), v(pv[1], 3, 1), w(pv[2], 3, 2);
  const D3 a2u2 = a2[0] * u * u, b2v2 = a2[1] * v * v, c2w2 = a2[2] * w * w;
  D3 t = pv.cwiseQuotient(a).squaredNorm() < 1.0 ? D3(0.0, Eigen::Vector3d::Zero())
                                                 : D3(a.maxCoeff() * sqrt(u * u + v * v + w * w));
  for (int i = 0; i < 64; ++i) {
    const D3 P = t + a2[0], Q = t + a2[1], R = t + a2[2];
    const D3 f =
        P * P * Q * Q * R * R - a2u2 * Q * Q * R * R - b2v2 * P * P * R * R - c2w2 * P * P * Q * Q;
    if (std::abs(f.value()) < 1e-9 || i == 63) {
      const D3 xd[3] = {a2[0] * u / P, a2[1] * v / Q, a2[2] * w / R};
      for (int k = 0; k < 3; ++k) {
        x[k] = T(xd[k].value());
        for (int j = 0; j < 3; ++j) x[k] += xd[k].derivatives()[j] * (p[j] - pv[j]);
      }
      return x;
    }
    t -= f / (2.0 * (P * Q * R * (Q * R + P * R + P * Q) - a2u2 * Q * R * (Q + R) -
                     b2v2 * P * R * (P + R) - c2w2 * P * Q * (P + Q)));
  }
  return x;
}

// ---------------------------------------------------------------------------------------------
// Ellipsoid (WrapEllipsoid::wrapLine, hybrid method). Coordinates are scaled by 3/(a+b+c) as
// OpenSim scales them, since its thresholds are in those units.

constexpr double kMuBlendMin = 0.7073;  // below: the fan alone
constexpr double kMuBlendMax = 0.9;     // above: the axial ("Frans") point alone
constexpr int kFanSamples = 300;
constexpr double kSvBoundaryBlend = 0.3;
constexpr double kSegment = 0.001;  // m, OpenSim's desiredSegLength over the ellipsoid

/** The point of the ellipse cut by the plane n·x + n4 = 0 where a line from p (in the plane)
 * touches it: also on the polar plane (p/a²)·x = 1; of the two, the one nearer `start`. */
template <class T>
V3<T> tangentInPlane(const Eigen::Vector3d& a, const V3<T>& p, const V3<T>& n, const T& n4,
                     const Eigen::Vector3d& start) {
  using std::sqrt;
  const V3<T> g = p.cwiseQuotient(a.cwiseProduct(a).cast<T>());
  const V3<T> d = n.cross(g);
  // a point of both planes: x0 = α n + β g with n·x0 = −n4, g·x0 = 1
  const T nn = n.dot(n), ng = n.dot(g), gg = g.dot(g), det = nn * gg - ng * ng;
  const T alpha = (-n4 * gg - ng) / det, beta = (nn + n4 * ng) / det;
  const V3<T> x0 = alpha * n + beta * g;
  const V3<T> xa = x0.cwiseQuotient(a.cast<T>()), da = d.cwiseQuotient(a.cast<T>());
  const T A = da.squaredNorm(), B = 2.0 * xa.dot(da), C = xa.squaredNorm() - 1.0;
  const T disc = B * B - 4.0 * A * C;
  const T root = val(disc) > 0.0 ? T(sqrt(disc)) : T(0.0);
  const V3<T> xp = x0 + ((-B + root) / (2.0 * A)) * d, xm = x0 + ((-B - root) / (2.0 * A)) * d;
  const Eigen::Vector3d vp(val(xp[0]), val(xp[1]), val(xp[2])),
      vm(val(xm[0]), val(xm[1]), val(xm[2]));
  return (vp - start).squaredNorm() <= (vm - start).squaredNorm() ? xp : xm;
}

/** A quantity in the scalar type from its value and its partial derivatives in `n` parameters
 * given in the scalar type: the chain rule's last step. */
inline double fromPartials(double value, const double*, const double*, int) { return value; }
inline AD fromPartials(double value, const double* partial, const AD* param, int n) {
  AD r(value, Eigen::Matrix<double, 6, 1>::Zero());
  for (int i = 0; i < n; ++i) r.derivatives() += partial[i] * param[i].derivatives();
  return r;
}

/** CalcDistanceOnEllipsoid: the polyline r1 -> r2 over the ellipse in the plane (vs, vs4),
 * int(|r1 − r2| / 1 mm) chords (at most 499), its points where rays from a0 (the plane's
 * crossing of the coordinate axis most normal to it) at equal angle steps meet the surface.
 * The sum runs in the plane's coordinates (e1 = a0 -> r1, e2 ⟂ e1) in plain doubles, with the
 * partial derivatives in its ten parameters by a reverse sweep; the parameters carry the rest. */
template <class T>
T chordSumOnEllipsoid(const Eigen::Vector3d& a, double factor, const V3<T>& r1, const V3<T>& r2,
                      const V3<T>& vs, const T& vs4, bool farSide, Eigen::Vector3d* first,
                      Eigen::Vector3d* last, int* interior) {
  using std::acos;
  const T chord = (r1 - r2).norm();
  if (interior) *interior = 0;
  if (val(chord) / factor < kSegment) return chord;
  const int n = std::min(static_cast<int>(val(chord) / factor / kSegment), 499);
  if (interior) *interior = n - 1;
  int imax = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(val(vs[i])) > std::abs(val(vs[imax]))) imax = i;
  V3<T> a0 = V3<T>::Zero();
  a0[imax] = -vs4 / vs[imax];
  const V3<T> d1 = r1 - a0, d2 = r2 - a0;
  const T rho1 = d1.norm();
  const V3<T> e1 = d1 / rho1, u2 = d2.normalized();
  const T dot = e1.dot(u2);
  const T phi0 = acos(val(dot) > 1.0 ? T(1.0) : val(dot) < -1.0 ? T(-1.0) : dot);
  const V3<T> e2 = e1.cross(u2).normalized().cross(e1);
  // a point c e1 + s e2 of a ray meets the surface at m(c, s) along it: the positive root of
  // aa m² + bb m + cc = 0, aa = A11 c² + 2 A12 c s + A22 s², bb = 2 (B1 c + B2 s)
  const V3<T> ea = e1.cwiseQuotient(a.cast<T>()), fa = e2.cwiseQuotient(a.cast<T>()),
              oa = a0.cwiseQuotient(a.cast<T>());
  const T param[10] = {farSide ? T(-(2 * M_PI - phi0) / double(n)) : T(phi0 / double(n)),
                       ea.squaredNorm(),
                       ea.dot(fa),
                       fa.squaredNorm(),
                       ea.dot(oa),
                       fa.dot(oa),
                       oa.squaredNorm() - 1.0,
                       rho1,
                       d2.dot(e1),
                       d2.dot(e2)};
  double p[10];
  for (int i = 0; i < 10; ++i) p[i] = val(param[i]);
  const double dphi = p[0], A11 = p[1], A12 = p[2], A22 = p[3], B1 = p[4], B2 = p[5], cc = p[6];
  // forward: the interior points (x_i, y_i), i = 1 .. n−1, between (ρ1, 0) and r2's (x2, y2)
  thread_local std::vector<double> xs, ys, ms, cs, ss, sq;
  xs.resize(n + 1), ys.resize(n + 1), ms.resize(n + 1), cs.resize(n + 1), ss.resize(n + 1);
  sq.resize(n + 1);
  xs[0] = p[7], ys[0] = 0.0, xs[n] = p[8], ys[n] = p[9];
  // cos and sin of i·dphi by rotating one step at a time (rounding ~1e-16 per step)
  const double cstep = std::cos(dphi), sstep = std::sin(dphi);
  double c = 1.0, s = 0.0;
  for (int i = 1; i < n; ++i) {
    const double cn = c * cstep - s * sstep;
    s = s * cstep + c * sstep;
    c = cn;
    const double aa = A11 * c * c + 2 * A12 * c * s + A22 * s * s, bb = 2 * (B1 * c + B2 * s);
    const double root = std::sqrt(bb * bb - 4 * aa * cc), m = (-bb + root) / (2 * aa);
    cs[i] = c, ss[i] = s, ms[i] = m, sq[i] = root;
    xs[i] = m * c, ys[i] = m * s;
  }
  double length = 0.0;
  double g[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  thread_local std::vector<double> gx, gy;
  gx.assign(n + 1, 0.0), gy.assign(n + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    const double dx = xs[i + 1] - xs[i], dy = ys[i + 1] - ys[i], l = std::sqrt(dx * dx + dy * dy);
    length += l;
    gx[i + 1] += dx / l, gy[i + 1] += dy / l, gx[i] -= dx / l, gy[i] -= dy / l;
  }
  g[7] = gx[0], g[8] = gx[n], g[9] = gy[n];
  // reverse: each interior point's pull back onto dphi and the ray coefficients
  for (int i = 1; i < n; ++i) {
    const double c = cs[i], s = ss[i], m = ms[i], root = sq[i];
    const double aa = A11 * c * c + 2 * A12 * c * s + A22 * s * s, bb = 2 * (B1 * c + B2 * s);
    const double gm = gx[i] * c + gy[i] * s;
    const double dmdb = (-1.0 + bb / root) / (2 * aa), dmda = -cc / (aa * root) - m / aa,
                 dmdc = -1.0 / root;
    double gc = gx[i] * m, gs = gy[i] * m;
    gc += gm * (dmda * (2 * A11 * c + 2 * A12 * s) + dmdb * 2 * B1);
    gs += gm * (dmda * (2 * A12 * c + 2 * A22 * s) + dmdb * 2 * B2);
    g[0] += i * (-gc * s + gs * c);
    g[1] += gm * dmda * c * c;
    g[2] += gm * dmda * 2 * c * s;
    g[3] += gm * dmda * s * s;
    g[4] += gm * dmdb * 2 * c;
    g[5] += gm * dmdb * 2 * s;
    g[6] += gm * dmdc;
  }
  const auto at = [&](int i) {
    const Eigen::Vector3d o(val(a0[0]), val(a0[1]), val(a0[2])),
        u(val(e1[0]), val(e1[1]), val(e1[2])), v(val(e2[0]), val(e2[1]), val(e2[2]));
    return (o + xs[i] * u + ys[i] * v).eval();
  };
  if (first && n > 1) *first = at(1);
  if (last && n > 1) *last = at(n - 1);
  return fromPartials(length, g, param, 10);
}

/** The fan: the sum over the points r1 + (i/300)(r2 − r1), i = 1 .. 298, of the unit vector from
 * each to its closest surface point. In plain doubles, each closest point's Newton started
 * from the previous sample's root and run to convergence (OpenSim starts each from 0 and stops
 * at |f| < 1e-9: the same root within that tolerance), the derivatives by the implicit function
 * theorem accumulated into the sum's Jacobians in r1 and r2. */
template <class T>
V3<T> fanSum(const Eigen::Vector3d& a, const V3<T>& R1, const V3<T>& R2) {
  const Eigen::Vector3d r1 = value(R1), r2 = value(R2), a2 = a.cwiseProduct(a);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d M1 = Eigen::Matrix3d::Zero(), M2 = Eigen::Matrix3d::Zero();
  double t = 0.0;
  for (int i = 1; i < kFanSamples - 1; ++i) {
    const double s = double(i) / kFanSamples;
    const Eigen::Vector3d x = r1 + s * (r2 - r1);
    Eigen::Vector3d c;
    Eigen::Matrix3d J;  // ∂c/∂x
    if ((x.array().abs() <= kRoundoff).any()) {
      // a coordinate plane: OpenSim's 2D special case (values only; a measure-zero case)
      c = closestOnEllipsoid<double>(a, x, -1);
      J.setZero();
    } else {
      // g(t) = Σ a²x²/(t + a²)² − 1 = 0, t > −min a² (inside: t < 0), Newton from the last root
      const Eigen::Array3d ax2 = a2.array() * x.array().square();
      for (int it = 0; it < 50; ++it) {
        const Eigen::Array3d q = 1.0 / (t + a2.array());
        const double g = (ax2 * q * q).sum() - 1.0, gt = -2.0 * (ax2 * q * q * q).sum();
        const double step = g / gt;
        t = std::max(t - step, 0.5 * (t - a2.minCoeff()));  // stay right of the pole
        if (std::abs(step) < 1e-15 * (1.0 + std::abs(t))) break;
      }
      const Eigen::Array3d q = 1.0 / (t + a2.array());
      c = (a2.array() * x.array() * q).matrix();
      const double gt = -2.0 * (ax2 * q * q * q).sum();
      const Eigen::Vector3d gx = (2.0 * a2.array() * x.array() * q * q).matrix();
      const Eigen::Vector3d dcdt = (-a2.array() * x.array() * q * q).matrix();
      J = (a2.array() * q).matrix().asDiagonal();
      J -= dcdt * (gx / gt).transpose();
    }
    const Eigen::Vector3d d = c - x;
    const double n = d.norm();
    const Eigen::Vector3d u = d / n;
    // ∂u/∂x = (I − uuᵀ)(J − I)/|d|
    const Eigen::Matrix3d du =
        (Eigen::Matrix3d::Identity() - u * u.transpose()) * (J - Eigen::Matrix3d::Identity()) / n;
    sum += u;
    M1 += (1.0 - s) * du;
    M2 += s * du;
  }
  V3<T> out;
  for (int k = 0; k < 3; ++k) {
    out[k] = T(sum[k]);
    for (int j = 0; j < 3; ++j) out[k] += M1(k, j) * (R1[j] - r1[j]) + M2(k, j) * (R2[j] - r2[j]);
  }
  return out;
}

template <class T>
Result<T> ellipsoidWrap(const WrapObject& w, const V3<T>& P1, const V3<T>& P2, bool decideOnly) {
  using std::sqrt;
  Result<T> out;
  const double factor = 3.0 / w.dimensions.sum();
  const Eigen::Vector3d a = w.dimensions * factor;
  const V3<T> p1 = P1 * factor, p2 = P2 * factor;
  const double p1e = val(p1.cwiseQuotient(a.cast<T>()).squaredNorm()) - 1.0;
  const double p2e = val(p2.cwiseQuotient(a.cast<T>()).squaredNorm()) - 1.0;
  if (p1e < -0.0001 || p2e < -0.0001) {
    out.inside = true;
    return out;
  }
  const V3<T> p1p2 = p1 - p2;
  if (std::abs(val(p1.normalized().dot(p2.normalized())) - 1.0) < 0.0001) return out;
  // the straight line must cut the ellipsoid between p1 and p2
  const V3<T> f1 = p1p2.cwiseQuotient(a.cast<T>()), f2 = p2.cwiseQuotient(a.cast<T>());
  const T aa = f1.squaredNorm(), bb = 2.0 * f1.dot(f2), cc = f2.squaredNorm() - 1.0;
  const T disc = bb * bb - 4.0 * aa * cc;
  if (val(disc) < 0.0) return out;
  const T l1 = (-bb + sqrt(disc)) / (2.0 * aa), l2 = (-bb - sqrt(disc)) / (2.0 * aa);
  if (!(0.0 < val(l1) && val(l1) < 1.0) || !(0.0 < val(l2) && val(l2) < 1.0)) return out;
  if (decideOnly) {
    out.wrapped = true;
    return out;
  }
  const V3<T> r1 = p2 + l1 * p1p2, r2 = p2 + l2 * p1p2, r1r2 = r2 - r1;

  // c1, the surface point that fixes the wrapping plane: the axial point where the line crosses
  // the coordinate plane most normal to it (closest surface point in that plane), the fan (the
  // mean direction from the chord's points to their closest surface points), or a blend
  using std::abs;
  V3<T> mu = p1p2.normalized();
  int best = 0;
  for (int i = 0; i < 3; ++i) mu[i] = abs(mu[i]);
  for (int i = 1; i < 3; ++i)
    if (val(mu[i]) > val(mu[best])) best = i;
  // the blend weights move with the line's direction: they are part of the length's gradient
  T muBest = mu[best];
  const T tBest = -r1[best] / r1r2[best];
  V3<T> c1 = V3<T>::Zero();
  if (val(muBest) > kMuBlendMin) {
    const double t = val(tBest);
    T s = T(1.0);
    if (t < 0.0 || t > 1.0) {
      s = T(0.0);
    } else if (t < kSvBoundaryBlend) {
      s = tBest / kSvBoundaryBlend;
    } else if (t > 1.0 - kSvBoundaryBlend) {
      s = (1.0 - tBest) / kSvBoundaryBlend;
    }
    if (val(s) < 1.0) muBest = kMuBlendMin + s * (muBest - kMuBlendMin);
  }
  if (val(muBest) > kMuBlendMin) c1 = closestOnEllipsoid<T>(a, V3<T>(r1 + tBest * r1r2), best);
  bool fanWeighed = false;
  T fanWeight = T(0.0);
  if (val(muBest) < kMuBlendMax) {
    const V3<T> sum = fanSum<T>(a, r1, r2);
    const V3<T> fan = closestOnEllipsoid<T>(a, V3<T>(r1 + 0.5 * r1r2 + sum.normalized()), -1);
    fanWeighed = true;
    if (val(muBest) <= kMuBlendMin) {
      c1 = fan;
      fanWeight = T(1.0);
    } else {
      const T tt = (muBest - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
      c1 = closestOnEllipsoid<T>(a, V3<T>(tt * c1 + (1.0 - tt) * fan), -1);
      fanWeight = 1.0 - tt;
    }
  }
  Eigen::Vector3d start(val(c1[0]), val(c1[1]), val(c1[2]));
  // on a constrained ellipsoid, c1 on the inactive side is mirrored to the active one (and,
  // as far as the fan weighs, pulled towards the plane between them)
  const int axis = w.quadrantAxis, sign = w.quadrantSign;
  if (axis >= 0 && dsign(val(c1[axis])) != sign) {
    c1[axis] = -c1[axis];
    start = Eigen::Vector3d(val(c1[0]), val(c1[1]), val(c1[2]));
    if (!fanWeighed) fanWeight = 1.0 - (muBest - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
    if (val(fanWeight) > 1.0) fanWeight = T(1.0);
    if (val(fanWeight) > 0.0) {
      c1[axis] *= 1.0 - fanWeight;
      c1 = closestOnEllipsoid<T>(a, c1, -1);
    }
  }
  // the wrapping plane through p1, p2 and c1; the tangent points in it
  const V3<T> vs = p1p2.cross(V3<T>(p1 - c1)).normalized();
  const T vs4 = -vs.dot(c1);
  out.r1 = std::abs(p1e) < 0.0001 ? p1 : tangentInPlane<T>(a, p1, vs, vs4, start);
  out.r2 = std::abs(p2e) < 0.0001 ? p2 : tangentInPlane<T>(a, p2, vs, vs4, start);
  Eigen::Vector3d w1, w2;
  int interior = 0;
  out.arc = chordSumOnEllipsoid<T>(a, factor, out.r1, out.r2, vs, vs4, false, &w1, &w2, &interior);
  if (axis >= 0 && interior > 0) {
    // the short way round doubles back at an end: OpenSim goes the long way round instead
    const auto dir = [](const V3<T>& from, const Eigen::Vector3d& to) {
      return (to - Eigen::Vector3d(val(from[0]), val(from[1]), val(from[2]))).normalized();
    };
    if (dir(out.r1, value(p1)).dot(dir(out.r1, w1)) > 0.0 ||
        dir(out.r2, value(p2)).dot(dir(out.r2, w2)) > 0.0)
      out.arc = chordSumOnEllipsoid<T>(a, factor, out.r1, out.r2, vs, vs4, true, nullptr, nullptr,
                                       nullptr);
  }
  out.r1 /= factor;
  out.r2 /= factor;
  out.arc /= factor;
  out.wrapped = out.mandatory = true;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Sphere (WrapSphere::wrapLine): wraps only when the straight line cuts the sphere; the arc is
// the great circle between the tangent points in the plane of p1, p2 and the centre.

template <class T>
Result<T> sphereWrap(const WrapObject& w, const V3<T>& p1, const V3<T>& p2) {
  using std::acos;
  using std::asin;
  using std::cos;
  using std::sqrt;
  Result<T> out;
  const double R = w.radius;
  if (val(p1.norm()) < R || val(p2.norm()) < R) {
    out.inside = true;
    return out;
  }
  const V3<T> ri = p1 - p2, mp = -p2;
  const T qa = ri.dot(ri), qb = -2.0 * mp.dot(ri), qc = mp.dot(mp) - R * R;
  const T disc = qb * qb - 4.0 * qa * qc;
  if (val(disc) < 0.0) return out;
  const double l1 = val((-qb + sqrt(disc)) / (2.0 * qa)), l2 = val((-qb - sqrt(disc)) / (2.0 * qa));
  if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0) || l1 < l2) return out;
  const V3<T> dir12 = ri.normalized();
  const V3<T> hp2 = dir12.cross(V3<T>(p2.normalized()));
  // OpenSim reuses the previous evaluation's tangent points when the line passes through the
  // centre, where the side is undefined; no wrap is the stateless choice
  if (val(hp2.norm()) < 0.00001) return out;
  out.wrapped = true;
  const V3<T> n = hp2.normalized();
  // each end's two tangent points, in the plane normal to n
  const auto tangents = [&](const V3<T>& p, V3<T>& ta, V3<T>& tb) {
    const V3<T> y = (-p).normalized(), z = n.cross(y);
    const T d = p.norm(), ang = asin(R / d), along = d * cos(ang);
    ta = p + along * (cos(ang) * y - sin(ang) * z);
    tb = p + along * (cos(ang) * y + sin(ang) * z);
  };
  V3<T> r1a, r1b, r2a, r2b;
  tangents(p1, r1a, r1b);
  tangents(p2, r2a, r2b);
  const V3<T> r1am = r1a.normalized(), r1bm = r1b.normalized(), r2am = r2a.normalized(),
              r2bm = r2b.normalized();
  const double j1 = val(r1am.dot(r2am)), j2 = val(r1am.dot(r2bm)), j3 = val(r1bm.dot(r2am)),
               j4 = val(r1bm.dot(r2bm));
  V3<T>*o1, *o2;  // the candidates not taken
  if (j1 > j2 && j1 > j3 && j1 > j4) {
    out.r1 = r1a, out.r2 = r2a, o1 = &r1b, o2 = &r2b;
  } else if (j2 > j3 && j2 > j4) {
    out.r1 = r1a, out.r2 = r2b, o1 = &r1b, o2 = &r2a;
  } else if (j3 > j4) {
    out.r1 = r1b, out.r2 = r2a, o1 = &r1a, o2 = &r2b;
  } else {
    out.r1 = r1b, out.r2 = r2b, o1 = &r1a, o2 = &r2a;
  }
  bool farSide = false;
  const int axis = w.quadrantAxis, sign = w.quadrantSign;
  if (axis >= 0) {
    const int s1 = dsign(val(p1[axis])), s2 = dsign(val(p2[axis]));
    if (s1 == sign || s2 == sign) {
      // the closest point of the line to the centre, along p2 -> p1 reversed
      const double tt = val(p1.dot(dir12));
      const V3<T> mm = p1 - p1.dot(dir12) * dir12;
      if (val(mm.squaredNorm()) < R * R && tt > 0.0 && tt < 1.0) {
        out.mandatory = true;
      } else if (!(s1 != s2 && dsign(val(mm[axis])) != sign)) {
        return Result<T>();
      }
    }
    if (s1 != sign || s2 != sign) {
      const V3<T> towards = (-p1 - p2).normalized();
      if (val(r1am.dot(towards)) > val(r1bm.dot(towards))) {
        out.r1 = r1a, o1 = &r1b;
      } else {
        out.r1 = r1b, o1 = &r1a;
      }
      if (val(r2am.dot(towards)) > val(r2bm.dot(towards))) {
        out.r2 = r2a, o2 = &r2b;
      } else {
        out.r2 = r2b, o2 = &r2a;
      }
      const V3<T> musc = (out.r1 - p1) + (out.r2 - p2);
      if (val(musc[axis]) * sign < 0.0) {
        out.r1 = *o1;
        out.r2 = *o2;
      }
      const V3<T> musc2 = (out.r1 - p1) + (out.r2 - p2), sumR = out.r1 + out.r2;
      farSide = val(sumR.dot(musc2)) < 0.0;
    }
  }
  const T c = out.r1.normalized().dot(out.r2.normalized());
  T angle = acos(val(c) > 1.0 ? T(1.0) : c);
  // OpenSim's far-side arc carries a negative sign (its length is −R(2π − angle))
  if (farSide) angle = -(2 * M_PI - angle);
  out.arc = R * angle;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Cylinder (WrapCylinder::wrapLine and _make_spiral_path): axis z, centred, length w.length.

constexpr double kTangency = 0.1 * M_PI / 180;  // OpenSim's TANGENCY_THRESHOLD
constexpr double kCylinderSegment = 0.002;      // m, its spiral's sample spacing

/** Closest points of the lines p1 + s(p2 − p1) and p3 + t(p4 − p3); false when parallel. */
template <class T>
bool closestOfLines(const V3<T>& p1, const V3<T>& p2, const V3<T>& p3, const V3<T>& p4, V3<T>& q1,
                    T& s, V3<T>& q2, T& t) {
  const V3<T> d1 = p2 - p1, d2 = p4 - p3;
  const T m1 = d1.norm(), m2 = d2.norm();
  const V3<T> e1 = d1 / m1, e2 = d2 / m2, cr = e1.cross(e2);
  const T denom = cr.squaredNorm();
  if (std::abs(val(denom)) <= kRoundoff) return false;
  const V3<T> w = p3 - p1;
  t = w.cross(e1).dot(cr) / denom;
  s = w.cross(e2).dot(cr) / denom;
  q2 = p3 + t * e2;
  q1 = p1 + s * e1;
  s /= m1;
  t /= m2;
  return true;
}

/** A point t ∈ [0, 1] of the way along the spiral from r1 (angle sense·t·θ about `ax`). */
template <class T>
V3<T> spiralPoint(double R, const V3<T>& r1a, const V3<T>& axial, const V3<T>& ax, const V3<T>& uu,
                  double sense, double t, const T& theta) {
  using std::cos;
  using std::sin;
  const T ang = sense * t * theta;
  // Rodrigues: uu rotated by ang about the unit axis ax (uu ⟂ ax)
  const V3<T> rotated = cos(ang) * uu + sin(ang) * ax.cross(uu);
  return r1a + R * rotated + t * axial;
}

/** _adjust_tangent_point: when the line pt -> r and the chord r -> w make angles with the axis
 * more than 0.1° apart, r slides along the axis by 1.5 times the way to where pt -> w crosses
 * r's axial line. */
template <class T>
bool adjustTangentPoint(const V3<T>& pt, V3<T>& r, const V3<T>& w) {
  using std::acos;
  const V3<T> dn(T(0.0), T(0.0), T(1.0));
  const V3<T> pr = normalizedOrZero<T>(V3<T>(r - pt)), rw = normalizedOrZero<T>(V3<T>(w - r));
  const double alpha = std::acos(val(pr[2])), omega = std::acos(val(rw[2]));
  if (!(std::abs(alpha - omega) > kTangency)) return false;
  const V3<T> pa = r + (pt - r).dot(dn) * dn, wa = r + (w - r).dot(dn) * dn;
  V3<T> q1, q2;
  T s, t;
  if (!closestOfLines<T>(pt, w, pa, wa, q1, s, q2, t)) return false;
  r += 1.5 * (q2 - r);
  return true;
}

template <class T>
Result<T> cylinderWrap(const WrapObject& w, const V3<T>& p1, const V3<T>& p2, bool decideOnly) {
  using std::acos;
  using std::sqrt;
  Result<T> out;
  const double R = w.radius, halfL = 0.5 * w.length;
  const int axis = w.quadrantAxis, sign = w.quadrantSign;
  const bool constrained = axis >= 0;
  const T rho1 = p1.template head<2>().norm(), rho2 = p2.template head<2>().norm();
  if (val(rho1) * val(rho1) < R * R || val(rho2) * val(rho2) < R * R) {
    out.inside = true;
    return out;
  }
  // what only decides a branch is taken in plain doubles
  const Eigen::Vector3d q1 = value(p1), q2 = value(p2);
  Eigen::Vector3d near12, near00;
  double t12, t00;
  if (!closestOfLines<double>(q1, q2, Eigen::Vector3d(0.0, 0.0, -halfL),
                              Eigen::Vector3d(0.0, 0.0, halfL), near12, t12, near00, t00))
    return out;
  const bool cuts = (near12 - near00).squaredNorm() < R * R && t12 > 0.0 && t12 < 1.0;
  if (!constrained) {
    if (!cuts) return out;
    out.mandatory = true;
  }
  const V3<T> p11(T(0.0), T(0.0), p1[2]), p22(T(0.0), T(0.0), p2[2]);
  const Eigen::Vector3d q11(0.0, 0.0, q1[2]), q22(0.0, 0.0, q2[2]);
  const V3<T> dn(T(0.0), T(0.0), T(1.0));
  // each end's two tangent lines' points in its cross-section
  const auto candidates = [&](const V3<T>& p, const V3<T>& pAxis, const T& rho, V3<T>& ra,
                              V3<T>& rb) {
    const V3<T> v = (p - pAxis) / rho;
    const T d = R * (R / rho);
    const V3<T> pp = pAxis + d * v, u = dn.cross(v);
    const T h = sqrt(R * R - d * d);
    ra = pp + h * u;
    rb = pp - h * u;
  };
  V3<T> r1a, r1b, r2a, r2b;
  candidates(p1, p11, rho1, r1a, r1b);
  candidates(p2, p22, rho2, r2a, r2b);
  bool farSide = false, longWrap = false;
  if (constrained) {
    const int s1 = dsign(val(p1[axis])), s2 = dsign(val(p2[axis]));
    if (s1 == sign || s2 == sign) {
      if (cuts) {
        out.mandatory = true;
      } else if (!(s1 != s2 && dsign(near12[axis]) != sign)) {
        return out;
      }
    }
    const Eigen::Vector3d r1am = value(r1a) - q11, r1bm = value(r1b) - q11, r2am = value(r2a) - q22,
                          r2bm = value(r2b) - q22;
    const double alpha = std::acos(r1am.dot(r2bm) / (r1am.norm() * r2bm.norm()));
    const double beta = std::acos(r1bm.dot(r2am) / (r1bm.norm() * r2am.norm()));
    const auto active = [&](const V3<T>& r) { return dsign(val(r[axis])) == sign; };
    // OpenSim's table: which pair, and whether that pair goes the far way round
    const auto take = [&](bool aFirst) {
      out.r1 = aFirst ? r1a : r1b;
      out.r2 = aFirst ? r2b : r2a;
      farSide = aFirst ? alpha > beta : !(alpha > beta);
    };
    if (active(r1a) && active(r1b)) {
      take(!active(r2a));
    } else if (active(r1a)) {
      take(true);
    } else if (active(r1b)) {
      take(false);
    } else if (active(r2a)) {
      take(false);
    } else if (active(r2b)) {
      take(true);
    } else {
      take(alpha > beta);
      farSide = true;
    }
    const Eigen::Vector3d t1 = value(out.r1), t2 = value(out.r2);
    const Eigen::Vector3d sumMusc = (t1 - q1) + (t2 - q2), sumR = (t1 - q11) + (t2 - q22);
    longWrap = sumR.dot(sumMusc) < 0.0;
  } else {
    const Eigen::Vector3d r1am = (value(r1a) - q11).normalized(),
                          r1bm = (value(r1b) - q11).normalized(),
                          r2am = (value(r2a) - q22).normalized(),
                          r2bm = (value(r2b) - q22).normalized();
    const double d1 = r1am.dot(r2am), d2 = r1am.dot(r2bm), d3 = r1bm.dot(r2am), d4 = r1bm.dot(r2bm);
    if (d1 > d2 && d1 > d3 && d1 > d4) {
      out.r1 = r1a, out.r2 = r2a;
    } else if (d2 > d3 && d2 > d4) {
      out.r1 = r1a, out.r2 = r2b;
    } else if (d3 > d4) {
      out.r1 = r1b, out.r2 = r2a;
    } else {
      out.r1 = r1b, out.r2 = r2b;
    }
  }
  // the apex: on the cylinder below the point of the line that divides it in the ratio of the
  // ends' distances from the axis; the plane through p1, p2 and the apex then fixes how far
  // each tangent point slides along its line of tangency
  const T tm = rho1 / (rho1 + rho2);
  const V3<T> mpt = p1 + tm * (p2 - p1);
  const V3<T> axisPt(T(0.0), T(0.0), mpt[2]);
  const V3<T> l1 = normalizedOrZero<T>(V3<T>(p1 - axisPt)),
              l2 = normalizedOrZero<T>(V3<T>(p2 - axisPt));
  const V3<T> pn = normalizedOrZero<T>(V3<T>(l1.cross(l2)));
  const V3<T> apex1 = axisPt + R * normalizedOrZero<T>(V3<T>(dn.cross(pn))),
              apex2 = axisPt + R * normalizedOrZero<T>(V3<T>(pn.cross(dn)));
  const bool firstNearer = val((mpt - apex1).squaredNorm()) < val((mpt - apex2).squaredNorm());
  const V3<T> apex = firstNearer != farSide ? apex1 : apex2;
  const V3<T> n = normalizedOrZero<T>(
      V3<T>(normalizedOrZero<T>(V3<T>(p1 - apex)).cross(normalizedOrZero<T>(V3<T>(p2 - apex)))));
  const T d = -p1.dot(n);
  const auto slide = [&](V3<T>& r, const V3<T>& from, const V3<T>& to) {
    // the segment r ∓ 10 dn against the plane (OpenSim's IntersectLineSegPlane)
    const V3<T> lo = r - 10.0 * dn;
    const T dot = 20.0 * n[2];
    if (std::abs(val(dot)) < 0.00001) return;
    const T t = (-d - n.dot(lo)) / dot;
    if (val(t) < -0.00001 || val(t) > 1.00001) return;
    const V3<T> rp = lo + t * 20.0 * dn;
    if (std::abs(val(rp[2] - to[2])) < std::abs(val(from[2] - to[2]))) r = rp;
  };
  slide(out.r1, p11, p22);
  slide(out.r2, p22, p11);
  const auto outside = [&](const V3<T>& r) { return val(r[2]) < -halfL || val(r[2]) > halfL; };
  if (outside(out.r1) && outside(out.r2)) return Result<T>();
  if (decideOnly) {
    out.wrapped = true;
    return out;
  }
  // the spiral (helix) between the tangent points, which slide until the straight parts meet
  // the spiral's first and last chords (2 mm apart) within 0.1° (at most 100 times). A slide
  // moves a tangent point along its line of tangency (its height alone), so the spiral's plan
  // (the radial directions, the angle, the axis of turn) is fixed before the loop
  const double sense = longWrap ? -1.0 : 1.0;
  const V3<T> uu(out.r1[0] / R, out.r1[1] / R, T(0.0)), vv(out.r2[0] / R, out.r2[1] / R, T(0.0));
  const T c = uu.dot(vv) / (uu.norm() * vv.norm());
  T theta = acos(val(c) > 1.0 ? T(1.0) : val(c) < -1.0 ? T(-1.0) : c);
  if (longWrap) theta = 2 * M_PI - theta;
  const V3<T> ax = normalizedOrZero<T>(V3<T>(uu.cross(vv)));
  // the slides in plain doubles, the chord count and which ends moved kept for the derivatives
  struct Slide {
    int segments;
    bool moved1, moved2;
    double z1, z2;  // the heights it started from
  };
  Slide slides[100];
  int count = 0;
  const Eigen::Vector3d u = value(uu), axis1 = value(ax);
  const double angle = val(theta);
  Eigen::Vector3d r1 = value(out.r1), r2 = value(out.r2);
  double arc = 0.0;
  for (int iterations = 0;; ++iterations) {
    const Eigen::Vector3d r1a_(0.0, 0.0, r1[2]), axial = Eigen::Vector3d(0.0, 0.0, r2[2]) - r1a_;
    arc = std::sqrt(R * angle * (R * angle) + axial.squaredNorm());
    if (iterations >= 100) break;
    const int segments = std::max(1, static_cast<int>(arc / kCylinderSegment));
    if (segments < 2) break;
    const double t = 1.0 / segments;
    const Eigen::Vector3d w1 = spiralPoint<double>(R, r1a_, axial, axis1, u, sense, t, angle);
    const Eigen::Vector3d w2 = spiralPoint<double>(R, r1a_, axial, axis1, u, sense, 1.0 - t, angle);
    const double z1 = r1[2], z2 = r2[2];
    const bool moved1 = adjustTangentPoint<double>(q1, r1, w1);
    const bool moved2 = adjustTangentPoint<double>(q2, r2, w2);
    if (!moved1 && !moved2) break;
    slides[count++] = {segments, moved1, moved2, z1, z2};
  }
  if constexpr (std::is_same_v<T, double>) {
    out.r1 = r1;
    out.r2 = r2;
    out.arc = arc;
  } else {
    // For a given chord count a slide is affine in the two heights: the spiral's samples are
    // w_z = z1 + t (z2 − z1) above a fixed plan point, and an end p slides to 1.5 times the way
    // to the height p_z + s (w_z − p_z) where p -> w passes closest to its tangent line, with s
    // fixed by the plan. The derivatives of the heights OpenSim stops at (its iterate, not the
    // fixed point: the stop is 0.1° off tangency) by a reverse sweep over the slides taken,
    // onto the parameters: the heights before the first slide, p1_z, p2_z and each chord
    // count's s1, s2, which carry the rest
    const auto along = [&](const V3<T>& p, const V3<T>& r, double at) {
      const V3<T> zero = V3<T>::Zero();
      const V3<T> w = spiralPoint<T>(R, zero, zero, ax, uu, sense, at, theta);
      const Eigen::Matrix<T, 2, 1> pw = w.template head<2>() - p.template head<2>();
      return T((r.template head<2>() - p.template head<2>()).dot(pw) / pw.squaredNorm());
    };
    thread_local std::vector<T> param;
    thread_local std::vector<double> partial1, partial2;
    param.assign({out.r1[2], out.r2[2], p1[2], p2[2]});
    int group[100];  // where each slide's s1 is in param (s2 follows)
    for (int k = 0; k < count; ++k) {
      if (k == 0 || slides[k].segments != slides[k - 1].segments) {
        const double t = 1.0 / slides[k].segments;
        param.push_back(along(p1, out.r1, t));
        param.push_back(along(p2, out.r2, 1.0 - t));
      }
      group[k] = static_cast<int>(param.size()) - 2;
    }
    partial1.assign(param.size(), 0.0);
    partial2.assign(param.size(), 0.0);
    double* partial[2] = {partial1.data(), partial2.data()};
    Eigen::Matrix2d L = Eigen::Matrix2d::Identity();  // ∂(final heights)/∂(heights before slide k)
    for (int k = count - 1; k >= 0; --k) {
      const Slide& sl = slides[k];
      const double t = 1.0 / sl.segments;
      const int g = group[k];
      const double s1 = val(param[g]), s2 = val(param[g + 1]);
      Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
      if (sl.moved1) {
        A.row(0) << -0.5 + 1.5 * s1 * (1.0 - t), 1.5 * s1 * t;
        const double w1z = sl.z1 + t * (sl.z2 - sl.z1);
        for (int o = 0; o < 2; ++o) {
          partial[o][2] += L(o, 0) * 1.5 * (1.0 - s1);
          partial[o][g] += L(o, 0) * 1.5 * (w1z - q1[2]);
        }
      }
      if (sl.moved2) {
        A.row(1) << 1.5 * s2 * t, -0.5 + 1.5 * s2 * (1.0 - t);
        const double w2z = sl.z1 + (1.0 - t) * (sl.z2 - sl.z1);
        for (int o = 0; o < 2; ++o) {
          partial[o][3] += L(o, 1) * 1.5 * (1.0 - s2);
          partial[o][g + 1] += L(o, 1) * 1.5 * (w2z - q2[2]);
        }
      }
      L = (L * A).eval();
    }
    for (int o = 0; o < 2; ++o) {
      partial[o][0] += L(o, 0);
      partial[o][1] += L(o, 1);
    }
    const int n = static_cast<int>(param.size());
    out.r1[2] = fromPartials(r1[2], partial1.data(), param.data(), n);
    out.r2[2] = fromPartials(r2[2], partial2.data(), param.data(), n);
    const T dz = out.r2[2] - out.r1[2];
    out.arc = sqrt(R * theta * (R * theta) + dz * dz);
    out.arc.value() = arc;  // the loop's value (the same but for rounding)
  }
  out.wrapped = true;
  return out;
}

/** `decideOnly`: as far as whether the segment wraps (the cylinder and the ellipsoid stop where
 * that is settled; the sphere's quadrant rules settle it late, and it is cheap). */
template <class T>
Result<T> wrapOf(const WrapObject& w, const V3<T>& a, const V3<T>& b, bool decideOnly) {
  switch (w.shape) {
    case WrapObject::Shape::Cylinder:
      return cylinderWrap<T>(w, a, b, decideOnly);
    case WrapObject::Shape::Sphere:
      return sphereWrap<T>(w, a, b);
    case WrapObject::Shape::Ellipsoid:
      break;
  }
  return ellipsoidWrap<T>(w, a, b, decideOnly);
}

}  // namespace

WrapPath calcWrapPath(const WrapObject& w, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  // plain doubles first, as far as whether it wraps: most segments a wrap is tried on do not,
  // and those need no derivatives (the differentiated pass takes the same branches: its values
  // are the same operations on the same numbers)
  const Result<double> plain = wrapOf<double>(w, p1, p2, true);
  if (!plain.wrapped) {
    WrapPath out;
    out.inside = plain.inside;
    return out;
  }
  V3<AD> a, b;
  for (int k = 0; k < 3; ++k) {
    a[k] = AD(p1[k], 6, k);
    b[k] = AD(p2[k], 6, 3 + k);
  }
  const Result<AD> r = wrapOf<AD>(w, a, b, false);
  WrapPath out;
  out.inside = r.inside;
  if (!r.wrapped) return out;
  out.wrapped = true;
  out.mandatory = r.mandatory;
  const AD length = (r.r1 - a).norm() + r.arc + (b - r.r2).norm();
  for (int k = 0; k < 3; ++k) {
    out.t1[k] = r.r1[k].value();
    out.t2[k] = r.r2[k].value();
  }
  out.arc = r.arc.value();
  out.length = length.value();
  out.grad1 = length.derivatives().head<3>();
  out.grad2 = length.derivatives().tail<3>();
  return out;
}

}  // namespace sinew
