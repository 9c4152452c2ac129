// Pay-out of a line through a guide (the J-lay ramp's point S, seed eqs.
// 9.79-9.86). The elements still on the vessel are held by the guide: each
// keeps the guide's orientation and slides along its axis by the paid-out
// length chi(t) (eq. 9.86: S sits at chi along the element in the guide).
// Stored elements are spaced l (1 + T0/EA) apart, so that the SDE behind S
// takes over the pretension T0 when an element lets go instead of starting
// from 0. Element j lets go when its far end has passed S, at
// chi = l + j l (1 + T0/EA); the next one is then the element in the guide.
// The last stored element is never let go, so the line always ends in it.
// The stored pipe is used up when that element's far end reaches S, at
// chi = l + (stored - 1) l (1 + T0/EA): paying out more stops the run
// (guide_overrun, the line's fault), instead of driving the last element on
// past S.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/constraint.hpp"
#include "engine/motion.hpp"

namespace offdyn {

// Paid-out length chi(t) [m] with its rate and acceleration: a constant
// speed or a scalar motion.
struct Payout {
  double speed = 0, ramp = 0;  // the speed fades in over `ramp` (the C2 step of smooth_ramp)
  const Motion* motion = nullptr;
  ScalarSample at(double t) const {
    if (motion) return motion->scalar(t);
    if (ramp <= 0 || t >= ramp) return {speed * (t - 0.5 * std::max(ramp, 0.0)), speed, 0.0};
    if (t <= 0) return {};
    // chi = speed * integral of 10s^3 - 15s^4 + 6s^5, s = t / ramp.
    const double s = t / ramp, r = smooth_ramp(t, ramp).value;
    return {speed * ramp * s * s * s * s * (2.5 - 3 * s + s * s), speed * r,
            speed / ramp * 30 * s * s * (1 - s) * (1 - s)};
  }
};

// The paid-out length at which stored element j lets go (its far end at S),
// and how many have let go at chi: the one rule the holds and the line's
// outputs share.
inline double guide_release(int j, double l, double spacing) { return l + j * spacing; }
inline int guide_released(double chi, double l, double spacing) {
  return chi < l ? 0 : 1 + int(std::floor((chi - l) / spacing));
}

// The pay-out at which the stored pipe is used up (the last element's far end at S).
inline double guide_capacity(int stored, double l, double spacing) { return guide_release(stored - 1, l, spacing); }
// Empty while chi(t) <= guide_capacity, else the message of the line's fault:
// its name, the time, the stored and the demanded length.
std::string guide_overrun(const std::string& line, const Payout& payout, int stored, double l, double spacing,
                          double t);

// Holds stored element j (0 = the first behind S) in the guide on body1.
class GuideHold : public Constraint {
 public:
  Payout payout;
  int j = 0;
  double l = 1;         // element length
  double spacing = 1;   // distance between the centres of stored elements
  bool last = false;    // the last stored element: held throughout
  Vec3 S = Vec3::Zero();           // guide point, body1 frame
  Mat3 A = Mat3::Identity();       // guide axes in body1: x out of the guide (towards the first end)
  Mat3 F2 = Mat3::Identity();      // the same axes in the element's frame

  int rows() const override { return 6; }
  // Centre of element j behind S at chi = 0.
  double behind() const { return 0.5 * l + j * spacing; }
  bool enabled(const EvalContext& ctx) const override { return last || payout.at(ctx.t).value < guide_release(j, l, spacing); }
  void evaluate(const EvalContext& ctx, ConstraintRow* rows) const override;
  int switch_count() const override { return last ? 0 : 1; }
  void switches(const EvalContext& ctx, double* g) const override {
    if (!last) g[0] = payout.at(ctx.t).value - guide_release(j, l, spacing);  // the last has no switch
  }
  Vec3 reaction_point(const EvalContext& ctx) const override { return ctx.body(body2).r; }
};

}  // namespace offdyn
