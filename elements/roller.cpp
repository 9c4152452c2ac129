// `roller`: a one-sided support of a slender element (a `line`, a `beam`)
// on a roller fixed to a body: the seed's S-lay rollers, "spring-damping
// elements with clearance" between the stinger and the pipe (section 9.3.2).
// The roller is a cylinder of radius r about an axis through `point`; the
// pipe is the chain of axis segments of the named element
// (ForceElement::axis_segments) with its outer radius. Whichever segment is
// nearest the roller's axis carries the contact, so the pipe may slide or be
// paid out over it: penetration = r + r_pipe - distance(roller axis, pipe
// axis), normal force k pen + c pen_dot while positive (never pulling), and
// optional regularised Coulomb friction mu N tanh(s / v_eps) against the
// sliding speed s along the pipe's axis (a roller's bearing drag; a free
// roller turns and has none).
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>
#include <algorithm>
#include <cmath>

#include "elements/elements.hpp"
#include "engine/model_builder.hpp"

namespace offdyn {
namespace {

// Derivatives of the loads by forward-mode automatic differentiation
// (Eigen's AutoDiffScalar, fixed size: no heap): 60 directions, per slot
// (the two ends of each of up to two segments, the roller) dr, dphi, dv, domega.
constexpr int kSlots = 5, kDirs = 12 * kSlots;
constexpr double kBlend = 1e-4;      // of the reach (m): the blending width of two neighbouring segments
constexpr double kTouchBand = 1e-9;  // of the reach (m): "on the threshold" for the Jacobian
using Deriv = Eigen::Matrix<double, kDirs, 1>;
using AD = Eigen::AutoDiffScalar<Deriv>;

template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using M3 = Eigen::Matrix<T, 3, 3>;

template <class T>
V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return V3<T>(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
}

// One body's kinematics in scalar type T.
template <class T>
struct Kin {
  V3<T> r, v, w;
  M3<T> R;
};

Kin<double> plain(const BodyKin& k) { return {k.r, k.v, k.w, k.R}; }

// The same with derivative directions: slot s's dr, dphi, dv, domega are
// directions 12 s + 0..11; R is (I + [dphi]x) R (exact to first order at 0).
Kin<AD> seeded(const BodyKin& k, int s) {
  Kin<AD> K;
  V3<AD> phi;
  for (int i = 0; i < 3; ++i) {
    K.r[i] = AD(k.r[i], kDirs, 12 * s + i);
    phi[i] = AD(0.0, kDirs, 12 * s + 3 + i);
    K.v[i] = AD(k.v[i], kDirs, 12 * s + 6 + i);
    K.w[i] = AD(k.w[i], kDirs, 12 * s + 9 + i);
  }
  M3<AD> S;
  S << AD(1.0), -phi.z(), phi.y(), phi.z(), AD(1.0), -phi.x(), -phi.y(), phi.x(), AD(1.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      AD sum(0.0);
      for (int q = 0; q < 3; ++q) sum = sum + S(i, q) * AD(k.R(q, j));
      K.R(i, j) = sum;
    }
  return K;
}

template <class T>
V3<T> lift(const Vec3& x) {
  return V3<T>(T(x.x()), T(x.y()), T(x.z()));
}

template <class T>
T value(const T& x) {
  return x;
}
double value(const AD& x) { return x.value(); }

struct Params {
  Vec3 point = Vec3::Zero(), axis = Vec3::UnitY();  // roller body frame
  double reach = 0;                                 // roller radius + pipe radius
  double k = 0, c = 0, mu = 0, v_eps = 1e-3;
};

// The roller against one axis segment, in scalar type T: the segment's
// point nearest the roller's axis (u in [0, 1]; a segment parallel to the
// axis is taken at its middle), the penetration there, the common normal
// from the roller's axis to the pipe's, and the velocity of the pipe's
// point relative to the roller's material point under it.
template <class T>
struct SegGeom {
  T pen = T(0.0), u = T(0.0);
  V3<T> n, x, vrel, d, ra, rb;  // ra, rb: the segment's points from their bodies' origins
};

template <class T>
SegGeom<T> segment_geom(const Params& P, const Kin<T>& ka, const Vec3& la, const Kin<T>& kb, const Vec3& lb,
                        const Kin<T>& kr, bool full) {
  using std::sqrt;
  SegGeom<T> g;
  g.ra = ka.R * lift<T>(la), g.rb = kb.R * lift<T>(lb);
  const V3<T> A = ka.r + g.ra, B = kb.r + g.rb;
  const V3<T> c = kr.r + kr.R * lift<T>(P.point), e = kr.R * lift<T>(P.axis);
  g.d = B - A;
  const V3<T> h = A - c;
  const V3<T> Pd = g.d - e * e.dot(g.d), Ph = h - e * e.dot(h);
  const T den = Pd.dot(Pd);
  T u(0.5);
  if (value(den) > 1e-24 * value(g.d.dot(g.d))) {
    u = -Ph.dot(Pd) / den;
    if (value(u) < 0) u = T(0.0);
    if (value(u) > 1) u = T(1.0);
  }
  const V3<T> q = Ph + Pd * u;
  const T dist = sqrt(q.dot(q));
  g.u = u;
  g.pen = T(P.reach) - dist;
  if (!full) return g;
  g.n = value(dist) > 1e-12 ? V3<T>(q / dist) : V3<T>(e.cross(g.d).normalized());
  g.x = A + g.d * u;
  const V3<T> va = ka.v + cross<T>(ka.w, g.ra), vb = kb.v + cross<T>(kb.w, g.rb);
  const V3<T> xr = c + e * e.dot(g.x - c);  // the roller's material point under the pipe's
  g.vrel = va + (vb - va) * u - (kr.v + cross<T>(kr.w, V3<T>(xr - kr.r)));
  return g;
}

// The blend of two neighbouring segments whose penetrations are within
// delta of each other (the roller over an element joint): the weights
// w_best = delta / (2 delta - D), w_other = (delta - D) / (2 delta - D),
// D = pen_best - pen_other in [0, delta), are 1/2 each at a tie and move
// continuously to (1, 0) at D = delta, and swapping the two gives the same
// weights: the load does not jump from one element to the next as the best
// changes. The law acts on the larger penetration (no dip between elements)
// along the weighted normal.
template <class T>
struct Load {
  bool touching = false;
  T N = T(0.0), w[2] = {T(1.0), T(0.0)};
  V3<T> F;
};

template <class T>
Load<T> blended_load(const Params& P, const SegGeom<T>* g, int count, double delta, double band) {
  using std::sqrt;
  using std::tanh;
  Load<T> L;
  const T pen = g[0].pen;
  if (!(value(pen) > -band)) return L;
  V3<T> n = g[0].n, vrel = g[0].vrel, d = g[0].d;
  if (count == 2) {
    const T D = g[0].pen - g[1].pen;
    L.w[0] = T(delta) / (T(2 * delta) - D);
    L.w[1] = (T(delta) - D) / (T(2 * delta) - D);
    n = g[0].n * L.w[0] + g[1].n * L.w[1];
    n = n / sqrt(n.dot(n));
    vrel = g[0].vrel * L.w[0] + g[1].vrel * L.w[1];
    d = g[0].d * L.w[0] + g[1].d * L.w[1];
  }
  const T vn = n.dot(vrel);
  const T N = T(P.k) * pen - T(P.c) * vn;
  if (!(value(N) > 0) && !(band > 0 && std::abs(value(pen)) < band)) return L;
  L.N = N;
  L.touching = true;
  L.F = n * N;
  if (P.mu > 0) {  // along the pipe's axis, in the plane normal to n
    const V3<T> tt = d - n * n.dot(d);
    const T tn = sqrt(tt.dot(tt));
    if (value(tn) > 1e-12) {
      const V3<T> t = tt / tn;
      L.F = L.F - t * (T(P.mu) * N * tanh(t.dot(vrel) / T(P.v_eps)));
    }
  }
  return L;
}

class Roller : public ForceElement {
 public:
  int roller = 0;  // the roller's body
  Params P;
  std::vector<AxisSegment> segs;
  std::string target;  // the line's name

  // The blending width delta of two neighbouring segments' penetrations
  // (the gap an SDE or a beam node leaves between two elements' ends is
  // far smaller; a straight pipe blends within sqrt(2 reach delta) of a joint).
  double delta() const { return kBlend * std::max(P.reach, 1e-3); }

  SegGeom<double> geom(const EvalContext& ctx, int i, bool full) const {
    return segment_geom<double>(P, plain(ctx.body(segs[i].a.body)), segs[i].a.local, plain(ctx.body(segs[i].b.body)),
                                segs[i].b.local, plain(ctx.body(roller)), full);
  }

  // The segment nearest the roller's axis and its penetration (-inf without
  // segments). Unless `exact`, segments whose middle is farther from the
  // axis than their half length plus the reach, and farther than the best
  // so far, are passed over without the full computation (their
  // penetration is below both).
  std::pair<int, double> nearest(const EvalContext& ctx, bool exact) const {
    const BodyKin& kr = ctx.body(roller);
    const Vec3 c = kr.r + kr.R * P.point, e = kr.R * P.axis;
    int best = -1;
    double best_pen = -INFINITY;
    for (std::size_t i = 0; i < segs.size(); ++i) {
      if (!exact) {
        const Vec3 A = ctx.position(segs[i].a), B = ctx.position(segs[i].b);
        const Vec3 m = 0.5 * (A + B) - c;
        const double off = (m - e * e.dot(m)).norm() - 0.5 * (B - A).norm() - P.reach;
        if (off > 0 && off > -best_pen) continue;
      }
      const double pen = geom(ctx, int(i), false).pen;
      if (pen > best_pen) best_pen = pen, best = int(i);
    }
    return {best, best_pen};
  }

  // The segments in contact: the nearest, and its neighbour when within
  // delta of it (count 2). Returns the count (0: none near).
  int contact_set(const EvalContext& ctx, int idx[2], double& pen) const {
    const auto [i, p] = nearest(ctx, false);
    pen = p;
    if (i < 0) return 0;
    idx[0] = i;
    int j = -1;
    double pj = -INFINITY;
    for (int nb : {i - 1, i + 1})
      if (nb >= 0 && nb < int(segs.size())) {
        const double q = geom(ctx, nb, false).pen;
        if (q > pj) pj = q, j = nb;
      }
    if (j >= 0 && pj > p - delta()) {
      idx[1] = j;
      return 2;
    }
    return 1;
  }

  void apply(const EvalContext& ctx, Loads& loads, double* out) const override {
    int idx[2];
    double pen = -INFINITY;
    const int count = contact_set(ctx, idx, pen);
    for (int q = 0; q < 7; ++q) out[q] = 0;
    out[5] = pen;
    out[6] = count ? idx[0] : -1;
    if (!count || !(pen > 0)) return;
    SegGeom<double> g[2];
    for (int q = 0; q < count; ++q) g[q] = geom(ctx, idx[q], true);
    const Load<double> L = blended_load<double>(P, g, count, delta(), 0.0);
    if (!L.touching) return;
    const BodyKin& kr = ctx.body(roller);
    for (int q = 0; q < count; ++q) {
      const AxisSegment& sg = segs[idx[q]];
      const BodyKin &ka = ctx.body(sg.a.body), &kb = ctx.body(sg.b.body);
      const Vec3 F = L.w[q] * L.F;
      loads.force_at(sg.a.body, (1 - g[q].u) * F, ka.r + g[q].ra, ka.r);
      loads.force_at(sg.b.body, g[q].u * F, kb.r + g[q].rb, kb.r);
      loads.force_at(roller, -F, g[q].x, kr.r);
    }
    out[0] = L.F.x(), out[1] = L.F.y(), out[2] = L.F.z();
    out[3] = 1;
    out[4] = L.N;
  }

  // Exact derivatives of apply()'s loads (the choice of segments held), by
  // automatic differentiation of the same law: the geometry (the nearest
  // points moving along the segments, the normals turning, the blend), the
  // damping on the relative velocity and the friction. On the threshold
  // (|pen| below kTouchBand of the reach) they are the contact branch's: a
  // pipe laid exactly on its rollers (pen = 0 to round-off) would otherwise
  // give Newton no support at all, and its first step lets the pipe fall
  // through them.
  bool has_jacobian() const override { return true; }
  void jacobian(const EvalContext& ctx, JacobianSink& sink) const override {
    int idx[2];
    double pen = -INFINITY;
    const int count = contact_set(ctx, idx, pen);
    const double band = kTouchBand * std::max(1.0, P.reach);
    if (!count || !(pen > -band)) return;
    const Kin<AD> kr = seeded(ctx.body(roller), 4);
    SegGeom<AD> g[2];
    Kin<AD> ka[2], kb[2];
    for (int q = 0; q < count; ++q) {
      const AxisSegment& sg = segs[idx[q]];
      ka[q] = seeded(ctx.body(sg.a.body), 2 * q), kb[q] = seeded(ctx.body(sg.b.body), 2 * q + 1);
      g[q] = segment_geom<AD>(P, ka[q], sg.a.local, kb[q], sg.b.local, kr, true);
    }
    const Load<AD> L = blended_load<AD>(P, g, count, delta(), band);
    if (!L.touching) return;
    int body[kSlots] = {roller, roller, roller, roller, roller};
    Eigen::Matrix<double, 6 * kSlots, kDirs> D = Eigen::Matrix<double, 6 * kSlots, kDirs>::Zero();  // (F, M) per slot
    for (int q = 0; q < count; ++q) {
      const AxisSegment& sg = segs[idx[q]];
      body[2 * q] = sg.a.body, body[2 * q + 1] = sg.b.body;
      const V3<AD> F = L.F * L.w[q];
      const V3<AD> Fa = F * (AD(1.0) - g[q].u), Fb = F * g[q].u;
      const V3<AD> Ma = cross<AD>(g[q].ra, Fa), Mb = cross<AD>(g[q].rb, Fb), Mr = cross<AD>(V3<AD>(g[q].x - kr.r), V3<AD>(-F));
      for (int c = 0; c < 3; ++c) {
        D.row(12 * q + c) = Fa[c].derivatives().transpose();
        D.row(12 * q + 3 + c) = Ma[c].derivatives().transpose();
        D.row(12 * q + 6 + c) = Fb[c].derivatives().transpose();
        D.row(12 * q + 9 + c) = Mb[c].derivatives().transpose();
        D.row(24 + c) -= F[c].derivatives().transpose();
        D.row(27 + c) += Mr[c].derivatives().transpose();
      }
    }
    const int used[kSlots] = {1, 1, count == 2, count == 2, 1};
    for (int a = 0; a < kSlots; ++a)
      for (int b = 0; b < kSlots; ++b) {
        if (!used[a] || !used[b]) continue;
        const Mat6 K = D.block<6, 6>(6 * a, 12 * b), C = D.block<6, 6>(6 * a, 12 * b + 6);
        if (!K.isZero(0) || !C.isZero(0)) sink.add(body[a], body[b], K, C);
      }
  }

  int switch_count() const override { return 1; }
  void switches(const EvalContext& ctx, double* g) const override { g[0] = nearest(ctx, true).second; }

  std::vector<ChannelSpec> channels() const override {
    return {{"force", 3, "N", "force of the roller on the pipe, world (normal force and friction)"},
            {"contact", 1, "-", "1 while the roller presses on the pipe, else 0"},
            {"normal_force", 1, "N", "normal force k pen + c pen_dot (>= 0)"},
            {"penetration", 1, "m", "roller radius + pipe radius - distance of the axes at the nearest segment "
                                    "(negative: clear)"},
            {"segment", 1, "-", "index of the pipe's axis segment nearest the roller (its element; -1: none)"}};
  }
  std::vector<int> bodies() const override {
    std::vector<int> b{roller};
    for (const AxisSegment& s : segs)
      for (int x : {s.a.body, s.b.body})
        if (std::find(b.begin(), b.end(), x) == b.end()) b.push_back(x);
    return b;
  }
  // The roller with each pair of neighbouring segments' bodies (a blend
  // couples two): the pipe's elements are not coupled to the rest through
  // the roller, so implicit Jacobians stay banded.
  std::vector<std::vector<int>> coupled_bodies() const override {
    std::vector<std::vector<int>> g;
    for (std::size_t i = 0; i < segs.size(); ++i) {
      std::vector<int> grp{roller};
      for (std::size_t j = i; j < std::min(segs.size(), i + 2); ++j)
        for (int x : {segs[j].a.body, segs[j].b.body})
          if (std::find(grp.begin(), grp.end(), x) == grp.end()) grp.push_back(x);
      g.push_back(std::move(grp));
    }
    return g;
  }
  std::vector<StiffnessEstimate> stiffness() const override {
    std::vector<StiffnessEstimate> s;
    for (int b : bodies())
      if (b != roller) s.push_back({P.k, P.c, roller, b});
    return s;
  }
};

void build(const ParamReader& r, ModelBuilder& bld) {
  auto e = new_element<Roller>(r);
  e->roller = bld.body(r.str("body"), r.ptr("body"));
  // The axis point: in the body's frame, or where it is in the world at the
  // start (`at`, as a joint's), for rollers laid out along a curve in world
  // coordinates and carried by whichever stinger element is under them.
  if (r.has("at") && r.has("point")) r.error("at", "give the roller's 'point' (body frame) or 'at' (world), not both");
  if (r.has("at"))
    e->P.point = bld.initial_rotation(e->roller).transpose() * (r.vec3("at") - bld.initial_position({e->roller, Vec3::Zero()}));
  else
    e->P.point = r.vec3("point");
  const Vec3 a = r.vec3("axis");
  if (!(a.norm() > 1e-12)) r.error("axis", "the roller's axis has zero length", short_dump(r.raw("axis")), "a non-zero direction");
  else e->P.axis = a.normalized();
  e->P.k = r.number("stiffness");
  e->P.c = r.number("damping");
  e->P.mu = r.number("friction");
  e->P.v_eps = r.number("friction_velocity");
  e->target = r.str("line");
  ForceElement* f = bld.force(e->target, r.ptr("line"), "line or beam");
  if (!f) return;
  e->segs = f->axis_segments();
  if (e->segs.empty()) {
    r.error("line", "a roller supports a line or a beam; '" + e->target + "' is a '" + f->type + "'",
            "\"" + e->target + "\"", "the name of a line or beam assembly");
    return;
  }
  for (const auto& s : e->segs)
    if (s.a.body == e->roller || s.b.body == e->roller) {
      r.error("body", "the roller is fixed to a body of the line it supports", "\"" + r.str("body") + "\"",
              "a body that is not part of '" + e->target + "'");
      return;
    }
  e->P.reach = r.number("radius") + f->axis_radius();
  bld.add_force(std::move(e));
}

}  // namespace

void register_roller(Registry& reg) {
  TypeInfo t;
  t.name = "roller";
  t.category = Category::Force;
  t.summary = "one-sided support of a line or beam on a roller fixed to a body (S-lay stinger rollers): "
              "acts on whichever element passes over it; spring-damper normal force, optional friction along the pipe";
  t.params = {param("body", PType::BodyName, "the body the roller is fixed to (a stinger node, the vessel)").req(),
              param("point", PType::Vec3, "a point of the roller's axis, body frame").u("m").def({0, 0, 0}),
              param("at", PType::Vec3, "instead of point: where that point is at the start, world").u("m"),
              param("axis", PType::Vec3, "direction of the roller's axis, body frame").def({0, 1, 0}),
              param("radius", PType::Number, "roller radius (the pipe's outer radius is added)").u("m").ge(0).req(),
              param("line", PType::String, "the line or beam it supports (an assembly, listed before it)").req(),
              param("stiffness", PType::Number, "normal stiffness on the penetration").u("N/m").gt(0).req(),
              param("damping", PType::Number, "normal damping on the penetration rate").u("N s/m").ge(0).def(0.0),
              param("friction", PType::Number, "Coulomb coefficient along the pipe's axis (regularised)").ge(0)
                  .def(0.0),
              param("friction_velocity", PType::Number, "regularisation speed v_eps of the friction law").u("m/s")
                  .gt(0).def(1e-3)};
  t.outputs = Roller().channels();
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
