// `wind`: drag on a projected area of a body at a point,
// F = 1/2 rho_air Cd A |U| U, U the wind of the environment at the point
// minus (when `relative`) the point's velocity.
#include "engine/model_builder.hpp"
#include "modules/modules.hpp"

namespace offdyn {
namespace {

class Wind : public ForceElement {
 public:
  int body = 0;
  Vec3 point = Vec3::Zero();  // body frame
  double cd_area = 0;         // Cd A
  bool relative = true;
  const Environment* env = nullptr;

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const BodyKin& k = ctx.body(body);
    const Vec3 x = k.r + k.R * point;
    Vec3 U = env->wind(x, ctx.t);
    if (relative) U -= ctx.velocity_at(body, x);
    const Vec3 F = 0.5 * env->air_density * cd_area * U.norm() * U;
    loads.force_at(body, F, x, k.r);
    for (int i = 0; i < 3; ++i) out[i] = F[i];
    out[3] = U.norm();
  }
  std::vector<ChannelSpec> channels() const override { return outputs(); }
  static std::vector<ChannelSpec> outputs() {
    return {{"force", 3, "N", "wind force, world"}, {"speed", 1, "m/s", "(relative) wind speed at the point"}};
  }
  std::vector<int> bodies() const override { return {body}; }
};

void build(const ParamReader& r, ModelBuilder& b) {
  auto e = new_element<Wind>(r);
  e->body = b.body(r.str("body"), r.ptr("body"));
  e->point = r.vec3("point");
  e->cd_area = r.number("cd") * r.number("area");
  e->relative = r.flag("relative");
  e->env = b.model().environment.get();
  b.add_force(std::move(e));
}

}  // namespace

void register_wind(Registry& reg) {
  TypeInfo t;
  t.name = "wind";
  t.category = Category::Force;
  t.summary = "wind drag 1/2 rho_air Cd A |U| U on a projected area of a body at a point (environment.wind)";
  t.params = {param("body", PType::BodyName, "the body").req(),
              param("point", PType::Vec3, "where the force acts, body frame").u("m").def({0, 0, 0}),
              param("area", PType::Number, "projected area A").u("m^2").gt(0).req(),
              param("cd", PType::Number, "drag coefficient").ge(0).def(1.0),
              param("relative", PType::Bool, "use the wind relative to the moving point").def(true)};
  t.outputs = Wind::outputs();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
