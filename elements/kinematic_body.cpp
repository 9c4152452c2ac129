// `kinematic` and `ground`: bodies whose pose is prescribed (a deck, a
// vessel, a ramp) or fixed (a frame on the ground).
#include "elements/body_common.hpp"
#include "elements/elements.hpp"

namespace offdyn {
namespace {

void build(const ParamReader& r, ModelBuilder& b, BodyKind kind) {
  BodyDef body;
  body.name = r.str("name");
  body.type = kind == BodyKind::Ground ? "ground" : "kinematic";
  body.pointer = r.pointer();
  body.kind = kind;
  body.position = r.vec3("position");
  body.orientation = read_orientation(r, "orientation");
  body.markers = read_markers(r, "markers");
  check_shape(r, "shape");
  body.shape = read_shape(r, "shape");
  if (kind == BodyKind::Kinematic && r.has("motion"))
    body.motion = b.motion(r.str("motion"), r.ptr("motion"), true);
  b.add_body(std::move(body));
}

std::vector<ParamSpec> pose_params() {
  return {param("position", PType::Vec3, "reference position of the body origin, world").u("m").def({0, 0, 0}),
          orientation_param(), markers_param(),
          shape_param("drawn in the VTK series, centred at the body origin (cylinder axis = body z)")};
}

}  // namespace

void register_kinematic_body(Registry& reg) {
  TypeInfo t;
  t.name = "kinematic";
  t.category = Category::Body;
  t.summary = "body moved by a 6-DOF motion from its reference pose (deck, vessel); still without one";
  t.params = pose_params();
  t.params.insert(t.params.begin(), param("motion", PType::MotionName, "6-DOF motion (harmonic)"));
  t.build = [](const ParamReader& r, ModelBuilder& b) { build(r, b, BodyKind::Kinematic); };
  reg.add(std::move(t));

  TypeInfo g;
  g.name = "ground";
  g.category = Category::Body;
  g.summary = "fixed frame; name it \"ground\" to give the built-in ground markers";
  g.params = pose_params();
  g.build = [](const ParamReader& r, ModelBuilder& b) { build(r, b, BodyKind::Ground); };
  reg.add(std::move(g));
}

}  // namespace offdyn
