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

}  // namespace offdyn
