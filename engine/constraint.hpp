// Joints and drivers: rows of Phi(q, t) = 0 on the bodies they connect.
// Each row gives its residual, its Jacobian on the velocities (v, omega) of
// body1 and body2 in world axes (Phi' = J u + rate) and gamma, the part of
// Phi'' that does not depend on accelerations (J u' = gamma). The System
// turns these into the constraint equations of M u' = f - G^T lambda.
#pragma once
#include <string>
#include <vector>

#include "engine/force_element.hpp"

namespace offdyn {

struct ConstraintRow {
  double phi = 0, rate = 0, gamma = 0;
  double J1[6] = {}, J2[6] = {};  // d Phi'/d(v_world, omega_world) of body1, body2
};

class Constraint {
 public:
  virtual ~Constraint() = default;
  virtual int rows() const = 0;
  virtual void evaluate(const EvalContext& ctx, ConstraintRow* rows) const = 0;
  // A constraint that lets go at a time of its own (a pay-out guide releasing
  // an element) returns false from then on; its rows are then switched off
  // (ConstraintSolver::evaluate) and its multipliers are zero.
  virtual bool enabled(const EvalContext& /*ctx*/) const { return true; }
  // Switch functions that change sign where enabled() changes (as
  // ForceElement::switches): idas stops there and starts again consistently.
  virtual int switch_count() const { return 0; }
  virtual void switches(const EvalContext& /*ctx*/, double* /*g*/) const {}
  // Output channels, written by outputs() from the multipliers of this constraint.
  virtual std::vector<ChannelSpec> channels() const;
  // Default: reaction (force on body2, world), reaction_local (body1 axes) and
  // moment (on body2 about `reaction_point`, world).
  virtual void outputs(const EvalContext& ctx, const ConstraintRow* rows, const double* lambda,
                       double* out) const;
  // World point about which the joint moment is reported (default body2 origin).
  virtual Vec3 reaction_point(const EvalContext& ctx) const { return ctx.body(body2).r; }
  // A lock (a joint's `lock`) holds its coordinates where they are when a
  // stage engages it: their values then become its zero (ConstraintSolver::hold).
  // Other constraints close to where they were built.
  virtual bool holds_where_engaged() const { return false; }

  bool starts_enabled = true;  // false: switched off until a stage engages it (a lock given as "released")

  int body1 = 0, body2 = 0;
  std::string name, type, pointer;

 protected:
  // Force and moment (about body2's origin) the rows exert on body2, world.
  void resultant_on_body2(const ConstraintRow* rows, const double* lambda, Vec3& F, Vec3& M) const;
};

// The primitive constraints every joint is built from. Vectors are in body
// frames (suffix l); `p` rows are written from index 0.
namespace primitive {
// x2 - x1 = 0 for the points s1l (body1) and s2l (body2): 3 rows.
void coincident(const EvalContext& ctx, int b1, const Vec3& s1l, int b2, const Vec3& s2l, ConstraintRow* p);
// a1 . b2 = 0 for unit vectors a1l (body1), b2l (body2): 1 row.
void perpendicular(const EvalContext& ctx, int b1, const Vec3& a1l, int b2, const Vec3& b2l, ConstraintRow* p);
// p1 . (x2 - x1) - s(t) = 0 with (s, s', s'') = target: 1 row.
void along(const EvalContext& ctx, int b1, const Vec3& p1l, const Vec3& s1l, int b2, const Vec3& s2l,
           double s, double sd, double sdd, ConstraintRow* p);
// angle of x2 from x1 about z1 minus s(t), wrapped to (-pi, pi]: 1 row.
void angle(const EvalContext& ctx, int b1, const Vec3& x1l, const Vec3& z1l, int b2, const Vec3& x2l,
           double s, double sd, double sdd, ConstraintRow* p);
}  // namespace primitive

}  // namespace offdyn
