#include "elements/sde.hpp"

namespace offdyn {

SdeMeasure sde_measure(const EvalContext& ctx, const PointRef& p1, const PointRef& p2, const Quat& rel0) {
  const BodyKin& b1 = ctx.body(p1.body);
  const BodyKin& b2 = ctx.body(p2.body);
  SdeMeasure s;
  s.x1 = ctx.position(p1), s.x2 = ctx.position(p2);
  const Mat3 R1t = b1.R.transpose();
  s.d = R1t * (s.x2 - s.x1);
  s.ddot = R1t * (ctx.velocity(p2) - ctx.velocity(p1)) - (R1t * b1.w).cross(s.d);
  s.theta = rotation_vector(Quat(b1.R).conjugate() * Quat(b2.R) * rel0.conjugate());
  s.wrel = R1t * (b2.w - b1.w);
  return s;
}

void apply_sde(const EvalContext& ctx, Loads& loads, const PointRef& p1, const PointRef& p2,
               const SdeMeasure& s, const Vec3& F, const Vec3& M, Vec3& Fw, Vec3& Mw) {
  const Mat3& R1 = ctx.body(p1.body).R;
  Fw = R1 * F, Mw = R1 * M;
  apply_pair(ctx, loads, p2, Fw, s.x2, p1, s.x1);
  loads.moment(p2.body, Mw);
  loads.moment(p1.body, -Mw);
}

// World perturbations of body j: dq = (dr, dphi), du = (dv, domega). With
// Delta = x2 - x1, rho_j = R_j s_j, g = v_p2 - v_p1 - omega1 x Delta
// (ddot = R1^T g) and J = J_l(theta)^-1:
//   d(d)     / dq1 = R1^T [-I, [rho1]x + [Delta]x]   d(d)     / dq2 = R1^T [I, -[rho2]x]
//   d(theta) / dq1 = [0, -J R1^T]                     d(theta) / dq2 = [0, J R1^T]
//   d(ddot)  / dq1 = R1^T [[omega1]x, [g]x]           d(ddot)  / dq2 = R1^T [-[omega1]x, -[omega2 - omega1]x [rho2]x]
//   d(wrel)  / dq1 = R1^T [0, [omega2 - omega1]x]     d(wrel)  / dq2 = 0
//   d(ddot, wrel) / du_j: as d(d) / dq_j, and R1^T [0, -+I]
// (at fixed world velocities). Loads: Fw = R1 F, Mw = R1 M, turning with R1
// (d Fw = R1 dF - [Fw]x dphi1); body2 gets (Fw, [rho2]x Fw + Mw), body1 minus
// (Fw, [rho1]x Fw + Mw), and the turn of each arm rho_j adds +-[Fw]x[rho_j]x.
void sde_jacobian(const EvalContext& ctx, const PointRef& p1, const PointRef& p2, const SdeMeasure& s,
                  const Vec3& F, const Vec3& M, const Mat6& Kx, const Mat6& Cv, JacobianSink& sink) {
  using M63 = Eigen::Matrix<double, 6, 3>;
  const BodyKin& b1 = ctx.body(p1.body);
  const BodyKin& b2 = ctx.body(p2.body);
  const Mat3 R1t = b1.R.transpose();
  const Vec3 rho1 = b1.R * p1.local, rho2 = b2.R * p2.local, Delta = s.x2 - s.x1;
  const Vec3 g = ctx.velocity(p2) - ctx.velocity(p1) - b1.w.cross(Delta);
  const Mat3 J = so3_left_jacobian_inverse(s.theta) * R1t;
  const Mat3 I = Mat3::Identity(), Z = Mat3::Zero();
  Mat6 X[2], V[2], U[2];  // d(d, theta)/dq_j, d(ddot, wrel)/dq_j, d(ddot, wrel)/du_j
  X[0] << -R1t, R1t * (skew(rho1) + skew(Delta)), Z, -J;
  X[1] << R1t, -R1t * skew(rho2), Z, J;
  V[0] << R1t * skew(b1.w), R1t * skew(g), Z, R1t * skew(b2.w - b1.w);
  V[1] << -R1t * skew(b1.w), -R1t * skew(b2.w - b1.w) * skew(rho2), Z, Z;
  U[0] << -R1t, R1t * (skew(rho1) + skew(Delta)), Z, -R1t;
  U[1] << R1t, -R1t * skew(rho2), Z, R1t;
  Mat6 R1b = Mat6::Zero();
  R1b.topLeftCorner<3, 3>() = b1.R, R1b.bottomRightCorner<3, 3>() = b1.R;
  const Vec3 Fw = b1.R * F, Mw = b1.R * M;
  M63 turn;  // d(Fw, Mw)/dphi1 from R1
  turn << -skew(Fw), -skew(Mw);
  Mat6 E[2];  // d(F_i, M_i)/d(Fw, Mw), body1 and body2
  const double sign[2] = {-1, 1};
  const Mat3 rho[2] = {skew(rho1), skew(rho2)};
  const int body[2] = {p1.body, p2.body};
  for (int i = 0; i < 2; ++i) E[i] << sign[i] * I, Z, sign[i] * rho[i], sign[i] * I;
  for (int j = 0; j < 2; ++j) {
    Mat6 Yk = R1b * (Kx * X[j] + Cv * V[j]);
    if (j == 0) Yk.rightCols<3>() += turn;
    const Mat6 Yc = R1b * Cv * U[j];
    for (int i = 0; i < 2; ++i) {
      Mat6 K = E[i] * Yk;
      if (i == j) K.bottomRightCorner<3, 3>() += sign[i] * skew(Fw) * rho[i];
      sink.add(body[i], body[j], K, E[i] * Yc);
    }
  }
}

}  // namespace offdyn
