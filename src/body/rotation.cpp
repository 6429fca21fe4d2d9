#include "mogras/body/rotation.hpp"

#include <algorithm>
#include <cmath>

#include "mogras/core/error.hpp"

namespace mogras::body {

namespace {

// Below this angle the coefficients come from their Taylor series (truncation < 1e-21).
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

}  // namespace mogras::body
