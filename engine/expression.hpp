// Scene parameters and "=expression" strings (muparser), and compiled
// expressions in time t used by expr motions.
#pragma once
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "engine/diagnostics.hpp"

namespace mu { class Parser; }

namespace offdyn {

class Parameters {
 public:
  // Resolves `parameters` (numbers or "=expr" over other parameters, in any
  // order); cycles, unknown names and bad syntax go to `diag`.
  void load(const nlohmann::json& params, const std::string& pointer, Diagnostics& diag);
  // Evaluates an expression over the parameters. Returns false and sets
  // `error` on failure.
  bool evaluate(const std::string& expr, double& value, std::string& error) const;
  // The same with more names defined (a pattern's variables); they shadow parameters.
  bool evaluate(const std::string& expr, const std::map<std::string, double>& extra, double& value,
                std::string& error) const;
  // A JSON number, or a string "=expr": the number it denotes.
  bool to_number(const nlohmann::json& v, double& value, std::string& error) const;
  const std::map<std::string, double>& values() const { return values_; }

 private:
  std::map<std::string, double> values_;
};

// An expression in `t` and the parameters, compiled once, evaluated without allocation.
class TimeExpression {
 public:
  TimeExpression();
  ~TimeExpression();
  TimeExpression(const TimeExpression&) = delete;
  TimeExpression& operator=(const TimeExpression&) = delete;
  bool compile(const std::string& expr, const Parameters& params, std::string& error);
  double operator()(double t) const;

 private:
  std::unique_ptr<mu::Parser> parser_;
  mutable double t_ = 0;  // muparser reads `t` through this pointer
};

}  // namespace offdyn
