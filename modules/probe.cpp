// `probe`: the sea at a fixed point (top-level "probes"): surface elevation
// above the still water level at (x, y), and the fluid velocity, acceleration
// and dynamic pressure at (x, y, z); zero when the point is dry. Applies no load.
#include "engine/model_builder.hpp"
#include "modules/modules.hpp"

namespace offdyn {
namespace {

class Probe : public ForceElement {
 public:
  Vec3 at = Vec3::Zero();
  const Environment* env = nullptr;

  void apply(const EvalContext& ctx, Loads&, double* out) const override {
    const FluidSample s = env->water(at, ctx.t);
    out[0] = s.elevation;
    for (int i = 0; i < 3; ++i) out[1 + i] = s.velocity[i], out[4 + i] = s.acceleration[i];
    out[7] = s.pressure;
  }
  std::vector<ChannelSpec> channels() const override { return outputs(); }
  static std::vector<ChannelSpec> outputs() {
    return {{"elevation", 1, "m", "surface elevation above the still water level at (x, y)"},
            {"velocity", 3, "m/s", "fluid velocity (waves and current), world"},
            {"acceleration", 3, "m/s^2", "fluid acceleration, world"},
            {"pressure", 1, "Pa", "dynamic wave pressure (hydrostatic excluded)"}};
  }
  std::vector<int> bodies() const override { return {}; }
};

void build(const ParamReader& r, ModelBuilder& b) {
  auto e = new_element<Probe>(r);
  e->at = r.vec3("at");
  e->env = b.model().environment.get();
  b.add_force(std::move(e));
}

}  // namespace

void register_probe(Registry& reg) {
  TypeInfo t;
  t.name = "probe";
  t.category = Category::Force;
  t.summary = "the sea at a fixed world point (usually listed under the top-level \"probes\"); applies no load";
  t.params = {param("at", PType::Vec3, "the point, world").u("m").req()};
  t.outputs = Probe::outputs();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
