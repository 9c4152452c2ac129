#include "modules/line/beam_element.hpp"

#include <cmath>

namespace offdyn {
namespace {

using M312 = Eigen::Matrix<double, 3, 12>;
using R12 = Eigen::Matrix<double, 1, 12>;

// A unit vector a / |a| and its derivative from that of a.
void normalise(const Vec3& a, const M312& Ja, Vec3& e, M312& Je) {
  const double n = a.norm();
  e = a / n;
  Je = (Mat3::Identity() - e * e.transpose()) / n * Ja;
}

// theta = log(Rb) (rotation vector) and its derivative, from the columns
// E_r of the frame and t_c of the triad (Rb(r, c) = E_r . t_c) with theirs.
// Rb - Rb^T = 2 sin(phi) [a]x, so v = vee(Rb - Rb^T) / 2 = sin(phi) a and
// theta = (phi / |v|) v, phi = atan2(|v|, (tr Rb - 1) / 2); below |v| = 1e-3
// phi / |v| is its series 1 + s^2/6 + 3 s^4/40 in s^2 = |v|^2 (truncation
// ~5e-20), which keeps the derivative regular at theta = 0.
void log_and_jacobian(const Mat3& E, const M312* JE, const Mat3& T, const M312* JT, Vec3& theta, M312& Jtheta) {
  auto entry = [&](int r, int c, double& val) -> R12 {
    val = E.col(r).dot(T.col(c));
    return T.col(c).transpose() * JE[r] + E.col(r).transpose() * JT[c];
  };
  double a, b;
  Vec3 v;
  M312 Jv;
  R12 Ja = entry(2, 1, a), Jb = entry(1, 2, b);
  v[0] = 0.5 * (a - b), Jv.row(0) = 0.5 * (Ja - Jb);
  Ja = entry(0, 2, a), Jb = entry(2, 0, b);
  v[1] = 0.5 * (a - b), Jv.row(1) = 0.5 * (Ja - Jb);
  Ja = entry(1, 0, a), Jb = entry(0, 1, b);
  v[2] = 0.5 * (a - b), Jv.row(2) = 0.5 * (Ja - Jb);
  double d0, d1, d2;
  const R12 Jtr = entry(0, 0, d0) + entry(1, 1, d1) + entry(2, 2, d2);
  const double c = 0.5 * (d0 + d1 + d2 - 1);
  const R12 Jc = 0.5 * Jtr;
  const double s2 = v.squaredNorm();
  const R12 Js2 = 2 * v.transpose() * Jv;
  double f;
  R12 Jf;
  if (s2 < 1e-6 && c > 0) {
    f = 1 + s2 / 6 + 3 * s2 * s2 / 40;
    Jf = (1.0 / 6 + 3 * s2 / 20) * Js2;
  } else {
    const double s = std::sqrt(s2), phi = std::atan2(s, c);
    const R12 Js = Js2 / (2 * s);
    const R12 Jphi = (c * Js - s * Jc) / (s2 + c * c);
    f = phi / s;
    Jf = (Jphi * s - phi * Js) / s2;
  }
  theta = f * v;
  Jtheta = f * Jv + v * Jf;
}

}  // namespace

Mat7 beam_local_matrix(double l0, double EA, double GJ, double EIy, double EIz, const double* scale) {
  const double one[4] = {1, 1, 1, 1};
  const double* f = scale ? scale : one;
  Mat7 K = Mat7::Zero();
  K(0, 0) = f[0] * EA / l0;
  const double t = f[1] * GJ / l0;  // on the twist theta2_x - theta1_x
  K(1, 1) = K(4, 4) = t, K(1, 4) = K(4, 1) = -t;
  const double by = f[2] * EIy / l0, bz = f[3] * EIz / l0;
  K(2, 2) = K(5, 5) = 4 * by, K(2, 5) = K(5, 2) = 2 * by;
  K(3, 3) = K(6, 6) = 4 * bz, K(3, 6) = K(6, 3) = 2 * bz;
  return K;
}

void beam_kinematics(const BeamElementData& e, const Vec3& x1, const Mat3& R1, const Vec3& x2, const Mat3& R2,
                     BeamKinematics& k) {
  const Mat3 I = Mat3::Identity();
  // The chord and its derivative: p = (dr1, dphi1, dr2, dphi2).
  const Vec3 D = x2 - x1;
  M312 JD = M312::Zero();
  JD.block<3, 3>(0, 0) = -I, JD.block<3, 3>(0, 6) = I;
  const double ln = D.norm();
  Vec3 e1;
  M312 Je1;
  normalise(D, JD, e1, Je1);
  // The node triads: a column t turns with its node, dt = dphi x t.
  const Mat3 T[2] = {R1 * e.Q1, R2 * e.Q2};
  M312 JT[2][3];
  for (int n = 0; n < 2; ++n)
    for (int c = 0; c < 3; ++c) {
      JT[n][c].setZero();
      JT[n][c].block<3, 3>(0, 3 + 6 * n) = -skew(T[n].col(c));
    }
  const Vec3 q = 0.5 * (T[0].col(1) + T[1].col(1));
  const M312 Jq = 0.5 * (JT[0][1] + JT[1][1]);
  const Vec3 a = e1.cross(q);
  const M312 Ja = -skew(q) * Je1 + skew(e1) * Jq;
  Vec3 e3;
  M312 Je3;
  normalise(a, Ja, e3, Je3);
  const Vec3 e2 = e3.cross(e1);
  const M312 Je2 = -skew(e1) * Je3 + skew(e3) * Je1;
  k.E.col(0) = e1, k.E.col(1) = e2, k.E.col(2) = e3;
  const M312 JE[3] = {Je1, Je2, Je3};
  k.d[0] = ln - e.l0;
  k.B.row(0) = e1.transpose() * JD;
  for (int n = 0; n < 2; ++n) {
    Vec3 th;
    M312 Jth;
    log_and_jacobian(k.E, JE, T[n], JT[n], th, Jth);
    k.d.segment<3>(1 + 3 * n) = th;
    k.B.block<3, 12>(1 + 3 * n, 0) = Jth;
  }
}

Vec12 beam_force(const BeamElementData& e, const BeamKinematics& k, const Vec12& u, Vec7& s) {
  s = e.K * k.d + e.C * (k.B * u);
  return k.B.transpose() * s;
}

void beam_tangent(const BeamElementData& e, const Vec3& x1, const Mat3& R1, const Vec3& x2, const Mat3& R2,
                  const Vec12& u, Mat12& Kt, Mat12& Ct) {
  BeamKinematics k0;
  beam_kinematics(e, x1, R1, x2, R2, k0);
  const Vec7 s0 = e.K * k0.d + e.C * (k0.B * u);
  Kt = -k0.B.transpose() * e.K * k0.B;
  Ct = -k0.B.transpose() * e.C * k0.B;
  const bool damped = !e.C.isZero();
  const double hr = 1e-5 * e.l0, ha = 1e-5;
  for (int c = 0; c < 12; ++c) {
    const int n = c / 6, axis = c % 3;
    const bool rot = (c % 6) >= 3;
    Vec12 g[2];
    for (int side = 0; side < 2; ++side) {
      const double h = side == 0 ? 1.0 : -1.0;
      Vec3 y1 = x1, y2 = x2;
      Mat3 S1 = R1, S2 = R2;
      if (rot) {
        const Mat3 turn = Eigen::AngleAxisd(h * ha, Vec3::Unit(axis)).toRotationMatrix();
        (n == 0 ? S1 : S2) = turn * (n == 0 ? R1 : R2);
      } else {
        (n == 0 ? y1 : y2)[axis] += h * hr;
      }
      BeamKinematics kp;
      beam_kinematics(e, y1, S1, y2, S2, kp);
      // The geometric part: B turns under the fixed natural forces, and the
      // damping's rate B u under the fixed velocities.
      g[side] = kp.B.transpose() * s0;
      if (damped) g[side] += k0.B.transpose() * (e.C * (kp.B * u));
    }
    Kt.col(c) -= (g[0] - g[1]) / (2 * (rot ? ha : hr));
  }
}

}  // namespace offdyn
