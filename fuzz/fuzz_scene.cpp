// libFuzzer target: scene text in (the loader, the case patcher, the pattern
// expander and every element's validation). Never a crash, a hang or a
// sanitizer report; a rejected scene always has a diagnostic to show.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "engine/model.hpp"
#include "engine/scene.hpp"
#include "fuzz/registry.hpp"

using namespace offdyn;

namespace {
using fuzz::registry;

// The base scene and up to 8 cases, each compiled as `offdyn validate` does.
void check(const SceneFile& scene) {
  std::vector<std::string> cases = {""};
  if (scene.doc.contains("cases") && scene.doc["cases"].is_object())
    for (const auto& [k, v] : scene.doc["cases"].items())
      if (cases.size() < 9) cases.push_back(k);
  for (const auto& c : cases) {
    Diagnostics diag;
    diag.set_case(c);
    json doc;
    std::unique_ptr<Model> model;
    if (apply_case(scene.doc, c, doc, diag)) model = compile_scene(doc, registry(), diag, "/nonexistent-fuzz-dir");
    if (!model && diag.ok()) std::abort();  // rejected without saying why
    (void)diag.format("fuzz.json", scene.map);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;  // scenes of this size say nothing more to the parser
  SceneFile scene;
  Diagnostics diag;
  if (!load_scene_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json", scene, diag)) {
    if (diag.ok()) std::abort();  // a text refused without a diagnostic
    (void)diag.format("fuzz.json", scene.map);
    return 0;
  }
  check(scene);
  return 0;
}
