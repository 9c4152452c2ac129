#include "engine/pattern.hpp"

#include "engine/params.hpp"

#include <cmath>
#include <set>

namespace offdyn {
namespace {

using nlohmann::json;
using Vars = std::vector<std::pair<std::string, json>>;  // one instance: variable -> number or string

constexpr std::size_t kMaxInstances = 100000;  // a typo in a range must not eat the memory

bool identifier(const std::string& n) {
  if (n.empty() || std::isdigit(static_cast<unsigned char>(n[0]))) return false;
  for (char c : n)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

std::string text_of(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  const double x = v.get<double>();
  if (std::abs(x) < 1e15 && x == std::round(x)) return std::to_string(static_cast<long long>(x));
  return json(x).dump();  // shortest text that reads back as the same double
}

std::string describe(const Vars& vars) {
  std::string s;
  for (const auto& [k, v] : vars) s += (s.empty() ? "" : ", ") + k + "=" + text_of(v);
  return s;
}

class Expander {
 public:
  Expander(const Parameters& params, Diagnostics& diag) : params_(params), diag_(diag) {}

  void entry(const json& e, const std::string& ptr, std::vector<WrittenItem>& out) {
    if (!is_pattern(e)) {
      out.push_back({e, {ptr}, "", ""});
      return;
    }
    for (const auto& [k, v] : e.items())
      if (k != "pattern" && k != "template")
        error(ptr + "/" + pointer_token(k), "a pattern has only \"pattern\" and \"template\"", "\"" + k + "\"",
              "the element's keys inside \"template\"");
    if (!e.contains("template") || !(e["template"].is_object() || e["template"].is_array())) {
      error(ptr, "a pattern needs a \"template\": the item (or a list of items) to repeat",
            e.contains("template") ? short_dump(e["template"]) : "", "\"template\": { \"name\": \"x${i}\", ... }");
      return;
    }
    std::vector<Vars> instances;
    if (!variables(e["pattern"], ptr + "/pattern", instances)) return;
    const json& tpl = e["template"];
    std::vector<std::pair<const json*, std::string>> templates;
    if (tpl.is_object()) templates.push_back({&tpl, ptr + "/template"});
    else
      for (std::size_t j = 0; j < tpl.size(); ++j) templates.push_back({&tpl[j], ptr + "/template/" + std::to_string(j)});
    for (const auto& [t, tptr] : templates)
      if (instances.size() > 1 && t->is_object() && t->contains("name") && (*t)["name"].is_string() &&
          (*t)["name"].get<std::string>().find("${") == std::string::npos)
        error(tptr + "/name", "every instance of the pattern would have this name", short_dump((*t)["name"]),
              "a name with a variable, e.g. \"" + (*t)["name"].get<std::string>() + "${" +
                  instances.front().front().first + "}\"");
    for (std::size_t k = 0; k < instances.size(); ++k) {
      const std::string note = "pattern instance " + describe(instances[k]);
      for (const auto& [t, tptr] : templates) {
        json inst;
        if (is_pattern(*t)) {
          error(tptr, "patterns do not nest", "a pattern in a template",
                "one pattern with all the variables (it takes every combination)");
          continue;
        }
        if (substitute(*t, tptr, instances[k], note, inst))
          out.push_back({inst, {tptr}, tptr, note, t->is_object() ? t->value("name", std::string()) : ""});
      }
    }
  }

 private:
  const Parameters& params_;
  Diagnostics& diag_;
  std::set<std::string> reported_;  // one report per template location, not one per instance

  void error(const std::string& ptr, const std::string& msg, const std::string& found = {},
             const std::string& expected = {}, const std::string& note = {}) {
    if (reported_.insert(ptr + '\n' + msg).second) diag_.error_as_written(ptr, msg, found, expected, note);
  }

  // The values one variable takes: a list, a range "a:b" or "a:b:step" (ends
  // and step numbers or expressions over the parameters, both ends included),
  // or a single number or string.
  bool values(const json& v, const std::string& ptr, std::vector<json>& out) {
    if (v.is_array()) {
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_number() && !v[i].is_string()) {
          error(ptr + "/" + std::to_string(i), "a pattern value is a number or a string", short_dump(v[i]));
          return false;
        }
        out.push_back(v[i]);
      }
      if (out.empty()) error(ptr, "a pattern variable with no values", "[]", "at least one value");
      return !out.empty();
    }
    if (v.is_number()) {
      out.push_back(v);
      return true;
    }
    if (!v.is_string()) {
      error(ptr, "a pattern variable takes a list of values or a range", short_dump(v), "[1, 2, 3] or \"1:3\"");
      return false;
    }
    const std::string s = v.get<std::string>();
    std::vector<std::string> parts;
    for (std::size_t a = 0, b; a <= s.size(); a = b + 1) {
      b = s.find(':', a);
      if (b == std::string::npos) b = s.size();
      parts.push_back(s.substr(a, b - a));
    }
    if (parts.size() == 1) {  // a single string value
      out.push_back(v);
      return true;
    }
    if (parts.size() > 3) {
      error(ptr, "a range is \"first:last\" or \"first:last:step\"", short_dump(v), "e.g. \"1:16\" or \"0:30:2.5\"");
      return false;
    }
    double x[3] = {0, 0, 1};
    for (std::size_t i = 0; i < parts.size(); ++i) {
      std::string err;
      if (!params_.evaluate(parts[i], x[i], err)) {
        error(ptr, "bad range: " + err, short_dump(v), "numbers or expressions over the parameters: \"1:n\"");
        return false;
      }
    }
    const double span = x[1] - x[0];
    if (x[2] == 0 || span * x[2] < 0) {
      error(ptr, "the range's step never reaches its last value", short_dump(v), "a step with the sign of last - first");
      return false;
    }
    const double n = std::floor(span / x[2] * (1 + 1e-12) + 1e-9);  // last value included despite round-off
    if (n + 1 > double(kMaxInstances)) {
      error(ptr, "the range has too many values", short_dump(v), "at most " + std::to_string(kMaxInstances));
      return false;
    }
    for (long k = 0; k <= long(n); ++k) out.push_back(x[0] + double(k) * x[2]);
    return true;
  }

  bool variables(const json& p, const std::string& ptr, std::vector<Vars>& out) {
    if (p.is_array()) {  // rows of values, one instance each
      for (std::size_t r = 0; r < p.size(); ++r) {
        const std::string rptr = ptr + "/" + std::to_string(r);
        if (!p[r].is_object() || p[r].empty()) {
          error(rptr, "a row of a pattern is an object of variable values", short_dump(p[r]), "{\"leg\": \"P1\", \"x\": 12.5}");
          return false;
        }
        Vars row;
        for (const auto& [k, v] : p[r].items()) {
          if (!identifier(k)) error(rptr + "/" + pointer_token(k), "bad pattern variable name", "\"" + k + "\"",
                                    "letters, digits and _, not starting with a digit");
          else if (!v.is_number() && !v.is_string()) error(rptr + "/" + pointer_token(k), "a pattern value is a number or a string", short_dump(v));
          else row.push_back({k, v});
        }
        if (row.size() != p[r].size()) return false;
        out.push_back(std::move(row));
      }
      if (out.empty()) error(ptr, "a pattern with no rows", "[]", "at least one row");
      return !out.empty();
    }
    if (!p.is_object() || p.empty()) {
      error(ptr, "a pattern's variables are an object (variable -> values) or a list of rows", short_dump(p),
            "{\"i\": \"1:4\"} or [{\"leg\": \"P1\"}, ...]");
      return false;
    }
    out = {Vars{}};
    for (const auto& [k, v] : p.items()) {
      const std::string vptr = ptr + "/" + pointer_token(k);
      if (!identifier(k)) {
        error(vptr, "bad pattern variable name", "\"" + k + "\"", "letters, digits and _, not starting with a digit");
        return false;
      }
      std::vector<json> vals;
      if (!values(v, vptr, vals)) return false;
      if (out.size() * vals.size() > kMaxInstances) {
        error(ptr, "the pattern has too many instances", std::to_string(out.size() * vals.size()),
              "at most " + std::to_string(kMaxInstances));
        return false;
      }
      std::vector<Vars> next;
      for (const auto& base : out)
        for (const auto& x : vals) {
          next.push_back(base);
          next.back().push_back({k, x});
        }
      out = std::move(next);
    }
    return true;
  }

  // "${...}" in one string; `whole` is set where the string is only that.
  bool text(const std::string& s, const std::string& ptr, const Vars& vars, const std::string& note, json& out) {
    std::string r;
    for (std::size_t i = 0; i < s.size();) {
      if (s.compare(i, 3, "$${") == 0) {  // "$${" writes a literal "${"
        r += "${";
        i += 3;
        continue;
      }
      if (s.compare(i, 2, "${") != 0) {
        r += s[i++];
        continue;
      }
      const std::size_t end = s.find('}', i + 2);
      if (end == std::string::npos) {
        error(ptr, "\"${\" without its \"}\"", "\"" + s + "\"", "\"${name}\" or \"${expression}\"", note);
        return false;
      }
      std::string inner = s.substr(i + 2, end - i - 2);
      inner.erase(0, inner.find_first_not_of(' '));
      inner.erase(inner.find_last_not_of(' ') + 1);
      json value;
      auto it = std::find_if(vars.begin(), vars.end(), [&](const auto& kv) { return kv.first == inner; });
      if (it != vars.end()) {
        value = it->second;
      } else {
        std::map<std::string, double> numbers;
        for (const auto& [k, v] : vars)
          if (v.is_number()) numbers[k] = v.get<double>();
        double x = 0;
        std::string err;
        if (!params_.evaluate(inner, numbers, x, err)) {
          std::string names;
          for (const auto& [k, v] : vars) names += (names.empty() ? "" : ", ") + k;
          error(ptr, err, "\"" + s + "\"", "the pattern's variables (" + names + "), parameters and math in ${...}",
                note);
          return false;
        }
        value = x;
      }
      if (i == 0 && end + 1 == s.size()) {  // the whole string: keep the value's own type
        out = value;
        return true;
      }
      r += text_of(value);
      i = end + 1;
    }
    out = r;
    return true;
  }

  bool substitute(const json& t, const std::string& ptr, const Vars& vars, const std::string& note, json& out) {
    if (t.is_string()) return text(t.get<std::string>(), ptr, vars, note, out);
    if (t.is_array()) {
      out = json::array();
      bool ok = true;
      for (std::size_t i = 0; i < t.size(); ++i) {
        json v;
        ok = substitute(t[i], ptr + "/" + std::to_string(i), vars, note, v) && ok;
        out.push_back(std::move(v));
      }
      return ok;
    }
    if (t.is_object()) {
      out = json::object();
      bool ok = true;
      for (const auto& [k, v] : t.items()) {
        const std::string kptr = ptr + "/" + pointer_token(k);
        json key = k, value;
        if (k.find("${") != std::string::npos) {
          ok = text(k, kptr, vars, note, key) && ok;
          if (!key.is_string()) key = text_of(key);
        }
        ok = substitute(v, kptr, vars, note, value) && ok;
        out[key.get<std::string>()] = std::move(value);
      }
      return ok;
    }
    out = t;
    return true;
  }
};

}  // namespace

bool is_pattern(const json& item) { return item.is_object() && item.contains("pattern") && !item.contains("type"); }

std::vector<WrittenItem> expand_patterns(const json& array, const std::string& pointer, const Parameters& params,
                                         Diagnostics& diag) {
  std::vector<WrittenItem> out;
  Expander x(params, diag);
  for (std::size_t i = 0; i < array.size(); ++i) x.entry(array[i], pointer + "/" + std::to_string(i), out);
  return out;
}

}  // namespace offdyn
