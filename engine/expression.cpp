#include "engine/expression.hpp"

#include <cmath>
#include <muParser.h>
#include <nlohmann/json.hpp>

namespace offdyn {
namespace {

double fn_atan2(double y, double x) { return std::atan2(y, x); }
double fn_floor(double x) { return std::floor(x); }
double fn_ceil(double x) { return std::ceil(x); }
double fn_deg(double x) { return x * 180.0 / M_PI; }
double fn_rad(double x) { return x * M_PI / 180.0; }

// Constants and functions beyond muparser's own (sin, cos, sqrt, exp, ...).
void setup(mu::Parser& p, const std::map<std::string, double>& values) {
  p.DefineConst("pi", M_PI);
  p.DefineFun("atan2", fn_atan2);
  p.DefineFun("floor", fn_floor);
  p.DefineFun("ceil", fn_ceil);
  p.DefineFun("deg", fn_deg);
  p.DefineFun("rad", fn_rad);
  for (const auto& [name, v] : values) p.DefineConst(name, v);
}

bool valid_name(const std::string& n) {
  if (n.empty() || std::isdigit(static_cast<unsigned char>(n[0]))) return false;
  for (char c : n)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return n != "t" && n != "pi";
}

}  // namespace

bool Parameters::evaluate(const std::string& expr, double& value, std::string& error) const {
  return evaluate(expr, {}, value, error);
}

bool Parameters::evaluate(const std::string& expr, const std::map<std::string, double>& extra, double& value,
                          std::string& error) const {
  try {
    mu::Parser p;
    if (extra.empty()) {
      setup(p, values_);
    } else {
      std::map<std::string, double> all = values_;
      for (const auto& [k, v] : extra) all[k] = v;
      setup(p, all);
    }
    p.SetExpr(expr);
    value = p.Eval();
    if (!std::isfinite(value)) {
      error = "expression '" + expr + "' is not finite";
      return false;
    }
    return true;
  } catch (const mu::Parser::exception_type& e) {
    error = "bad expression '" + expr + "': " + e.GetMsg();
    return false;
  }
}

bool Parameters::to_number(const nlohmann::json& v, double& value, std::string& error) const {
  if (v.is_number()) {
    value = v.get<double>();
    return true;
  }
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    if (!s.empty() && s[0] == '=') return evaluate(s.substr(1), value, error);
    error = "a string that is not an \"=expression\"";
    return false;
  }
  error = "not a number";
  return false;
}

void Parameters::load(const nlohmann::json& params, const std::string& pointer,
                      Diagnostics& diag) {
  values_.clear();
  if (params.is_null()) return;
  if (!params.is_object()) {
    diag.error(pointer, "parameters must be an object", params.dump(), "{\"name\": value, ...}");
    return;
  }
  std::map<std::string, std::string> pending;  // name -> expression
  for (const auto& [name, v] : params.items()) {
    const std::string ptr = pointer + "/" + pointer_token(name);
    if (!valid_name(name)) {
      diag.error(ptr, "bad parameter name '" + name + "'", name,
                 "letters, digits and _, not starting with a digit, not 't' or 'pi'");
    } else if (v.is_number()) {
      values_[name] = v.get<double>();
    } else if (v.is_string() && !v.get<std::string>().empty() && v.get<std::string>()[0] == '=') {
      pending[name] = v.get<std::string>().substr(1);
    } else {
      diag.error(ptr, "parameter '" + name + "' is not a number", v.dump(),
                 "a number or an \"=expression\"");
    }
  }
  // Parameters may refer to each other in any order: resolve in passes.
  std::map<std::string, std::string> last_error;
  for (bool progress = true; progress && !pending.empty();) {
    progress = false;
    for (auto it = pending.begin(); it != pending.end();) {
      double value = 0;
      std::string error;
      if (evaluate(it->second, value, error)) {
        values_[it->first] = value;
        it = pending.erase(it);
        progress = true;
      } else {
        last_error[it->first] = error;
        ++it;
      }
    }
  }
  for (const auto& [name, expr] : pending) {
    bool refers_pending = false;
    for (const auto& [other, unused] : pending)
      if (expr.find(other) != std::string::npos) refers_pending = true;
    diag.error(pointer + "/" + pointer_token(name),
               refers_pending ? "parameter '" + name + "' depends on itself (circular reference)"
                              : last_error[name],
               "=" + expr, "an expression over numbers and defined parameters");
  }
}

TimeExpression::TimeExpression() = default;
TimeExpression::~TimeExpression() = default;

bool TimeExpression::compile(const std::string& expr, const Parameters& params,
                             std::string& error) {
  try {
    parser_ = std::make_unique<mu::Parser>();
    setup(*parser_, params.values());
    parser_->DefineVar("t", &t_);
    parser_->SetExpr(expr);
    t_ = 0;
    const double v = parser_->Eval();  // forces parsing now: errors surface at load time
    (void)v;
    return true;
  } catch (const mu::Parser::exception_type& e) {
    error = "bad expression '" + expr + "': " + e.GetMsg();
    parser_.reset();
    return false;
  }
}

double TimeExpression::operator()(double t) const {
  t_ = t;
  return parser_->Eval();
}

}  // namespace offdyn
