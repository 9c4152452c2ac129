// `seabed`: points of a body on the flat seabed of the environment (at the
// water depth). Each point stands for `length` metres of line: normal force
// (k delta + c delta') l while it penetrates (never pulling; the spring starts
// C1-smooth over the first 0.1 mm, k (delta - 0.05 mm) beyond, and the
// damping grows linearly from 0 to c over the same 0.1 mm), and Coulomb
// friction with separate coefficients along and across the line's axis,
// on the friction ellipse and regularised (viscous) below the slip velocity:
//   F_t = -N (mu_a^2 v_a e_a + mu_l^2 v_l e_l) / sqrt(mu_a^2 v_a^2 + mu_l^2 v_l^2) * |v| / sqrt(|v|^2 + v_slip^2),
// so sliding along the axis resists with mu_a N, across it with mu_l N.
#include <cmath>

#include "engine/model_builder.hpp"
#include "modules/modules.hpp"

namespace offdyn {
namespace {

constexpr double kSmooth = 1e-4;  // m

class Seabed : public ForceElement, public SeabedSpec {
 public:

  // The normal law per metre at penetration pen > 0: spring force, damping
  // coefficient, and their slopes in pen.
  struct Normal {
    double spring, damper, dspring, ddamper;
  };
  Normal normal_law(double pen) const {
    // C1 start over the first kSmooth of penetration: a Newton iteration
    // would cycle at the kink of k * max(0, pen) (nodes touching and lifting).
    // The damping comes in over the same kSmooth: c v at the instant of
    // touch would be a jump of the force, across which Newton cycles (a
    // generalized_alpha run of line_heave with c > 0 failed at the first
    // landing even at h = 0.3 ms with newton_tolerance 1e-8).
    if (pen < kSmooth) return {k * pen * pen / (2 * kSmooth), c * pen / kSmooth, k * pen / kSmooth, c / kSmooth};
    return {k * (pen - 0.5 * kSmooth), c, k, 0.0};
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const BodyKin& kb = ctx.body(body);
    Vec3 total = Vec3::Zero();
    double normal = 0, max_pen = -INFINITY;
    // Axial direction on the seabed plane (lateral is across it).
    Vec3 ea = kb.R * axis;
    ea.z() = 0;
    ea = ea.norm() > 1e-12 ? Vec3(ea.normalized()) : Vec3::UnitX();
    const Vec3 el = Vec3::UnitZ().cross(ea);
    for (const Vec3& p : points) {
      const Vec3 x = kb.r + kb.R * p;
      const double pen = z_bed - (x.z() - offset);
      max_pen = std::max(max_pen, pen);
      if (pen <= 0) continue;
      const Vec3 v = ctx.velocity_at(body, x);
      const Normal law = normal_law(pen);
      const double N = std::max(0.0, (law.spring - law.damper * v.z()) * length);
      if (N == 0) continue;
      const double va = v.dot(ea), vl = v.dot(el);
      const double w = std::sqrt(mu_a * mu_a * va * va + mu_l * mu_l * vl * vl);
      const double v_t = std::sqrt(va * va + vl * vl);
      const Vec3 Ft = w > 0 ? Vec3(-N * (mu_a * mu_a * va * ea + mu_l * mu_l * vl * el) / w *
                                   (v_t / std::sqrt(v_t * v_t + v_slip * v_slip)))
                            : Vec3::Zero();
      const Vec3 F = N * Vec3::UnitZ() + Ft;
      loads.force_at(body, F, x, kb.r);
      total += F;
      normal += N;
    }
    for (int i = 0; i < 3; ++i) out[i] = total[i];
    out[3] = normal;
    out[4] = max_pen;
  }
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override;
  int switch_count() const override { return int(points.size()); }
  void switches(const EvalContext& ctx, double* g) const override {
    const BodyKin& kb = ctx.body(body);
    for (std::size_t i = 0; i < points.size(); ++i) g[i] = z_bed - ((kb.r + kb.R * points[i]).z() - offset);
  }
  std::vector<ChannelSpec> channels() const override { return outputs(); }
  static std::vector<ChannelSpec> outputs() {
    return {{"force", 3, "N", "total seabed force on the body (normal and friction), world"},
            {"normal_force", 1, "N", "sum of the normal forces"},
            {"penetration", 1, "m", "largest penetration of a point (negative: above the seabed)"}};
  }
  std::vector<int> bodies() const override { return {body}; }
  std::vector<StiffnessEstimate> stiffness() const override {
    const double n = double(points.size());
    return {{n * k * length, n * c * length, body, 0}};
  }
};

// The derivatives of apply()'s loads on the branch it is on, by the chain
// rule per contact point: with d = R p its arm and q one of (dr, dphi, v, w),
//   dx = dr + dphi x d,  d(d) = dphi x d,  dv_p = dv + dw x d + w x d(d),
//   d(pen) = -dx_z,  dN = l ((s' - c' v_pz) d(pen) - c dv_pz)   (s, c: spring, damper),
// the axial direction turning with the body (projected on the seabed and
// normalised), and the friction law differentiated in (N, v_a, v_l, e_a, e_l).
void Seabed::jacobian(const EvalContext& ctx, JacobianSink& sink) const {
  const BodyKin& kb = ctx.body(body);
  const Vec3 ea0 = kb.R * axis;
  Vec3 eh = ea0;
  eh.z() = 0;
  const double nh = eh.norm();
  const bool turns = nh > 1e-12;  // else the axial direction is fixed (x)
  const Vec3 ea = turns ? Vec3(eh / nh) : Vec3::UnitX(), el = Vec3::UnitZ().cross(ea);
  Mat3 P = Mat3::Identity();
  P(2, 2) = 0;
  const Mat3 Ea = turns ? Mat3((Mat3::Identity() - ea * ea.transpose()) / nh * P * -skew(ea0)) : Mat3::Zero();  // dea/dphi
  const Mat3 El = skew(Vec3::UnitZ()) * Ea;
  const Mat3 I = Mat3::Identity(), Z = Mat3::Zero(), Sw = skew(kb.w);
  Mat6 K = Mat6::Zero(), C = Mat6::Zero();
  for (const Vec3& p : points) {
    const Vec3 d = kb.R * p, x = kb.r + d;
    const double pen = z_bed - (x.z() - offset);
    if (pen <= 0) continue;
    const Vec3 v = ctx.velocity_at(body, x);
    const Normal law = normal_law(pen);
    const double N = (law.spring - law.damper * v.z()) * length;
    if (N <= 0) continue;
    const double va = v.dot(ea), vl = v.dot(el);
    const double w = std::sqrt(mu_a * mu_a * va * va + mu_l * mu_l * vl * vl), vt = std::sqrt(va * va + vl * vl);
    const double root = std::sqrt(vt * vt + v_slip * v_slip), sl = vt / root;
    const Vec3 G = mu_a * mu_a * va * ea + mu_l * mu_l * vl * el;
    const Vec3 F = N * Vec3::UnitZ() - (w > 0 ? Vec3(N * G * sl / w) : Vec3::Zero());
    const Mat3 Sd = skew(d);
    for (int q = 0; q < 4; ++q) {
      const Mat3 X = q == 0 ? I : q == 1 ? Mat3(-Sd) : Z;  // dx
      const Mat3 Dd = q == 1 ? Mat3(-Sd) : Z;              // d(d)
      Mat3 V = Sw * Dd;                                     // dv_p
      if (q == 2) V += I;
      if (q == 3) V -= Sd;
      const Mat3 A = q == 1 ? Ea : Z, L = q == 1 ? El : Z;  // dea, del
      const Eigen::RowVector3d dN = length * (-(law.dspring - law.ddamper * v.z()) * X.row(2) - law.damper * V.row(2));
      Mat3 dF = Vec3::UnitZ() * dN;
      if (w == 0 && vt == 0) {
        // At rest the law has a derivative only where mu_a = mu_l (its slope
        // depends on the direction of sliding): the slopes along the two
        // axes, -N mu / v_slip, are taken.
        dF -= N / v_slip * (mu_a * ea * ea.transpose() + mu_l * el * el.transpose()) * V;
      }
      if (w > 0) {
        const Eigen::RowVector3d dva = ea.transpose() * V + v.transpose() * A, dvl = el.transpose() * V + v.transpose() * L;
        const Mat3 dG = mu_a * mu_a * (ea * dva + va * A) + mu_l * mu_l * (el * dvl + vl * L);
        const Eigen::RowVector3d dw = (mu_a * mu_a * va * dva + mu_l * mu_l * vl * dvl) / w;
        const Eigen::RowVector3d dsl = v_slip * v_slip / (root * root * root) * (va * dva + vl * dvl) / vt;
        dF -= G * sl / w * dN + N / w * (sl * dG + G * dsl - G * sl / w * dw);
      }
      Mat6& out = q < 2 ? K : C;
      const int col = (q % 2) * 3;
      out.block<3, 3>(0, col) += dF;
      out.block<3, 3>(3, col) += Sd * dF - skew(F) * Dd;
    }
  }
  sink.add(body, body, K, C);
}

void build(const ParamReader& r, ModelBuilder& b) {
  auto e = new_element<Seabed>(r);
  const Environment& env = b.environment();
  e->body = b.body(r.str("body"), r.ptr("body"));
  e->points = r.vec3_list("points");
  e->axis = r.vec3("axis");
  if (e->axis.norm() <= 0) r.error("axis", "the axis must not be zero", "[0, 0, 0]", "a direction");
  else e->axis.normalize();
  e->length = r.number("length");
  e->offset = r.number("offset");
  if (!std::isfinite(env.water_depth))
    r.error("", "the seabed needs a finite water depth", "", "environment.water.depth");
  e->z_bed = env.seabed_z();
  const SeabedSettings& s = env.seabed;
  e->k = r.has("stiffness") ? r.number("stiffness") : s.stiffness;
  e->c = r.has("damping") ? r.number("damping") : s.damping;
  e->mu_a = r.has("friction_axial") ? r.number("friction_axial") : s.friction_axial;
  e->mu_l = r.has("friction_lateral") ? r.number("friction_lateral") : s.friction_lateral;
  e->v_slip = s.slip_velocity;
  if (e->k <= 0) r.error("stiffness", "the seabed has no stiffness", "0", "environment.seabed.stiffness or stiffness > 0");
  b.add_force(std::move(e));
}

}  // namespace

std::unique_ptr<ForceElement> make_seabed(const SeabedSpec& spec, std::string name) {
  auto e = std::make_unique<Seabed>();
  static_cast<SeabedSpec&>(*e) = spec;
  e->name = std::move(name);
  e->type = "seabed";
  return e;
}

void register_seabed(Registry& reg) {
  TypeInfo t;
  t.name = "seabed";
  t.category = Category::Force;
  t.summary = "points of a body on the environment's flat seabed: normal stiffness and damping per metre of "
              "line, regularised Coulomb friction along and across the line";
  t.params = {param("body", PType::BodyName, "the body").req(),
              param("points", PType::Vec3List, "contact points, body frame").u("m").req(),
              param("length", PType::Number, "line length each point stands for").u("m").gt(0).def(1.0),
              param("offset", PType::Number, "contact when a point is this close above the seabed (a pipe's radius)").u("m").ge(0).def(0.0),
              param("axis", PType::Vec3, "direction of the line, body frame (axial friction)").def({1, 0, 0}),
              param("stiffness", PType::Number, "default: environment.seabed.stiffness").u("N/m^2").ge(0),
              param("damping", PType::Number, "default: environment.seabed.damping").u("N s/m^2").ge(0),
              param("friction_axial", PType::Number, "default: environment.seabed.friction.axial").ge(0),
              param("friction_lateral", PType::Number, "default: environment.seabed.friction.lateral").ge(0)};
  t.outputs = Seabed::outputs();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
