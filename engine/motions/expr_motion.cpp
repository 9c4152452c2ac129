// `expr`: a scalar motion given as an expression in t and the parameters.
// Its rate and acceleration come from optional expressions of their own, or
// from central differences (error O(h^2) with h = 1e-4 s, about 1e-8 relative
// for smooth functions on the time scales of offshore motions).
#include <cmath>

#include "engine/model_builder.hpp"
#include "engine/motions/motions.hpp"

namespace offdyn {
namespace {

class ExprMotion : public Motion {
 public:
  TimeExpression value, rate, accel;
  bool has_rate = false, has_accel = false;

  bool is_pose() const override { return false; }
  ScalarSample scalar(double t) const override {
    constexpr double h = 1e-4;
    ScalarSample s;
    s.value = value(t);
    if (has_rate) {
      s.rate = rate(t);
    } else {
      s.rate = (value(t + h) - value(t - h)) / (2 * h);
    }
    if (has_accel) s.accel = accel(t);
    else if (has_rate) s.accel = (rate(t + h) - rate(t - h)) / (2 * h);
    else s.accel = (value(t + h) - 2 * s.value + value(t - h)) / (h * h);
    return s;
  }
};

std::string strip_eq(std::string s) { return !s.empty() && s[0] == '=' ? s.substr(1) : s; }

void build(const ParamReader& r, ModelBuilder& b) {
  auto m = std::make_unique<ExprMotion>();
  auto compile = [&](const char* key, TimeExpression& e) {
    std::string err;
    if (!e.compile(strip_eq(r.str(key)), b.parameters(), err))
      r.error(key, err, "\"" + r.str(key) + "\"", "an expression in t and the parameters");
  };
  compile("value", m->value);
  if ((m->has_rate = r.has("rate"))) compile("rate", m->rate);
  if ((m->has_accel = r.has("acceleration"))) compile("acceleration", m->accel);
  b.add_motion(r, std::move(m));
}

}  // namespace

void register_expr_motion(Registry& reg) {
  TypeInfo t;
  t.name = "expr";
  t.category = Category::Motion;
  t.summary = "scalar motion from an expression in t and the parameters, e.g. \"0.4*t\"";
  t.params = {
      param("value", PType::String, "expression f(t)").req(),
      param("rate", PType::String, "expression df/dt (default: central differences)"),
      param("acceleration", PType::String, "expression d2f/dt2 (default: central differences)")};
  t.build = build;
  reg.add(std::move(t));
}

}  // namespace offdyn
