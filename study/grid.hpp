// The grid of a study: `--grid KEY=LIST` axes over scene parameters or keys
// of the scene, expanded into cases, each a merge patch of the scene (the
// machinery of named cases, engine/case_patch.cpp, applies it).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scene.hpp"

namespace offdyn::study {

using nlohmann::json;

// One axis of the grid.
struct Axis {
  std::string key;                  // as the user wrote it: "hs", "waves.seed", "/environment/waves/seed"
  std::string label;                // in folder names and table headers ("environment.waves.seed" for a pointer)
  bool parameter = false;           // a name in the `parameters` block
  std::vector<std::string> path;    // else the keys to the value; items of named arrays by name
  std::vector<json> values;
};

// One run of a study: a named case of the scene (or none) with the axes' values.
struct Case {
  std::string label;      // folder name: "hs=2,tp=8" (named case first: "calm,hs=2")
  std::string case_name;  // "" without --cases
  std::vector<json> values;  // one per axis
  json patch;             // the merge patch of the scene: the named case's, then the axes'
  double cost = 0;        // estimate (simulated steps x state size), for the order of dispatch
};

// "tp=6:14:2,heading=0:180:30" or "hs=1,2,3": one or more axes (an item with
// '=' starts the next axis). Lists are numbers (`a:b:step` ranges, both ends
// included; `a:b` steps by 1), or strings. Problems go to `errors`.
void parse_grid_arg(const std::string& arg, std::vector<Axis>& axes, std::vector<std::string>& errors);

// Checks every key against the scene (its parameters, the named cases'
// parameters, its keys after the cases and patterns are resolved) and fills
// Axis::parameter and Axis::path; a key that does not exist is an error
// with a suggestion.
void resolve_axes(const SceneFile& scene, const std::vector<std::string>& case_names, std::vector<Axis>& axes,
                  std::vector<std::string>& errors);

// The full factorial of the axes (the last one fastest), times the named
// cases (outermost; {""} for none).
std::vector<Case> expand(const SceneFile& scene, const std::vector<std::string>& case_names,
                         const std::vector<Axis>& axes, std::vector<std::string>& errors);

// One case's patch: the named case's patch with `values` set on the axes.
json compose_patch(const SceneFile& scene, const std::string& case_name, const std::vector<Axis>& axes,
                   const std::vector<json>& values, std::vector<std::string>& errors);

// A value as written in labels and tables: numbers with up to 12 significant digits.
std::string value_text(const json& v);
std::string case_label(const std::string& case_name, const std::vector<Axis>& axes, const std::vector<json>& values);

// The scene a case resolves to (its patch applied as a case of the scene, patterns expanded).
bool case_scene(const SceneFile& scene, const Case& c, json& out, Diagnostics& diag);

}  // namespace offdyn::study
