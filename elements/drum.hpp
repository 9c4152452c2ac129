// A winch drum that a rope winds onto: the revolute joint it turns in and
// the turned angle, counted over any number of turns. The `winch` element
// owns the link and the angle's history; the rope it drives reads both
// (its unstretched length is length + payout - radius * angle).
#pragma once
#include <cmath>
#include <string>

#include "engine/force_element.hpp"

namespace offdyn {

struct DrumLink {
  int frame = 0, drum = 0;       // body1 (the winch's frame) and body2 (the drum) of the joint
  Mat3 F1 = Mat3::Identity();    // the joint frame in body1 (z = axis)
  Mat3 F2 = Mat3::Identity();    // the joint frame in body2, equal to R1 F1 in the world at the start
  double radius = 0;
  const ForceElement* owner = nullptr;  // the winch: its history holds the angle

  Vec3 axis(const EvalContext& ctx) const { return ctx.body(frame).R * F1.col(2); }
  // Rotation of the drum about the axis from the start, in (-pi, pi].
  double raw_angle(const EvalContext& ctx) const {
    const Mat3 Q = (ctx.body(frame).R * F1).transpose() * (ctx.body(drum).R * F2);
    return std::atan2(Q(1, 0) - Q(0, 1), Q(0, 0) + Q(1, 1));
  }
  // The angle over all turns: the last committed angle plus the change of
  // the raw angle since then, taken in (-pi, pi] (the drum turns less than
  // half a turn per step; Winch::fault stops a run that comes near it).
  double angle(const EvalContext& ctx) const {
    const double* h = ctx.history ? ctx.history + owner->history_offset : nullptr;
    if (!h) return raw_angle(ctx);
    return h[0] + wrap(raw_angle(ctx) - h[1]);
  }
  double speed(const EvalContext& ctx) const {
    return (ctx.body(drum).w - ctx.body(frame).w).dot(axis(ctx));
  }
  static double wrap(double a) { return std::remainder(a, 2 * M_PI); }
};

// A rope that a winch may drive (the `rope` element).
class DrumDriven {
 public:
  // Couples the rope to the drum; an error message when it cannot be.
  virtual std::string attach_drum(const DrumLink* link) = 0;
  // The rope's tension at the present evaluation's state.
  virtual double drum_tension(const EvalContext& ctx) const = 0;

 protected:
  ~DrumDriven() = default;
};

}  // namespace offdyn
