// The geometry and the losses of a rope's sheaves (elements/rope.cpp).
//
// Geometry. A sheave of radius r at path point i is a circle about its centre
// x_i in the plane normal to its axis a (fixed in the sheave's body), and the
// rope runs counterclockwise about a over it, from the incoming segment to
// the outgoing one. Each straight segment is tangent to the circles at its
// ends: the tangent point towards a neighbour is taken in the sheave's plane
// from the neighbour's end of the segment projected into that plane (a fleet
// angle out of the plane leaves the tangent point where it is in the plane;
// the segment itself runs straight in 3D). Adjacent sheaves depend on each
// other; a Gauss-Seidel sweep over the sheaves converges by a factor of about
// r/d per sweep (d the segment length). The wrap theta_i is the angle from
// the incoming to the outgoing tangent point about a, in (-90, 270] degrees,
// and the rope's length adds r_i theta_i. In the sheave's plane l is
// stationary in the tangent points; with a fleet angle it is not (the
// tangent point is held at the sheave's edge in projection), so the element
// takes l' (for its damping) from central differences of l along the motion.
//
// Losses. Over sheave i the ratio of the tension before it (towards the first
// path point) to the one after is exp(psi_i sigma(u_i)), psi_i = -ln(eta) for
// an efficiency eta or mu theta_i for capstan friction (the deflection angle
// between the segments where r = 0), sigma(u) = tanh(u / v_run), u_i the
// speed at which the rope runs over the sheave towards the first path point.
// With the rope's material fixed at its last point (the dead end; the payout
// goes on at the first point, the winch), u_i = -(rate of the length after
// sheave i). A rope at rest over a sheave (u = 0) carries equal tensions on
// both sides: the standard choice between the two limiting friction states.
#pragma once
#include <algorithm>
#include <cmath>

#include "engine/math.hpp"

namespace offdyn::rope {

struct Sheave {
  double radius = 0;
  double log_ratio = 0;  // -ln(efficiency): log of T_high/T_low per passage
  double mu = 0;         // capstan friction coefficient on the wrap angle
  Vec3 axis = Vec3::UnitZ();  // sheave body frame, unit; the rope runs counterclockwise about it
  bool lossy() const { return log_ratio > 0 || mu > 0; }
};

// The tangent point on the circle (centre c, unit axis a, radius r) of the
// straight rope to or from q: arriving (`in`) or leaving, counterclockwise about a.
inline Vec3 tangent_point(const Vec3& c, const Vec3& a, double r, const Vec3& q, bool in) {
  Vec3 d = q - c;
  d -= a.dot(d) * a;
  const double m = d.norm();
  if (!(m > 0)) return c;
  const Vec3 u = d / m, w = a.cross(u);
  const double cb = std::min(1.0, r / m), sb = std::sqrt(1 - cb * cb);  // q inside the circle: touches at u
  return c + r * (cb * u + (in ? sb : -sb) * w);
}

// Segment j runs from A[j] to B[j]; x are the path points (sheave centres),
// a the sheaves' axes in the world (used where radius > 0). Fills A, B and the
// wraps theta (0 where radius = 0) for n path points.
inline void wrap_sheaves(int n, const Vec3* x, const Vec3* a, const Sheave* sh, Vec3* A, Vec3* B, double* theta) {
  for (int j = 0; j + 1 < n; ++j) A[j] = x[j], B[j] = x[j + 1];
  for (int i = 0; i < n; ++i) theta[i] = 0;
  for (int sweep = 0; sweep < 60; ++sweep) {
    bool moved = false;
    for (int i = 1; i + 1 < n; ++i) {
      const double r = sh[i].radius;
      if (!(r > 0)) continue;
      const Vec3 in = tangent_point(x[i], a[i], r, A[i - 1], true);
      const Vec3 out = tangent_point(x[i], a[i], r, B[i], false);
      const double tol = 1e-13 * (1 + x[i].norm());  // a few ulps of the coordinates
      moved = moved || (in - B[i - 1]).norm() > tol || (out - A[i]).norm() > tol;
      B[i - 1] = in, A[i] = out;
    }
    if (!moved) break;
  }
  for (int i = 1; i + 1 < n; ++i) {
    if (!(sh[i].radius > 0)) continue;
    const Vec3 p = B[i - 1] - x[i], q = A[i] - x[i];
    double th = std::atan2(a[i].dot(p.cross(q)), p.dot(q));
    if (th < -M_PI / 2) th += 2 * M_PI;
    theta[i] = th;
  }
}

}  // namespace offdyn::rope
