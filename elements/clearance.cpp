// `clearance`: a one-axis gap element (the seed's guides and anti-lift
// clearances). Along `axis` (fixed in the `from` body) the `to` point may
// move freely within +-gap; beyond it a unilateral spring-damper pushes it
// back, never pulling across the gap. With `offset_motion` the centre of
// the gap moves along the axis by a scalar motion delta(t): a stop driven
// through a spring, the seed's kinematic travel drive (eq. 9.27).
#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

enum class Side { Both, Positive, Negative };

class Clearance : public ForceElement {
 public:
  PointRef a, b;
  Vec3 axis = Vec3::UnitX();  // unit, in the body frame of a
  double gap = 0, k = 0, c = 0, offset = 0;
  Side side = Side::Both;
  const Motion* moving = nullptr;  // offset_motion: delta(t) added to offset

  // d = n.(x_b - x_a) - offset - delta(t) and its rate.
  void extension(const EvalContext& ctx, double& d, double& ddot) const {
    const BodyKin& ka = ctx.body(a.body);
    const Vec3 n = ka.R * axis;
    const Vec3 r = ctx.position(b) - ctx.position(a);
    d = n.dot(r) - offset;
    ddot = n.dot(ctx.velocity(b) - ctx.velocity(a)) + ka.w.cross(n).dot(r);
    if (moving) {
      const ScalarSample s = moving->scalar(ctx.t);
      d -= s.value, ddot -= s.rate;
    }
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const Vec3 xa = ctx.position(a), xb = ctx.position(b);
    const Vec3 n = ctx.body(a.body).R * axis;
    double d, ddot;
    extension(ctx, d, ddot);
    double f = 0;  // along n, positive resists motion of b beyond +gap
    if (d > gap && side != Side::Negative) f = std::max(0.0, k * (d - gap) + c * ddot);
    if (d < -gap && side != Side::Positive) f = std::min(0.0, k * (d + gap) + c * ddot);
    const Vec3 F_b = -f * n;
    apply_pair(ctx, loads, b, F_b, xb, a, xa);
    out[0] = F_b.x(), out[1] = F_b.y(), out[2] = F_b.z();
    out[3] = f;
    out[4] = d;
  }
  int switch_count() const override { return 2; }
  void switches(const EvalContext& ctx, double* g) const override {  // the two stops
    double d, ddot;
    extension(ctx, d, ddot);
    g[0] = d - gap;
    g[1] = d + gap;
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "force on the 'to' point, world"},
            {"normal_force", 1, "N", "contact force along the axis (+ at the +gap stop, - at the -gap stop)"},
            {"extension", 1, "m", "displacement d of 'to' from 'from' along the axis, minus offset (and offset_motion)"}};
  }
  std::vector<int> bodies() const override { return {a.body, b.body}; }
  std::vector<StiffnessEstimate> stiffness() const override { return {{k, c, a.body, b.body}}; }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Clearance>(r);
  const auto a = bld.point(r, "from"), b = bld.point(r, "to");
  if (!a || !b) return;
  e->a = *a, e->b = *b;
  const Vec3 ax = r.vec3("axis");
  if (ax.norm() < 1e-12) {
    r.error("axis", "axis has zero length", "[0, 0, 0]", "a non-zero direction");
    return;
  }
  e->axis = ax.normalized();
  e->gap = r.number("gap");
  e->k = r.number("stiffness");
  e->c = r.number("damping");
  e->offset = r.number("offset");
  const std::string s = r.str("side");
  e->side = s == "positive" ? Side::Positive : s == "negative" ? Side::Negative : Side::Both;
  if (r.has("offset_motion")) {
    e->moving = bld.motion(r.str("offset_motion"), r.ptr("offset_motion"), false);
    if (!e->moving) return;
  }
  bld.add_force(std::move(e));
}

}  // namespace

void register_clearance(Registry& reg) {
  TypeInfo t;
  t.name = "clearance";
  t.category = Category::Force;
  t.summary = "one-axis gap element: free within +-gap, unilateral spring-damper beyond (guides, anti-lift)";
  t.params = {param("from", PType::Point, "point on the guiding body (its frame carries the axis)").req(),
              param("to", PType::Point, "point on the guided body").req(),
              param("axis", PType::Vec3, "direction of the gap, in the frame of the 'from' body").def({1, 0, 0}),
              param("gap", PType::Number, "free play each side").u("m").ge(0).req(),
              param("stiffness", PType::Number, "contact stiffness").u("N/m").ge(0).req(),
              param("damping", PType::Number, "contact damping").u("N s/m").ge(0).def(0.0),
              param("offset", PType::Number, "value of d at the centre of the gap").u("m").def(0.0),
              param("side", PType::Choice, "stops acting: both, only at +gap, only at -gap")
                  .one_of({"both", "positive", "negative"}).def("both"),
              param("offset_motion", PType::MotionName, "scalar motion delta(t) added to offset: the gap's centre "
                    "moves along the axis by it (a stop driven through the spring: the seed's kinematic travel drive, "
                    "eq. 9.27)").u("m")};
  t.outputs = Clearance().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
