// `external`: a force and moment on a body whose components are constants,
// "=expressions" or names of scalar motions (e.g. a drive torque history).
#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

class External : public ForceElement {
 public:
  int body = 0;
  Vec3 point = Vec3::Zero();
  ScalarSource f[3], m[3];
  bool body_frame = false;

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const BodyKin& k = ctx.body(body);
    Vec3 F(f[0](ctx.t), f[1](ctx.t), f[2](ctx.t)), M(m[0](ctx.t), m[1](ctx.t), m[2](ctx.t));
    if (body_frame) F = k.R * F, M = k.R * M;
    loads.force_at(body, F, k.r + k.R * point, k.r);
    loads.moment(body, M);
    for (int i = 0; i < 3; ++i) out[i] = F[i], out[3 + i] = M[i];
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "applied force, world"}, {"moment", 3, "N m", "applied moment, world"}};
  }
  std::vector<int> bodies() const override { return {body}; }
};

void read_components(const ParamReader& r, const char* key, ModelBuilder& bld, ScalarSource* out) {
  const json& v = r.raw(key);
  if (v.is_null()) return;
  if (!v.is_array() || v.size() != 3) {
    r.error(key, "expected 3 components", short_dump(v), "[x, y, z] of numbers or scalar motion names");
    return;
  }
  for (int i = 0; i < 3; ++i) {
    const std::string p = r.ptr(key) + "/" + std::to_string(i);
    double x;
    std::string err;
    const bool name = v[i].is_string() && !v[i].get<std::string>().empty() && v[i].get<std::string>()[0] != '=';
    if (!name && !r.parameters().to_number(v[i], x, err)) {
      bld.diag().error(p, err, short_dump(v[i]), "a number, \"=expression\" or scalar motion name");
      continue;
    }
    out[i] = bld.scalar(v[i], p);
  }
}

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<External>(r);
  e->body = bld.body(r.str("body"), r.ptr("body"));
  e->point = r.vec3("point");
  e->body_frame = r.str("frame") == "body";
  read_components(r, "force", bld, e->f);
  read_components(r, "moment", bld, e->m);
  bld.add_force(std::move(e));
}

}  // namespace

void register_external_load(Registry& reg) {
  TypeInfo t;
  t.name = "external";
  t.category = Category::Force;
  t.summary = "prescribed force and moment on a body; components are numbers or scalar motion names";
  t.params = {param("body", PType::BodyName, "loaded body").req(),
              param("point", PType::Vec3, "point of application, body frame").u("m").def({0, 0, 0}),
              param("force", PType::Any, "[Fx, Fy, Fz]: numbers, \"=expr\" or scalar motion names").u("N"),
              param("moment", PType::Any, "[Mx, My, Mz]: numbers, \"=expr\" or scalar motion names").u("N m"),
              param("frame", PType::Choice, "axes of the components").one_of({"world", "body"}).def("world")};
  t.outputs = External().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
