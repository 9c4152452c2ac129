// `spring_damper`: a linear spring and dashpot between two points, acting in
// both directions, in tension only (rope-like) or in compression only, with
// an optional dead band (gap) around the free length.
#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

enum class Acts { Both, Tension, Compression };

class SpringDamper : public ForceElement {
 public:
  PointRef a, b;
  double k = 0, c = 0, free_length = 0, gap = 0;
  Acts acts = Acts::Both;

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const Vec3 xa = ctx.position(a), xb = ctx.position(b);
    const Vec3 d = xb - xa;
    const double l = d.norm();
    const Vec3 e = l > 1e-12 ? Vec3(d / l) : Vec3::Zero();  // no direction at zero length: no force
    const double rate = e.dot(ctx.velocity(b) - ctx.velocity(a));
    const double ext = l - free_length;
    // Inside the gap the element is inactive; outside, the spring acts on the
    // extension beyond the gap and the dashpot only while engaged.
    double tension = 0;
    if (ext > gap) tension = k * (ext - gap) + c * rate;
    else if (ext < -gap) tension = k * (ext + gap) + c * rate;
    if (acts == Acts::Tension) tension = std::max(tension, 0.0);
    if (acts == Acts::Compression) tension = std::min(tension, 0.0);
    // With free play the ends are in contact only while engaged: the dashpot
    // may not pull them back across the gap (no sticky impacts). Without a
    // gap the element stays the linear spring-dashpot.
    if (gap > 0 && ext > gap) tension = std::max(tension, 0.0);
    if (gap > 0 && ext < -gap) tension = std::min(tension, 0.0);
    const Vec3 F_b = -tension * e;  // force on the `to` point
    apply_pair(ctx, loads, b, F_b, xb, a, xa);
    out[0] = F_b.x(), out[1] = F_b.y(), out[2] = F_b.z();
    out[3] = tension;
    out[4] = ext;
    out[5] = l;
  }
  // Kinks: the edges of the dead band, or zero extension for one-way springs.
  int switch_count() const override { return gap > 0 ? 2 : acts != Acts::Both ? 1 : 0; }
  void switches(const EvalContext& ctx, double* g) const override {
    const double ext = (ctx.position(b) - ctx.position(a)).norm() - free_length;
    g[0] = ext - gap;
    if (gap > 0) g[1] = ext + gap;
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "force on the 'to' point, world"},
            {"tension", 1, "N", "axial force, positive pulling the ends together"},
            {"extension", 1, "m", "length minus free length"},
            {"length", 1, "m", "distance between the points"}};
  }
  std::vector<int> bodies() const override { return {a.body, b.body}; }
  std::vector<StiffnessEstimate> stiffness() const override { return {{k, c, a.body, b.body}}; }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<SpringDamper>(r);
  const auto a = bld.point(r, "from"), b = bld.point(r, "to");
  if (!a || !b) return;
  e->a = *a;
  e->b = *b;
  e->k = r.number("stiffness");
  e->c = r.number("damping");
  e->gap = r.number("gap");
  e->free_length = r.has("free_length") ? r.number("free_length")
                                        : (bld.initial_position(*b) - bld.initial_position(*a)).norm();
  const std::string acts = r.str("acts");
  e->acts = acts == "tension" ? Acts::Tension : acts == "compression" ? Acts::Compression : Acts::Both;
  if (e->acts == Acts::Both && e->free_length == 0 && e->k > 0)
    r.error("free_length", "a two-way spring of zero free length has no direction at rest", "0",
            "free_length > 0, or acts \"tension\"");
  bld.add_force(std::move(e));
}

}  // namespace

void register_spring_damper(Registry& reg) {
  TypeInfo t;
  t.name = "spring_damper";
  t.category = Category::Force;
  t.summary = "linear spring and dashpot between two points; both ways, tension or compression only, optional gap";
  t.params = {param("from", PType::Point, "first end").req(),
              param("to", PType::Point, "second end").req(),
              param("stiffness", PType::Number, "spring stiffness k").u("N/m").ge(0).req(),
              param("damping", PType::Number, "dashpot coefficient c").u("N s/m").ge(0).def(0.0),
              param("free_length", PType::Number, "unstretched length; default: initial distance").u("m").ge(0),
              param("acts", PType::Choice, "direction of action").one_of({"both", "tension", "compression"}).def("both"),
              param("gap", PType::Number, "dead band around the free length (free play)").u("m").ge(0).def(0.0)};
  t.outputs = SpringDamper().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
