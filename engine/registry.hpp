// The registry: one source of truth for every element type. Each type
// registers its name, a factory and its parameter descriptions; validation,
// `offdyn list`, `offdyn schema` and docs/elements.md all come from here.
// Registration is explicit (register_elements(reg) per folder) so static
// linking cannot drop it; plugins call the same API.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/force_element.hpp"
#include "engine/params.hpp"

namespace offdyn {

class ModelBuilder;
class Integrator;

enum class Category { Body, Motion, Force, Joint, Assembly, Solver };
const char* category_name(Category c);  // "body", "motion", ...
const char* category_section(Category c);  // scene key: "bodies", "motions", ...

using BuildFn = std::function<void(const ParamReader&, ModelBuilder&)>;
using SolverFn = std::function<std::shared_ptr<Integrator>(const ParamReader&)>;
class StaticSolver;
using StaticFn = std::function<std::shared_ptr<StaticSolver>(const ParamReader&)>;

class Environment;
using EnvironmentFn = std::function<std::shared_ptr<Environment>(const ParamReader&, ModelBuilder&)>;
// The scene's "environment" object: one per build, registered by the sea module.
struct EnvironmentInfo {
  std::string summary;
  std::vector<ParamSpec> params;
  EnvironmentFn build;
};

struct TypeInfo {
  std::string name;
  Category category = Category::Force;
  std::string summary;
  std::vector<ParamSpec> params;      // without "name" and "type": added by the registry
  std::vector<ChannelSpec> outputs;   // documented output channels
  BuildFn build;                      // bodies, motions, forces, joints, assemblies
  SolverFn make_solver;               // time integrators
  StaticFn make_static;               // static solvers
  std::string origin = "built-in";    // or the plugin path
  int pass = 0;                       // items of pass 1 are built after pass 0 (drivers after joints)
};

class Registry {
 public:
  // Throws std::logic_error on a duplicate name in a category (a programming error).
  void add(TypeInfo info);
  const TypeInfo* find(Category c, const std::string& name) const;
  std::vector<const TypeInfo*> list(Category c) const;
  std::vector<std::string> names(Category c) const;
  void set_environment(EnvironmentInfo info) { environment_ = std::make_shared<EnvironmentInfo>(std::move(info)); }
  const EnvironmentInfo* environment() const { return environment_.get(); }
  // Where newly added types come from ("built-in" or a plugin path).
  void set_origin(std::string origin) { origin_ = std::move(origin); }

 private:
  std::map<std::pair<Category, std::string>, TypeInfo> types_;
  std::string origin_ = "built-in";
  std::shared_ptr<EnvironmentInfo> environment_;
};

// The full parameter list of a type as the scene sees it (name and type first).
std::vector<ParamSpec> scene_params(const TypeInfo& t);

// Human-readable listing (`offdyn list`), Markdown reference (docs/elements.md)
// and JSON Schema (`offdyn schema`), all generated from the registry.
std::string registry_listing(const Registry& reg);
std::string registry_markdown(const Registry& reg);
nlohmann::json registry_schema(const Registry& reg);

}  // namespace offdyn
