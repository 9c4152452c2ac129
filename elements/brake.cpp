// `brake`: a constant braking force at a radius (or a torque) against the
// turning of a revolute joint: the passive drive of the reel of seed 9.3.3
// ("a constant force applied at a dividing radius" of the gear, D_p / 2).
// The Coulomb law is regularised, B tanh(w / w0), as the winch's brake is:
// a brake at rest holds nothing until it creeps at about w0, so a static
// stage needs the joint held (a lock) and a dynamic one finds the brake
// slipping at any real speed. Reactions on the joint's body1.
#include <cmath>

#include "elements/drum.hpp"
#include "elements/elements.hpp"
#include "elements/joint.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

class Brake : public ForceElement {
 public:
  DrumLink link;
  double torque = 0, w0 = 0.01;

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const double w = link.speed(ctx);
    const double M = -torque * std::tanh(w / w0);
    const Vec3 a = link.axis(ctx);
    loads.moment(link.drum, M * a);
    loads.moment(link.frame, -M * a);
    out[0] = M;
    out[1] = w;
    out[2] = std::abs(M) / torque;
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"torque", 1, "N m", "brake moment on the joint's body2 about the axis (against its speed)"},
            {"speed", 1, "rad/s", "speed of body2 relative to body1 about the joint axis"},
            {"slip", 1, "", "|torque| / the brake's full torque: 1 slipping, below 1 creeping (about at rest)"}};
  }
  std::vector<int> bodies() const override { return {link.frame, link.drum}; }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Brake>(r);
  const bool by_torque = r.has("torque"), by_force = r.has("force");
  if (by_torque == by_force) {
    r.error("", "give the brake as a 'torque', or as a 'force' at a 'radius', one of them", "",
            "\"torque\": N m, or \"force\": N with \"radius\": m");
    return;
  }
  if (by_force && !r.has("radius")) r.error("radius", "a braking force acts at a radius", "", "\"radius\": m");
  if (by_torque && r.has("radius")) r.error("radius", "a radius goes with 'force'", "", "no radius with 'torque'");
  e->torque = by_torque ? r.number("torque") : r.number("force") * r.number("radius");
  e->w0 = r.number("velocity");
  const Constraint* c = bld.constraint(r.str("joint"), r.ptr("joint"));
  if (!c || !r.valid()) return;
  const auto* j = dynamic_cast<const RigidJoint*>(c);
  if (!j || j->kind != RigidJoint::Kind::Revolute) {
    r.error("joint", "a brake acts in a revolute joint", "joint '" + c->name + "' of type " + c->type,
            "a revolute joint");
    return;
  }
  if (!(e->torque > 0)) {
    r.error(by_torque ? "torque" : "force", "the brake must hold something", "0", "> 0");
    return;
  }
  e->link.frame = j->body1, e->link.drum = j->body2;
  e->link.F1 = j->F1, e->link.F2 = j->F2;
  bld.add_force(std::move(e));
}

}  // namespace

void register_brake(Registry& reg) {
  TypeInfo t;
  t.name = "brake";
  t.category = Category::Force;
  t.summary = "regularised Coulomb brake in a revolute joint: a torque, or a force at a radius (a reel's passive "
              "drive), against the joint's speed";
  t.params = {param("joint", PType::String, "the revolute joint it brakes (on body2, reaction on body1)").req(),
              param("torque", PType::Number, "brake torque").u("N m").ge(0),
              param("force", PType::Number, "braking force at `radius` (e.g. at the gear's dividing radius D_p / 2)")
                  .u("N").ge(0),
              param("radius", PType::Number, "radius of the braking force").u("m").gt(0),
              param("velocity", PType::Number, "speed at which the brake reaches tanh(1) = 76 % of its torque "
                    "(regularisation)").u("rad/s").gt(0).def(0.01)};
  t.outputs = Brake().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
