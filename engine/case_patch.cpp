// Resolving a case: the scene with the case's patch applied and its patterns
// expanded. A case is an RFC 7386 merge patch, except that an array of named
// objects may be patched as an object keyed by name:
//   "forces": { "absorber": null, "hoist": { "EA": 7e7 }, "+": [ {...} ] }
// removes one item, changes keys of another, and appends. Every resolved item
// remembers where it was written (Origin), so errors point at the user's text.
#include <algorithm>

#include "engine/pattern.hpp"
#include "engine/scene.hpp"

namespace offdyn {
namespace {

// The sections that are arrays of named objects.
constexpr const char* kNamedSections[] = {"bodies", "assemblies", "joints", "forces", "probes"};

bool named_section(const std::string& key) {
  return std::any_of(std::begin(kNamedSections), std::end(kNamedSections), [&](const char* s) { return key == s; });
}

std::string item_name(const json& item) {
  return item.is_object() && item.contains("name") && item["name"].is_string() ? item["name"].get<std::string>() : "";
}

// Applies one section's patch by name to its (expanded) items.
void patch_by_name(std::vector<WrittenItem>& items, const json& patch, const std::string& ptr, const std::string& section,
                   const Parameters& params, Diagnostics& diag) {
  for (const auto& [key, value] : patch.items()) {
    if (key == "+") continue;  // appended after the patches, so a patch never lands on a new item
    const std::string kptr = ptr + "/" + pointer_token(key);
    const std::string name = key;  // (a structured binding is not captured by lambdas before C++20)
    auto it = std::find_if(items.begin(), items.end(), [&](const WrittenItem& w) { return item_name(w.item) == name; });
    if (it == items.end()) {
      std::vector<std::string> names;
      for (const auto& w : items) names.push_back(item_name(w.item));
      const std::string g = did_you_mean(key, names);
      diag.error_as_written(kptr, "no item named '" + key + "' in " + section + " to patch", "\"" + key + "\"",
                    g.empty() ? "the name of one of the scene's " + section + ", or \"+\" to append"
                              : "did you mean '" + g + "'?");
      continue;
    }
    if (value.is_null()) {
      items.erase(it);
    } else if (value.is_object()) {
      it->item.merge_patch(value);
      it->written.insert(it->written.begin(), kptr);  // keys the case gave are found there first
    } else {
      diag.error_as_written(kptr, "a patch by name is null (remove the item) or an object (the keys to change)",
                    short_dump(value), "null or { \"key\": value, ... }");
    }
  }
  if (!patch.contains("+")) return;
  const json& add = patch["+"];
  if (!add.is_array()) {
    diag.error_as_written(ptr + "/+", "\"+\" appends a list of items", short_dump(add), "[ {...}, ... ]");
    return;
  }
  for (auto& w : expand_patterns(add, ptr + "/+", params, diag)) items.push_back(std::move(w));
}

}  // namespace

bool has_patterns(const json& scene) {
  if (!scene.is_object()) return false;
  for (const char* s : kNamedSections)
    if (scene.contains(s) && scene[s].is_array())
      for (const auto& item : scene[s])
        if (is_pattern(item)) return true;
  return false;
}

bool apply_case(const json& scene, const std::string& name, json& out, Diagnostics& diag) {
  out = scene;
  json patch = json::object();
  std::string case_ptr;
  if (!name.empty()) {
    std::vector<std::string> names;
    if (scene.contains("cases") && scene["cases"].is_object())
      for (const auto& [k, v] : scene["cases"].items()) names.push_back(k);
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      const std::string g = did_you_mean(name, names);
      diag.error("/cases", "no case named '" + name + "'", name,
                 g.empty() ? (names.empty() ? "the scene defines no cases" : "one of the scene's cases")
                           : "did you mean '" + g + "'?");
      return false;
    }
    case_ptr = "/cases/" + pointer_token(name);
    patch = scene["cases"][name];
    if (!patch.is_object()) {
      diag.error(case_ptr, "a case must be a merge-patch object", short_dump(patch), "{ ... }");
      return false;
    }
  }
  return apply_patch(scene, patch, case_ptr, out, diag);
}

bool apply_patch(const json& scene, const json& patch, const std::string& case_ptr, json& out, Diagnostics& diag) {
  out = scene;
  if (!patch.is_object()) {
    diag.error_as_written(case_ptr, "a patch must be a merge-patch object", short_dump(patch), "{ ... }");
    return false;
  }
  // 1. The plain merge patch (RFC 7386), all but the patches by name.
  std::map<std::string, json> by_name;
  for (const auto& [key, value] : patch.items()) {
    if (named_section(key) && value.is_object()) by_name[key] = value;
    else out.merge_patch(json{{key, value}});
  }
  // 2. The parameters as the case leaves them: pattern ranges and ${...} use them
  // (their own problems are reported when the scene is compiled).
  Parameters params;
  Diagnostics quiet;
  params.load(out.contains("parameters") ? out["parameters"] : json(), "/parameters", quiet);
  // 3. Patterns expanded, then the patches by name, in each named section.
  const std::size_t errors_before = diag.size();
  std::vector<Origin> origins;
  for (const char* section : kNamedSections) {
    const bool patched = by_name.count(section) > 0;
    if (!patched && !(out.contains(section) && out[section].is_array())) continue;
    if (!out.contains(section)) out[section] = json::array();
    if (!out[section].is_array()) {
      if (patched)
        diag.error_as_written(case_ptr + "/" + section, "a patch by name needs the scene's " + std::string(section) +
                      " to be an array", short_dump(out[section]), "[ {...}, ... ]");
      continue;  // the wrong kind itself is reported when the scene is compiled
    }
    const bool replaced = patch.contains(section) && patch[section].is_array();
    const std::string written = (replaced ? case_ptr : std::string()) + "/" + section;
    auto items = expand_patterns(out[section], written, params, diag);
    if (patched) patch_by_name(items, by_name[section], case_ptr + "/" + section, section, params, diag);
    json resolved = json::array();
    for (std::size_t i = 0; i < items.size(); ++i) {
      std::string ptr = "/";
      ptr.append(section).append("/").append(std::to_string(i));  // (not a + chain: GCC 12 warns falsely on it)
      if (items[i].written.front() != ptr || !items[i].note.empty())
        origins.push_back({ptr, items[i].written, items[i].shown, items[i].note, item_name(items[i].item),
                           items[i].template_name});
      resolved.push_back(std::move(items[i].item));
    }
    out[section] = std::move(resolved);
  }
  out.erase("cases");  // the resolved scene keeps the cases as written, not merged into each other
  if (scene.contains("cases")) out["cases"] = scene["cases"];
  diag.set_origins(std::move(origins));
  return diag.size() == errors_before;
}

}  // namespace offdyn
