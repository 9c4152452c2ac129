// `bushing`: a 6-DOF spring-damping element (SDE) between two body frames at
// a common point: the connecting element of the rigid finite element method.
// Translation is measured in body1 axes; relative rotation is the rotation
// vector of the relative quaternion from its initial value (exact for any
// angle about one axis, linear coupling for small rotations).
#include <algorithm>
#include <cmath>

#include "elements/elements.hpp"
#include "elements/sde.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

double dead_band(double x, double g) { return x > g ? x - g : x < -g ? x + g : 0.0; }

class Bushing : public ForceElement {
 public:
  PointRef p1, p2;  // attachment points on body1 and body2 (coincident at start)
  Quat rel0 = Quat::Identity();  // initial q1^-1 q2
  double k[6] = {}, c[6] = {}, gap[6] = {};

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const SdeMeasure s = sde_measure(ctx, p1, p2, rel0);
    const Vec3 &d = s.d, &ddot = s.ddot, &theta = s.theta, &wrel = s.wrel;
    Vec3 F, M;  // on body2, body1 axes
    for (int i = 0; i < 3; ++i) {
      const double u = dead_band(d[i], gap[i]), a = dead_band(theta[i], gap[3 + i]);
      F[i] = -k[i] * u - (u != 0 || gap[i] == 0 ? c[i] * ddot[i] : 0.0);
      M[i] = -k[3 + i] * a - (a != 0 || gap[3 + i] == 0 ? c[3 + i] * wrel[i] : 0.0);
    }
    Vec3 Fw, Mw;
    apply_sde(ctx, loads, p1, p2, s, F, M, Fw, Mw);
    for (int i = 0; i < 3; ++i) {
      out[i] = Fw[i];
      out[3 + i] = Mw[i];
      out[6 + i] = F[i];
      out[9 + i] = d[i];
      out[12 + i] = theta[i];
    }
  }
  // Exact (sde_jacobian): each axis of the law is linear outside its dead
  // band (slope -k, dashpot -c) and zero inside it, where the dashpot is off too.
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    const SdeMeasure s = sde_measure(ctx, p1, p2, rel0);
    Vec3 F, M;
    Mat6 Kx = Mat6::Zero(), Cv = Mat6::Zero();
    for (int i = 0; i < 3; ++i) {
      const double u = dead_band(s.d[i], gap[i]), a = dead_band(s.theta[i], gap[3 + i]);
      const bool du = u != 0 || gap[i] == 0, da = a != 0 || gap[3 + i] == 0;
      F[i] = -k[i] * u - (du ? c[i] * s.ddot[i] : 0.0);
      M[i] = -k[3 + i] * a - (da ? c[3 + i] * s.wrel[i] : 0.0);
      Kx(i, i) = du ? -k[i] : 0.0, Cv(i, i) = du ? -c[i] : 0.0;
      Kx(3 + i, 3 + i) = da ? -k[3 + i] : 0.0, Cv(3 + i, 3 + i) = da ? -c[3 + i] : 0.0;
    }
    sde_jacobian(ctx, p1, p2, s, F, M, Kx, Cv, sink);
  }
  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "force on body2, world"},
            {"moment", 3, "N m", "moment on body2, world"},
            {"force_local", 3, "N", "force on body2, body1 axes"},
            {"displacement", 3, "m", "relative displacement, body1 axes"},
            {"rotation", 3, "rad", "relative rotation vector, body1 axes"}};
  }
  std::vector<int> bodies() const override { return {p1.body, p2.body}; }
  std::vector<StiffnessEstimate> stiffness() const override {
    return {{std::max({k[0], k[1], k[2]}), std::max({c[0], c[1], c[2]}), p1.body, p2.body, false},
            {std::max({k[3], k[4], k[5]}), std::max({c[3], c[4], c[5]}), p1.body, p2.body, true}};
  }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Bushing>(r);
  const int b1 = bld.body(r.str("body1"), r.ptr("body1"));
  const int b2 = bld.body(r.str("body2"), r.ptr("body2"));
  if (b1 == b2) r.error("body2", "a bushing needs two different bodies", "\"" + r.str("body2") + "\"", "another body");
  const BodyDef& B1 = bld.model().bodies[b1];
  const BodyDef& B2 = bld.model().bodies[b2];
  const Vec3 r1 = bld.initial_position({b1, Vec3::Zero()}), r2 = bld.initial_position({b2, Vec3::Zero()});
  const Vec3 at = r.has("at") ? r.vec3("at") : r2;
  const Mat3 R1 = B1.orientation.toRotationMatrix(), R2 = B2.orientation.toRotationMatrix();
  e->p1 = {b1, R1.transpose() * (at - r1)};
  e->p2 = {b2, R2.transpose() * (at - r2)};
  e->rel0 = B1.orientation.conjugate() * B2.orientation;
  const auto k = r.numbers("stiffness"), c = r.numbers("damping"), g = r.numbers("gap");
  for (int i = 0; i < 6; ++i) {
    e->k[i] = i < int(k.size()) ? k[i] : 0;
    e->c[i] = i < int(c.size()) ? c[i] : 0;
    e->gap[i] = i < int(g.size()) ? g[i] : 0;
  }
  bld.add_force(std::move(e));
}

}  // namespace

void register_bushing(Registry& reg) {
  TypeInfo t;
  t.name = "bushing";
  t.category = Category::Force;
  t.summary = "6-DOF spring-damping element between two body frames (translations in body1 axes, rotation vector)";
  t.params = {param("body1", PType::BodyName, "first body (its axes measure the deformation)").req(),
              param("body2", PType::BodyName, "second body").req(),
              param("at", PType::Vec3, "common point at the start, world; default: body2 origin").u("m"),
              param("stiffness", PType::Numbers, "[kx, ky, kz, krx, kry, krz]").u("N/m, N m/rad").len({6}).ge(0).req(),
              param("damping", PType::Numbers, "[cx, cy, cz, crx, cry, crz]").u("N s/m, N m s/rad").len({6}).ge(0)
                  .def({0, 0, 0, 0, 0, 0}),
              param("gap", PType::Numbers, "free play per axis (m, rad)").len({6}).ge(0).def({0, 0, 0, 0, 0, 0})};
  t.outputs = Bushing().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
