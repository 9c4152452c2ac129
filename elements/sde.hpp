// The measure of a six-DOF spring-damping element (SDE) of the rigid finite
// element method, shared by `bushing` and the `line` assembly: the relative
// displacement of two body points and the relative rotation of the two
// frames, with their rates, all in body1's axes; and applying the resulting
// force and moment (on body2, body1 axes) to both bodies.
#pragma once
#include "engine/force_element.hpp"

namespace offdyn {

struct SdeMeasure {
  Vec3 x1, x2;      // the two points, world
  Vec3 d, ddot;     // R1^T (x2 - x1) and its rate in body1's rotating axes
  Vec3 theta, wrel; // rotation vector of q1^-1 q2 rel0^-1, R1^T (w2 - w1)
};

// rel0: the relative orientation q1^-1 q2 at which the element is unstressed.
SdeMeasure sde_measure(const EvalContext& ctx, const PointRef& p1, const PointRef& p2, const Quat& rel0);

// Applies F, M (on body2 at p2, body1 axes; minus on body1 at p1) and returns
// them in world axes.
void apply_sde(const EvalContext& ctx, Loads& loads, const PointRef& p1, const PointRef& p2,
               const SdeMeasure& s, const Vec3& F, const Vec3& M, Vec3& Fw, Vec3& Mw);

// The exact derivatives (JacobianSink blocks) of the loads apply_sde adds,
// for a law F, M (on body2, body1 axes) of the measure with Kx = d(F, M) /
// d(d, theta) and Cv = d(F, M) / d(ddot, wrel): the chain rule through the
// measure, the rotation vector's derivative J_l(theta)^-1 R1^T (dphi2 - dphi1)
// included (so3_left_jacobian_inverse; theta = log(R1^T R2 rel0^T)).
void sde_jacobian(const EvalContext& ctx, const PointRef& p1, const PointRef& p2, const SdeMeasure& s,
                  const Vec3& F, const Vec3& M, const Mat6& Kx, const Mat6& Cv, JacobianSink& sink);

}  // namespace offdyn
