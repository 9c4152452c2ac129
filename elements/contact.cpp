// `contact`: points of a body against a plane fixed to another body. Normal
// force k*delta + c*delta_dot while a point penetrates, never pulling;
// Coulomb friction regularised as mu*N*tanh(|v_t|/v_eps) against the sliding
// velocity (ERRATA: the seed's sgn(v) needs smoothing for integration).
#include <cmath>

#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

constexpr int kMaxPoints = 64;

class Contact : public ForceElement {
 public:
  int body = 0, surface = 0;
  std::vector<Vec3> points;  // body frame of `body`
  Vec3 s_point = Vec3::Zero(), s_normal = Vec3::UnitZ();  // surface body frame, normal unit
  double k = 0, c = 0, mu = 0, v_eps = 1e-3;

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const BodyKin& kb = ctx.body(body);
    const BodyKin& ks = ctx.body(surface);
    const Vec3 n = ks.R * s_normal, x0 = ks.r + ks.R * s_point;
    Vec3 total = Vec3::Zero();
    double normal_sum = 0, max_pen = -INFINITY;
    int touching = 0;
    for (const Vec3& p : points) {
      const Vec3 x = kb.r + kb.R * p;
      const double pen = -n.dot(x - x0);
      max_pen = std::max(max_pen, pen);
      if (pen <= 0) continue;
      const Vec3 vrel = ctx.velocity_at(body, x) - ctx.velocity_at(surface, x);
      const double vn = vrel.dot(n);
      const double N = std::max(0.0, k * pen - c * vn);
      if (N == 0) continue;
      ++touching;
      const Vec3 vt = vrel - vn * n;
      const double s = vt.norm();
      const Vec3 Ft = s > 1e-15 ? Vec3(-mu * N * std::tanh(s / v_eps) * vt / s) : Vec3::Zero();
      const Vec3 F = N * n + Ft;
      loads.force_at(body, F, x, kb.r);
      loads.force_at(surface, -F, x, ks.r);
      total += F;
      normal_sum += N;
    }
    out[0] = total.x(), out[1] = total.y(), out[2] = total.z();
    out[3] = normal_sum;
    out[4] = max_pen;
    out[5] = touching;
  }
  int switch_count() const override { return int(points.size()); }
  void switches(const EvalContext& ctx, double* g) const override {  // penetration of each point
    const BodyKin &kb = ctx.body(body), &ks = ctx.body(surface);
    const Vec3 n = ks.R * s_normal, x0 = ks.r + ks.R * s_point;
    for (std::size_t i = 0; i < points.size(); ++i) g[i] = -n.dot(kb.r + kb.R * points[i] - x0);
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "total contact force on the body, world"},
            {"normal_force", 1, "N", "sum of the normal forces"},
            {"penetration", 1, "m", "largest penetration of a point (negative: clear of the plane)"},
            {"points_in_contact", 1, "-", "number of points pressing on the plane"}};
  }
  std::vector<int> bodies() const override { return {body, surface}; }
  // All points touching at once: n k on the body.
  std::vector<StiffnessEstimate> stiffness() const override {
    const double n = double(points.size());
    return {{n * k, n * c, body, surface}};
  }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Contact>(r);
  e->body = bld.body(r.str("body"), r.ptr("body"));
  e->points = r.vec3_list("points");
  if (e->points.size() > kMaxPoints)
    r.error("points", "too many contact points", std::to_string(e->points.size()), "at most " + std::to_string(kMaxPoints));
  const ParamReader s = r.sub("surface");
  e->surface = s.has("body") ? bld.body(s.str("body"), s.ptr("body")) : 0;
  e->s_point = s.vec3("point");
  const Vec3 n = s.has("normal") ? s.vec3("normal") : Vec3::UnitZ();
  if (n.norm() < 1e-12) s.error("normal", "normal has zero length", "[0, 0, 0]", "a non-zero direction");
  else e->s_normal = n.normalized();
  if (e->surface == e->body) r.error("surface", "a body cannot touch a plane of its own", "", "another body");
  e->k = r.number("stiffness");
  e->c = r.number("damping");
  e->mu = r.number("friction");
  e->v_eps = r.number("friction_velocity");
  bld.add_force(std::move(e));
}

}  // namespace

void register_contact(Registry& reg) {
  TypeInfo t;
  t.name = "contact";
  t.category = Category::Force;
  t.summary = "body points against a plane on another body: unilateral spring-damper with regularised Coulomb friction";
  t.params = {param("body", PType::BodyName, "body whose points touch the plane").req(),
              param("points", PType::Vec3List, "contact points, body frame").u("m").req(),
              param("surface", PType::Object, "the plane, fixed to a body")
                  .with({param("body", PType::BodyName, "body carrying the plane").def("ground"),
                         param("point", PType::Vec3, "a point of the plane, body frame").u("m").def({0, 0, 0}),
                         param("normal", PType::Vec3, "outward normal, body frame").def({0, 0, 1})})
                  .req(),
              param("stiffness", PType::Number, "normal stiffness per point").u("N/m").ge(0).req(),
              param("damping", PType::Number, "normal damping per point").u("N s/m").ge(0).def(0.0),
              param("friction", PType::Number, "Coulomb coefficient mu").ge(0).def(0.0),
              param("friction_velocity", PType::Number, "regularisation speed v_eps of the friction law").u("m/s")
                  .gt(0).def(1e-3)};
  t.outputs = Contact().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
