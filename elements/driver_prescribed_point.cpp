// `prescribed_point`: the displacement of a point from where it starts,
// along an axis of a reference body, follows a scalar motion: the seed's
// force-input travel drive (eqs. 9.29-9.30). One row; its multiplier is the
// drive force along the axis. The other directions stay free.
#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

class PrescribedPoint : public Constraint {
 public:
  Vec3 axis = Vec3::UnitX();  // unit, reference body frame
  Vec3 s1 = Vec3::Zero();     // start of the point, reference body frame
  Vec3 s2 = Vec3::Zero();     // the point, its body's frame
  const Motion* motion = nullptr;

  int rows() const override { return 1; }
  void evaluate(const EvalContext& ctx, ConstraintRow* p) const override {
    const ScalarSample s = motion->scalar(ctx.t);
    primitive::along(ctx, body1, axis, s1, body2, s2, s.value, s.rate, s.accel, p);
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"reaction", 1, "N", "drive force on the point along the axis"},
            {"force", 3, "N", "drive force on the point, world"},
            {"displacement", 1, "m", "displacement of the point along the axis"}};
  }
  void outputs(const EvalContext& ctx, const ConstraintRow* rows, const double* lambda, double* out) const override {
    const Vec3 n = ctx.body(body1).R * axis;
    out[0] = -lambda[0];
    for (int i = 0; i < 3; ++i) out[1 + i] = -lambda[0] * n[i];
    out[4] = rows[0].phi + motion->scalar(ctx.t).value;
  }
};

void build(const ParamReader& r, ModelBuilder& b) {
  auto d = new_element<PrescribedPoint>(r);
  const auto p = b.point(r, "point");
  d->body1 = b.body(r.str("reference"), r.ptr("reference"));
  d->motion = b.motion(r.str("motion"), r.ptr("motion"), false);
  if (!p || !d->motion) return;
  d->body2 = p->body;
  d->s2 = p->local;
  if (!b.model().bodies[d->body2].dynamic()) {
    r.error("point", "the driven point must be on a rigid body or point mass", "\"" + b.model().bodies[d->body2].name + "\"",
            "a point of a moving body");
    return;
  }
  const Vec3 ax = r.vec3("axis");
  if (ax.norm() < 1e-12) {
    r.error("axis", "axis has zero length", "[0, 0, 0]", "a non-zero direction");
    return;
  }
  d->axis = ax.normalized();
  const Mat3 R1 = b.initial_rotation(d->body1);
  d->s1 = R1.transpose() * (b.initial_position(*p) - b.initial_position({d->body1, Vec3::Zero()}));
  b.add_constraint(std::move(d));
}

}  // namespace

void register_prescribed_point_driver(Registry& reg) {
  TypeInfo t;
  t.name = "prescribed_point";
  t.category = Category::Joint;
  t.summary = "force-input drive: a point's displacement along an axis of a reference body follows a scalar motion";
  t.params = {param("point", PType::Point, "the driven point (\"body.marker\" or {body, point})").req(),
              param("reference", PType::BodyName, "body whose frame carries the axis (the deck)").def("ground"),
              param("axis", PType::Vec3, "direction of travel, reference body frame").def({1, 0, 0}),
              param("motion", PType::MotionName, "displacement from the start along the axis (m)").req()};
  t.outputs = PrescribedPoint().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
