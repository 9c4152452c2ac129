// Parameter descriptions (the registry's single source of truth for
// validation, `offdyn list`, `offdyn schema` and docs/elements.md) and the
// reader that checks a JSON object against them, collecting every problem.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/diagnostics.hpp"
#include "engine/expression.hpp"
#include "engine/math.hpp"

namespace offdyn {

using nlohmann::json;

enum class PType {
  Number,          // number or "=expression"
  Integer,
  Bool,
  String,
  Choice,          // one of `choices`
  Vec3,            // [x, y, z]
  Numbers,         // array of numbers; `sizes` lists accepted lengths
  Vec3List,        // [[x, y, z], ...]
  BodyName,        // name of a body
  MotionName,      // name of a motion
  Point,           // "body.marker", "body", {"body": b, "point": [..]} or [x, y, z] on ground
  PointList,       // array of Point
  NumberOrMotion,  // a number or the name of a scalar motion
  Object,          // nested object described by `fields` (or free if none)
  ObjectList,      // array of objects described by `fields`
  Vec3Map,         // {"name": [x, y, z], ...}
  StringList,
  Any,
};

struct ParamSpec {
  std::string name;
  PType type = PType::Number;
  std::string doc;
  std::string unit;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool required = false;
  json default_value;  // null: no default
  std::vector<std::string> choices;
  std::vector<int> sizes;
  std::vector<ParamSpec> fields;
  bool closed = false;  // an Object whose keys are exactly `fields` (set by with())

  // Fluent setters so element files read like a table.
  ParamSpec& u(std::string s) { unit = std::move(s); return *this; }
  ParamSpec& ge(double v) { min = v; min_exclusive = false; return *this; }
  ParamSpec& gt(double v) { min = v; min_exclusive = true; return *this; }
  ParamSpec& le(double v) { max = v; return *this; }
  ParamSpec& req() { required = true; return *this; }
  ParamSpec& def(json v) { default_value = std::move(v); return *this; }
  ParamSpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  ParamSpec& len(std::vector<int> s) { sizes = std::move(s); return *this; }
  ParamSpec& with(std::vector<ParamSpec> f) { fields = std::move(f); closed = true; return *this; }
};

inline ParamSpec param(std::string name, PType type, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.doc = std::move(doc);
  return p;
}

std::string type_description(const ParamSpec& spec);  // "number [N/m] > 0"

// Reads one JSON object against its specs. Construction validates the whole
// object (recursively for nested objects) and reports every problem to
// `diag`; getters then return the value, or the default where it was missing
// or invalid, so a factory can go on and find further problems.
class ParamReader {
 public:
  ParamReader(const json& obj, std::string pointer, const std::vector<ParamSpec>& specs,
              const Parameters& params, Diagnostics& diag, std::string what);

  bool has(const std::string& key) const;
  double number(const std::string& key) const;
  int integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  std::string str(const std::string& key) const;
  Vec3 vec3(const std::string& key) const;
  std::vector<double> numbers(const std::string& key) const;
  std::vector<Vec3> vec3_list(const std::string& key) const;
  const json& raw(const std::string& key) const;  // the value, else the default, else null
  std::string ptr(const std::string& key) const { return pointer_ + "/" + pointer_token(key); }
  const std::string& pointer() const { return pointer_; }
  const std::string& what() const { return what_; }
  // Reader for a nested object (already validated: it reports nothing again).
  ParamReader sub(const std::string& key) const;
  // Readers for each object of an ObjectList.
  std::vector<ParamReader> items(const std::string& key) const;
  void error(const std::string& key, const std::string& message, const std::string& found = {},
             const std::string& expected = {}) const;
  bool valid() const { return valid_; }
  const Parameters& parameters() const { return *params_; }
  Diagnostics& diagnostics() const { return *diag_; }

 private:
  ParamReader(const json& obj, std::string pointer, const std::vector<ParamSpec>* specs,
              const Parameters* params, Diagnostics* diag, std::string what, bool quiet);
  const ParamSpec* spec(const std::string& key) const;
  bool check_value(const ParamSpec& spec, const json& v, const std::string& ptr) const;
  bool check_number(const ParamSpec& spec, const json& v, const std::string& ptr,
                    double& out) const;
  double to_num(const json& v) const;

  const json* obj_;
  std::string pointer_;
  const std::vector<ParamSpec>* specs_;
  const Parameters* params_;
  Diagnostics* diag_;
  std::string what_;
  bool quiet_;
  bool valid_ = true;
  std::vector<std::string> bad_keys_;
};

std::string short_dump(const json& v);

}  // namespace offdyn
