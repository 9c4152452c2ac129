// Compiled body data: part of the immutable Model.
#pragma once
#include <map>
#include <string>

#include "engine/math.hpp"
#include "engine/motion.hpp"

namespace offdyn {

enum class BodyKind { Ground, Kinematic, PointMass, Rigid };

// What a body looks like in the VTK series (ParaView): a rigid body's
// `shape` (which also gives its inertia) or the drawing-only `shape` of
// the other body types, centred at the body origin (a rigid body's centre
// of mass); None: drawn as a marker (one vertex) at the origin.
struct BodyShape {
  enum class Kind { None, Box, Cylinder, Sphere } kind = Kind::None;
  Vec3 size = Vec3::Zero();  // box: edges along x, y, z; cylinder (along z): diameter, length; sphere: diameter
};

struct BodyDef {
  std::string name;
  std::string type;     // registry type name ("rigid", ...)
  std::string pointer;  // JSON pointer of its definition
  BodyKind kind = BodyKind::Ground;
  double mass = 0;
  Mat3 inertia = Mat3::Zero();      // about the centre of mass, body axes
  Mat3 inertia_inv = Mat3::Zero();
  Vec3 position = Vec3::Zero();     // initial / reference, world
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero();          // world
  Vec3 angular_velocity = Vec3::Zero();  // body axes
  const Motion* motion = nullptr;        // kinematic bodies only
  std::map<std::string, Vec3> markers;   // body frame
  BodyShape shape;                       // for drawing only
  int state_offset = -1;                 // into the State vector; -1 if not dynamic

  bool dynamic() const { return kind == BodyKind::PointMass || kind == BodyKind::Rigid; }
  int state_size() const { return kind == BodyKind::Rigid ? 13 : kind == BodyKind::PointMass ? 6 : 0; }
};

// Layout of a rigid body's 13 states: r(3) world, p(4) quaternion w,x,y,z,
// v(3) world, omega(3) body axes. A point mass has r(3), v(3).
namespace rigid_layout {
constexpr int r = 0, p = 3, v = 7, w = 10;
}
namespace point_layout {
constexpr int r = 0, v = 3;
}

// Kinematics of every body during one evaluation, world axes.
struct BodyKin {
  Vec3 r = Vec3::Zero();
  Mat3 R = Mat3::Identity();
  Vec3 v = Vec3::Zero();
  Vec3 w = Vec3::Zero();
  Vec3 a = Vec3::Zero();      // acceleration of the origin (known after the evaluation)
  Vec3 alpha = Vec3::Zero();  // angular acceleration
};

// Resultant load on a body: force (world) and moment about its origin (world).
struct BodyLoad {
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
};

// A point fixed to a body, body-frame coordinates.
struct PointRef {
  int body = 0;
  Vec3 local = Vec3::Zero();
};

}  // namespace offdyn
