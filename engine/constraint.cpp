#include "engine/constraint.hpp"

#include <cmath>

namespace offdyn {

namespace {
void put(double* J, const Vec3& v, const Vec3& w) {
  for (int i = 0; i < 3; ++i) J[i] = v[i], J[3 + i] = w[i];
}
}  // namespace

std::vector<ChannelSpec> Constraint::channels() const {
  return {{"reaction", 3, "N", "force on body2 from body1, world"},
          {"reaction_local", 3, "N", "force on body2 from body1, body1 axes"},
          {"moment", 3, "N m", "moment on body2 from body1 about the joint point, world"}};
}

void Constraint::resultant_on_body2(const ConstraintRow* rows, const double* lambda, Vec3& F, Vec3& M) const {
  F.setZero();
  M.setZero();
  for (int r = 0; r < this->rows(); ++r)
    for (int i = 0; i < 3; ++i) F[i] -= rows[r].J2[i] * lambda[r], M[i] -= rows[r].J2[3 + i] * lambda[r];
}

void Constraint::outputs(const EvalContext& ctx, const ConstraintRow* rows, const double* lambda,
                         double* out) const {
  Vec3 F, M;
  resultant_on_body2(rows, lambda, F, M);
  const Vec3 Mj = M - (reaction_point(ctx) - ctx.body(body2).r).cross(F);
  const Vec3 Fl = ctx.body(body1).R.transpose() * F;
  for (int i = 0; i < 3; ++i) out[i] = F[i], out[3 + i] = Fl[i], out[6 + i] = Mj[i];
}

namespace primitive {

void coincident(const EvalContext& ctx, int b1, const Vec3& s1l, int b2, const Vec3& s2l, ConstraintRow* p) {
  const BodyKin &k1 = ctx.body(b1), &k2 = ctx.body(b2);
  const Vec3 rho1 = k1.R * s1l, rho2 = k2.R * s2l;
  const Vec3 d = (k2.r + rho2) - (k1.r + rho1);
  const Vec3 c = k2.w.cross(k2.w.cross(rho2)) - k1.w.cross(k1.w.cross(rho1));
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = Vec3::Unit(i);
    p[i].phi = d[i];
    p[i].rate = 0;
    p[i].gamma = -c[i];
    put(p[i].J1, -e, -rho1.cross(e));
    put(p[i].J2, e, rho2.cross(e));
  }
}

void perpendicular(const EvalContext& ctx, int b1, const Vec3& a1l, int b2, const Vec3& b2l, ConstraintRow* p) {
  const BodyKin &k1 = ctx.body(b1), &k2 = ctx.body(b2);
  const Vec3 a = k1.R * a1l, b = k2.R * b2l;
  const Vec3 axb = a.cross(b), wa = k1.w.cross(a), wb = k2.w.cross(b);
  p->phi = a.dot(b);
  p->rate = 0;
  p->gamma = -(k1.w.cross(wa).dot(b) + 2 * wa.dot(wb) + a.dot(k2.w.cross(wb)));
  put(p->J1, Vec3::Zero(), axb);
  put(p->J2, Vec3::Zero(), -axb);
}

void along(const EvalContext& ctx, int b1, const Vec3& p1l, const Vec3& s1l, int b2, const Vec3& s2l,
           double s, double sd, double sdd, ConstraintRow* p) {
  const BodyKin &k1 = ctx.body(b1), &k2 = ctx.body(b2);
  const Vec3 n = k1.R * p1l, rho1 = k1.R * s1l, rho2 = k2.R * s2l;
  const Vec3 d = (k2.r + rho2) - (k1.r + rho1);
  const Vec3 dd = (k2.v + k2.w.cross(rho2)) - (k1.v + k1.w.cross(rho1));
  const Vec3 wn = k1.w.cross(n);
  p->phi = n.dot(d) - s;
  p->rate = -sd;
  p->gamma = sdd - (k1.w.cross(wn).dot(d) + 2 * wn.dot(dd) +
                    n.dot(k2.w.cross(k2.w.cross(rho2)) - k1.w.cross(k1.w.cross(rho1))));
  put(p->J1, -n, n.cross(d + rho1));
  put(p->J2, n, rho2.cross(n));
}

void angle(const EvalContext& ctx, int b1, const Vec3& x1l, const Vec3& z1l, int b2, const Vec3& x2l,
           double s, double sd, double sdd, ConstraintRow* p) {
  const BodyKin &k1 = ctx.body(b1), &k2 = ctx.body(b2);
  const Vec3 x1 = k1.R * x1l, z1 = k1.R * z1l, x2 = k2.R * x2l;
  const double theta = std::atan2(x1.cross(x2).dot(z1), x1.dot(x2));
  p->phi = std::remainder(theta - s, 2 * M_PI);  // a slew may turn any number of times
  p->rate = -sd;
  p->gamma = sdd - k1.w.cross(z1).dot(k2.w - k1.w);
  put(p->J1, Vec3::Zero(), -z1);
  put(p->J2, Vec3::Zero(), z1);
}

}  // namespace primitive
}  // namespace offdyn
