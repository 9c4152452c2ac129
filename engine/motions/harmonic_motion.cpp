// `harmonic`: the seed's pseudo-harmonic base motion (eq. 9.3): per DOF a sum
// of A sin(w t + phi), translations in metres along world axes, rotations in
// radians applied in ZYX order (yaw, pitch, roll), optionally faded in,
// plus a steady forward speed (a lay vessel's).
#include <cmath>

#include "engine/model_builder.hpp"
#include "engine/motions/motions.hpp"

namespace offdyn {
namespace {

struct Term {
  double amplitude, omega, phase;
};

class HarmonicMotion : public Motion {
 public:
  std::vector<Term> dof[6];  // surge, sway, heave, roll, pitch, yaw
  double ramp = 0;
  Vec3 velocity = Vec3::Zero();  // steady translation, world (not faded in)

  bool is_pose() const override { return true; }

  ScalarSample series(int i, double t) const {
    ScalarSample g;
    for (const Term& k : dof[i]) {
      const double s = std::sin(k.omega * t + k.phase), c = std::cos(k.omega * t + k.phase);
      g.value += k.amplitude * s;
      g.rate += k.amplitude * k.omega * c;
      g.accel -= k.amplitude * k.omega * k.omega * s;
    }
    if (ramp <= 0) return g;
    const ScalarSample r = smooth_ramp(t, ramp);  // product rule with the fade-in
    return {r.value * g.value, r.rate * g.value + r.value * g.rate,
            r.accel * g.value + 2 * r.rate * g.rate + r.value * g.accel};
  }

  PoseSample pose(double t) const override {
    ScalarSample q[6];
    for (int i = 0; i < 6; ++i) q[i] = series(i, t);
    for (int i = 0; i < 3; ++i) q[i].value += velocity[i] * t, q[i].rate += velocity[i];
    return pose_from_dofs(q);
  }
};

const std::vector<ParamSpec>& term_fields() {
  static const std::vector<ParamSpec> f = {
      param("amplitude", PType::Number, "amplitude A (m for surge/sway/heave, rad for roll/pitch/yaw)").req(),
      param("omega", PType::Number, "angular frequency (or give period)").u("rad/s").ge(0),
      param("period", PType::Number, "period (or give omega)").u("s").gt(0),
      param("phase_deg", PType::Number, "phase angle phi").u("deg").def(0.0),
      param("phase", PType::Number, "phase angle phi (alternative to phase_deg)").u("rad")};
  return f;
}

const char* kDof[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

void build(const ParamReader& r, ModelBuilder& b) {
  auto m = std::make_unique<HarmonicMotion>();
  m->ramp = r.number("ramp");
  m->velocity = r.vec3("velocity");
  for (int i = 0; i < 6; ++i)
    for (const ParamReader& t : r.items(kDof[i])) {
      const bool has_w = t.has("omega"), has_T = t.has("period");
      if (has_w == has_T) {
        t.error("", "give exactly one of 'omega' and 'period'", "", "omega [rad/s] or period [s]");
        continue;
      }
      if (t.has("phase") && t.has("phase_deg")) t.error("phase", "give phase or phase_deg, not both");
      const double w = has_w ? t.number("omega") : 2 * M_PI / t.number("period");
      const double ph = t.has("phase") ? t.number("phase") : t.number("phase_deg") * M_PI / 180;
      m->dof[i].push_back({t.number("amplitude"), w, ph});
    }
  b.add_motion(r, std::move(m));
}

}  // namespace

PoseSample pose_from_dofs(const ScalarSample q[6]) {
  PoseSample p;
  p.offset = {q[0].value, q[1].value, q[2].value};
  p.velocity = {q[0].rate, q[1].rate, q[2].rate};
  p.acceleration = {q[0].accel, q[1].accel, q[2].accel};
  const double yaw = q[5].value, pitch = q[4].value, roll = q[3].value;
  p.rotation = euler_zyx_to_matrix(yaw, pitch, roll);
  // w = yaw' ez + pitch' e2 + roll' e3 with e2 = Rz ey, e3 = Rz Ry ex.
  const Vec3 e1 = Vec3::UnitZ();
  const Mat3 Rz = euler_zyx_to_matrix(yaw, 0, 0), Rzy = euler_zyx_to_matrix(yaw, pitch, 0);
  const Vec3 e2 = Rz * Vec3::UnitY(), e3 = Rzy * Vec3::UnitX();
  const Vec3 w1 = q[5].rate * e1, w12 = w1 + q[4].rate * e2;
  p.omega = w12 + q[3].rate * e3;
  // d/dt of each term: axes e2, e3 turn with w1 and w12 respectively.
  p.alpha = q[5].accel * e1 + q[4].accel * e2 + q[4].rate * w1.cross(e2) + q[3].accel * e3 +
            q[3].rate * w12.cross(e3);
  return p;
}

void register_harmonic_motion(Registry& reg) {
  TypeInfo t;
  t.name = "harmonic";
  t.category = Category::Motion;
  t.summary = "6-DOF pseudo-harmonic motion (seed eq. 9.3): per DOF a sum of A sin(omega t + phi); "
              "rotations applied in ZYX order";
  for (const char* d : kDof)
    t.params.push_back(param(d, PType::ObjectList, std::string("terms of ") + d).with(term_fields()));
  t.params.push_back(param("ramp", PType::Number, "smooth (C2) fade-in time; 0 = none").u("s").ge(0).def(0.0));
  t.params.push_back(param("velocity", PType::Vec3, "steady velocity added to the translations (a vessel under way), "
                           "world axes; not faded in").u("m/s").def({0, 0, 0}));
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
