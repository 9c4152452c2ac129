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

}  // namespace offdyn
