#include "engine/scene.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/checkpoint.hpp"
#include "engine/events.hpp"
#include "engine/integrator.hpp"
#include "engine/model_builder.hpp"
#include "engine/planar.hpp"

namespace offdyn {
namespace {

const std::vector<ParamSpec>& analysis_fields() {
  static const std::vector<ParamSpec> f = {
      param("type", PType::Choice, "kind of stage").one_of({"dynamic", "static"}).req(),
      param("t_end", PType::Number, "end time of a dynamic stage").u("s").ge(0).def(10.0),
      param("solver", PType::Object, "time integrator: {\"type\": NAME, settings...}; default dopri5"),
      param("tolerance", PType::Number, "static: largest residual force as a fraction of the total weight").gt(0).def(1e-6),
      param("load_steps", PType::Integer, "static: gravity ramped over this many steps").ge(1).def(1),
      param("time", PType::Number, "static: motions evaluated at t + time*i/load_steps (staged displacements)").u("s").ge(0).def(0.0),
      param("max_iterations", PType::Integer, "static: Newton iterations per load step").ge(1).def(50),
      param("relaxation", PType::Bool, "static: dynamic relaxation when Newton stalls").def(true),
      param("gravity_ramp", PType::Bool, "static: ramp gravity over the load steps (false: full gravity "
            "throughout, for a stage that only moves or engages something)").def(true),
      param("jacobian", PType::Choice, "static: Newton matrix from analytic element Jacobians where elements "
            "provide them (finite differences of the rest), or all by finite differences").one_of({"analytic", "fd"})
          .def("analytic"),
      param("release", PType::StringList, "joints, drivers and locks (JOINT.lock) switched off from this stage on (their "
            "reactions are zero)"),
      param("engage", PType::StringList, "joints and drivers switched back on at this stage; a static "
            "stage closes them over its load steps (the seed's J-lay procedure), a dynamic stage needs "
            "them closed; a lock (JOINT.lock) holds its joint where it is when engaged")};
  return f;
}

}  // namespace

const std::vector<ParamSpec>& surrogate_training_fields() {
  static const std::vector<ParamSpec> f = {
      param("inputs", PType::ObjectList, "the network's inputs, in order: each a scene parameter and its range")
          .with({param("name", PType::String, "the input's name in net.json").req(),
                 param("parameter", PType::String, "the scene parameter (top-level `parameters`) set per sample").req(),
                 param("min", PType::Number, "lower end of the sampled range").req(),
                 param("max", PType::Number, "upper end of the sampled range (> min)").req()})
          .req(),
      param("outputs", PType::ObjectList, "the network's outputs, in order: each a column of the static result")
          .with({param("name", PType::String, "the output's name in net.json").req(),
                 param("channel", PType::String, "a column of static.json (as timeseries.csv names it: "
                       "\"lock.moment.y\")").req()})
          .req(),
      param("samples", PType::Integer, "static runs, at Latin-hypercube points of the input box").ge(4).def(300),
      param("hidden", PType::Numbers, "widths of the hidden tanh layers").def({16, 16}),
      param("seed", PType::Integer, "seed of the sampling and of the training").ge(0).def(1),
      param("validation", PType::Number, "fraction of the samples held out to measure the error").gt(0).le(0.5)
          .def(0.2)};
  return f;
}

namespace {

const std::vector<ParamSpec>& top_level_specs() {
  static const std::vector<ParamSpec> s = {
      param("format", PType::String, "format version: \"offdyn/1\"").def("offdyn/1"),
      param("name", PType::String, "short identifier of the scene"),
      param("description", PType::String, "free text"),
      param("parameters", PType::Any, "named numbers and \"=expressions\" usable anywhere a number goes"),
      param("plugins", PType::StringList, "shared libraries with element types (loaded only with --allow-plugins)"),
      param("planar", PType::Vec3, "a planar model: the plane's normal (through the origin); every dynamic body "
            "is held in the plane, its out-of-plane freedoms removed by exact constraints (default: none, 3-D)"),
      param("gravity", PType::Vec3, "gravitational acceleration, world axes").u("m/s^2").def({0, 0, -9.81}),
      param("environment", PType::Object, "water, current, waves, seabed and wind (see the environment reference)"),
      param("probes", PType::Any, "array of sea probes {\"name\", \"at\"}: elevation, velocity, acceleration, pressure"),
      param("motions", PType::Object, "named prescribed time functions"),
      param("bodies", PType::Any, "array of bodies"),
      param("assemblies", PType::Any, "array of assemblies (lines)"),
      param("joints", PType::Any, "array of joints and drivers"),
      param("forces", PType::Any, "array of force elements"),
      param("analysis", PType::ObjectList, "stages run in order").with(analysis_fields()),
      param("output", PType::Object, "what is written").with({
          param("dt", PType::Number, "output interval").u("s").gt(0).def(0.01),
          param("channels", PType::StringList, "channel or column names; default: every channel"),
          param("range_times", PType::Numbers, "times at which ranges.csv holds the lines' values along arc length "
                "(besides the end of each stage and the envelopes)").u("s"),
          param("divergence_limit", PType::Number,
                "a state component beyond this magnitude stops the run as diverged").gt(0).def(1e8),
          param("vtk", PType::Object, "write a ParaView series (animation.pvd, vtk/): bodies, lines, ropes, the sea")
              .with({param("dt", PType::Number, "interval between frames; default output.dt").u("s").gt(0),
                     param("sea", PType::Bool, "the sea surface as a grid coloured by elevation, when there are waves")
                         .def(true),
                     param("sea_x", PType::Numbers, "[min, max] of the sea grid; default around the model at the start")
                         .u("m").len({2}),
                     param("sea_y", PType::Numbers, "[min, max] of the sea grid along y").u("m").len({2}),
                     param("sea_points", PType::Numbers, "grid points [along x, along y]").len({2}).def({41, 41})}),
          param("checkpoint_every", PType::Number, "write a checkpoint (checkpoint.cbor in the run folder) every so "
                "many simulated seconds, and where a stop ends the run, for `offdyn run --resume`; solvers rk4, "
                "dopri5, generalized_alpha; timeseries.csv output only").u("s").gt(0),
          param("sums", PType::Object, "channel name -> the element channels it adds up, component by component "
                "('*' matches any characters): {\"leg1.force\": [\"leg1_support.force\", \"leg1_lift.force\"]}"),
          param("events", PType::ObjectList, "threshold detectors on output columns, reported in summary.json "
                "(see docs/scene-format.md, Output)").with(event_fields())}),
      param("cases", PType::Object, "case name -> JSON merge patch (RFC 7386) of this scene"),
      param("surrogate_training", PType::Object, "how `offdyn surrogate train` samples the scene's statics to "
            "train a network (docs/surrogate.md)").with(surrogate_training_fields()),
      param("constraints", PType::Object, "how the explicit solvers keep joints closed").with({
          param("baumgarte_alpha", PType::Number, "Baumgarte velocity term").u("1/s").ge(0).def(0.0),
          param("baumgarte_beta", PType::Number, "Baumgarte position term").u("1/s").ge(0).def(0.0),
          param("projection", PType::Bool, "project positions and velocities onto the constraints after each step").def(true),
          param("tolerance", PType::Number, "largest |Phi| left by the projection").u("m, rad").gt(0).def(1e-11),
          param("max_iterations", PType::Integer, "Newton iterations of the position projection").ge(1).def(10)}),
  };
  return s;
}

std::string name_of(const json& item) {
  return item.is_object() && item.contains("name") && item["name"].is_string()
             ? item["name"].get<std::string>()
             : std::string();
}

// Dispatches one scene item to its type's factory through the registry.
void dispatch_item(const Registry& reg, Category cat, const json& item, const std::string& ptr,
                   const std::string& display, ModelBuilder& b) {
  Diagnostics& diag = b.diag();
  if (!item.is_object()) {
    diag.error(ptr, std::string("a ") + category_name(cat) + " must be an object",
               short_dump(item), "{\"type\": ..., ...}");
    return;
  }
  if (!item.contains("type") || !item["type"].is_string()) {
    diag.error(ptr, std::string("a ") + category_name(cat) + " needs a \"type\"",
               item.contains("type") ? short_dump(item["type"]) : "", "a type name (see offdyn list)");
    return;
  }
  const std::string type = item["type"].get<std::string>();
  const TypeInfo* t = reg.find(cat, type);
  if (!t) {
    const auto names = reg.names(cat);
    const std::string g = did_you_mean(type, names);
    std::string expected;
    if (!g.empty()) expected = "did you mean '" + g + "'?";
    else if (names.empty()) expected = std::string("none: this version has no ") + category_name(cat) + " types";
    else {
      expected = "one of:";
      for (const auto& n : names) expected += " " + n;
    }
    diag.error(ptr + "/type", std::string("unknown ") + category_name(cat) + " type '" + type + "'",
               "\"" + type + "\"", expected);
    return;
  }
  const auto specs = scene_params(*t);
  ParamReader r(item, ptr, specs, b.parameters(), diag, type + " '" + display + "'");
  t->build(r, b);
}

// An item whose entry has errors is marked failed, so that what refers to it
// (its channels, a joint on it) reports nothing more: one error per cause.
void build_item(const Registry& reg, Category cat, const json& item, const std::string& ptr,
                const std::string& display, ModelBuilder& b) {
  const std::size_t before = b.diag().size();
  dispatch_item(reg, cat, item, ptr, display, b);
  if (b.diag().size() > before && !display.empty()) b.mark_failed(display);
}

void build_section(const Registry& reg, Category cat, const json& scene, ModelBuilder& b) {
  const std::string key = category_section(cat);
  if (!scene.contains(key)) return;
  const json& arr = scene[key];
  if (!arr.is_array()) {
    b.diag().error("/" + key, key + " must be an array", short_dump(arr), "[ {...}, ... ]");
    return;
  }
  // Items that refer to others of their section (drivers to joints) come in a later pass.
  auto pass_of = [&](const json& item) {
    const TypeInfo* t = item.is_object() && item.contains("type") && item["type"].is_string()
                            ? reg.find(cat, item["type"].get<std::string>()) : nullptr;
    return t ? t->pass : 0;
  };
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < arr.size(); ++i)
      if (pass_of(arr[i]) == pass)
        build_item(reg, cat, arr[i], "/" + key + "/" + std::to_string(i), name_of(arr[i]), b);
}

void add_body_channels(Model& m) {
  auto add = [&m](const std::string& name, int i) {
    using S = Channel::Source;
    m.channels.push_back({name + ".position", 3, "m", S::BodyPosition, i, "", "", "centre of mass, world axes"});
    m.channels.push_back({name + ".velocity", 3, "m/s", S::BodyVelocity, i, "", "", "of the centre of mass, world axes"});
    m.channels.push_back({name + ".acceleration", 3, "m/s^2", S::BodyAcceleration, i, "", "",
                          "of the centre of mass, world axes"});
    if (m.bodies[i].kind == BodyKind::PointMass) return;  // no attitude: no angles, no angular velocity
    m.channels.push_back({name + ".angular_velocity", 3, "rad/s", S::BodyAngularVelocity, i, "", "", "body axes"});
    m.channels.push_back({name + ".euler_zyx", 3, "rad", S::BodyEuler, i, "", "", "yaw, pitch, roll (ZYX)"});
  };
  auto add_named = [&](const std::string& name, int i) {
    const std::size_t first = m.channels.size();
    add(name, i);
    for (std::size_t k = first; k < m.channels.size(); ++k)
      m.channels[k].object = name, m.channels[k].object_type = m.bodies[i].type;
  };
  for (std::size_t i = 1; i < m.bodies.size(); ++i)
    if (m.bodies[i].kind != BodyKind::Ground) add_named(m.bodies[i].name, int(i));
  // Aliases (a line's NAME.first and NAME.last) output under their own names too.
  for (const auto& [name, i] : m.body_index)
    if (i > 0 && name != m.bodies[i].name && m.bodies[i].kind != BodyKind::Ground) add_named(name, i);
}

void layout(Model& m, Diagnostics& diag) {
  m.state_size = 0;
  for (auto& b : m.bodies) {
    b.state_offset = b.dynamic() ? m.state_size : -1;
    m.state_size += b.state_size();
  }
  add_body_channels(m);
  m.output_size = 0;
  m.history_size = 0;
  for (const auto& f : m.forces) {
    f->history_offset = m.history_size;
    m.history_size += f->history_size();
    m.force_output_offset.push_back(m.output_size);
    for (const auto& c : f->channels()) {
      m.channels.push_back({f->name + "." + c.quantity, c.size, c.unit, Channel::Source::Element,
                            m.output_size, f->name, f->type, c.doc, c.indexed || c.along});
      m.output_size += c.size;
    }
  }
  for (const auto& c : m.constraints) {
    m.constraint_output_offset.push_back(m.output_size);
    for (const auto& ch : c->channels()) {
      m.channels.push_back({c->name + "." + ch.quantity, ch.size, ch.unit, Channel::Source::Element, m.output_size,
                            c->name, c->type, ch.doc, ch.indexed || ch.along});
      m.output_size += ch.size;
    }
  }
  std::map<std::string, int> seen;
  for (const auto& c : m.channels)
    if (seen[c.name]++ == 1)
      diag.error("", "two elements give a channel named '" + c.name + "'", c.name,
                 "different names for the body and the force element");
}

}  // namespace

bool load_scene_file(const std::filesystem::path& path, SceneFile& scene, Diagnostics& diag) {
  scene.path = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    diag.error("", "cannot open scene file '" + path.string() + "'");
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return load_scene_text(ss.str(), path, scene, diag);
}

bool load_scene_text(std::string text, const std::filesystem::path& path, SceneFile& scene, Diagnostics& diag) {
  scene.path = path;
  scene.text = std::move(text);
  try {
    scene.doc = json::parse(scene.text, nullptr, true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
    if (auto p = msg.find(" at line "); p != std::string::npos) msg.erase(p, msg.find(':', p) - p);
    SourcePos pos{1, 1};  // e.byte is the 1-based offset of the offending character
    for (std::size_t i = 0; i + 1 < e.byte && i < scene.text.size(); ++i)
      scene.text[i] == '\n' ? (++pos.line, pos.column = 1) : ++pos.column;
    diag.error_at(pos, "not valid JSON: " + msg);
    return false;
  } catch (const json::out_of_range& e) {  // a number beyond a double ("1e400"): at the number itself
    std::string msg = e.what(), token;
    if (auto a = msg.find('\''), b = msg.rfind('\''); a != std::string::npos && b > a) token = msg.substr(a + 1, b - a - 1);
    SourcePos pos{1, 1};
    const std::size_t at = token.empty() ? std::string::npos : scene.text.find(token);
    for (std::size_t i = 0; at != std::string::npos && i < at; ++i)
      scene.text[i] == '\n' ? (++pos.line, pos.column = 1) : ++pos.column;
    diag.error_at(at == std::string::npos ? SourcePos{} : pos,
                  "not a usable number: " + (token.empty() ? msg : "'" + token + "' is beyond the range of a double"));
    return false;
  }
  if (!scene.doc.is_object()) {
    diag.error("", "a scene must be a JSON object", short_dump(scene.doc), "{ \"format\": \"offdyn/1\", ... }");
    return false;
  }
  scene.map = SourceMap::build(scene.text);
  for (const auto& [p, pos] : scene.map.duplicate_keys())
    diag.error_at(pos, "key '" + p.substr(p.rfind('/') + 1) + "' is written twice in one object (each key once)", p);
  return diag.ok();
}

void apply_overrides(json& scene, const Overrides& o, const Registry& reg, Diagnostics& diag) {
  if (!o.solver && !o.dt && !o.t_end && o.settings.empty()) return;
  if (!scene.contains("analysis")) scene["analysis"] = json::array({{{"type", "dynamic"}}});
  if (!scene["analysis"].is_array()) return;  // reported when the scene is compiled
  for (auto& stage : scene["analysis"]) {
    if (!stage.is_object() || !stage.contains("type") || stage["type"] != "dynamic") continue;
    if (o.t_end) stage["t_end"] = *o.t_end;
    json solver = stage.contains("solver") && stage["solver"].is_object() ? stage["solver"] : json::object();
    if (o.solver) {
      const TypeInfo* t = reg.find(Category::Solver, *o.solver);
      if (!t) {
        const std::string g = did_you_mean(*o.solver, reg.names(Category::Solver));
        diag.error("", "--solver: unknown solver '" + *o.solver + "'", *o.solver,
                   g.empty() ? "a solver listed by offdyn list" : "did you mean '" + g + "'?");
        return;
      }
      json kept = {{"type", *o.solver}};  // keep only the settings the new solver knows
      for (const auto& p : t->params)
        if (solver.contains(p.name)) kept[p.name] = solver[p.name];
      solver = kept;
    }
    if (o.dt) {
      const std::string type = solver.contains("type") && solver["type"].is_string()
                                   ? solver["type"].get<std::string>() : "dopri5";
      const TypeInfo* t = reg.find(Category::Solver, type);
      bool takes_dt = false;
      if (t)
        for (const auto& p : t->params) takes_dt |= p.name == "dt";
      if (!takes_dt) {
        diag.error("", "--dt: solver '" + type + "' has no fixed step", std::to_string(*o.dt),
                   "a fixed-step solver (rk4)");
        return;
      }
      solver["dt"] = *o.dt;
    }
    for (const auto& [key, value] : o.settings) solver[key] = value;
    if (!solver.empty()) stage["solver"] = solver;
  }
}

std::vector<std::filesystem::path> scene_plugins(const json& scene, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  if (scene.contains("plugins") && scene["plugins"].is_array())
    for (const auto& p : scene["plugins"])
      if (p.is_string()) {
        std::filesystem::path f(p.get<std::string>());
        out.push_back(f.is_absolute() ? f : dir / f);
      }
  return out;
}

namespace {

// The joints or drivers a stage's `release` or `engage` names, by index.
std::vector<int> constraint_indices(const Model& model, const ModelBuilder& b, const json& stage, const char* key,
                                    const std::string& ptr, Diagnostics& diag) {
  std::vector<int> out;
  if (!stage.contains(key) || !stage[key].is_array()) return out;  // a wrong kind is reported by the reader
  std::vector<std::string> names;
  for (const auto& c : model.constraints) names.push_back(c->name);
  const json& list = stage[key];
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_string()) continue;
    const std::string name = list[i].get<std::string>();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it != names.end()) {
      out.push_back(int(it - names.begin()));
      continue;
    }
    if (b.failed(name)) continue;  // its own entry's error was reported
    const std::string g = did_you_mean(name, names);
    diag.error(ptr + "/" + key + "/" + std::to_string(i), "no joint or driver named '" + name + "'",
               "\"" + name + "\"", g.empty() ? "the name of a joint, a driver, a lock (JOINT.lock) or a line end (NAME.end_first)"
                                              : "did you mean '" + g + "'?");
  }
  return out;
}

}  // namespace

std::unique_ptr<Model> compile_scene(const json& scene, const Registry& reg, Diagnostics& diag,
                                     const std::filesystem::path& base_dir) {
  if (has_patterns(scene)) {  // a scene handed over unresolved: resolve its patterns first
    json resolved;
    if (!apply_case(scene, "", resolved, diag)) return nullptr;
    return compile_scene(resolved, reg, diag, base_dir);
  }
  auto model = std::make_unique<Model>();
  model->fingerprint = fingerprint(scene.dump());  // a checkpoint resumes only the scene it was written for
  Parameters params;
  params.load(scene.contains("parameters") ? scene["parameters"] : json(), "/parameters", diag);
  ParamReader top(scene, "", top_level_specs(), params, diag, "the scene");
  if (top.has("format") && top.str("format") != "offdyn/1")
    diag.error("/format", "unsupported format", short_dump(scene["format"]), "\"offdyn/1\"");
  model->name = top.str("name");
  model->gravity = top.vec3("gravity");

  ModelBuilder b(*model, diag, params, base_dir);
  BodyDef ground;
  ground.name = "ground";
  ground.type = "ground";
  b.add_body(ground);

  // The environment first: motions (RAOs) and forces (Morison, seabed, wind) read it.
  if (top.has("environment") && top.raw("environment").is_object()) {
    if (const EnvironmentInfo* env = reg.environment()) {
      ParamReader er(top.raw("environment"), "/environment", env->params, params, diag, "the environment");
      if (er.valid())
        if (auto e = env->build(er, b)) model->environment = std::move(e);
    } else {
      diag.error("/environment", "this build has no sea module", "", "a scene without 'environment'");
    }
  }
  if (scene.contains("motions") && scene["motions"].is_object())
    for (const auto& [name, m] : scene["motions"].items())
      build_item(reg, Category::Motion, m, "/motions/" + pointer_token(name), name, b);
  // Motions are registered by the factories under the key they were given.
  build_section(reg, Category::Body, scene, b);
  build_section(reg, Category::Assembly, scene, b);
  build_section(reg, Category::Joint, scene, b);
  build_section(reg, Category::Force, scene, b);
  // Probes are force elements of type "probe" that apply no load.
  if (top.has("probes")) {
    const json& probes = top.raw("probes");
    if (!probes.is_array()) {
      diag.error("/probes", "probes must be an array", short_dump(probes), "[ {\"name\": ..., \"at\": [x, y, z]}, ... ]");
    } else {
      for (std::size_t i = 0; i < probes.size(); ++i) {
        json item = probes[i];
        if (item.is_object() && !item.contains("type")) item["type"] = "probe";
        build_item(reg, Category::Force, item, "/probes/" + std::to_string(i), name_of(item), b);
      }
    }
  }

  // After every body (those of assemblies too): the plane holds them all.
  if (top.has("planar")) add_planar_constraints(*model, top.vec3("planar"), "/planar", diag);

  // Analysis stages; without any, one dynamic stage with the defaults.
  const bool listed = top.has("analysis") && top.raw("analysis").is_array();
  const json stages = listed ? top.raw("analysis") : json::array({{{"type", "dynamic"}}});
  const auto readers = listed ? top.items("analysis") : std::vector<ParamReader>{};
  auto string_or = [](const json& obj, const char* key, const char* fallback) {
    return obj.contains(key) && obj[key].is_string() ? obj[key].get<std::string>() : std::string(fallback);
  };
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string ptr = "/analysis/" + std::to_string(i);
    const json& st = stages[i];
    if (!st.is_object()) continue;
    Stage stage;
    stage.pointer = ptr;
    stage.release = constraint_indices(*model, b, st, "release", ptr, diag);
    stage.engage = constraint_indices(*model, b, st, "engage", ptr, diag);
    const std::string kind = string_or(st, "type", "dynamic");
    if (kind == "static") {
      const TypeInfo* t = reg.find(Category::Solver, "static");
      if (!t || !t->make_static) {
        diag.error(ptr + "/type", "this build has no static solver", "\"static\"", "\"dynamic\"");
        continue;
      }
      json settings = {{"type", "static"}};
      for (const auto& p : t->params)
        if (st.contains(p.name)) settings[p.name] = st[p.name];
      Diagnostics quiet;  // the stage's keys were checked above
      const auto specs = scene_params(*t);
      stage.kind = Stage::Kind::Static;
      stage.solver_type = "static";
      stage.static_solver = t->make_static(ParamReader(settings, ptr, specs, params, quiet, "static stage"));
      model->stages.push_back(std::move(stage));
      continue;
    }
    double t_end = 10.0;
    if (i < readers.size()) t_end = readers[i].number("t_end");
    stage.t_end = t_end;
    const json solver = st.contains("solver") ? st["solver"] : json{{"type", "dopri5"}};
    const std::string sptr = st.contains("solver") ? ptr + "/solver" : ptr;
    if (!solver.is_object()) continue;  // reported by the reader
    if (solver.contains("type") && !solver["type"].is_string()) {
      diag.error(sptr + "/type", "a solver type is a name", short_dump(solver["type"]), "a solver listed by offdyn list");
      continue;
    }
    const std::string type = string_or(solver, "type", "dopri5");
    const TypeInfo* t = reg.find(Category::Solver, type);
    if (!t) {
      const std::string g = did_you_mean(type, reg.names(Category::Solver));
      diag.error(sptr + "/type", "unknown solver '" + type + "'", "\"" + type + "\"",
                 g.empty() ? "a solver listed by offdyn list" : "did you mean '" + g + "'?");
      continue;
    }
    json with_type = solver;
    with_type["type"] = type;
    const auto specs = scene_params(*t);
    ParamReader sr(with_type, sptr, specs, params, diag, "solver " + type);
    stage.solver_type = type;
    stage.solver = t->make_solver(sr);
    model->stages.push_back(std::move(stage));
  }

  const ParamReader cs = top.sub("constraints");
  ConstraintSettings& set = model->constraint_settings;
  if (cs.has("baumgarte_alpha")) set.baumgarte_alpha = cs.number("baumgarte_alpha");
  if (cs.has("baumgarte_beta")) set.baumgarte_beta = cs.number("baumgarte_beta");
  if (cs.has("projection")) set.projection = cs.flag("projection");
  if (cs.has("tolerance")) set.tolerance = cs.number("tolerance");
  if (cs.has("max_iterations")) set.max_iterations = cs.integer("max_iterations");
  const ParamReader out = top.sub("output");
  model->output_dt = out.has("dt") ? out.number("dt") : 0.01;
  model->divergence_limit = out.has("divergence_limit") ? out.number("divergence_limit") : 1e8;
  if (out.has("range_times")) model->range_times = out.numbers("range_times");
  if (out.has("checkpoint_every")) {
    model->checkpoint_every = out.number("checkpoint_every");
    for (const auto& st : model->stages)  // a checkpoint that could not be resumed would be a lost result
      if (st.solver && !st.solver->checkpoints())
        out.error("checkpoint_every", "the solver of stage " + st.pointer + " (" + st.solver_type +
                  ") cannot write checkpoints", st.solver_type, "rk4, dopri5 or generalized_alpha in every dynamic stage");
    if (out.has("vtk"))
      out.error("checkpoint_every", "a resumed run cannot continue a ParaView series yet", "output.vtk with checkpoint_every",
                "one of them");
  }
  if (out.has("vtk")) {
    const ParamReader v = out.sub("vtk");
    VtkSettings& vs = model->vtk;
    vs.enabled = true;
    if (v.has("dt")) vs.dt = v.number("dt");
    if (v.has("sea")) vs.sea = v.flag("sea");
    if (v.has("sea_x") != v.has("sea_y"))
      v.error(v.has("sea_x") ? "sea_x" : "sea_y", "give sea_x and sea_y together", "", "both or neither");
    if (v.has("sea_x") && v.has("sea_y")) {
      const auto x = v.numbers("sea_x"), y = v.numbers("sea_y");
      if (x.size() == 2 && y.size() == 2) {
        vs.sea_extent = true, vs.x[0] = x[0], vs.x[1] = x[1], vs.y[0] = y[0], vs.y[1] = y[1];
        if (!(x[1] > x[0])) v.error("sea_x", "max must exceed min", short_dump(v.raw("sea_x")), "[min, max]");
        if (!(y[1] > y[0])) v.error("sea_y", "max must exceed min", short_dump(v.raw("sea_y")), "[min, max]");
      }
    }
    if (v.has("sea_points")) {
      const auto n = v.numbers("sea_points");
      for (int i = 0; i < 2 && n.size() == 2; ++i) {
        vs.points[i] = int(n[i]);
        if (!(n[i] >= 2 && n[i] <= 2001 && n[i] == std::floor(n[i])))
          v.error("sea_points", "grid points must be whole numbers from 2 to 2001", short_dump(v.raw("sea_points")),
                  "[nx, ny], each 2 to 2001");
      }
    }
  }
  layout(*model, diag);
  if (out.has("sums"))
    for (const auto& bad : add_sum_channels(*model, out.raw("sums"), out.ptr("sums"), diag,
                                            [&b](const std::string& n) { return b.failed(n); }))
      b.mark_failed(bad);
  if (out.has("channels") && out.raw("channels").is_array()) {
    std::vector<std::string> known;
    for (const auto& c : model->channels)
      for (const auto& col : column_names(c)) known.push_back(col);
    for (const auto& c : model->channels) known.push_back(c.name);
    const json& chans = out.raw("channels");
    for (std::size_t i = 0; i < chans.size(); ++i) {
      if (!chans[i].is_string()) continue;
      const std::string name = chans[i].get<std::string>();
      // A channel of an item that failed to build is a consequence, not a cause (a typo
      // in a channel of an item that was built is still one).
      const bool lost = b.failed(name) && std::none_of(model->channels.begin(), model->channels.end(),
          [&](const Channel& c) { return name.compare(0, c.object.size() + 1, c.object + ".") == 0; });
      if (std::find(known.begin(), known.end(), name) == known.end() && !lost) {
        const std::string g = did_you_mean(name, known);
        diag.error("/output/channels/" + std::to_string(i), "no channel named '" + name + "'",
                   "\"" + name + "\"", g.empty() ? "a channel listed by offdyn validate --channels"
                                                 : "did you mean '" + g + "'?");
      }
      model->output_channels.push_back(name);
    }
  }
  read_events(*model, out, [&b](const std::string& n) { return b.failed(n); });
  if (!diag.ok()) return nullptr;
  return model;
}

json scene_schema(const Registry& reg) {
  json defs = registry_schema(reg);
  json props = json::object();
  for (const auto& p : top_level_specs()) props[p.name] = {{"description", p.doc}};
  props["bodies"] = {{"type", "array"}, {"items", {{"$ref", "#/$defs/body"}}}};
  props["forces"] = {{"type", "array"}, {"items", {{"$ref", "#/$defs/force"}}}};
  props["joints"] = {{"type", "array"}, {"items", {{"$ref", "#/$defs/joint"}}}};
  props["assemblies"] = {{"type", "array"}, {"items", {{"$ref", "#/$defs/assembly"}}}};
  props["motions"] = {{"type", "object"}, {"additionalProperties", {{"$ref", "#/$defs/motion"}}}};
  if (defs.contains("environment")) props["environment"] = {{"$ref", "#/$defs/environment"}};
  props["gravity"]["type"] = "array";
  props["cases"]["type"] = "object";
  props["parameters"]["type"] = "object";
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"title", "offdyn scene (offdyn/1)"},
          {"type", "object"},
          {"properties", props},
          {"additionalProperties", false},
          {"$defs", defs}};
}

}  // namespace offdyn
