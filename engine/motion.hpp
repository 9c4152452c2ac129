// Prescribed time functions: scalar motions (payout, drive angles, loads)
// and pose motions (6-DOF deck or vessel motion for kinematic bodies).
#pragma once
#include "engine/math.hpp"

namespace offdyn {

struct ScalarSample {
  double value = 0, rate = 0, accel = 0;  // f, df/dt, d2f/dt2
};

// A pose relative to the body's reference pose: position offset in world
// axes, and a rotation applied on top of the reference orientation.
struct PoseSample {
  Vec3 offset = Vec3::Zero(), velocity = Vec3::Zero(), acceleration = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 omega = Vec3::Zero(), alpha = Vec3::Zero();  // world axes
};

class Motion {
 public:
  virtual ~Motion() = default;
  virtual bool is_pose() const = 0;
  // Only called when !is_pose() (checked at load time).
  virtual ScalarSample scalar(double t) const { return {}; }
  // Only called when is_pose().
  virtual PoseSample pose(double t) const { return {}; }
};

// A scalar that is either a constant or a motion (e.g. an external force component).
struct ScalarSource {
  double constant = 0;
  const Motion* motion = nullptr;
  double operator()(double t) const { return motion ? motion->scalar(t).value : constant; }
};

// A pose from six DOF time series (surge, sway, heave along world axes; roll,
// pitch, yaw applied in ZYX order), with the angular velocity and
// acceleration from the Euler-angle rates.
PoseSample pose_from_dofs(const ScalarSample q[6]);

// C2 smooth step 0 -> 1 over [0, T] (10s^3 - 15s^4 + 6s^5) with derivatives:
// fades motions in without a jump in velocity or acceleration.
ScalarSample smooth_ramp(double t, double T);

}  // namespace offdyn
