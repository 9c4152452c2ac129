#include "python/src/convert.hpp"

#include <pybind11/stl.h>

#include <cmath>

namespace py = pybind11;

namespace offdyn {
namespace {

const char* ptype_name(PType t) {
  switch (t) {
    case PType::Number: return "number";
    case PType::Integer: return "integer";
    case PType::Bool: return "bool";
    case PType::String: return "string";
    case PType::Choice: return "choice";
    case PType::Vec3: return "vec3";
    case PType::Numbers: return "numbers";
    case PType::Vec3List: return "vec3_list";
    case PType::BodyName: return "body_name";
    case PType::MotionName: return "motion_name";
    case PType::Point: return "point";
    case PType::PointList: return "point_list";
    case PType::NumberOrMotion: return "number_or_motion";
    case PType::Object: return "object";
    case PType::ObjectList: return "object_list";
    case PType::Vec3Map: return "vec3_map";
    case PType::StringList: return "string_list";
    case PType::Any: return "any";
  }
  return "any";
}

py::object bound(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); }

py::list params_to_python(const std::vector<ParamSpec>& specs) {
  py::list out;
  for (const auto& s : specs) {
    py::dict d;
    d["name"] = s.name;
    d["type"] = ptype_name(s.type);
    d["description"] = type_description(s);
    d["unit"] = s.unit;
    d["doc"] = s.doc;
    d["required"] = s.required;
    d["default"] = json_to_python(s.default_value);
    d["min"] = bound(s.min);
    d["min_exclusive"] = s.min_exclusive;
    d["max"] = bound(s.max);
    d["choices"] = s.choices;
    d["sizes"] = s.sizes;
    d["fields"] = params_to_python(s.fields);
    out.append(d);
  }
  return out;
}

}  // namespace

py::object json_to_python(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return py::none();
    case json::value_t::boolean: return py::bool_(v.get<bool>());
    case json::value_t::number_integer: return py::int_(v.get<std::int64_t>());
    case json::value_t::number_unsigned: return py::int_(v.get<std::uint64_t>());
    case json::value_t::number_float: return py::float_(v.get<double>());
    case json::value_t::string: return py::str(v.get<std::string>());
    case json::value_t::array: {
      py::list l;
      for (const auto& x : v) l.append(json_to_python(x));
      return l;
    }
    case json::value_t::object: {
      py::dict d;
      for (const auto& [k, x] : v.items()) d[py::str(k)] = json_to_python(x);
      return d;
    }
    default: return py::none();  // binary and discarded values: never in a parsed scene
  }
}

py::dict registry_to_python(const Registry& reg) {
  py::dict out;
  if (const EnvironmentInfo* env = reg.environment()) {
    py::dict e;
    e["name"] = "environment", e["category"] = "environment", e["section"] = "environment";
    e["summary"] = env->summary;
    e["params"] = params_to_python(env->params);
    out["environment"] = e;
  }
  for (Category c : {Category::Body, Category::Motion, Category::Force, Category::Joint, Category::Assembly,
                     Category::Solver}) {
    py::dict types;
    for (const TypeInfo* t : reg.list(c)) {
      py::dict d;
      d["name"] = t->name;
      d["category"] = category_name(c);
      d["section"] = category_section(c);
      d["summary"] = t->summary;
      d["origin"] = t->origin;
      d["params"] = params_to_python(scene_params(*t));
      py::list outputs;
      for (const auto& ch : t->outputs) {
        py::dict o;
        o["quantity"] = ch.quantity, o["size"] = ch.size, o["unit"] = ch.unit, o["doc"] = ch.doc;
        o["along"] = ch.along;
        outputs.append(o);
      }
      d["outputs"] = outputs;
      types[py::str(t->name)] = d;
    }
    out[category_name(c)] = types;
  }
  return out;
}

}  // namespace offdyn
