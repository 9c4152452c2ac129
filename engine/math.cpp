#include "engine/math.hpp"

#include <cmath>

namespace offdyn {

Mat3 euler_zyx_to_matrix(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 matrix_to_euler_zyx(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {yaw, pitch, roll};
}

Vec3 rotation_vector(const Quat& q_in) {
  // Take the shorter of the two equivalent rotations (w >= 0).
  Quat q = q_in.w() < 0 ? Quat(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // small-angle limit, exact to O(angle^3)
  return (2.0 * std::atan2(s, q.w()) / s) * v;
}

Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

Mat3 so3_right_jacobian(const Vec3& phi) {
  const double t2 = phi.squaredNorm(), t = std::sqrt(t2);
  // Below t = 1e-2 the series (next terms ~t^6/8!) beat the cancellation in 1 - cos t and t - sin t.
  const double a = t < 1e-2 ? 0.5 - t2 / 24 + t2 * t2 / 720 : (1 - std::cos(t)) / t2;
  const double b = t < 1e-2 ? 1.0 / 6 - t2 / 120 + t2 * t2 / 5040 : (t - std::sin(t)) / (t2 * t);
  const Mat3 S = skew(phi);
  return Mat3::Identity() - a * S + b * S * S;
}

Mat3 so3_left_jacobian_inverse(const Vec3& theta) {
  const double t2 = theta.squaredNorm(), t = std::sqrt(t2);
  const double c = t < 1e-2 ? 1.0 / 12 + t2 / 720 + t2 * t2 / 30240 : 1 / t2 - 1 / (2 * t * std::tan(0.5 * t));
  const Mat3 S = skew(theta);
  return Mat3::Identity() - 0.5 * S + c * S * S;
}

}  // namespace offdyn
