// What a factory sees while the scene is compiled: name resolution for
// bodies, markers, points and motions, and where to put what it builds.
#pragma once
#include <filesystem>
#include <optional>
#include <unordered_set>

#include "engine/model.hpp"
#include "engine/params.hpp"

namespace offdyn {

// A new force element carrying the name, type and JSON pointer of its scene entry.
template <class E>
std::unique_ptr<E> new_element(const ParamReader& r) {
  auto e = std::make_unique<E>();
  e->name = r.str("name");
  e->type = r.str("type");
  e->pointer = r.pointer();
  return e;
}

class ModelBuilder {
 public:
  ModelBuilder(Model& model, Diagnostics& diag, const Parameters& params,
               std::filesystem::path base_dir)
      : model_(model), diag_(diag), params_(params), base_dir_(std::move(base_dir)) {}

  // Index of a body by name; reports a dangling name at `ptr` and returns 0 (ground).
  int body(const std::string& name, const std::string& ptr);
  // Resolves a point reference (see PType::Point); reports problems at `ptr`.
  std::optional<PointRef> point(const json& v, const std::string& ptr);
  std::optional<PointRef> point(const ParamReader& r, const std::string& key) {
    return point(r.raw(key), r.ptr(key));
  }
  // A motion by name; `pose` says whether a 6-DOF motion is wanted.
  const Motion* motion(const std::string& name, const std::string& ptr, bool pose);
  // A number, "=expr", or the name of a scalar motion.
  ScalarSource scalar(const json& v, const std::string& ptr);

  // World position of a point at t = 0 (bodies already added).
  Vec3 initial_position(const PointRef& p) const;
  Mat3 initial_rotation(int body) const;

  void add_body(BodyDef body);
  // A motion under the key it has in "motions" (the last token of r's pointer).
  void add_motion(const ParamReader& r, std::unique_ptr<Motion> m);
  void add_motion(const std::string& name, std::unique_ptr<Motion> m);
  void add_force(std::unique_ptr<ForceElement> f);
  void add_constraint(std::unique_ptr<Constraint> c);
  // A joint built earlier, by name; reports a dangling name at `ptr`.
  const Constraint* constraint(const std::string& name, const std::string& ptr);
  // A force element built earlier (listed before in "forces"), by name;
  // reports a dangling name at `ptr` (what: "rope", for the message).
  ForceElement* force(const std::string& name, const std::string& ptr, const std::string& what);

  // Names of scene items whose entries had errors: a reference to one (or to
  // its parts, "pipe.3") is not reported again, the cause was (one error per cause).
  void mark_failed(const std::string& name) { failed_.push_back(name); }
  bool failed(const std::string& name) const;

  Model& model() { return model_; }
  // The scene's environment (built before motions, bodies and forces).
  const Environment& environment() const { return *model_.environment; }
  Diagnostics& diag() { return diag_; }
  const Parameters& parameters() const { return params_; }
  // Relative file names in a scene are relative to the scene's folder.
  std::filesystem::path resolve_file(const std::string& name) const;

 private:
  Model& model_;
  Diagnostics& diag_;
  const Parameters& params_;
  std::filesystem::path base_dir_;
  bool ground_declared_ = false;
  std::vector<std::string> failed_;
  std::unordered_set<std::string> force_names_;  // of model_.forces (add_force)
};

}  // namespace offdyn
