// `point_mass`: 3 translational DOF, no attitude (a hook, a payload point).
#include "elements/body_common.hpp"
#include "elements/elements.hpp"

namespace offdyn {
namespace {

void build(const ParamReader& r, ModelBuilder& b) {
  BodyDef body;
  body.name = r.str("name");
  body.type = "point_mass";
  body.pointer = r.pointer();
  body.kind = BodyKind::PointMass;
  body.mass = r.number("mass");
  body.position = r.vec3("position");
  body.velocity = r.vec3("velocity");
  check_shape(r, "shape");
  body.shape = read_shape(r, "shape");
  b.add_body(std::move(body));
}

}  // namespace

void register_point_mass(Registry& reg) {
  TypeInfo t;
  t.name = "point_mass";
  t.category = Category::Body;
  t.summary = "point mass with 3 translational DOF";
  t.params = {param("mass", PType::Number, "mass").u("kg").gt(0).req(),
              param("position", PType::Vec3, "initial position, world").u("m").def({0, 0, 0}),
              param("velocity", PType::Vec3, "initial velocity, world").u("m/s").def({0, 0, 0}),
              shape_param("drawn in the VTK series, centred at the point (no inertia: a point mass has none)")};
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
