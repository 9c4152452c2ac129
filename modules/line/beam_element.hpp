// The kernel of a corotational 3-D Euler-Bernoulli beam element between two
// 6-DOF node bodies (the `beam` assembly, beam.cpp): its natural
// deformations and their exact derivatives. After Battini & Pacoste (2002,
// CMAME 191, 1755-1789; element frame from the chord and the mean of the
// nodes' second axes) and Crisfield (1990, CMAME 81, 131-150; local
// rotations of the node triads in the element frame); our own code.
//
//   e1 = (x2 - x1) / |x2 - x1|,  q = (T1 e_y + T2 e_y) / 2,
//   e3 = e1 x q / |e1 x q|,  e2 = e3 x e1,  E = [e1 e2 e3],
//   T_i = R_i Q_i  (Q_i: the node frame's offset, so that T_i = E at the start),
//   d = (|x2 - x1| - l0,  log(E^T T1),  log(E^T T2))   (7 values),
// and B = dd/dp (7 x 12) for the perturbation p = (dr1, dphi1, dr2, dphi2),
// world, x_i <- x_i + dr_i, R_i <- exp([dphi_i]x) R_i: the exact derivative
// of each step (forward-mode differentiation in matrix form). The local law
// is linear in d: axial EA/l0, torsion GJ/l0 on theta2_x - theta1_x, and the
// Euler-Bernoulli (no shear: cubic Hermite) end-rotation stiffness
// EI/l0 [4 2; 2 4] about e2 and about e3. Its energy U = d^T K d / 2 gives
// the generalised force B^T K d exactly (no small-rotation shortcut in the
// derivative of log), so the element is conservative and its statics are
// those of the energy.
#pragma once
#include <Eigen/Dense>

#include "engine/math.hpp"

namespace offdyn {

using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Mat7x12 = Eigen::Matrix<double, 7, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

struct BeamElementData {
  double l0 = 1;                    // unstressed length
  Mat3 Q1 = Mat3::Identity(), Q2 = Mat3::Identity();  // node frame -> element triad at the start
  Mat7 K = Mat7::Zero();            // local stiffness on d
  Mat7 C = Mat7::Zero();            // local damping on d' (stiffness-proportional per mode)
};

// The local stiffness (and damping with a time constant per mode: axial,
// torsion, bending about e2, bending about e3) of an Euler-Bernoulli element.
Mat7 beam_local_matrix(double l0, double EA, double GJ, double EIy, double EIz, const double* scale = nullptr);

struct BeamKinematics {
  Vec7 d;          // natural deformations
  Mat7x12 B;       // dd/dp
  Mat3 E;          // element frame (columns e1 e2 e3), world
};

void beam_kinematics(const BeamElementData& e, const Vec3& x1, const Mat3& R1, const Vec3& x2, const Mat3& R2,
                     BeamKinematics& k);

// The element's generalised force f = B^T s (s = K d + C B u: natural forces)
// at node velocities u = (v1, w1, v2, w2) (world): the loads on the nodes
// are -f (forces, moments about the node origins, world). s is returned.
Vec12 beam_force(const BeamElementData& e, const BeamKinematics& k, const Vec12& u, Vec7& s);

// Derivatives of -f: Kt = d(-f)/dp at fixed velocities (world), Ct =
// d(-f)/du. The material part -B^T K B and the damping -B^T C B are exact;
// the geometric part (dB^T/dp) s and B^T C (dB/dp) u by central differences
// of B over the twelve perturbations (steps 1e-5 l0 and 1e-5 rad: truncation
// ~1e-10, round-off ~1e-11 of the entries).
void beam_tangent(const BeamElementData& e, const Vec3& x1, const Mat3& R1, const Vec3& x2, const Mat3& R2,
                  const Vec12& u, Mat12& Kt, Mat12& Ct);

}  // namespace offdyn
