// Reading a scene file, applying a case, and compiling it into a Model.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "engine/diagnostics.hpp"
#include "engine/model.hpp"
#include "engine/registry.hpp"

namespace offdyn {

struct SceneFile {
  std::filesystem::path path;
  std::string text;
  json doc;
  SourceMap map;
};

// Reads and parses (comments allowed). Problems go to `diag`; never throws.
bool load_scene_file(const std::filesystem::path& path, SceneFile& scene, Diagnostics& diag);
// The same from text already read (the Python module's scenes from a dict);
// `path` names it in messages and its folder resolves relative paths.
bool load_scene_text(std::string text, const std::filesystem::path& path, SceneFile& scene, Diagnostics& diag);

// The scene a case resolves to ("" means the base scene): the case's merge
// patch (RFC 7386, with arrays of named objects patchable by name) applied and
// the patterns expanded (engine/pattern.hpp). Sets diag's origins, so errors
// in the resolved scene point at the text as written. False on a problem.
bool apply_case(const json& scene, const std::string& name, json& out, Diagnostics& diag);
// apply_case with the patch given (the Python module's scene.patch): `patch_ptr`
// is where the patch is written ("/cases/NAME" for a case, "" for a patch of its own).
bool apply_patch(const json& scene, const json& patch, const std::string& patch_ptr, json& out, Diagnostics& diag);

// True where an array of named objects holds a pattern entry.
bool has_patterns(const json& scene);

// Command-line overrides of the dynamic stages (--solver, --dt, --t-end).
struct Overrides {
  std::optional<std::string> solver;
  // Solver settings for the dynamic stages ("rk4:dt=1e-3" on the command
  // line; numbers, or booleans from key=true/false), checked against the
  // solver's keys when the scene is compiled.
  std::vector<std::pair<std::string, json>> settings;
  std::optional<double> dt;
  std::optional<double> t_end;
};
void apply_overrides(json& scene, const Overrides& o, const Registry& reg, Diagnostics& diag);

// Plugin paths a scene asks for (resolved against its folder).
std::vector<std::filesystem::path> scene_plugins(const json& scene, const std::filesystem::path& dir);

// Compiles a (case-merged) scene. Returns null when diag has errors.
std::unique_ptr<Model> compile_scene(const json& scene, const Registry& reg, Diagnostics& diag,
                                     const std::filesystem::path& base_dir);

// The scene's `output.sums` (at `ptr`) as channels of kind Sum, appended to
// m.channels after the element channels are laid out; `failed` says whether
// an item's entry had errors (a term naming it is then not reported again).
// Returns the names of the sums that had errors (so that output.channels
// naming them are not reported again).
std::vector<std::string> add_sum_channels(Model& m, const json& sums, const std::string& ptr, Diagnostics& diag,
                      const std::function<bool(const std::string&)>& failed);

// The keys of the scene's `surrogate_training` block (checked with every
// scene; `offdyn surrogate train` reads it: docs/surrogate.md).
const std::vector<ParamSpec>& surrogate_training_fields();

// JSON Schema of the whole scene format, from the registry.
json scene_schema(const Registry& reg);

}  // namespace offdyn
