#include "engine/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace offdyn {
namespace {

const json& null_json() {
  static const json n;
  return n;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string range_text(const ParamSpec& s) {
  const bool lo = std::isfinite(s.min), hi = std::isfinite(s.max);
  if (lo && hi) return "in [" + fmt(s.min) + ", " + fmt(s.max) + "]";
  if (lo) return (s.min_exclusive ? "> " : ">= ") + fmt(s.min);
  if (hi) return "<= " + fmt(s.max);
  return "";
}

bool is_point_syntax(const json& v) {
  if (v.is_string()) return !v.get<std::string>().empty();
  if (v.is_array()) return v.size() == 3;
  if (v.is_object()) return v.contains("body");
  return false;
}

}  // namespace

std::string short_dump(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string type_description(const ParamSpec& s) {
  std::string t;
  switch (s.type) {
    case PType::Number: t = "number"; break;
    case PType::Integer: t = "integer"; break;
    case PType::Bool: t = "true or false"; break;
    case PType::String: t = "string"; break;
    case PType::Choice: {
      t = "one of";
      for (const auto& c : s.choices) t += " \"" + c + "\"";
      break;
    }
    case PType::Vec3: t = "[x, y, z]"; break;
    case PType::Numbers: {
      t = "array of";
      for (std::size_t i = 0; i < s.sizes.size(); ++i)
        t += (i ? " or " : " ") + std::to_string(s.sizes[i]);
      t += " numbers";
      break;
    }
    case PType::Vec3List: t = "array of [x, y, z]"; break;
    case PType::BodyName: t = "body name"; break;
    case PType::MotionName: t = "motion name"; break;
    case PType::Point: t = "point (\"body.marker\", \"body\", {\"body\", \"point\"} or [x, y, z] on ground)"; break;
    case PType::PointList: t = "array of points"; break;
    case PType::NumberOrMotion: t = "number or scalar motion name"; break;
    case PType::Object: t = "object"; break;
    case PType::ObjectList: t = "array of objects"; break;
    case PType::Vec3Map: t = "{\"name\": [x, y, z], ...}"; break;
    case PType::StringList: t = "array of strings"; break;
    case PType::Any: t = "any"; break;
  }
  const std::string r = range_text(s);
  if (!r.empty()) t += " " + r;
  return t;
}

ParamReader::ParamReader(const json& obj, std::string pointer, const std::vector<ParamSpec>& specs,
                         const Parameters& params, Diagnostics& diag, std::string what)
    : ParamReader(obj, std::move(pointer), &specs, &params, &diag, std::move(what), false) {}

ParamReader::ParamReader(const json& obj, std::string pointer, const std::vector<ParamSpec>* specs,
                         const Parameters* params, Diagnostics* diag, std::string what, bool quiet)
    : obj_(&obj), pointer_(std::move(pointer)), specs_(specs), params_(params), diag_(diag),
      what_(std::move(what)), quiet_(quiet) {
  if (!obj.is_object()) {
    valid_ = false;
    if (!quiet_)
      diag_->error(pointer_, what_ + " must be an object", short_dump(obj), "{ ... }");
    obj_ = &null_json();
    return;
  }
  std::vector<std::string> known;
  for (const auto& s : *specs_) known.push_back(s.name);
  for (const auto& [key, v] : obj.items()) {
    const ParamSpec* s = spec(key);
    if (!s) {
      valid_ = false;
      bad_keys_.push_back(key);
      if (quiet_) continue;
      const std::string guess = did_you_mean(key, known);
      std::string expected = guess.empty() ? "" : "did you mean '" + guess + "'?";
      if (guess.empty() && !known.empty()) {
        expected = "one of:";
        for (const auto& k : known) expected += " " + k;
      }
      if (known.empty()) expected = "no keys here (none are available in this version)";
      diag_->error(ptr(key), "unknown key '" + key + "' in " + what_, "", expected);
    } else if (!check_value(*s, v, ptr(key))) {
      valid_ = false;
      // A nested object with a bad field stays readable: its own reader
      // hands out defaults for the bad fields.
      if (s->type != PType::Object && s->type != PType::ObjectList) bad_keys_.push_back(key);
    }
  }
  for (const auto& s : *specs_)
    if (s.required && !obj.contains(s.name)) {
      valid_ = false;
      if (!quiet_)
        diag_->error(pointer_, what_ + " needs '" + s.name + "'", "", type_description(s));
    }
}

const ParamSpec* ParamReader::spec(const std::string& key) const {
  for (const auto& s : *specs_)
    if (s.name == key) return &s;
  return nullptr;
}

namespace {
// Magnitudes beyond any offshore structure, by unit: a slip of the exponent
// (1e30 for 1e3), not a model. Rejected before any work rather than run
// into a stiff or ill-conditioned system that fails hours later.
struct Plausible {
  double limit;
  const char* why;
};
Plausible plausible(const std::string& unit) {
  if (unit == "kg") return {1e10, "the largest ships displace about 6e8 kg"};
  if (unit == "kg m^2") return {1e17, "a 400 m hull of 6e8 kg has about 1e13 kg m^2"};
  if (unit == "m") return {1e7, "10 000 km"};
  if (unit == "s") return {1e9, "about 30 years"};
  return {1e20, "beyond any force, stiffness or modulus of a structure"};
}
}  // namespace

bool ParamReader::check_number(const ParamSpec& s, const json& v, const std::string& p,
                               double& out) const {
  std::string err;
  if (!params_->to_number(v, out, err)) {
    if (!quiet_) diag_->error(p, err, short_dump(v), type_description(s));
    return false;
  }
  if (s.type == PType::Integer && std::floor(out) != out) {
    if (!quiet_) diag_->error(p, "not an integer", short_dump(v), type_description(s));
    return false;
  }
  const bool below = s.min_exclusive ? !(out > s.min) : !(out >= s.min);
  if (below || out > s.max) {
    if (!quiet_) diag_->error(p, "value out of range", short_dump(v), type_description(s));
    return false;
  }
  if (const Plausible q = plausible(s.unit); std::abs(out) > q.limit) {
    char expected[160];
    std::snprintf(expected, sizeof expected, "|value| <= %g%s%s (%s)", q.limit, s.unit.empty() ? "" : " ",
                  s.unit.c_str(), q.why);
    if (!quiet_) diag_->error(p, "absurd magnitude", short_dump(v), expected);
    return false;
  }
  return true;
}

bool ParamReader::check_value(const ParamSpec& s, const json& v, const std::string& p) const {
  auto wrong = [&](const std::string& msg) {
    if (!quiet_) diag_->error(p, msg, short_dump(v), type_description(s));
    return false;
  };
  double x = 0;
  switch (s.type) {
    case PType::Number:
    case PType::Integer:
      return check_number(s, v, p, x);
    case PType::Bool:
      return v.is_boolean() ? true : wrong("wrong type");
    case PType::String:
    case PType::BodyName:
    case PType::MotionName:
      return v.is_string() && !v.get<std::string>().empty() ? true : wrong("expected a name");
    case PType::Choice:
      if (!v.is_string()) return wrong("wrong type");
      if (std::find(s.choices.begin(), s.choices.end(), v.get<std::string>()) == s.choices.end()) {
        const std::string g = did_you_mean(v.get<std::string>(), s.choices);
        return wrong(g.empty() ? "unknown choice" : "unknown choice; did you mean '" + g + "'?");
      }
      return true;
    case PType::Vec3:
    case PType::Numbers: {
      const bool size_ok =
          v.is_array() && (s.type == PType::Vec3 ? v.size() == 3
                                                 : (s.sizes.empty() ||
                                                    std::find(s.sizes.begin(), s.sizes.end(),
                                                              int(v.size())) != s.sizes.end()));
      if (!size_ok) return wrong("wrong type or length");
      bool ok = true;
      for (std::size_t i = 0; i < v.size(); ++i)
        ok = check_number(s, v[i], p + "/" + std::to_string(i), x) && ok;
      return ok;
    }
    case PType::Vec3List: {
      if (!v.is_array() || v.empty()) return wrong("expected a non-empty array of [x, y, z]");
      bool ok = true;
      ParamSpec c = s;
      c.type = PType::Vec3;
      for (std::size_t i = 0; i < v.size(); ++i)
        ok = check_value(c, v[i], p + "/" + std::to_string(i)) && ok;
      return ok;
    }
    case PType::Vec3Map: {
      if (!v.is_object()) return wrong("wrong type");
      bool ok = true;
      ParamSpec c = s;
      c.type = PType::Vec3;
      for (const auto& [k, e] : v.items()) ok = check_value(c, e, p + "/" + pointer_token(k)) && ok;
      return ok;
    }
    case PType::Point:
      if (v.is_array()) {
        ParamSpec c = s;
        c.type = PType::Vec3;
        return check_value(c, v, p);
      }
      if (v.is_object()) {
        static const std::vector<ParamSpec> fields = {
            param("body", PType::BodyName, "body the point is fixed to").req(),
            param("point", PType::Vec3, "coordinates in the body frame").u("m")};
        return ParamReader(v, p, &fields, params_, diag_, "point", quiet_).valid();
      }
      return is_point_syntax(v) ? true : wrong("not a point");
    case PType::PointList: {
      if (!v.is_array() || v.size() < 2) return wrong("expected an array of at least 2 points");
      bool ok = true;
      ParamSpec c = s;
      c.type = PType::Point;
      for (std::size_t i = 0; i < v.size(); ++i)
        ok = check_value(c, v[i], p + "/" + std::to_string(i)) && ok;
      return ok;
    }
    case PType::NumberOrMotion:
      if (v.is_string() && !v.get<std::string>().empty() && v.get<std::string>()[0] != '=')
        return true;  // a motion name: resolved by the builder
      return check_number(s, v, p, x);
    case PType::Object:
      if (!v.is_object()) return wrong("wrong type");
      if (!s.closed) return true;
      return ParamReader(v, p, &s.fields, params_, diag_, s.name, quiet_).valid();
    case PType::ObjectList: {
      if (!v.is_array()) return wrong("wrong type");
      bool ok = true;
      for (std::size_t i = 0; i < v.size(); ++i)
        ok = ParamReader(v[i], p + "/" + std::to_string(i), &s.fields, params_, diag_, s.name,
                         quiet_)
                 .valid() &&
             ok;
      return ok;
    }
    case PType::StringList: {
      if (!v.is_array()) return wrong("wrong type");
      for (const auto& e : v)
        if (!e.is_string()) return wrong("expected strings");
      return true;
    }
    case PType::Any:
      return true;
  }
  return true;
}

bool ParamReader::has(const std::string& key) const { return obj_->contains(key); }

const json& ParamReader::raw(const std::string& key) const {
  const bool bad = std::find(bad_keys_.begin(), bad_keys_.end(), key) != bad_keys_.end();
  if (!bad && obj_->contains(key)) return (*obj_)[key];
  if (const ParamSpec* s = spec(key)) return s->default_value;
  return null_json();
}

double ParamReader::to_num(const json& v) const {
  double x = 0;
  std::string err;
  return params_->to_number(v, x, err) ? x : 0.0;
}

double ParamReader::number(const std::string& key) const { return to_num(raw(key)); }
int ParamReader::integer(const std::string& key) const { return int(std::lround(number(key))); }
bool ParamReader::flag(const std::string& key) const {
  const json& v = raw(key);
  return v.is_boolean() && v.get<bool>();
}
std::string ParamReader::str(const std::string& key) const {
  const json& v = raw(key);
  return v.is_string() ? v.get<std::string>() : std::string();
}
Vec3 ParamReader::vec3(const std::string& key) const {
  const json& v = raw(key);
  if (!v.is_array() || v.size() != 3) return Vec3::Zero();
  return {to_num(v[0]), to_num(v[1]), to_num(v[2])};
}
std::vector<double> ParamReader::numbers(const std::string& key) const {
  std::vector<double> out;
  const json& v = raw(key);
  if (v.is_array())
    for (const auto& e : v) out.push_back(to_num(e));
  return out;
}
std::vector<Vec3> ParamReader::vec3_list(const std::string& key) const {
  std::vector<Vec3> out;
  const json& v = raw(key);
  if (v.is_array())
    for (const auto& e : v)
      if (e.is_array() && e.size() == 3) out.emplace_back(to_num(e[0]), to_num(e[1]), to_num(e[2]));
  return out;
}

ParamReader ParamReader::sub(const std::string& key) const {
  const ParamSpec* s = spec(key);
  static const std::vector<ParamSpec> none;
  return ParamReader(raw(key), ptr(key), s ? &s->fields : &none, params_, diag_, key, true);
}

std::vector<ParamReader> ParamReader::items(const std::string& key) const {
  std::vector<ParamReader> out;
  const ParamSpec* s = spec(key);
  const json& v = raw(key);
  if (!s || !v.is_array()) return out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(ParamReader(v[i], ptr(key) + "/" + std::to_string(i), &s->fields, params_, diag_,
                              key, true));
  return out;
}

void ParamReader::error(const std::string& key, const std::string& message,
                        const std::string& found, const std::string& expected) const {
  diag_->error(key.empty() ? pointer_ : ptr(key), message, found, expected);
}

}  // namespace offdyn
