// libFuzzer target: the expression parser (muparser behind Parameters and
// TimeExpression): "=expressions" in numbers, parameters over parameters,
// expr motions in t. Never a crash; a bad expression is an error message.
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/expression.hpp"

using namespace offdyn;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The input as a parameter's expression beside two plain ones, and
  // cross-referenced (cycles must be found, not recursed into).
  Diagnostics diag;
  Parameters p;
  p.load(nlohmann::json{{"a", 2.0}, {"b", "=a*3"}, {"x", "=" + text}, {"y", "=x+1"}}, "/parameters", diag);
  double v = 0;
  std::string err;
  if (!p.evaluate(text, v, err) && err.empty()) std::abort();  // refused without a reason
  (void)p.to_number(nlohmann::json("=" + text), v, err);
  TimeExpression e;
  if (e.compile(text, p, err)) {
    (void)e(0.0);
    (void)e(1e6);
  } else if (err.empty()) {
    std::abort();
  }
  return 0;
}
