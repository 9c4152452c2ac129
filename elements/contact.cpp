// `contact`: points of a body against a plane fixed to another body. Normal
// force k*delta + c*delta_dot while a point penetrates, never pulling;
// Coulomb friction regularised as mu*N*tanh(|v_t|/v_eps) against the sliding
// velocity (ERRATA: the seed's sgn(v) needs smoothing for integration), or
// per direction of the plane's axes by the elliptic law of friction_law.hpp;
// with `static_friction`, static stages use the same law on each point's
// tangential displacement since the stage began (a capped sticking spring).
#include <cmath>
#include <cstdio>

#include "elements/elements.hpp"
#include "elements/friction_law.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

constexpr int kMaxPoints = 64;
// A point slides where its friction is at 0.99 of its Coulomb limit or more
// (the slip beyond 2.65 regularisation lengths): channel points_sliding and
// the static note.
constexpr double kSliding = 0.99;

class Contact : public ForceElement {
 public:
  int body = 0, surface = 0;
  std::vector<Vec3> points;  // body frame of `body`
  // Surface body frame: a point of the plane, its unit normal and in-plane
  // unit axes (x_axis projected onto the plane, y = normal x x).
  Vec3 s_point = Vec3::Zero(), s_normal = Vec3::UnitZ(), s_ex = Vec3::UnitX(), s_ey = Vec3::UnitY();
  double k = 0, c = 0, mu = 0, v_eps = 1e-3;
  double mu_x = 0, mu_y = 0;  // per surface axis; isotropic (the scalar law) where equal
  bool static_friction = false;
  double stick_length = 1e-4;  // regularisation of the static law (m)

  struct PointLoad {
    Vec3 x, F, Ft;     // world point, total force on the body, its friction part
    double N = 0, pen = 0, u = 0;  // normal force, penetration, friction utilisation
  };

  // The load of point i (N = 0 where it does not press on the plane).
  PointLoad point_load(const EvalContext& ctx, std::size_t i, const Vec3& n, const Vec3& x0) const {
    const BodyKin& kb = ctx.body(body);
    const BodyKin& ks = ctx.body(surface);
    PointLoad P;
    P.x = kb.r + kb.R * points[i];
    P.pen = -n.dot(P.x - x0);
    P.F = P.Ft = Vec3::Zero();
    if (P.pen <= 0) return P;
    const Vec3 vrel = ctx.velocity_at(body, P.x) - ctx.velocity_at(surface, P.x);
    const double vn = vrel.dot(n);
    const double N = std::max(0.0, k * P.pen - c * vn);
    if (N == 0) return P;
    P.N = N;
    // The slip the law acts on: the sliding velocity, or in a static stage
    // with static_friction the displacement from where the point was when
    // the stage began (that place fixed to the surface body), both tangential.
    Vec3 w;
    double eps = v_eps;
    if (static_friction && ctx.stage_start) {
      const BodyKin& kb0 = ctx.stage_start[body];
      const BodyKin& ks0 = ctx.stage_start[surface];
      const Vec3 anchor = ks.r + ks.R * (ks0.R.transpose() * (kb0.r + kb0.R * points[i] - ks0.r));
      const Vec3 d = P.x - anchor;
      w = d - d.dot(n) * n;
      eps = stick_length;
    } else {
      w = vrel - vn * n;
    }
    if (mu_x == mu_y) {  // the isotropic law, as it always was
      const double s = w.norm();
      if (s > 1e-15) {
        const double u = std::tanh(s / eps);
        P.u = mu > 0 ? u : 0.0;
        P.Ft = -mu * N * u * w / s;
      }
    } else {
      const Vec3 ex = ks.R * s_ex, ey = ks.R * s_ey;
      const Friction2 f = elliptic_friction(mu_x, mu_y, Eigen::Vector2d(w.dot(ex), w.dot(ey)), eps);
      P.u = f.utilisation;
      P.Ft = N * (f.f.x() * ex + f.f.y() * ey);
    }
    P.F = N * n + P.Ft;
    return P;
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const BodyKin& kb = ctx.body(body);
    const BodyKin& ks = ctx.body(surface);
    const Vec3 n = ks.R * s_normal, x0 = ks.r + ks.R * s_point;
    Vec3 total = Vec3::Zero(), friction = Vec3::Zero();
    double normal_sum = 0, max_pen = -INFINITY, max_u = 0;
    int touching = 0, sliding = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const PointLoad P = point_load(ctx, i, n, x0);
      max_pen = std::max(max_pen, P.pen);
      if (P.N == 0) continue;
      ++touching;
      loads.force_at(body, P.F, P.x, kb.r);
      loads.force_at(surface, -P.F, P.x, ks.r);
      total += P.F;
      friction += P.Ft;
      normal_sum += P.N;
      max_u = std::max(max_u, P.u);
      sliding += P.u >= kSliding;
    }
    out[0] = total.x(), out[1] = total.y(), out[2] = total.z();
    out[3] = normal_sum;
    out[4] = max_pen;
    out[5] = touching;
    out[6] = friction.x(), out[7] = friction.y(), out[8] = friction.z();
    out[9] = max_u;
    out[10] = sliding;
  }
  std::string static_note(const EvalContext& ctx) const override {
    if (!static_friction || (mu_x == 0 && mu_y == 0)) return {};
    const BodyKin& ks = ctx.body(surface);
    const Vec3 n = ks.R * s_normal, x0 = ks.r + ks.R * s_point;
    int touching = 0, sliding = 0;
    double max_u = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const PointLoad P = point_load(ctx, i, n, x0);
      if (P.N == 0) continue;
      ++touching;
      sliding += P.u >= kSliding;
      max_u = std::max(max_u, P.u);
    }
    if (sliding == 0) return {};
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "contact '%s': %d of %d points in contact slide (friction at %.4f of its Coulomb limit mu N; a "
                  "point counts as sliding from %.2g)",
                  name.c_str(), sliding, touching, max_u, kSliding);
    return buf;
  }
  // The derivatives of apply()'s loads (see JacobianSink), point by point
  // on the branch it is on: each quantity's change as a row over the 12
  // variables (dr_b, dphi_b, dr_s, dphi_s) at fixed velocities (K) and over
  // (v_b, omega_b, v_s, omega_s) (C), b the body and s the surface body.
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    using M3x12 = Eigen::Matrix<double, 3, 12>;
    using R12 = Eigen::Matrix<double, 1, 12>;
    const BodyKin& kb = ctx.body(body);
    const BodyKin& ks = ctx.body(surface);
    const Vec3 n = ks.R * s_normal, x0 = ks.r + ks.R * s_point, ex = ks.R * s_ex, ey = ks.R * s_ey;
    const bool statics = static_friction && ctx.stage_start;
    const double eps = statics ? stick_length : v_eps;
    const Mat3 I = Mat3::Identity();
    auto rot_s = [](const Vec3& a) {  // d(R_s a_local) = dphi_s x a = -[a]x dphi_s
      M3x12 D = M3x12::Zero();
      D.block<3, 3>(0, 9) = -skew(a);
      return D;
    };
    auto row_s = [](const Vec3& a) {  // a . dphi_s
      R12 r = R12::Zero();
      r.segment<3>(9) = a.transpose();
      return r;
    };
    Eigen::Matrix<double, 12, 12> K = Eigen::Matrix<double, 12, 12>::Zero(), C = K;  // rows (F_b, M_b, F_s, M_s)
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec3 x = kb.r + kb.R * points[i];
      const double pen = -n.dot(x - x0);
      if (pen <= 0) continue;
      const Vec3 rb = x - kb.r, rs = x - ks.r;
      const Vec3 vrel = ctx.velocity_at(body, x) - ctx.velocity_at(surface, x);
      const double vn = vrel.dot(n);
      const double N = std::max(0.0, k * pen - c * vn);
      if (N == 0) continue;
      M3x12 Dx = M3x12::Zero(), Drb = M3x12::Zero(), Drs, Dn = rot_s(n), Dx0 = rot_s(x0 - ks.r);
      Dx.block<3, 3>(0, 0) = I, Dx.block<3, 3>(0, 3) = -skew(rb);
      Drb.block<3, 3>(0, 3) = -skew(rb);
      Drs = Dx, Drs.block<3, 3>(0, 6) = -I;
      Dx0.block<3, 3>(0, 6) = I;
      const R12 Dpen = -n.transpose() * (Dx - Dx0) - row_s(n.cross(x - x0));
      const M3x12 Dv_K = skew(kb.w) * Drb - skew(ks.w) * Drs;
      M3x12 Dv_C = M3x12::Zero();
      Dv_C.block<3, 3>(0, 0) = I, Dv_C.block<3, 3>(0, 3) = -skew(rb);
      Dv_C.block<3, 3>(0, 6) = -I, Dv_C.block<3, 3>(0, 9) = skew(rs);
      const R12 Dvn_K = n.transpose() * Dv_K + row_s(n.cross(vrel)), Dvn_C = n.transpose() * Dv_C;
      const R12 DN_K = k * Dpen - c * Dvn_K, DN_C = -c * Dvn_C;
      // The slip and its derivatives.
      Vec3 w;
      M3x12 Dw_K, Dw_C = M3x12::Zero();
      if (statics) {
        const BodyKin& kb0 = ctx.stage_start[body];
        const BodyKin& ks0 = ctx.stage_start[surface];
        const Vec3 a = ks.R * (ks0.R.transpose() * (kb0.r + kb0.R * points[i] - ks0.r));  // anchor - r_s
        const Vec3 d = x - ks.r - a;
        M3x12 Dd = Dx - rot_s(a);
        Dd.block<3, 3>(0, 6) -= I;
        w = d - d.dot(n) * n;
        Dw_K = Dd - n * (n.transpose() * Dd + row_s(n.cross(d))) - d.dot(n) * Dn;
      } else {
        w = vrel - vn * n;
        Dw_K = Dv_K - n * Dvn_K - vn * Dn;
        Dw_C = Dv_C - n * Dvn_C;
      }
      Vec3 Ft = Vec3::Zero();
      M3x12 DFt_K = M3x12::Zero(), DFt_C = M3x12::Zero();
      if (mu_x == mu_y) {
        const double s = w.norm();
        if (mu > 0) {
          double h, hpA;
          tanh_over(s, eps, h, hpA);
          if (s > 1e-15) Ft = -mu * N * std::tanh(s / eps) * w / s;
          const Mat3 G = h * I + hpA * w * w.transpose();
          DFt_K = -mu * (h * w * DN_K + N * G * Dw_K);
          DFt_C = -mu * (h * w * DN_C + N * G * Dw_C);
        }
      } else {
        const Friction2 f = elliptic_friction(mu_x, mu_y, Eigen::Vector2d(w.dot(ex), w.dot(ey)), eps);
        const Vec3 fu = f.f.x() * ex + f.f.y() * ey;
        Ft = N * fu;
        Eigen::Matrix<double, 2, 12> Dw2_K, Dw2_C;
        Dw2_K.row(0) = ex.transpose() * Dw_K + row_s(ex.cross(w)), Dw2_K.row(1) = ey.transpose() * Dw_K + row_s(ey.cross(w));
        Dw2_C.row(0) = ex.transpose() * Dw_C, Dw2_C.row(1) = ey.transpose() * Dw_C;
        Eigen::Matrix<double, 3, 2> E;
        E.col(0) = ex, E.col(1) = ey;
        DFt_K = fu * DN_K + N * E * f.df_dw * Dw2_K + N * (f.f.x() * rot_s(ex) + f.f.y() * rot_s(ey));
        DFt_C = fu * DN_C + N * E * f.df_dw * Dw2_C;
      }
      const Vec3 F = N * n + Ft;
      const M3x12 DF_K = n * DN_K + N * Dn + DFt_K, DF_C = n * DN_C + DFt_C;
      K.block<3, 12>(0, 0) += DF_K, C.block<3, 12>(0, 0) += DF_C;
      K.block<3, 12>(3, 0) += -skew(F) * Drb + skew(rb) * DF_K, C.block<3, 12>(3, 0) += skew(rb) * DF_C;
      K.block<3, 12>(6, 0) -= DF_K, C.block<3, 12>(6, 0) -= DF_C;
      K.block<3, 12>(9, 0) += skew(F) * Drs - skew(rs) * DF_K, C.block<3, 12>(9, 0) -= skew(rs) * DF_C;
    }
    const int id[2] = {body, surface};
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const Mat6 Kab = K.block<6, 6>(6 * a, 6 * b), Cab = C.block<6, 6>(6 * a, 6 * b);
        if (!Kab.isZero(0) || !Cab.isZero(0)) sink.add(id[a], id[b], Kab, Cab);
      }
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
            {"points_in_contact", 1, "-", "number of points pressing on the plane"},
            {"friction_force", 3, "N", "total friction force on the body, world"},
            {"friction_utilisation", 1, "-", "largest friction of a point as a fraction of its Coulomb limit"},
            {"points_sliding", 1, "-", "number of points whose friction is at 0.99 of its limit or more"}};
  }
  std::vector<int> bodies() const override { return {body, surface}; }
  // All points touching at once: n k on the body.
  std::vector<StiffnessEstimate> stiffness() const override {
    const double n = double(points.size());
    return {{n * k, n * c, body, surface}};
  }
};

// `friction`: a number mu, or {"x": mu_x, "y": mu_y} along the surface axes.
void read_friction(const ParamReader& r, Contact& e) {
  const json& f = r.raw("friction");
  static const std::vector<ParamSpec> axes = {
      param("x", PType::Number, "Coulomb coefficient along the surface's x axis").ge(0).req(),
      param("y", PType::Number, "Coulomb coefficient along the surface's y axis").ge(0).req()};
  const std::string expected = "a number >= 0, or {\"x\": mu_x, \"y\": mu_y} (numbers >= 0)";
  if (f.is_object()) {
    const ParamReader a(f, r.ptr("friction"), axes, r.parameters(), r.diagnostics(), "friction");
    e.mu_x = a.number("x"), e.mu_y = a.number("y");
    e.mu = e.mu_x;  // used where the two are equal
    return;
  }
  double mu = 0;
  std::string err;
  if (f.is_boolean() || !r.parameters().to_number(f, mu, err)) {
    r.error("friction", err.empty() ? "wrong type" : err, short_dump(f), expected);
  } else if (!(mu >= 0)) {
    r.error("friction", "value out of range", short_dump(f), expected);
  } else {
    e.mu = e.mu_x = e.mu_y = mu;
  }
}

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
  // In-plane axes: x_axis projected onto the plane; by default the surface
  // body's x axis, or its y axis where the normal is within 5.7 degrees of x.
  const Vec3 nn = e->s_normal;
  auto in_plane = [&](const Vec3& a) { return Vec3(a - a.dot(nn) * nn); };
  if (s.has("x_axis")) {
    const Vec3 a = s.vec3("x_axis");
    if (a.norm() < 1e-12 || in_plane(a).norm() < 1e-6 * a.norm())
      s.error("x_axis", "x_axis is zero or along the normal", short_dump(s.raw("x_axis")), "a direction in the plane");
    else e->s_ex = in_plane(a).normalized();
  } else {
    e->s_ex = (in_plane(Vec3::UnitX()).norm() >= 0.1 ? in_plane(Vec3::UnitX()) : in_plane(Vec3::UnitY())).normalized();
  }
  e->s_ey = nn.cross(e->s_ex);
  if (e->surface == e->body) r.error("surface", "a body cannot touch a plane of its own", "", "another body");
  e->k = r.number("stiffness");
  e->c = r.number("damping");
  read_friction(r, *e);
  e->v_eps = r.number("friction_velocity");
  e->static_friction = r.flag("static_friction");
  e->stick_length = r.number("stick_length");
  bld.add_force(std::move(e));
}

}  // namespace

void register_contact(Registry& reg) {
  TypeInfo t;
  t.name = "contact";
  t.category = Category::Force;
  t.summary = "body points against a plane on another body: unilateral spring-damper with regularised Coulomb "
              "friction, isotropic or per direction of the plane";
  t.params = {param("body", PType::BodyName, "body whose points touch the plane").req(),
              param("points", PType::Vec3List, "contact points, body frame").u("m").req(),
              param("surface", PType::Object, "the plane, fixed to a body")
                  .with({param("body", PType::BodyName, "body carrying the plane").def("ground"),
                         param("point", PType::Vec3, "a point of the plane, body frame").u("m").def({0, 0, 0}),
                         param("normal", PType::Vec3, "outward normal, body frame").def({0, 0, 1}),
                         param("x_axis", PType::Vec3, "the plane's x axis for friction per direction, body frame, "
                               "projected onto the plane (default: the body's x axis projected, or its y axis "
                               "where the normal is within 5.7 deg of x); y = normal x x_axis")})
                  .req(),
              param("stiffness", PType::Number, "normal stiffness per point").u("N/m").ge(0).req(),
              param("damping", PType::Number, "normal damping per point").u("N s/m").ge(0).def(0.0),
              param("friction", PType::Any, "Coulomb coefficient mu (a number >= 0), or {\"x\": mu_x, \"y\": mu_y} "
                    "along the plane's axes (elliptic law; 0 leaves that direction free)").def(0.0),
              param("friction_velocity", PType::Number, "regularisation speed v_eps of the friction law").u("m/s")
                  .gt(0).def(1e-3),
              param("static_friction", PType::Bool, "friction acts in static stages too, as a sticking spring on "
                    "each point's displacement since the stage began (false: statics have no friction)").def(false),
              param("stick_length", PType::Number, "regularisation length of the static law: the displacement "
                    "along which friction reaches 76 % of its limit (tanh 1)").u("m").gt(0).def(1e-4)};
  t.outputs = Contact().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
