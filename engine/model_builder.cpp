#include "engine/model_builder.hpp"

namespace offdyn {

namespace {
std::vector<std::string> keys_of(const auto& map) {
  std::vector<std::string> out;
  for (const auto& [k, v] : map) out.push_back(k);
  return out;
}
std::string suggestion(const std::string& word, const std::vector<std::string>& names) {
  const std::string g = did_you_mean(word, names);
  if (!g.empty()) return "did you mean '" + g + "'?";
  if (names.empty()) return "a defined name (there are none)";
  if (names.size() > 12) return "a defined name";
  std::string all = "one of:";
  for (const auto& n : names) all += " " + n;
  return all;
}
}  // namespace

bool ModelBuilder::failed(const std::string& name) const {
  for (const auto& f : failed_)  // the item itself or one of its parts: "pipe" fails "pipe.3" and "pipe.last"
    if (name.compare(0, f.size(), f) == 0 && (name.size() == f.size() || name[f.size()] == '.')) return true;
  return false;
}

int ModelBuilder::body(const std::string& name, const std::string& ptr) {
  auto it = model_.body_index.find(name);
  if (it != model_.body_index.end()) return it->second;
  if (failed(name)) return 0;
  diag_.error(ptr, "no body named '" + name + "'", "\"" + name + "\"",
              suggestion(name, keys_of(model_.body_index)));
  return 0;
}

std::optional<PointRef> ModelBuilder::point(const json& v, const std::string& ptr) {
  if (v.is_array() && v.size() == 3) {  // a point fixed in the world
    PointRef p;
    for (int i = 0; i < 3; ++i) {
      std::string err;
      if (!params_.to_number(v[i], p.local[i], err)) return std::nullopt;
    }
    return p;
  }
  if (v.is_object() && v.contains("body") && v["body"].is_string()) {
    PointRef p;
    p.body = body(v["body"].get<std::string>(), ptr + "/body");
    if (v.contains("point") && v["point"].is_array() && v["point"].size() == 3)
      for (int i = 0; i < 3; ++i) {
        std::string err;
        if (!params_.to_number(v["point"][i], p.local[i], err)) return std::nullopt;
      }
    return p;
  }
  if (!v.is_string()) return std::nullopt;  // syntax already reported by the reader
  const std::string s = v.get<std::string>();
  if (auto it = model_.body_index.find(s); it != model_.body_index.end())
    return PointRef{it->second, Vec3::Zero()};
  const auto dot = s.rfind('.');
  if (dot == std::string::npos) {
    body(s, ptr);
    return std::nullopt;
  }
  const std::string bname = s.substr(0, dot), marker = s.substr(dot + 1);
  auto it = model_.body_index.find(bname);
  if (it == model_.body_index.end()) {
    if (failed(bname)) return std::nullopt;
    diag_.error(ptr, "no body named '" + bname + "' (in point '" + s + "')", "\"" + s + "\"",
                suggestion(bname, keys_of(model_.body_index)));
    return std::nullopt;
  }
  const BodyDef& b = model_.bodies[it->second];
  auto m = b.markers.find(marker);
  if (m == b.markers.end()) {
    diag_.error(ptr, "body '" + bname + "' has no marker '" + marker + "'", "\"" + s + "\"",
                suggestion(marker, keys_of(b.markers)));
    return std::nullopt;
  }
  return PointRef{it->second, m->second};
}

const Motion* ModelBuilder::motion(const std::string& name, const std::string& ptr, bool pose) {
  auto it = model_.motion_by_name.find(name);
  if (it == model_.motion_by_name.end()) {
    if (failed(name)) return nullptr;
    diag_.error(ptr, "no motion named '" + name + "'", "\"" + name + "\"",
                suggestion(name, keys_of(model_.motion_by_name)));
    return nullptr;
  }
  if (it->second->is_pose() != pose) {
    diag_.error(ptr, "motion '" + name + "' is " + (pose ? "a scalar motion" : "a 6-DOF motion"),
                "\"" + name + "\"",
                pose ? "a 6-DOF motion (harmonic)" : "a scalar motion (expr, table)");
    return nullptr;
  }
  return it->second;
}

ScalarSource ModelBuilder::scalar(const json& v, const std::string& ptr) {
  ScalarSource s;
  if (v.is_string() && !v.get<std::string>().empty() && v.get<std::string>()[0] != '=') {
    s.motion = motion(v.get<std::string>(), ptr, false);
    return s;
  }
  std::string err;
  params_.to_number(v, s.constant, err);  // syntax already checked by the reader
  return s;
}

void ModelBuilder::add_body(BodyDef body) {
  // A scene may declare "ground" itself (type ground) to give it markers.
  if (body.name == "ground" && body.kind == BodyKind::Ground && !ground_declared_ &&
      !model_.bodies.empty()) {
    ground_declared_ = true;
    model_.bodies[0] = std::move(body);
    return;
  }
  if (model_.body_index.count(body.name)) {
    diag_.error(body.pointer + "/name", "duplicate body name '" + body.name + "'",
                "\"" + body.name + "\"", "a name not used by another body");
    return;
  }
  model_.body_index[body.name] = int(model_.bodies.size());
  model_.bodies.push_back(std::move(body));
}

Vec3 ModelBuilder::initial_position(const PointRef& p) const {
  const BodyDef& b = model_.bodies[p.body];
  Vec3 r = b.position;
  Mat3 R = b.orientation.toRotationMatrix();
  if (b.kind == BodyKind::Kinematic && b.motion) {
    const PoseSample s = b.motion->pose(0.0);
    r += s.offset;
    R = s.rotation * R;
  }
  return r + R * p.local;
}

Mat3 ModelBuilder::initial_rotation(int body) const {
  const BodyDef& b = model_.bodies[body];
  const Mat3 R = b.orientation.toRotationMatrix();
  return b.kind == BodyKind::Kinematic && b.motion ? Mat3(b.motion->pose(0.0).rotation * R) : R;
}

void ModelBuilder::add_motion(const ParamReader& r, std::unique_ptr<Motion> m) {
  std::string token = r.pointer().substr(r.pointer().rfind('/') + 1), name;
  for (std::size_t i = 0; i < token.size(); ++i)  // undo RFC 6901 escaping
    if (token[i] == '~' && i + 1 < token.size()) name += token[++i] == '1' ? '/' : '~';
    else name += token[i];
  add_motion(name, std::move(m));
}

void ModelBuilder::add_motion(const std::string& name, std::unique_ptr<Motion> m) {
  model_.motion_by_name[name] = m.get();
  model_.motions.push_back(std::move(m));
}

void ModelBuilder::add_force(std::unique_ptr<ForceElement> f) {
  // A set, not a scan of the forces so far: a line of 1e5 elements adds 1e5
  // SDEs, and the scan made compiling it quadratic (found by fuzzing).
  if (!force_names_.insert(f->name).second) {
    diag_.error(f->pointer + "/name", "duplicate force name '" + f->name + "'",
                "\"" + f->name + "\"", "a name not used by another force");
    return;
  }
  model_.forces.push_back(std::move(f));
}

void ModelBuilder::add_constraint(std::unique_ptr<Constraint> c) {
  if (model_.find_constraint(c->name)) {
    diag_.error(c->pointer + "/name", "duplicate joint name '" + c->name + "'", "\"" + c->name + "\"",
                "a name not used by another joint");
    return;
  }
  model_.constraints.push_back(std::move(c));
}

const Constraint* ModelBuilder::constraint(const std::string& name, const std::string& ptr) {
  if (const Constraint* c = model_.find_constraint(name)) return c;
  std::vector<std::string> names;
  for (const auto& c : model_.constraints) names.push_back(c->name);
  if (failed(name)) return nullptr;
  diag_.error(ptr, "no joint named '" + name + "'", "\"" + name + "\"", suggestion(name, names));
  return nullptr;
}

ForceElement* ModelBuilder::force(const std::string& name, const std::string& ptr, const std::string& what) {
  std::vector<std::string> names;
  for (const auto& f : model_.forces) {
    if (f->name == name) return f.get();
    names.push_back(f->name);
  }
  if (failed(name)) return nullptr;
  diag_.error(ptr, "no " + what + " named '" + name + "' listed before this entry in \"forces\"", "\"" + name + "\"",
              names.empty() ? "the name of a " + what + " listed before it" : suggestion(name, names));
  return nullptr;
}

std::filesystem::path ModelBuilder::resolve_file(const std::string& name) const {
  std::filesystem::path p(name);
  return p.is_absolute() ? p : base_dir_ / p;
}

}  // namespace offdyn
