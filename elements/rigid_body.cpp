// `rigid`: a 6-DOF rigid body, position of its centre of mass and a unit
// quaternion; inertia given directly or from a uniform shape.
#include <cmath>

#include <Eigen/Eigenvalues>

#include "elements/body_common.hpp"
#include "elements/elements.hpp"

namespace offdyn {
namespace {

// Inertia about the centre of a uniform solid (body axes; cylinder along z).
bool shape_inertia(const ParamReader& s, double m, Mat3& I) {
  I.setZero();
  int given = s.has("box") + s.has("cylinder") + s.has("sphere");
  if (given != 1) {
    s.error("", "give exactly one of box, cylinder, sphere", std::to_string(given) + " shapes", "one shape");
    return false;
  }
  if (s.has("box")) {
    const Vec3 d = s.vec3("box");
    I.diagonal() << m * (d.y() * d.y() + d.z() * d.z()) / 12, m * (d.x() * d.x() + d.z() * d.z()) / 12,
        m * (d.x() * d.x() + d.y() * d.y()) / 12;
  } else if (s.has("cylinder")) {
    const ParamReader c = s.sub("cylinder");
    const double r = c.number("diameter") / 2, L = c.number("length");
    I.diagonal() << m * (3 * r * r + L * L) / 12, m * (3 * r * r + L * L) / 12, m * r * r / 2;
  } else {
    const double r = s.sub("sphere").number("diameter") / 2;
    I.diagonal().setConstant(0.4 * m * r * r);
  }
  return true;
}

void build(const ParamReader& r, ModelBuilder& b) {
  BodyDef body;
  body.name = r.str("name");
  body.type = "rigid";
  body.pointer = r.pointer();
  body.kind = BodyKind::Rigid;
  body.mass = r.number("mass");
  if (r.has("inertia") == r.has("shape")) {
    r.error("", "give exactly one of 'inertia' and 'shape'", "", "inertia [Ixx, Iyy, Izz(, Ixy, Ixz, Iyz)] or shape");
  } else if (r.has("inertia")) {
    const auto v = r.numbers("inertia");
    if (v.size() >= 3) body.inertia.diagonal() << v[0], v[1], v[2];
    if (v.size() == 6) {
      body.inertia(0, 1) = body.inertia(1, 0) = v[3];
      body.inertia(0, 2) = body.inertia(2, 0) = v[4];
      body.inertia(1, 2) = body.inertia(2, 1) = v[5];
    }
  } else {
    shape_inertia(r.sub("shape"), body.mass, body.inertia);
    body.shape = read_shape(r, "shape");
  }
  if (body.inertia != Mat3::Zero() || r.has("inertia")) {
    // A physical inertia tensor is positive definite and its principal
    // moments satisfy the triangle inequality.
    Eigen::SelfAdjointEigenSolver<Mat3> es(body.inertia);
    const Vec3 p = es.eigenvalues();
    const bool pd = p.minCoeff() > 0;
    const double tol = 1e-9 * p.cwiseAbs().maxCoeff();
    const bool tri = p[0] + p[1] >= p[2] - tol && p[0] + p[2] >= p[1] - tol && p[1] + p[2] >= p[0] - tol;
    if (!pd || !tri)
      r.error(r.has("inertia") ? "inertia" : "shape", "inertia is not physical",
              "principal moments " + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]),
              "positive principal moments with I1 + I2 >= I3");
    else
      body.inertia_inv = body.inertia.inverse();
  }
  body.position = r.vec3("position");
  body.orientation = read_orientation(r, "orientation");
  body.velocity = r.vec3("velocity");
  body.angular_velocity = r.vec3("angular_velocity");
  body.markers = read_markers(r, "markers");
  b.add_body(std::move(body));
}

}  // namespace

void register_rigid_body(Registry& reg) {
  TypeInfo t;
  t.name = "rigid";
  t.category = Category::Body;
  t.summary = "rigid body with 6 DOF: centre-of-mass position and unit-quaternion attitude";
  t.params = {
      param("mass", PType::Number, "mass").u("kg").gt(0).req(),
      param("inertia", PType::Numbers, "about the centre of mass, body axes: [Ixx, Iyy, Izz] or "
            "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (tensor components)").u("kg m^2").len({3, 6}),
      shape_param("uniform solid instead of inertia (cylinder axis = body z); also drawn in the VTK series"),
      param("position", PType::Vec3, "initial centre of mass, world").u("m").def({0, 0, 0}),
      orientation_param(),
      param("velocity", PType::Vec3, "initial velocity, world").u("m/s").def({0, 0, 0}),
      param("angular_velocity", PType::Vec3, "initial angular velocity, body axes").u("rad/s").def({0, 0, 0}),
      markers_param()};
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
