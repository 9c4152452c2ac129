#include "engine/checkpoint.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>

namespace offdyn {

nlohmann::json to_json(const RunPoint& p) {
  nlohmann::json starts = nlohmann::json::array();
  for (const auto& s : p.stage_starts) starts.push_back({{"t", s.t}, {"y", s.y}});
  return {{"stage", p.stage}, {"begun", p.begun},   {"t", p.t},       {"y", p.y},
          {"history", p.history}, {"stage_starts", starts}, {"solver", p.solver}};
}

bool from_json(const nlohmann::json& j, RunPoint& p, std::string& err) {
  try {
    p.stage = j.at("stage").get<int>();
    p.begun = j.at("begun").get<bool>();
    p.t = j.at("t").get<double>();
    p.y = j.at("y").get<std::vector<double>>();
    p.history = j.at("history").get<std::vector<double>>();
    p.solver = j.at("solver").get<std::vector<double>>();
    p.stage_starts.clear();
    for (const auto& s : j.at("stage_starts")) p.stage_starts.push_back({s.at("t").get<double>(), s.at("y").get<std::vector<double>>()});
  } catch (const nlohmann::json::exception& e) {
    err = std::string("the checkpoint's run state is incomplete: ") + e.what();
    return false;
  }
  return true;
}

bool write_checkpoint(const std::filesystem::path& dir, const nlohmann::json& doc, std::string& err) {
  const std::filesystem::path file = dir / kCheckpointFile, tmp = dir / (std::string(kCheckpointFile) + ".tmp");
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(doc);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.flush();
    if (!out) {
      err = "cannot write " + tmp.string();
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);  // atomic on one file system (POSIX rename)
  if (ec) {
    err = "cannot rename " + tmp.string() + " to " + file.string() + ": " + ec.message();
    return false;
  }
  return true;
}

bool read_checkpoint(const std::filesystem::path& dir, nlohmann::json& doc, std::string& err) {
  const std::filesystem::path file = dir / kCheckpointFile;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    err = "no checkpoint in '" + dir.string() + "' (" + file.filename().string() +
          "; a run writes one with output.checkpoint_every)";
    return false;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  doc = nlohmann::json::from_cbor(bytes, true, false);  // strict, no exceptions: discarded on error
  if (doc.is_discarded() || !doc.is_object()) {
    err = file.string() + " is not a checkpoint (not CBOR, or cut short)";
    return false;
  }
  if (doc.value("version", 0) != kCheckpointVersion) {
    err = file.string() + " is a checkpoint of another format version (found " +
          std::to_string(doc.value("version", 0)) + ", expected " + std::to_string(kCheckpointVersion) + ")";
    return false;
  }
  return true;
}

std::string fingerprint(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace offdyn
