#include "engine/planar.hpp"

#include <cmath>
#include <memory>
#include <sstream>

namespace offdyn {
namespace {

void put(double* J, const Vec3& v, const Vec3& w) {
  for (int i = 0; i < 3; ++i) J[i] = v[i], J[3 + i] = w[i];
}

class PlanarConstraint : public Constraint {
 public:
  Vec3 n, t[2];  // plane normal and in-plane axes, world
  Vec3 nb;       // the normal in body2's axes
  bool rigid = true;

  int rows() const override { return rigid ? 3 : 1; }
  void evaluate(const EvalContext& ctx, ConstraintRow* p) const override {
    const BodyKin& k = ctx.body(body2);
    p[0].phi = n.dot(k.r);  // n . a = 0: no velocity-dependent part
    p[0].rate = p[0].gamma = 0;
    put(p[0].J1, Vec3::Zero(), Vec3::Zero());
    put(p[0].J2, n, Vec3::Zero());
    if (!rigid) return;
    const Vec3 b = k.R * nb, wb = k.w.cross(b);
    for (int i = 0; i < 2; ++i) {  // t_i . b = 0; (t_i . b)'' = t_i . (alpha x b + w x (w x b))
      ConstraintRow& r = p[1 + i];
      r.phi = t[i].dot(b);
      r.rate = 0;
      r.gamma = -t[i].dot(k.w.cross(wb));
      put(r.J1, Vec3::Zero(), Vec3::Zero());
      put(r.J2, Vec3::Zero(), b.cross(t[i]));
    }
  }
  // Its reactions are the plane's on the body: not output (a line of N
  // elements would add 9 N columns).
  std::vector<ChannelSpec> channels() const override { return {}; }
  void outputs(const EvalContext&, const ConstraintRow*, const double*, double*) const override {}
};

std::string vec(const Vec3& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

}  // namespace

void add_planar_constraints(Model& m, const Vec3& normal, const std::string& pointer, Diagnostics& diag) {
  if (!(normal.norm() > 0)) {
    diag.error(pointer, "the plane's normal has zero length", vec(normal), "a direction, e.g. [0, 1, 0]");
    return;
  }
  const Vec3 n = normal.normalized();
  const Vec3 ref = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = (ref - ref.dot(n) * n).normalized(), t2 = n.cross(t1);
  double scale = 1;
  for (const BodyDef& b : m.bodies)
    if (b.dynamic()) scale = std::max(scale, b.position.norm());
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const BodyDef& b = m.bodies[i];
    if (!b.dynamic()) continue;
    // Off the plane is a modelling error, not something to move silently:
    // 1e-9 of the model's size (and of the speeds) is round-off of the input.
    const double off = n.dot(b.position);
    const Vec3 w = b.orientation.toRotationMatrix() * b.angular_velocity;  // world
    const double v_off = n.dot(b.velocity), w_off = (w - n.dot(w) * n).norm();
    std::ostringstream what;
    if (std::abs(off) > 1e-9 * scale)
      what << "starts " << off << " m off the plane";
    else if (std::abs(v_off) > 1e-9 * std::max(1.0, b.velocity.norm()))
      what << "starts moving out of the plane (" << v_off << " m/s along its normal)";
    else if (b.kind == BodyKind::Rigid && w_off > 1e-9 * std::max(1.0, w.norm()))
      what << "starts turning about an axis in the plane (" << w_off << " rad/s)";
    if (!what.str().empty()) {
      diag.error(b.pointer, "body '" + b.name + "' " + what.str() + " of the planar model (" + pointer +
                 ": normal " + vec(n) + " through the origin)", "", "every dynamic body in the plane, moving in it");
      continue;
    }
    auto c = std::make_unique<PlanarConstraint>();
    c->name = "planar." + b.name;
    c->type = "planar";
    c->pointer = pointer;
    c->body1 = 0, c->body2 = int(i);
    c->n = n, c->t[0] = t1, c->t[1] = t2;
    c->nb = b.orientation.toRotationMatrix().transpose() * n;
    c->rigid = b.kind == BodyKind::Rigid;
    m.constraints.push_back(std::move(c));
  }
}

Vec3 planar_normal(const Model& m) {
  for (const auto& c : m.constraints)
    if (const auto* p = dynamic_cast<const PlanarConstraint*>(c.get())) return p->n;
  return Vec3::Zero();
}

}  // namespace offdyn
