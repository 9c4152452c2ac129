// Small geometric helpers shared by the engine and the elements.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace offdyn {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// R = Rz(yaw) * Ry(pitch) * Rx(roll): the ZYX convention of the seed (eq. 9.10).
Mat3 euler_zyx_to_matrix(double yaw, double pitch, double roll);
// Inverse of euler_zyx_to_matrix: returns (yaw, pitch, roll), pitch in [-pi/2, pi/2].
Vec3 matrix_to_euler_zyx(const Mat3& R);
// Rotation vector (axis * angle, |angle| <= pi) of a unit quaternion.
Vec3 rotation_vector(const Quat& q);
// Skew-symmetric cross-product matrix: skew(a) * b == a.cross(b).
Mat3 skew(const Vec3& a);
// Tangent maps of SO(3), rotation vector phi, t = |phi|:
// exp(phi + d) = exp(phi) exp(J_r(phi) d) to first order in d, with
// J_r = I - (1 - cos t)/t^2 [phi]x + (t - sin t)/t^3 [phi]x^2.
Mat3 so3_right_jacobian(const Vec3& phi);
// d log(exp(psi) R) / d psi at psi = 0, theta = log(R), |theta| < pi:
// J_l(theta)^-1 = I - 1/2 [theta]x + (1/t^2 - 1/(2 t tan(t/2))) [theta]x^2.
Mat3 so3_left_jacobian_inverse(const Vec3& theta);

}  // namespace offdyn
