// libFuzzer target: the file readers, RAO tables (.json or .csv) and the
// CSV time tables of `table` motions. The input is written to a file of
// the kind its first byte picks and read as a scene would read it.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/model.hpp"
#include "engine/scene.hpp"
#include "fuzz/registry.hpp"
#include "modules/rao_table.hpp"

using namespace offdyn;

namespace {
using fuzz::registry;
std::string temp_path(const char* ext) {
  return "/tmp/offdyn_fuzz_" + std::to_string(getpid()) + ext;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1 || size > 1 << 16) return 0;
  const int kind = data[0] % 3;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  Diagnostics diag;
  if (kind < 2) {  // an RAO table
    const std::string path = temp_path(kind == 0 ? ".json" : ".csv");
    std::ofstream(path, std::ios::binary) << body;
    auto t = RaoTable::read(path, nlohmann::json::object(), "/motions/m/rao", diag);
    if (!t && diag.ok()) std::abort();  // refused without a diagnostic
    if (t) {
      for (int dof = 0; dof < 6; ++dof)
        if (t->has(dof)) (void)t->sample(dof, 0.7, 0.3);
    }
    return 0;
  }
  // A table motion's CSV file, through a scene that uses it.
  const std::string path = temp_path(".csv");
  std::ofstream(path, std::ios::binary) << body;
  const nlohmann::json scene = {
      {"bodies", {{{"name", "ground"}, {"type", "ground"}}, {{"name", "m"}, {"type", "point_mass"}, {"mass", 1}}}},
      {"motions", {{"f", {{"type", "table"}, {"file", path}}}}},
      {"forces", {{{"name", "e"}, {"type", "external"}, {"body", "m"}, {"force", {"f", 0, 0}}}}},
      {"analysis", {{{"type", "dynamic"}, {"t_end", 1}}}}};
  auto model = compile_scene(scene, registry(), diag, "/");
  if (!model && diag.ok()) std::abort();
  if (model)
    if (const Motion* f = model->motion_by_name.at("f")) (void)f->scalar(0.5);
  return 0;
}
