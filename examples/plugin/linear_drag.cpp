// An out-of-tree element type: linear (viscous) drag F = -c v at a point of a
// body. It is built as a shared library and loaded with
//   offdyn run scene.json --plugin ./liboffdyn_example_plugin.so
// It uses only the public engine headers, exactly as a user's plugin would.
#include "engine/model_builder.hpp"
#include "engine/plugin.hpp"

namespace {

using namespace offdyn;

class LinearDrag : public ForceElement {
 public:
  PointRef at;
  double c = 0;

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const Vec3 x = ctx.position(at);
    const Vec3 F = -c * ctx.velocity(at);
    loads.force_at(at.body, F, x, ctx.body(at.body).r);
    out[0] = F.x(), out[1] = F.y(), out[2] = F.z();
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "drag force, world"}};
  }
  std::vector<int> bodies() const override { return {at.body}; }
};

void build(const ParamReader& r, ModelBuilder& b) {
  auto e = new_element<LinearDrag>(r);
  const auto p = b.point(r, "at");
  if (!p) return;
  e->at = *p;
  e->c = r.number("coefficient");
  b.add_force(std::move(e));
}

}  // namespace

OFFDYN_PLUGIN_ENTRY(offdyn::Registry* reg, int abi) {
  if (abi != OFFDYN_PLUGIN_ABI) return 1;  // built against another offdyn
  offdyn::TypeInfo t;
  t.name = "linear_drag";
  t.category = offdyn::Category::Force;
  t.summary = "viscous drag -c*v at a point of a body (example plugin)";
  t.params = {offdyn::param("at", offdyn::PType::Point, "point of application").req(),
              offdyn::param("coefficient", offdyn::PType::Number, "drag coefficient c").u("N s/m").ge(0).req()};
  t.outputs = LinearDrag().channels();
  t.build = build;
  reg->add(std::move(t));
  return 0;
}
