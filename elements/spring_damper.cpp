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

  // Tension T at length l and rate; `linear`: T = k (ext -+ gap) + c rate
  // there (false: clamped or inside the gap, T = 0 and so its derivative).
  double tension_of(double l, double rate, bool& linear) const {
    const double ext = l - free_length;
    // Inside the gap the element is inactive; outside, the spring acts on the
    // extension beyond the gap and the dashpot only while engaged.
    double tension = 0;
    linear = ext > gap || ext < -gap;
    if (ext > gap) tension = k * (ext - gap) + c * rate;
    else if (ext < -gap) tension = k * (ext + gap) + c * rate;
    const double raw = tension;
    if (acts == Acts::Tension) tension = std::max(tension, 0.0);
    if (acts == Acts::Compression) tension = std::min(tension, 0.0);
    // With free play the ends are in contact only while engaged: the dashpot
    // may not pull them back across the gap (no sticky impacts). Without a
    // gap the element stays the linear spring-dashpot.
    if (gap > 0 && ext > gap) tension = std::max(tension, 0.0);
    if (gap > 0 && ext < -gap) tension = std::min(tension, 0.0);
    if (tension != raw) linear = false;
    return tension;
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const Vec3 xa = ctx.position(a), xb = ctx.position(b);
    const Vec3 d = xb - xa;
    const double l = d.norm();
    const Vec3 e = l > 1e-12 ? Vec3(d / l) : Vec3::Zero();  // no direction at zero length: no force
    const double rate = e.dot(ctx.velocity(b) - ctx.velocity(a));
    const double ext = l - free_length;
    bool linear = false;
    const double tension = tension_of(l, rate, linear);
    const Vec3 F_b = -tension * e;  // force on the `to` point
    apply_pair(ctx, loads, b, F_b, xb, a, xa);
    out[0] = F_b.x(), out[1] = F_b.y(), out[2] = F_b.z();
    out[3] = tension;
    out[4] = ext;
    out[5] = l;
  }
  // Exact derivatives (JacobianSink), world axes. With d = x_b - x_a,
  // l = |d|, e = d/l, P = I - e e^T, w = v_b - v_a (point velocities) and
  // T = k (l - L0 -+ gap) + c e.w: F_b = -T e, so
  //   dF_b/dd = -(k e e^T + c e w^T P / l + T P / l)   (the last: geometric stiffness),
  //   dF_b/dw = -c e e^T.
  // A point x = r + rho (rho = R s) of body j moves by dr - [rho]x dphi, its
  // velocity v + omega x rho by -[omega]x[rho]x dphi (at fixed omega) and by
  // dv - [rho]x domega. The loads are F_b, rho_b x F_b on b and -F_b,
  // -rho_a x F_b on a; the turn of the arm rho adds [F_i]x[rho_i]x on (i, i)'s
  // rotation block. Where the law is clamped or in its gap, T = 0: all zero.
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    const Vec3 xa = ctx.position(a), xb = ctx.position(b);
    const Vec3 d = xb - xa;
    const double l = d.norm();
    if (l <= 1e-12) return;
    const Vec3 e = d / l, w = ctx.velocity(b) - ctx.velocity(a);
    bool linear = false;
    const double T = tension_of(l, e.dot(w), linear);
    if (!linear) return;
    const Mat3 P = Mat3::Identity() - e * e.transpose();
    const Mat3 D = -(k * e * e.transpose() + (c / l) * e * (P * w).transpose() + (T / l) * P);
    const Mat3 W = -c * e * e.transpose();
    const Vec3 Fb = -T * e;
    const PointRef* pt[2] = {&a, &b};
    const double sign[2] = {-1, 1};  // d and w: + body b's motion, - body a's
    Eigen::Matrix<double, 6, 3> E[2];  // d(F_i, M_i)/dF_b
    Eigen::Matrix<double, 3, 6> A[2], V[2];  // dF_b/dq_j, dF_b/du_j
    Mat3 rho[2];
    for (int s = 0; s < 2; ++s) {
      const BodyKin& kj = ctx.body(pt[s]->body);
      const Vec3 r = kj.R * pt[s]->local;
      rho[s] = skew(r);
      Eigen::Matrix<double, 3, 6> Gx, Gv, H;
      Gx << Mat3::Identity(), -rho[s];
      Gv << Mat3::Zero(), -skew(kj.w) * rho[s];
      H << Mat3::Identity(), -rho[s];
      A[s] = sign[s] * (D * Gx + W * Gv);
      V[s] = sign[s] * (W * H);
      E[s] << sign[s] * Mat3::Identity(), sign[s] * rho[s];
    }
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        Mat6 K = E[i] * A[j], C = E[i] * V[j];
        if (i == j) K.bottomRightCorner<3, 3>() += skew(sign[i] * Fb) * rho[i];
        sink.add(pt[i]->body, pt[j]->body, K, C);
      }
  }
  // Kinks: the edges of the dead band, or zero extension for one-way springs.
  int switch_count() const override { return gap > 0 ? 2 : acts != Acts::Both ? 1 : 0; }
  void switches(const EvalContext& ctx, double* g) const override {
    if (switch_count() == 0) return;  // g has no slot for it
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
