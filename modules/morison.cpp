// `morison`: a circular cylinder on a body between two body-frame points,
// split into segments. On the wet part of each segment (clipped at the
// instantaneous surface above the segment's middle):
//   drag     1/2 rho Cd_n D l |u_n| u_n  +  1/2 rho Cd_t pi D l |u_t| u_t
//            on the relative velocity u = fluid (waves + current) - body,
//   inertia  rho V ((1 + Ca_n) a_n + Ca_t a_t)  on the fluid acceleration,
//   buoyancy rho g V upwards at the centroid of the wet part,
// and the added mass rho V (Ca_n (I - t t^T) + Ca_t t t^T), which goes into
// the mass matrix (AddedMass), not into the forces (except its centripetal
// part -Ma w x (w x d) on a rotating body).
#include <cmath>
#include <utility>

#include "engine/model_builder.hpp"
#include "modules/modules.hpp"

namespace offdyn {
namespace {

class Morison : public ForceElement, public MorisonSpec {
 public:

  // Wet part of segment s: length, centroid; false when dry. eta: the
  // surface elevation above the segment's middle, by which it is clipped.
  bool wet_part(const Vec3& a, const Vec3& b, double t, double& len, Vec3& mid, double& eta) const {
    const Vec3 m = 0.5 * (a + b);
    eta = env->elevation(m.x(), m.y(), t);
    const double zs = env->water_level + eta;
    const double za = a.z() - zs, zb = b.z() - zs;
    const double L = (b - a).norm();
    if (za >= 0 && zb >= 0) return false;
    if (za < 0 && zb < 0) {
      len = L, mid = m;
      return true;
    }
    const double f = za / (za - zb);  // where the axis crosses the surface, from a
    const Vec3 x = a + f * (b - a);
    const Vec3& under = za < 0 ? a : b;
    len = (x - under).norm(), mid = 0.5 * (x + under);
    return len > 0;
  }

  // The ends of segment s of the axis from A to B (world).
  std::pair<Vec3, Vec3> segment_ends(const Vec3& A, const Vec3& B, int s) const {
    return {A + (B - A) * (double(s) / segments), A + (B - A) * (double(s + 1) / segments)};
  }

  // Every segment under the surface above its middle (as wet_part sees it).
  bool wholly_wet(const Vec3& A, const Vec3& B, double t) const {
    for (int s = 0; s < segments; ++s) {
      const auto [a, b] = segment_ends(A, B, s);
      const Vec3 m = 0.5 * (a + b);
      const double zs = env->water_level + env->elevation(m.x(), m.y(), t);
      if (a.z() >= zs || b.z() >= zs) return false;
    }
    return true;
  }

  // Calls wet(len, x, eta) for the wet part of each segment of the axis
  // from A to B (world), the same way for the loads and the added mass.
  template <class Wet>
  void each_wet_segment(const Vec3& A, const Vec3& B, double t, Wet&& wet) const {
    for (int s = 0; s < segments; ++s) {
      const auto [a, b] = segment_ends(A, B, s);
      double len, eta;
      Vec3 x;
      if (wet_part(a, b, t, len, x, eta)) wet(len, x, eta);
    }
  }

  // The load on the wet part (length len, centroid x) of a segment of the
  // body with kinematics k; Fd its drag, Fb its buoyancy.
  Vec3 segment_force(const BodyKin& k, double t, double g, double len, const Vec3& x, double eta, const Vec3& tax,
                     Vec3& Fd, Vec3& Fb) const {
    const FluidSample f = env->water_at(x, t, eta);  // the clip's surface, not re-evaluated
    const double rho = env->water_density, V = area * len;
    const Vec3 u = f.velocity - (k.v + k.w.cross(x - k.r));
    const double ut = u.dot(tax);
    const Vec3 un = u - ut * tax;
    Fd = 0.5 * rho * cdn * D * len * un.norm() * un + 0.5 * rho * cdt * M_PI * D * len * std::abs(ut) * ut * tax;
    const double at = f.acceleration.dot(tax);
    const Vec3 Fi = rho * V * ((1 + can) * (f.acceleration - at * tax) + cat * at * tax);
    Fb = buoyancy ? Vec3(-rho * V * g * gravity) : Vec3::Zero();
    // The added mass resists the point's whole acceleration; its a + alpha x d
    // part is in the mass matrix, the centripetal part w x (w x d) is a force.
    const Vec3 wwd = k.w.cross(k.w.cross(x - k.r));
    const double wt = wwd.dot(tax);
    const Vec3 Fc = -rho * V * (can * (wwd - wt * tax) + cat * wt * tax);
    return Fd + Fi + Fb + Fc;
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    const BodyKin& k = ctx.body(body);
    const Vec3 A = k.r + k.R * from, B = k.r + k.R * to;
    const Vec3 tax = (B - A).normalized();
    Vec3 total = Vec3::Zero(), drag = Vec3::Zero();
    double buoy = 0, wet_len = 0;
    each_wet_segment(A, B, ctx.t, [&](double len, const Vec3& x, double eta) {
      Vec3 Fd, Fb;
      const Vec3 F = segment_force(k, ctx.t, ctx.gravity_scale, len, x, eta, tax, Fd, Fb);
      loads.force_at(body, F, x, k.r);
      total += F, drag += Fd, buoy += Fb.norm(), wet_len += len;
    });
    for (int i = 0; i < 3; ++i) out[i] = total[i], out[3 + i] = drag[i];
    out[6] = buoy;
    out[7] = wet_len;
  }

  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override;
  void wet_segment(const EvalContext& ctx, const BodyKin& k, double len, const Vec3& x, double eta, const Vec3& t,
                   Mat6& K, Mat6& C) const;
  void cut_segment(const EvalContext& ctx, const BodyKin& k, int s, Mat6& K, Mat6& C) const;

  bool has_added_mass() const override { return can > 0 || cat > 0; }
  // Sum over the wet segments of the blocks of AddedMass::add_at with
  // A_s = rho area l_s Q, Q = Ca_n (I - t t^T) + Ca_t t t^T, at points
  // d_s = d0 + s_i t from the origin: with D = skew(d), the moment rows need
  // sum l D Q D = L0 D0 Q D0 + L1 (D0 Q T + T Q D0) + L2 T Q T (T = skew(t)).
  void added_mass(const EvalContext& ctx, AddedMass& m) const override {
    const BodyKin& k = ctx.body(body);
    const Vec3 A = k.r + k.R * from, B = k.r + k.R * to;
    if (wholly_wet(A, B, ctx.t)) return m.add_body(body, submerged_);  // the common case, first
    const Vec3 tax = (B - A).normalized();
    double L0 = 0, L1 = 0, L2 = 0;  // sums of l, l s, l s^2 (s along the axis from A)
    each_wet_segment(A, B, ctx.t, [&](double len, const Vec3& x, double) {
      const double si = (x - A).dot(tax);
      L0 += len, L1 += len * si, L2 += len * si * si;
    });
    if (L0 <= 0) return;
    // All under water: the block is fixed in the body (rounding of the
    // world-frame length aside, hence the relative 1e-12).
    if (L0 >= (1 - 1e-12) * (to - from).norm()) return m.add_body(body, submerged_);
    m.add(body, block(A - k.r, tax, L0, L1, L2));
  }

  // The added-mass block about the origin of a cylinder starting at d0 from
  // it along axis t, with the moments L0, L1, L2 of its wet length.
  Mat6 block(const Vec3& d0, const Vec3& tax, double L0, double L1, double L2) const {
    const double c = env->water_density * area;
    const Mat3 P = tax * tax.transpose(), Q = c * (can * (Mat3::Identity() - P) + cat * P);
    const Mat3 D0 = skew(d0), T = skew(tax);
    const Mat3 DQ = L0 * D0 + L1 * T;  // sum l_s D_s
    Mat6 M;
    M.topLeftCorner<3, 3>() = L0 * Q;
    M.topRightCorner<3, 3>() = -Q * DQ;
    M.bottomLeftCorner<3, 3>() = DQ * Q;
    M.bottomRightCorner<3, 3>() = -(L0 * D0 * Q * D0 + L1 * (D0 * Q * T + T * Q * D0) + L2 * T * Q * T);
    return M;
  }

  // The block of the whole cylinder wet, in body axes (once, at build).
  void prepare() {
    const Vec3 tax = (to - from).normalized();
    const double l = (to - from).norm() / segments;
    double L0 = 0, L1 = 0, L2 = 0;
    for (int s = 0; s < segments; ++s) {
      const double si = (s + 0.5) * l;
      L0 += l, L1 += l * si, L2 += l * si * si;
    }
    submerged_ = block(from, tax, L0, L1, L2);
  }

  Mat6 submerged_ = Mat6::Zero();

  std::vector<ChannelSpec> channels() const override { return outputs(); }
  static std::vector<ChannelSpec> outputs() {
    return {{"force", 3, "N", "total fluid force (drag, inertia, buoyancy), world"},
            {"drag", 3, "N", "drag force, world"},
            {"buoyancy", 1, "N", "buoyancy of the wet part"},
            {"wet_length", 1, "m", "length of the cylinder below the instantaneous surface"}};
  }
  std::vector<int> bodies() const override { return {body}; }
};

// The blocks of the loads of apply(): a segment wholly under the surface
// analytically (wet_segment), one the surface cuts by central differences of
// its own load (its wet length and centroid move with the body: rare, and
// the derivative of the clipping is not worth writing out), a dry one none.
void Morison::jacobian(const EvalContext& ctx, JacobianSink& sink) const {
  const BodyKin& k = ctx.body(body);
  const Vec3 A = k.r + k.R * from, B = k.r + k.R * to;
  const Vec3 tax = (B - A).normalized();
  Mat6 K = Mat6::Zero(), C = Mat6::Zero();
  for (int s = 0; s < segments; ++s) {
    const auto [a, b] = segment_ends(A, B, s);
    const Vec3 m = 0.5 * (a + b);
    const double eta = env->elevation(m.x(), m.y(), ctx.t), zs = env->water_level + eta;
    const bool a_wet = a.z() < zs, b_wet = b.z() < zs;  // as wet_part
    if (a_wet && b_wet) wet_segment(ctx, k, (b - a).norm(), m, eta, tax, K, C);
    else if (a_wet || b_wet) cut_segment(ctx, k, s, K, C);
  }
  sink.add(body, body, K, C);
}

namespace {
// The gradients of the water's velocity and acceleration at x (central
// differences of the wave kinematics, with the surface above each point;
// one-sided where a sample falls out of the water, above the surface or
// below the seabed, whose zero kinematics would read as a huge gradient).
void fluid_gradients(const Environment& env, const Vec3& x, double t, Mat3& Gu, Mat3& Ga) {
  constexpr double h = 1e-4;  // m: (k h)^2 ~ 1e-8 for waves as short as 6 m
  const FluidSample c = env.water(x, t);
  for (int i = 0; i < 3; ++i) {
    const FluidSample p = env.water(x + h * Vec3::Unit(i), t), m = env.water(x - h * Vec3::Unit(i), t);
    const FluidSample& hi = p.wet ? p : c;
    const FluidSample& lo = m.wet ? m : c;
    const double span = (p.wet ? h : 0.0) + (m.wet ? h : 0.0);
    Gu.col(i) = span > 0 ? Vec3((hi.velocity - lo.velocity) / span) : Vec3::Zero();
    Ga.col(i) = span > 0 ? Vec3((hi.acceleration - lo.acceleration) / span) : Vec3::Zero();
  }
}
}  // namespace

// One wet segment (centroid x, dx = x - r from the origin, axis t fixed in
// the body): with q one of (dr, dphi, v, w) and the first-order changes
//   dx = dr + dphi x dx,  d(dx) = dphi x dx,  dt = dphi x t,
//   du = Gu dx - dv - dw x dx - w x d(dx)   (u = fluid - point velocity),
//   daf = Ga dx,  d(w x (w x dx)) = dw x (w x dx) + w x (dw x dx) + w x (w x d(dx)),
// each term of segment_force is differentiated by the chain rule, and the
// moment about the origin by d(dx x F) = d(dx) x F + dx x dF.
void Morison::wet_segment(const EvalContext& ctx, const BodyKin& k, double len, const Vec3& x, double eta,
                          const Vec3& t, Mat6& K, Mat6& C) const {
  const FluidSample f = env->water_at(x, ctx.t, eta);
  Mat3 Gu = Mat3::Zero(), Ga = Mat3::Zero();
  if (!env->uniform_water()) fluid_gradients(*env, x, ctx.t, Gu, Ga);
  const double rho = env->water_density, V = area * len;
  const double cN = 0.5 * rho * cdn * D * len, cT = 0.5 * rho * cdt * M_PI * D * len;
  const Vec3 dx = x - k.r, u = f.velocity - (k.v + k.w.cross(dx)), af = f.acceleration;
  const double ut = u.dot(t), at = af.dot(t);
  const Vec3 un = u - ut * t, wwd = k.w.cross(k.w.cross(dx));
  const double wt = wwd.dot(t), nun = un.norm();
  Vec3 Fd, Fb;
  const Vec3 F = segment_force(k, ctx.t, ctx.gravity_scale, len, x, eta, t, Fd, Fb);
  const Mat3 I = Mat3::Identity(), Z = Mat3::Zero(), Sdx = skew(dx), St = skew(t), Sw = skew(k.w);
  const Mat3 Dn = nun > 0 ? Mat3(cN * (nun * I + un * un.transpose() / nun)) : Z;  // d(|un| un)/d un
  for (int q = 0; q < 4; ++q) {
    const Mat3 X = q == 0 ? I : q == 1 ? Mat3(-Sdx) : Z;  // dx
    const Mat3 Dd = q == 1 ? Mat3(-Sdx) : Z;              // d(dx)
    const Mat3 T = q == 1 ? Mat3(-St) : Z;                // dt
    Mat3 U = Gu * X - Sw * Dd;
    if (q == 2) U -= I;
    if (q == 3) U += Sdx;
    const Mat3 Af = Ga * X;
    const Eigen::RowVector3d dut = t.transpose() * U + u.transpose() * T;
    Mat3 dF = Dn * (U - t * dut - ut * T) + cT * (2 * std::abs(ut) * t * dut + std::abs(ut) * ut * T);
    const Eigen::RowVector3d dat = t.transpose() * Af + af.transpose() * T;
    dF += rho * V * ((1 + can) * Af + (cat - 1 - can) * (t * dat + at * T));
    const Mat3 W = q == 3 ? Mat3(-skew(k.w.cross(dx)) - Sw * Sdx) : q == 1 ? Mat3(Sw * Sw * Dd) : Z;
    const Eigen::RowVector3d dwt = t.transpose() * W + wwd.transpose() * T;
    dF -= rho * V * (can * W + (cat - can) * (t * dwt + wt * T));
    Mat6& out = q < 2 ? K : C;
    const int col = (q % 2) * 3;
    out.block<3, 3>(0, col) += dF;
    out.block<3, 3>(3, col) += Sdx * dF - skew(F) * Dd;
  }
}

// A segment the surface cuts: central differences of its load (force, and
// moment about the moved origin) over the body's 12 kinematic coordinates.
void Morison::cut_segment(const EvalContext& ctx, const BodyKin& k, int s, Mat6& K, Mat6& C) const {
  auto load = [&](const BodyKin& kk, Vec3& F, Vec3& M) {
    const Vec3 A = kk.r + kk.R * from, B = kk.r + kk.R * to;
    const auto [a, b] = segment_ends(A, B, s);
    double len, eta;
    Vec3 x, Fd, Fb;
    F.setZero(), M.setZero();
    if (!wet_part(a, b, ctx.t, len, x, eta)) return;
    F = segment_force(kk, ctx.t, ctx.gravity_scale, len, x, eta, (B - A).normalized(), Fd, Fb);
    M = (x - kk.r).cross(F);
  };
  for (int q = 0; q < 4; ++q)
    for (int c = 0; c < 3; ++c) {
      const double h = 1e-6 * (q == 0 ? std::max(1.0, k.r.norm()) : q == 2 ? std::max(1.0, k.v.norm())
                                 : q == 3 ? std::max(1.0, k.w.norm()) : 1.0);
      Vec3 Fp, Mp, Fm, Mm;
      for (int sign : {1, -1}) {
        BodyKin kk = k;
        switch (q) {
          case 0: kk.r[c] += sign * h; break;
          case 1: kk.R = Eigen::AngleAxisd(sign * h, Vec3::Unit(c)).toRotationMatrix() * k.R; break;
          case 2: kk.v[c] += sign * h; break;
          default: kk.w[c] += sign * h; break;
        }
        load(kk, sign > 0 ? Fp : Fm, sign > 0 ? Mp : Mm);
      }
      Mat6& out = q < 2 ? K : C;
      const int col = (q % 2) * 3 + c;
      out.block<3, 1>(0, col) += (Fp - Fm) / (2 * h);
      out.block<3, 1>(3, col) += (Mp - Mm) / (2 * h);
    }
}

void build(const ParamReader& r, ModelBuilder& b) {
  auto e = new_element<Morison>(r);
  e->body = b.body(r.str("body"), r.ptr("body"));
  e->from = r.vec3("from");
  e->to = r.vec3("to");
  if ((e->to - e->from).norm() <= 0) r.error("to", "the cylinder has zero length", "", "'to' different from 'from'");
  e->D = r.number("diameter");
  e->area = r.has("area") ? r.number("area") : M_PI * e->D * e->D / 4;
  e->cdn = r.number("cd_normal");
  e->cdt = r.number("cd_tangential");
  e->can = r.number("ca_normal");
  e->cat = r.number("ca_tangential");
  e->buoyancy = r.flag("buoyancy");
  e->segments = r.integer("segments");
  e->gravity = b.model().gravity;
  e->env = b.model().environment.get();
  e->prepare();
  b.add_force(std::move(e));
}

}  // namespace

std::unique_ptr<ForceElement> make_morison(const MorisonSpec& spec, std::string name) {
  auto e = std::make_unique<Morison>();
  static_cast<MorisonSpec&>(*e) = spec;
  e->name = std::move(name);
  e->type = "morison";
  e->prepare();
  return e;
}

void register_morison(Registry& reg) {
  TypeInfo t;
  t.name = "morison";
  t.category = Category::Force;
  t.summary = "Morison loads on a cylinder of a body: drag on the relative normal and tangential velocity, "
              "fluid inertia, added mass in the mass matrix, buoyancy of the part under the instantaneous surface";
  t.params = {param("body", PType::BodyName, "the body carrying the cylinder").req(),
              param("from", PType::Vec3, "one end of the axis, body frame").u("m").req(),
              param("to", PType::Vec3, "the other end of the axis, body frame").u("m").req(),
              param("diameter", PType::Number, "hydrodynamic diameter D").u("m").gt(0).req(),
              param("area", PType::Number, "cross-section for buoyancy and inertia; default pi D^2/4").u("m^2").gt(0),
              param("cd_normal", PType::Number, "drag coefficient across the axis (area D l)").ge(0).def(1.0),
              param("cd_tangential", PType::Number, "drag coefficient along the axis (area pi D l)").ge(0).def(0.0),
              param("ca_normal", PType::Number, "added-mass coefficient across the axis").ge(0).def(1.0),
              param("ca_tangential", PType::Number, "added-mass coefficient along the axis").ge(0).def(0.0),
              param("buoyancy", PType::Bool, "buoyancy of the wet part").def(true),
              param("segments", PType::Integer, "integration segments along the axis").ge(1).le(10000).def(10)};
  t.outputs = Morison::outputs();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
