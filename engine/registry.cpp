#include "engine/registry.hpp"

#include <sstream>
#include <stdexcept>

namespace offdyn {

const char* category_name(Category c) {
  switch (c) {
    case Category::Body: return "body";
    case Category::Motion: return "motion";
    case Category::Force: return "force";
    case Category::Joint: return "joint";
    case Category::Assembly: return "assembly";
    case Category::Solver: return "solver";
  }
  return "?";
}

const char* category_section(Category c) {
  switch (c) {
    case Category::Body: return "bodies";
    case Category::Motion: return "motions";
    case Category::Force: return "forces";
    case Category::Joint: return "joints";
    case Category::Assembly: return "assemblies";
    case Category::Solver: return "analysis[].solver";
  }
  return "?";
}

static const Category kAll[] = {Category::Body, Category::Motion, Category::Force,
                                Category::Joint, Category::Assembly, Category::Solver};

void Registry::add(TypeInfo info) {
  const auto key = std::make_pair(info.category, info.name);
  if (types_.count(key))
    throw std::logic_error(std::string("element type '") + info.name +
                           "' registered twice as a " + category_name(info.category));
  info.origin = origin_;
  types_.emplace(key, std::move(info));
}

const TypeInfo* Registry::find(Category c, const std::string& name) const {
  auto it = types_.find({c, name});
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<const TypeInfo*> Registry::list(Category c) const {
  std::vector<const TypeInfo*> out;
  for (const auto& [key, t] : types_)
    if (key.first == c) out.push_back(&t);
  return out;
}

std::vector<std::string> Registry::names(Category c) const {
  std::vector<std::string> out;
  for (const auto* t : list(c)) out.push_back(t->name);
  return out;
}

std::vector<ParamSpec> scene_params(const TypeInfo& t) {
  std::vector<ParamSpec> out;
  const bool named = t.category != Category::Motion && t.category != Category::Solver;
  if (named) out.push_back(param("name", PType::String, "unique name; channels are NAME.quantity").req());
  out.push_back(param("type", PType::String, "\"" + t.name + "\"").req());
  out.insert(out.end(), t.params.begin(), t.params.end());
  return out;
}

namespace {

std::string default_text(const ParamSpec& p) {
  if (p.required) return "required";
  if (p.default_value.is_null()) return "-";
  return p.default_value.dump();
}

void list_params(std::ostringstream& o, const std::vector<ParamSpec>& ps, const std::string& indent) {
  for (const auto& p : ps) {
    o << indent << p.name << "  (" << type_description(p);
    if (!p.unit.empty()) o << ", " << p.unit;
    o << ", " << default_text(p) << ")  " << p.doc << '\n';
    if (!p.fields.empty()) list_params(o, p.fields, indent + "    ");
  }
}

void markdown_params(std::ostringstream& o, const std::vector<ParamSpec>& ps, const std::string& prefix) {
  for (const auto& p : ps) {
    std::string desc = type_description(p);
    for (auto& ch : desc)
      if (ch == '|') ch = '/';
    o << "| `" << prefix << p.name << "` | " << desc << " | " << (p.unit.empty() ? "-" : p.unit)
      << " | " << default_text(p) << " | " << p.doc << " |\n";
    if (!p.fields.empty()) markdown_params(o, p.fields, prefix + p.name + ".");
  }
}

json number_schema(const ParamSpec& p) {
  json n = {{"type", p.type == PType::Integer ? "integer" : "number"}};
  if (std::isfinite(p.min)) n[p.min_exclusive ? "exclusiveMinimum" : "minimum"] = p.min;
  if (std::isfinite(p.max)) n["maximum"] = p.max;
  return {{"anyOf", json::array({n, {{"type", "string"}, {"pattern", "^="}}})}};
}

json object_schema(const std::vector<ParamSpec>& ps);

json param_schema(const ParamSpec& p) {
  json s;
  const json point = {{"anyOf", json::array({{{"type", "string"}},
                                             {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}},
                                             {{"type", "object"}, {"required", {"body"}}}})}};
  switch (p.type) {
    case PType::Number:
    case PType::Integer: s = number_schema(p); break;
    case PType::Bool: s = {{"type", "boolean"}}; break;
    case PType::String:
    case PType::BodyName:
    case PType::MotionName: s = {{"type", "string"}}; break;
    case PType::Choice: s = {{"enum", p.choices}}; break;
    case PType::Vec3: s = {{"type", "array"}, {"items", number_schema(p)}, {"minItems", 3}, {"maxItems", 3}}; break;
    case PType::Numbers: s = {{"type", "array"}, {"items", number_schema(p)}}; break;
    case PType::Vec3List: s = {{"type", "array"}, {"items", {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}}}}; break;
    case PType::Point: s = point; break;
    case PType::PointList: s = {{"type", "array"}, {"items", point}}; break;
    case PType::NumberOrMotion: s = {{"anyOf", json::array({{{"type", "number"}}, {{"type", "string"}}})}}; break;
    case PType::Object: s = p.fields.empty() ? json{{"type", "object"}} : object_schema(p.fields); break;
    case PType::ObjectList: s = {{"type", "array"}, {"items", object_schema(p.fields)}}; break;
    case PType::Vec3Map: s = {{"type", "object"}, {"additionalProperties", {{"type", "array"}}}}; break;
    case PType::StringList: s = {{"type", "array"}, {"items", {{"type", "string"}}}}; break;
    case PType::Any: s = json::object(); break;
  }
  s["description"] = p.doc + (p.unit.empty() ? "" : " [" + p.unit + "]");
  if (!p.default_value.is_null()) s["default"] = p.default_value;
  return s;
}

json object_schema(const std::vector<ParamSpec>& ps) {
  json s = {{"type", "object"}, {"properties", json::object()}, {"additionalProperties", false}};
  json req = json::array();
  for (const auto& p : ps) {
    s["properties"][p.name] = param_schema(p);
    if (p.required) req.push_back(p.name);
  }
  if (!req.empty()) s["required"] = req;
  return s;
}

}  // namespace

std::string registry_listing(const Registry& reg) {
  std::ostringstream o;
  if (const EnvironmentInfo* env = reg.environment()) {
    o << "== environment ==\n" << env->summary << '\n';
    list_params(o, env->params, "    ");
    o << '\n';
  }
  for (Category c : kAll) {
    const auto types = reg.list(c);
    if (types.empty()) continue;
    o << "== " << category_name(c) << " types (" << category_section(c) << ") ==\n";
    for (const auto* t : types) {
      o << t->name << ": " << t->summary;
      if (t->origin != "built-in") o << " [plugin " << t->origin << "]";
      o << '\n';
      list_params(o, t->params, "    ");
      if (!t->outputs.empty()) {
        o << "    outputs:";
        for (const auto& ch : t->outputs) o << ' ' << ch.quantity;
        o << '\n';
      }
    }
    o << '\n';
  }
  return o.str();
}

std::string registry_markdown(const Registry& reg) {
  std::ostringstream o;
  o << "# Element reference\n\n"
       "Generated from the registry by `offdyn list --markdown`; do not edit by hand\n"
       "(a test fails when this file is stale). Keys common to all types: `name`\n"
       "(bodies, forces) and `type`. Numbers may be `\"=expression\"` strings.\n\n";
  if (const EnvironmentInfo* env = reg.environment()) {
    o << "## The environment (`environment`)\n\n" << env->summary << "\n\n"
      << "| key | type | unit | default | meaning |\n|---|---|---|---|---|\n";
    markdown_params(o, env->params, "");
    o << '\n';
  }
  for (Category c : kAll) {
    const auto types = reg.list(c);
    if (types.empty()) continue;
    o << "## " << category_name(c) << " types (`" << category_section(c) << "`)\n\n";
    for (const auto* t : types) {
      if (t->origin != "built-in") continue;
      o << "### `" << t->name << "`\n\n" << t->summary << "\n\n";
      if (!t->params.empty()) {
        o << "| key | type | unit | default | meaning |\n|---|---|---|---|---|\n";
        markdown_params(o, t->params, "");
        o << '\n';
      }
      if (!t->outputs.empty()) {
        o << "Outputs:\n\n";
        for (const auto& ch : t->outputs)
          o << "- `NAME." << ch.quantity << "`" << (ch.size == 3 && !ch.indexed && !ch.along ? " (x, y, z)" : "")
            << (ch.unit.empty() ? "" : " [" + ch.unit + "]") << ": " << ch.doc << '\n';
        o << '\n';
      }
    }
  }
  return o.str();
}

json registry_schema(const Registry& reg) {
  json defs = json::object();
  for (Category c : kAll) {
    json any = json::array();
    for (const auto* t : reg.list(c)) {
      json s = object_schema(scene_params(*t));
      s["properties"]["type"] = {{"const", t->name}, {"description", t->summary}};
      any.push_back(s);
    }
    defs[category_name(c)] = any.empty() ? json{{"not", json::object()}} : json{{"anyOf", any}};
  }
  if (const EnvironmentInfo* env = reg.environment()) defs["environment"] = object_schema(env->params);
  return defs;
}

}  // namespace offdyn
