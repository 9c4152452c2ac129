// Parsing `--grid`, checking its keys against the scene, and turning the
// values into merge patches (see grid.hpp).
#include "study/grid.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "engine/diagnostics.hpp"

namespace offdyn::study {
namespace {

constexpr const char* kNamed[] = {"bodies", "assemblies", "joints", "forces", "probes"};
bool named_section(const std::string& s) {
  for (const char* n : kNamed)
    if (s == n) return true;
  return false;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

// Integral values become JSON integers (an integer key, a seed, takes them).
json number_value(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return json(static_cast<long long>(v));
  return json(v);
}

void parse_list(const std::string& key, const std::string& text, std::vector<json>& values,
                std::vector<std::string>& errors) {
  const std::string where = "--grid " + key + "=" + text + ": ";
  if (text.empty()) {
    errors.push_back(where + "empty list (expected a:b:step or v1,v2,...)");
    return;
  }
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? text.size() + 1 : comma + 1;
    if (item.empty()) {
      errors.push_back(where + "an empty item in the list");
      continue;
    }
    if (item.find(':') != std::string::npos) {  // a range a:b[:step], both ends included
      std::vector<std::string> parts;
      for (std::size_t p = 0, q; p <= item.size(); p = q + 1) {
        q = item.find(':', p);
        if (q == std::string::npos) q = item.size();
        parts.push_back(item.substr(p, q - p));
      }
      double a = 0, b = 0, step = 1;
      if (parts.size() > 3 || !parse_number(parts[0], a) || !parse_number(parts[1], b) ||
          (parts.size() == 3 && !parse_number(parts[2], step))) {
        errors.push_back(where + "'" + item + "' is not a range (expected a:b:step with numbers)");
        continue;
      }
      if (step == 0 || (b - a) / step < 0) {
        errors.push_back(where + "the range '" + item + "' is empty (step 0, or of the wrong sign)");
        continue;
      }
      // A little slack so that 0:1:0.1 includes 1 despite rounding.
      const double n = std::floor((b - a) / step + 1e-9) + 1;
      if (n > 1e6) {
        errors.push_back(where + "the range '" + item + "' has more than a million values");
        continue;
      }
      for (long i = 0; i < long(n); ++i) {
        // Rounded as the label prints it, so the value run is the value shown.
        const double v = std::strtod(value_text(json(a + double(i) * step)).c_str(), nullptr);
        values.push_back(number_value(v));
      }
      continue;
    }
    double v = 0;
    if (parse_number(item, v)) values.push_back(number_value(v));
    else if (item == "true" || item == "false") values.push_back(item == "true");
    else values.push_back(item);
  }
}

std::vector<std::string> pointer_tokens(const std::string& ptr) {
  std::vector<std::string> out;
  for (std::size_t p = 1; p <= ptr.size();) {
    std::size_t q = ptr.find('/', p);
    if (q == std::string::npos) q = ptr.size();
    std::string t = ptr.substr(p, q - p), u;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] == '~' && i + 1 < t.size()) u += t[i + 1] == '1' ? '/' : '~', ++i;
      else u += t[i];
    }
    out.push_back(u);
    p = q + 1;
  }
  return out;
}

std::string pointer_of(const std::vector<std::string>& path) {
  std::string s;
  for (const auto& t : path) s += "/" + pointer_token(t);
  return s;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// The item of a named section by name (or by index, when `tok` is one).
const json* named_item(const json& arr, const std::string& tok, std::string* name = nullptr) {
  for (const auto& it : arr)
    if (it.is_object() && it.contains("name") && it["name"] == tok) {
      if (name) *name = tok;
      return &it;
    }
  if (is_index(tok) && std::stoul(tok) < arr.size()) {
    const json& it = arr[std::stoul(tok)];
    if (name && it.is_object() && it.contains("name") && it["name"].is_string()) *name = it["name"];
    return &it;
  }
  return nullptr;
}

// Every key path of the resolved scene (items of named sections by name), for dotted keys.
void collect_paths(const json& node, std::vector<std::string>& path, bool top, std::vector<std::vector<std::string>>& out) {
  if (node.is_object()) {
    for (const auto& [k, v] : node.items()) {
      if (top && k == "cases") continue;
      path.push_back(k);
      out.push_back(path);
      collect_paths(v, path, false, out);
      path.pop_back();
    }
  } else if (node.is_array()) {
    const bool named = path.size() == 1 && named_section(path[0]);
    for (std::size_t i = 0; i < node.size(); ++i) {
      const json& it = node[i];
      path.push_back(named && it.is_object() && it.contains("name") && it["name"].is_string()
                         ? it["name"].get<std::string>() : std::to_string(i));
      out.push_back(path);
      collect_paths(it, path, false, out);
      path.pop_back();
    }
  }
}

std::string join(const std::vector<std::string>& v, std::size_t from, const std::string& sep) {
  std::string s;
  for (std::size_t i = from; i < v.size(); ++i) s += (i > from ? sep : "") + v[i];
  return s;
}

// Walks `path` through the resolved scene; "" when every key but perhaps the
// last (a key the scene leaves at its default) exists, else why not.
std::string check_path(const json& doc, std::vector<std::string>& path) {
  const json* node = &doc;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const std::string at = pointer_of(std::vector<std::string>(path.begin(), path.begin() + i));
    const bool last = i + 1 == path.size();
    if (node->is_object()) {
      if (node->contains(path[i])) {
        node = &(*node)[path[i]];
        continue;
      }
      if (last && i > 0) return "";  // a key the scene does not write (its default): the compiled case checks it
      std::vector<std::string> keys;
      for (const auto& [k, v] : node->items()) keys.push_back(k);
      const std::string g = did_you_mean(path[i], keys);
      return "the scene has no key '" + path[i] + "'" + (at.empty() ? "" : " in " + at) +
             (g.empty() ? "" : "; did you mean '" + g + "'?");
    }
    if (node->is_array()) {
      const bool named = i == 1 && named_section(path[0]);
      std::string name;
      const json* it = named ? named_item(*node, path[i], &name) : nullptr;
      if (!named && is_index(path[i]) && std::stoul(path[i]) < node->size()) it = &(*node)[std::stoul(path[i])];
      if (!it) {
        std::vector<std::string> names;
        if (named)
          for (const auto& x : *node)
            if (x.is_object() && x.contains("name") && x["name"].is_string()) names.push_back(x["name"]);
        const std::string g = did_you_mean(path[i], names);
        return "no item '" + path[i] + "' in " + at + (g.empty() ? " (an index 0.." + std::to_string(node->size()) +
               (named ? " or an item's name)" : ")") : "; did you mean '" + g + "'?");
      }
      if (named && !name.empty()) path[i] = name;  // named items are patched by name
      node = it;
      continue;
    }
    return at + " is a value, not an object or array, so it has no '" + path[i] + "'";
  }
  return "";
}

}  // namespace

std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", v.get<double>());
    return buf;
  }
  return v.dump();
}

void parse_grid_arg(const std::string& arg, std::vector<Axis>& axes, std::vector<std::string>& errors) {
  // Split at commas; an item holding '=' begins the next axis.
  std::vector<std::pair<std::string, std::string>> groups;
  std::size_t start = 0;
  while (start <= arg.size()) {
    std::size_t comma = arg.find(',', start);
    if (comma == std::string::npos) comma = arg.size();
    const std::string item = arg.substr(start, comma - start);
    const std::size_t eq = item.find('=');
    if (eq != std::string::npos) groups.push_back({item.substr(0, eq), item.substr(eq + 1)});
    else if (groups.empty()) {
      errors.push_back("--grid " + arg + ": expected KEY=LIST (a:b:step or v1,v2,...)");
      return;
    } else groups.back().second += "," + item;
    start = comma + 1;
  }
  for (auto& [key, list] : groups) {
    if (key.empty()) {
      errors.push_back("--grid " + arg + ": a KEY is missing before '='");
      continue;
    }
    for (const auto& a : axes)
      if (a.key == key) errors.push_back("--grid: the key '" + key + "' is given twice");
    Axis ax;
    ax.key = key;
    ax.label = key[0] == '/' ? join(pointer_tokens(key), 0, ".") : key;
    for (auto& ch : ax.label)
      if (ch == '/' || ch == ',') ch = '_';
    parse_list(key, list, ax.values, errors);
    axes.push_back(std::move(ax));
  }
}

void resolve_axes(const SceneFile& scene, const std::vector<std::string>& case_names, std::vector<Axis>& axes,
                  std::vector<std::string>& errors) {
  json base;
  Diagnostics quiet;
  apply_case(scene.doc, "", base, quiet);
  std::vector<std::string> params;
  auto add_params = [&](const json& p) {
    if (p.is_object())
      for (const auto& [k, v] : p.items()) params.push_back(k);
  };
  if (scene.doc.contains("parameters")) add_params(scene.doc["parameters"]);
  for (const auto& c : case_names)
    if (scene.doc.contains("cases") && scene.doc["cases"].contains(c) && scene.doc["cases"][c].is_object() &&
        scene.doc["cases"][c].contains("parameters"))
      add_params(scene.doc["cases"][c]["parameters"]);
  std::vector<std::vector<std::string>> paths;
  std::vector<std::string> scratch;
  collect_paths(base, scratch, true, paths);

  for (auto& ax : axes) {
    const std::string where = "--grid " + ax.key + ": ";
    if (ax.key[0] == '/') {
      ax.path = pointer_tokens(ax.key);
      if (const std::string why = check_path(base, ax.path); !why.empty()) errors.push_back(where + why);
      continue;
    }
    if (ax.key.find('.') == std::string::npos) {  // a parameter
      if (std::find(params.begin(), params.end(), ax.key) != params.end()) {
        ax.parameter = true;
        continue;
      }
      std::string hint = did_you_mean(ax.key, params);
      if (!hint.empty()) hint = "; did you mean '" + hint + "'?";
      else
        for (const auto& p : paths)
          if (p.back() == ax.key) {
            hint = "; did you mean the key " + pointer_of(p) + "?";
            break;
          }
      errors.push_back(where + "the scene has no parameter '" + ax.key + "'" +
                       (params.empty() ? " (it has no parameters block)" : "") + hint +
                       " (a JSON pointer /a/b or a dotted key a.b reaches any key of the scene)");
      continue;
    }
    // A dotted key: the one key path of the scene that ends so ("waves.seed": /environment/waves/seed).
    std::vector<std::string> comps;
    for (std::size_t p = 0, q; p <= ax.key.size(); p = q + 1) {
      q = ax.key.find('.', p);
      if (q == std::string::npos) q = ax.key.size();
      comps.push_back(ax.key.substr(p, q - p));
    }
    auto ends_with = [](const std::vector<std::string>& p, const std::vector<std::string>& c, std::size_t n) {
      if (p.size() < n) return false;
      return std::equal(c.begin(), c.begin() + n, p.end() - n);
    };
    std::vector<std::vector<std::string>> hits;
    for (const auto& p : paths)
      if (ends_with(p, comps, comps.size())) hits.push_back(p);
    if (hits.empty() && comps.size() > 1)  // a key the scene leaves at its default, in an object it writes
      for (const auto& p : paths)
        if (ends_with(p, comps, comps.size() - 1)) {
          const json* node = &base;
          for (std::size_t i = 0; i < p.size() && node; ++i)
            node = node->is_object() ? &(*node)[p[i]] : named_item(*node, p[i]);
          if (node && node->is_object()) hits.push_back(p), hits.back().push_back(comps.back());
        }
    if (hits.size() == 1) {
      ax.path = hits[0];
      continue;
    }
    if (hits.size() > 1) {
      std::string list;
      for (std::size_t i = 0; i < hits.size() && i < 4; ++i) list += (i ? ", " : "") + pointer_of(hits[i]);
      errors.push_back(where + "ambiguous: " + std::to_string(hits.size()) + " keys of the scene end so (" + list +
                       "); give the JSON pointer");
      continue;
    }
    std::vector<std::string> tails;
    for (const auto& p : paths)
      if (p.size() >= comps.size()) tails.push_back(join(p, p.size() - comps.size(), "."));
    const std::string g = did_you_mean(ax.key, tails);
    errors.push_back(where + "no key of the scene ends with " + ax.key +
                     (g.empty() ? "" : "; did you mean '" + g + "'?"));
  }
}

json compose_patch(const SceneFile& scene, const std::string& case_name, const std::vector<Axis>& axes,
                   const std::vector<json>& values, std::vector<std::string>& errors) {
  json patch = json::object();
  if (!case_name.empty()) patch = scene.doc["cases"][case_name];
  json resolved;
  Diagnostics quiet;
  apply_case(scene.doc, case_name, resolved, quiet);
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const Axis& ax = axes[a];
    const json& v = values[a];
    if (ax.parameter) {
      if (!patch.contains("parameters") || !patch["parameters"].is_object()) patch["parameters"] = json::object();
      patch["parameters"][ax.key] = v;
      continue;
    }
    const auto& t = ax.path;
    json* p = &patch;
    const json* r = &resolved;
    std::size_t i = 0;
    if (t.size() >= 2 && named_section(t[0]) && r->contains(t[0]) && (*r)[t[0]].is_array()) {
      r = named_item((*r)[t[0]], t[1]);
      if (!r) {
        errors.push_back("--grid " + ax.key + ": case '" + case_name + "' has no item '" + t[1] + "' in " + t[0]);
        continue;
      }
      if (p->contains(t[0]) && (*p)[t[0]].is_array()) {  // the case replaces the section: patch its copy
        json& arr = (*p)[t[0]];
        json* item = nullptr;
        for (auto& x : arr)
          if (x.is_object() && x.contains("name") && x["name"] == t[1]) item = &x;
        if (!item) continue;  // (cannot happen: r came from it)
        p = item;
      } else {
        if (!p->contains(t[0]) || !(*p)[t[0]].is_object()) (*p)[t[0]] = json::object();
        json& by_name = (*p)[t[0]];
        if (by_name.contains(t[1]) && by_name[t[1]].is_null()) {
          errors.push_back("--grid " + ax.key + ": case '" + case_name + "' removes the item '" + t[1] +
                           "' that the key changes");
          continue;
        }
        if (!by_name.contains(t[1]) || !by_name[t[1]].is_object()) by_name[t[1]] = json::object();
        p = &by_name[t[1]];
      }
      i = 2;
    }
    for (; i < t.size(); ++i) {
      const std::string& k = t[i];
      if (i + 1 == t.size()) {
        (*p)[k] = v;
        break;
      }
      const json* child = r->is_object() && r->contains(k) ? &(*r)[k] : nullptr;
      if (child && child->is_array()) {  // a merge patch replaces arrays whole: patch a copy of it
        if (!p->contains(k) || !(*p)[k].is_array()) (*p)[k] = *child;
        std::vector<std::string> rest(t.begin() + i + 1, t.end());
        try {
          (*p)[k][json::json_pointer(pointer_of(rest))] = v;
        } catch (const json::exception&) {
          errors.push_back("--grid " + ax.key + ": cannot set " + pointer_of(rest) + " in the array " + k);
        }
        break;
      }
      if (!p->contains(k) || !(*p)[k].is_object()) (*p)[k] = json::object();
      p = &(*p)[k];
      static const json empty = json::object();
      r = child ? child : &empty;
    }
  }
  return patch;
}

std::string case_label(const std::string& case_name, const std::vector<Axis>& axes, const std::vector<json>& values) {
  std::string s = case_name;
  for (auto& ch : s)
    if (ch == '/' || ch == ',') ch = '_';  // a folder name
  for (std::size_t a = 0; a < axes.size(); ++a) {
    std::string v = value_text(values[a]);
    for (auto& ch : v)
      if (ch == '/' || ch == ',') ch = '_';
    s += (s.empty() ? "" : ",") + axes[a].label + "=" + v;
  }
  return s;
}

std::vector<Case> expand(const SceneFile& scene, const std::vector<std::string>& case_names,
                         const std::vector<Axis>& axes, std::vector<std::string>& errors) {
  std::vector<Case> out;
  std::vector<std::string> names = case_names.empty() ? std::vector<std::string>{""} : case_names;
  std::size_t total = names.size();
  for (const auto& a : axes) total *= a.values.size();
  if (total == 0) return out;
  std::map<std::string, int> seen;
  for (const auto& name : names) {
    std::vector<std::size_t> idx(axes.size(), 0);
    while (true) {
      Case c;
      c.case_name = name;
      for (std::size_t a = 0; a < axes.size(); ++a) c.values.push_back(axes[a].values[idx[a]]);
      c.label = case_label(name, axes, c.values);
      c.patch = compose_patch(scene, name, axes, c.values, errors);
      if (seen[c.label]++ == 1) errors.push_back("--grid: two values give the same case '" + c.label + "'");
      out.push_back(std::move(c));
      std::size_t a = axes.size();
      while (a > 0 && ++idx[a - 1] == axes[a - 1].values.size()) idx[--a] = 0;
      if (a == 0) break;
    }
  }
  return out;
}

bool case_scene(const SceneFile& scene, const Case& c, json& out, Diagnostics& diag) {
  json doc = scene.doc;
  if (!doc.contains("cases") || !doc["cases"].is_object()) doc["cases"] = json::object();
  doc["cases"][c.label] = c.patch;
  diag.set_case(c.label);
  if (!apply_case(doc, c.label, out, diag)) return false;
  out.erase("cases");
  return true;
}

}  // namespace offdyn::study
