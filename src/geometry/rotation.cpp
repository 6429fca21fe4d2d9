#include "mogras/geometry/rotation.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

namespace {

// Below this angle the SO(3) coefficients come from their Taylor series (truncation < 1e-21).
constexpr double kSeriesAngle = 1e-2;

struct Coefficients {
  double a;  // sin(t) / t
  double b;  // (1 - cos(t)) / t^2
  double c;  // (t - sin(t)) / t^3
};

Coefficients coefficients(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t, t4 = t2 * t2, t6 = t4 * t2;
    return {1.0 - t2 / 6.0 + t4 / 120.0 - t6 / 5040.0, 0.5 - t2 / 24.0 + t4 / 720.0 - t6 / 40320.0,
            1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t6 / 362880.0};
  }
  const double s = std::sin(t), co = std::cos(t);
  return {s / t, (1.0 - co) / (t * t), (t - s) / (t * t * t)};
}

}  // namespace

Mat3d skew(const Vec3d& v) {
  Mat3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Mat3d rodrigues(const Vec3d& theta) {
  const Coefficients k = coefficients(theta.norm());
  const Mat3d K = skew(theta);
  return Mat3d::Identity() + k.a * K + k.b * (K * K);
}

Mat3d left_jacobian(const Vec3d& theta) {
  const Coefficients k = coefficients(theta.norm());
  const Mat3d K = skew(theta);
  return Mat3d::Identity() + k.b * K + k.c * (K * K);
}

std::array<Mat3d, 3> rodrigues_derivative(const Vec3d& theta) {
  const Mat3d R = rodrigues(theta);
  const Mat3d Jl = left_jacobian(theta);
  return {skew(Jl.col(0)) * R, skew(Jl.col(1)) * R, skew(Jl.col(2)) * R};
}

Vec3d axis_angle(const Mat3d& R) {
  MOGRAS_CHECK(
      (R.transpose() * R - Mat3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0.0,
      "axis_angle: not a rotation matrix:\n"
          << R);
  // w = sin(t) * axis, cos(t) from the trace.
  const Vec3d w = 0.5 * Vec3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double s = w.norm();
  const double t = std::atan2(s, c);
  if (c > -0.5) {
    // Away from pi: theta = w * t / sin(t).
    if (t < kSeriesAngle) {
      const double t2 = t * t;
      return w * (1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0);
    }
    return w * (t / s);
  }
  // Near pi: (R + R^T) / 2 - c I = (1 - c) a a^T; read a from its largest diagonal entry.
  const Mat3d S = 0.5 * (R + R.transpose()) - c * Mat3d::Identity();
  int k = 0;
  S.diagonal().maxCoeff(&k);
  Vec3d axis = S.col(k) / std::sqrt(std::max(S(k, k), 0.0) * (1.0 - c));
  axis.normalize();
  if (axis.dot(w) < 0.0) axis = -axis;
  return axis * t;
}

Vec3d compose(const Vec3d& a, const Vec3d& b) {
  return axis_angle(rodrigues(a) * rodrigues(b));
}

Mat3d rot_x(double angle) {
  return Eigen::AngleAxisd(angle, Vec3d::UnitX()).toRotationMatrix();
}
Mat3d rot_y(double angle) {
  return Eigen::AngleAxisd(angle, Vec3d::UnitY()).toRotationMatrix();
}
Mat3d rot_z(double angle) {
  return Eigen::AngleAxisd(angle, Vec3d::UnitZ()).toRotationMatrix();
}

Mat3d rotation_to_z(const Vec3d& n) {
  const double vx = n.y(), vy = -n.x(), c = n.z(), k = 1.0 / (1.0 + c);
  Mat3d R;
  R << 1.0 - k * vy * vy, k * vx * vy, vy,  //
      k * vx * vy, 1.0 - k * vx * vx, -vx,  //
      -vy, vx, 1.0 - k * (vx * vx + vy * vy);
  return R;
}

Vec3d rotvec_to_z(const Vec3d& n) {
  const double s = std::hypot(n.x(), n.y());
  if (s == 0.0) return Vec3d::Zero();
  const double angle = std::atan2(s, n.z());
  return Vec3d(angle * n.y() / s, -angle * n.x() / s, 0.0);
}

ExpCoefficients se3_coefficients(double t) {
  const double t2 = t * t;
  if (t < 0.05) {
    return {1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0)),
            0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)),
            1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0))};
  }
  const double s = std::sin(t), c = std::cos(t);
  return {s / t, (1.0 - c) / t2, (t - s) / (t2 * t)};
}

Twist se3_log(const Vec3d& w, const Vec3d& t) {
  const double th = w.norm();
  double D;  // V^-1 = I - [w]/2 + D [w]^2, D = (1 - A / (2 B)) / t^2
  if (th < 0.05) {
    const double t2 = th * th;
    D = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    const ExpCoefficients k = se3_coefficients(th);
    D = (1.0 - k.a / (2.0 * k.b)) / (th * th);
  }
  const Vec3d wt = w.cross(t);
  return {w, t - 0.5 * wt + D * w.cross(wt)};
}

Vec3d se3_apply(const Twist& t, const Vec3d& p) {
  const ExpCoefficients k = se3_coefficients(t.w.norm());
  const Vec3d wp = t.w.cross(p), wv = t.w.cross(t.v);
  return p + k.a * wp + k.b * t.w.cross(wp) + t.v + k.b * wv + k.c * t.w.cross(wv);
}

RigidMotion se3_exp(const Twist& t) {
  const double th = t.w.norm();
  const ExpCoefficients k = se3_coefficients(th);
  RigidMotion m;
  if (th > 0) m.R = Eigen::AngleAxisd(th, t.w / th).toRotationMatrix();
  const Mat3d W = skew(t.w);
  const Mat3d Vm = Mat3d::Identity() + k.b * W + k.c * W * W;
  m.t = Vm * t.v;
  return m;
}

}  // namespace mogras::geometry
