// `shock_absorber`: the hoist-rope shock absorber of the seed's crane as an
// element between two points (boom and absorber sheave): tension-only force
// from the smooth characteristic of eqs. 9.62-9.66 on the elongation beyond
// the free length, plus viscous damping while stretched.
#include "elements/absorber_characteristic.hpp"
#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

class ShockAbsorber : public ForceElement {
 public:
  PointRef a, b;
  double free_length = 0, damping = 0;
  AbsorberCharacteristic law{1, 2, 0.1, 1, 1.1};

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const Vec3 xa = ctx.position(a), xb = ctx.position(b);
    const Vec3 d = xb - xa;
    const double l = d.norm();
    const Vec3 e = l > 1e-12 ? Vec3(d / l) : Vec3::Zero();
    const double x = l - free_length;
    const double rate = e.dot(ctx.velocity(b) - ctx.velocity(a));
    // The characteristic passes through (0, 0); in compression the absorber is slack.
    const double T = x > 0 ? std::max(0.0, law.force(x) + damping * rate) : 0.0;
    const Vec3 F_b = -T * e;
    apply_pair(ctx, loads, b, F_b, xb, a, xa);
    out[0] = F_b.x(), out[1] = F_b.y(), out[2] = F_b.z();
    out[3] = T;
    out[4] = x;
  }
  int switch_count() const override { return 1; }
  void switches(const EvalContext& ctx, double* g) const override {
    g[0] = (ctx.position(b) - ctx.position(a)).norm() - free_length;
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "force on the 'to' point, world"},
            {"tension", 1, "N", "absorber force (>= 0)"},
            {"extension", 1, "m", "stroke x_bar = length - free length"}};
  }
  std::vector<int> bodies() const override { return {a.body, b.body}; }
  std::vector<StiffnessEstimate> stiffness() const override { return {{law.c, damping, a.body, b.body}}; }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<ShockAbsorber>(r);
  const auto a = bld.point(r, "from"), b = bld.point(r, "to");
  if (!a || !b) return;
  e->a = *a, e->b = *b;
  const double s1 = r.number("S1"), s2 = r.number("S2"), d1 = r.number("delta1"), d2 = r.number("delta2");
  if (!(s2 > s1)) r.error("S2", "S2 must exceed S1", std::to_string(s2), "> S1 = " + std::to_string(s1));
  if (!(d2 > d1)) r.error("delta2", "delta2 must exceed delta1", std::to_string(d2), "> delta1 = " + std::to_string(d1));
  if (s2 > s1 && d2 > d1 && !(s1 / d1 > (s2 - s1) / (d2 - d1)))
    r.error("", "working range must be softer than the stiff ends", "", "S1/delta1 > (S2-S1)/(delta2-delta1)");
  if (s2 > s1 && d2 > d1) e->law = AbsorberCharacteristic(s1, s2, d1, d2, r.number("a"));
  e->free_length = r.has("free_length") ? r.number("free_length")
                                        : (bld.initial_position(*b) - bld.initial_position(*a)).norm();
  e->damping = r.number("damping");
  bld.add_force(std::move(e));
}

}  // namespace

void register_shock_absorber(Registry& reg) {
  TypeInfo t;
  t.name = "shock_absorber";
  t.category = Category::Force;
  t.summary = "hoist-rope shock absorber: tension-only smooth characteristic of seed eqs. 9.62-9.66 (ERRATA)";
  t.params = {param("from", PType::Point, "fixed end (boom)").req(),
              param("to", PType::Point, "moving end (absorber sheave)").req(),
              param("S1", PType::Number, "force where the working range starts").u("N").gt(0).req(),
              param("S2", PType::Number, "force where the working range ends").u("N").gt(0).req(),
              param("delta1", PType::Number, "stroke at S1").u("m").gt(0).req(),
              param("delta2", PType::Number, "stroke at S2").u("m").gt(0).req(),
              param("a", PType::Number, "where the smooth branch joins the stiff lines (x = +-a*Delta)").gt(1).le(2)
                  .def(1.1),
              param("damping", PType::Number, "viscous damping while stretched").u("N s/m").ge(0).def(0.0),
              param("free_length", PType::Number, "distance at zero stroke; default: initial distance").u("m").ge(0)};
  t.outputs = ShockAbsorber().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
