#include "modules/rao_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace offdyn {

const char* const RaoTable::kDofs[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

namespace {

struct Choice {
  const char* key;
  std::vector<std::string> values;
  const char* doc;
};
const std::vector<Choice>& convention_keys() {
  static const std::vector<Choice> c = {
      {"phase", {"lead", "lag"}, "whether the response leads or lags the wave crest at the reference point"},
      {"phase_units", {"deg", "rad"}, "units of the phases"},
      {"rotation_units", {"deg", "rad"}, "rotational amplitudes per metre of wave amplitude"},
      {"frequency", {"rad/s", "hz", "period"}, "what the frequency column holds"},
      {"heading", {"going_to", "coming_from"}, "relative heading: where the waves go to or come from"},
      {"symmetry", {"none", "xz"}, "xz: port-starboard symmetric, headings 0..180 deg only"}};
  return c;
}

}  // namespace

std::optional<RaoConventions> read_conventions(const json& file, const json& scene, const std::string& ptr,
                                               Diagnostics& diag) {
  RaoConventions c;
  bool ok = true;
  std::vector<std::string> known{"reference_point"};
  for (const auto& k : convention_keys()) known.push_back(k.key);
  for (const json* src : {&file, &scene})
    if (src->is_object())
      for (const auto& [k, v] : src->items())
        if (std::find(known.begin(), known.end(), k) == known.end()) {
          const std::string g = did_you_mean(k, known);
          diag.error(ptr, "unknown RAO convention '" + k + "'", k, g.empty() ? "one of phase, phase_units, rotation_units, frequency, heading, symmetry, reference_point" : "did you mean '" + g + "'?");
          ok = false;
        }
  auto get = [&](const char* key) -> const json* {
    if (scene.is_object() && scene.contains(key)) return &scene[key];
    if (file.is_object() && file.contains(key)) return &file[key];
    return nullptr;
  };
  for (const auto& k : convention_keys()) {
    const json* v = get(k.key);
    std::string expected = "\"" + k.values[0] + "\"";
    for (std::size_t i = 1; i < k.values.size(); ++i) expected += " or \"" + k.values[i] + "\"";
    if (!v) {
      diag.error(ptr, std::string("the RAO conventions do not say '") + k.key + "' (" + k.doc + ")", "",
                 expected + " in the table's or the motion's \"conventions\"");
      ok = false;
      continue;
    }
    const auto it = v->is_string() ? std::find(k.values.begin(), k.values.end(), v->get<std::string>()) : k.values.end();
    if (it == k.values.end()) {
      diag.error(ptr, std::string("bad RAO convention '") + k.key + "'", short_dump(*v), expected);
      ok = false;
      continue;
    }
    const int i = int(it - k.values.begin());
    const std::string key = k.key;
    if (key == "phase") c.phase_lag = i == 1;
    if (key == "phase_units") c.phase_deg = i == 0;
    if (key == "rotation_units") c.rotation_deg = i == 0;
    if (key == "frequency") c.frequency = i;
    if (key == "heading") c.heading_coming_from = i == 1;
    if (key == "symmetry") c.symmetric_xz = i == 1;
  }
  const json* rp = get("reference_point");
  if (!rp) {
    diag.error(ptr, "the RAO conventions do not say 'reference_point' (where the RAOs are given, vessel axes from the body's position)",
               "", "[x, y, z] in the table's or the motion's \"conventions\"");
    ok = false;
  } else if (!rp->is_array() || rp->size() != 3 || !(*rp)[0].is_number() || !(*rp)[1].is_number() || !(*rp)[2].is_number()) {
    diag.error(ptr, "bad RAO convention 'reference_point'", short_dump(*rp), "[x, y, z]");
    ok = false;
  } else {
    for (int i = 0; i < 3; ++i) c.reference_point[i] = (*rp)[i].get<double>();
  }
  if (!ok) return std::nullopt;
  return c;
}

// Rows (frequency, heading, values per dof) gathered from either file format.
struct RaoTableBuilder {
  struct Row {
    double f, h;
    double amp[6], ph[6];
  };
  std::vector<Row> rows;
  bool present[6] = {};

  std::optional<RaoTable> finish(const RaoConventions& c, const std::string& where, const std::string& ptr,
                                 Diagnostics& diag) {
    RaoTable t;
    t.conv_ = c;
    const double deg = M_PI / 180;
    // Exports often repeat 0 deg as 360 deg: drop the repeat where 0 exists.
    bool has_zero = false;
    for (const auto& r : rows) has_zero |= std::abs(r.h) < 1e-9;
    if (has_zero)
      rows.erase(std::remove_if(rows.begin(), rows.end(), [](const Row& r) { return std::abs(r.h - 360.0) < 1e-9; }),
                 rows.end());
    for (auto& r : rows) {
      if (c.frequency == 1) r.f *= 2 * M_PI;
      else if (c.frequency == 2) r.f = r.f > 0 ? 2 * M_PI / r.f : -1;
      r.h = std::fmod(std::fmod(r.h * deg, 2 * M_PI) + 2 * M_PI, 2 * M_PI);
      for (int d = 0; d < 6; ++d) {
        if (c.phase_deg) r.ph[d] *= deg;
        if (c.phase_lag) r.ph[d] = -r.ph[d];
        if (d >= 3 && c.rotation_deg) r.amp[d] *= deg;
      }
    }
    for (const auto& r : rows)
      if (!(r.f > 0)) {
        diag.error(ptr, where + ": frequencies must be positive", std::to_string(r.f), "a frequency > 0 (or a period > 0)");
        return std::nullopt;
      }
    auto unique = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }), v.end());
      return v;
    };
    std::vector<double> fs, hs;
    for (const auto& r : rows) fs.push_back(r.f), hs.push_back(r.h);
    t.omega_ = unique(fs), t.beta_ = unique(hs);
    const std::size_t nf = t.omega_.size(), nh = t.beta_.size();
    if (rows.size() != nf * nh) {
      diag.error(ptr, where + ": the table is not a full grid of frequencies and headings",
                 std::to_string(rows.size()) + " rows", std::to_string(nf) + " x " + std::to_string(nh) + " rows");
      return std::nullopt;
    }
    for (int d = 0; d < 6; ++d) {
      t.present_[d] = present[d];
      t.amp_[d].assign(nf * nh, 0.0), t.phase_[d].assign(nf * nh, 0.0);
    }
    std::vector<char> seen(nf * nh, 0);
    auto index = [](const std::vector<double>& v, double x) {
      return std::size_t(std::lower_bound(v.begin(), v.end(), x - 1e-9) - v.begin());
    };
    for (const auto& r : rows) {
      const std::size_t k = index(t.omega_, r.f) * nh + index(t.beta_, r.h);
      if (seen[k]++) {
        diag.error(ptr, where + ": a frequency and heading appear twice", std::to_string(r.f) + " rad/s", "each once");
        return std::nullopt;
      }
      for (int d = 0; d < 6; ++d) t.amp_[d][k] = r.amp[d], t.phase_[d][k] = r.ph[d];
    }
    if (c.symmetric_xz && t.beta_.back() > M_PI + 1e-9) {
      diag.error(ptr, where + ": a table with symmetry xz holds headings 0..180 deg only",
                 std::to_string(t.beta_.back() / deg) + " deg", "headings in [0, 180]");
      return std::nullopt;
    }
    return t;
  }
};

namespace {

std::optional<RaoTable> read_json(const std::filesystem::path& file, const std::string& text,
                                  const json& scene_conv, const std::string& ptr, Diagnostics& diag) {
  const std::string where = file.string();
  json doc;
  try {
    doc = json::parse(text, nullptr, true, true);
  } catch (const json::parse_error& e) {
    diag.error(ptr, where + ": not valid JSON: " + e.what());
    return std::nullopt;
  }
  if (!doc.is_object()) {
    diag.error(ptr, where + ": an RAO table must be a JSON object", short_dump(doc), "{\"frequencies\": ..., \"headings_deg\": ..., \"heave\": ...}");
    return std::nullopt;
  }
  std::vector<std::string> known{"conventions", "frequencies", "headings_deg", "description"};
  for (const char* d : RaoTable::kDofs) known.push_back(d);
  bool ok = true;
  for (const auto& [k, v] : doc.items())
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      const std::string g = did_you_mean(k, known);
      diag.error(ptr, where + ": unknown key '" + k + "'", k, g.empty() ? "frequencies, headings_deg, conventions or a DOF name" : "did you mean '" + g + "'?");
      ok = false;
    }
  auto numbers = [&](const json& v, const std::string& what, std::vector<double>& out) {
    if (!v.is_array() || v.empty()) {
      diag.error(ptr, where + ": '" + what + "' must be a non-empty array of numbers", short_dump(v));
      return false;
    }
    for (const auto& x : v) {
      if (!x.is_number()) {
        diag.error(ptr, where + ": '" + what + "' must hold numbers", short_dump(x));
        return false;
      }
      out.push_back(x.get<double>());
    }
    return true;
  };
  std::vector<double> fs, hs;
  ok &= doc.contains("frequencies") && numbers(doc["frequencies"], "frequencies", fs);
  ok &= doc.contains("headings_deg") && numbers(doc["headings_deg"], "headings_deg", hs);
  if (!ok) {
    if (!doc.contains("frequencies") || !doc.contains("headings_deg"))
      diag.error(ptr, where + ": an RAO table needs 'frequencies' and 'headings_deg'");
    return std::nullopt;
  }
  RaoTableBuilder b;
  for (double f : fs)
    for (double h : hs) b.rows.push_back({f, h, {}, {}});
  int any = 0;
  for (int d = 0; d < 6; ++d) {
    const char* name = RaoTable::kDofs[d];
    if (!doc.contains(name)) continue;
    const json& dof = doc[name];
    for (const char* part : {"amplitude", "phase"}) {
      const json* m = dof.is_object() && dof.contains(part) ? &dof[part] : nullptr;
      bool good = m && m->is_array() && m->size() == fs.size();
      for (std::size_t i = 0; good && i < fs.size(); ++i) {
        const json& row = (*m)[i];
        good = row.is_array() && row.size() == hs.size();
        for (std::size_t j = 0; good && j < hs.size(); ++j) {
          good = row[j].is_number();
          if (good) (part[0] == 'a' ? b.rows[i * hs.size() + j].amp : b.rows[i * hs.size() + j].ph)[d] = row[j].get<double>();
        }
      }
      if (!good) {
        diag.error(ptr, where + ": " + name + "." + part + " must be a " + std::to_string(fs.size()) + " x " +
                            std::to_string(hs.size()) + " array (one row per frequency, one column per heading)",
                   m ? short_dump(*m) : "missing");
        return std::nullopt;
      }
    }
    b.present[d] = true;
    ++any;
  }
  if (!any) {
    diag.error(ptr, where + ": the table gives no DOF", "", "at least one of surge, sway, heave, roll, pitch, yaw");
    return std::nullopt;
  }
  const auto conv = read_conventions(doc.contains("conventions") ? doc["conventions"] : json(), scene_conv, ptr, diag);
  if (!conv) return std::nullopt;
  return b.finish(*conv, where, ptr, diag);
}

std::optional<RaoTable> read_csv(const std::filesystem::path& file, const std::string& text,
                                 const json& scene_conv, const std::string& ptr, Diagnostics& diag) {
  const std::string where = file.string();
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> header;
  json file_conv;
  RaoTableBuilder b;
  int lineno = 0;
  std::map<int, std::pair<int, bool>> column;  // column -> (dof, is phase); -1: frequency, -2: heading
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line[0] == '#') {
      const auto p = line.find("conventions:");
      if (p != std::string::npos) {
        try {
          file_conv = json::parse(line.substr(p + 12));
        } catch (const json::parse_error& e) {
          diag.error(ptr, where + ":" + std::to_string(lineno) + ": the conventions comment is not valid JSON");
          return std::nullopt;
        }
      }
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      cell.erase(0, cell.find_first_not_of(" \t"));
      cell.erase(cell.find_last_not_of(" \t") + 1);
      cells.push_back(cell);
    }
    if (header.empty()) {
      header = cells;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string& h = cells[i];
        if (h == "frequency") column[int(i)] = {-1, false};
        else if (h == "heading_deg") column[int(i)] = {-2, false};
        else {
          bool found = false;
          for (int d = 0; d < 6; ++d)
            for (int ph = 0; ph < 2; ++ph)
              if (h == std::string(RaoTable::kDofs[d]) + (ph ? "_phase" : "_amplitude")) {
                column[int(i)] = {d, ph == 1};
                b.present[d] = true;
                found = true;
              }
          if (!found) {
            diag.error(ptr, where + ":" + std::to_string(lineno) + ": unknown column '" + h + "'", h,
                       "frequency, heading_deg, DOF_amplitude, DOF_phase (DOF: surge ... yaw)");
            return std::nullopt;
          }
        }
      }
      continue;
    }
    if (cells.size() != header.size()) {
      diag.error(ptr, where + ":" + std::to_string(lineno) + ": wrong number of cells", std::to_string(cells.size()),
                 std::to_string(header.size()) + " as in the header");
      return std::nullopt;
    }
    RaoTableBuilder::Row r{0, 0, {}, {}};
    for (std::size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || *end) {
        diag.error(ptr, where + ":" + std::to_string(lineno) + ": not a number in column '" + header[i] + "'", cells[i]);
        return std::nullopt;
      }
      const auto [d, ph] = column[int(i)];
      if (d == -1) r.f = v;
      else if (d == -2) r.h = v;
      else (ph ? r.ph : r.amp)[d] = v;
    }
    b.rows.push_back(r);
  }
  bool f = false, h = false;
  for (const auto& [i, c] : column) f |= c.first == -1, h |= c.first == -2;
  if (!f || !h || b.rows.empty()) {
    diag.error(ptr, where + ": a CSV RAO table needs the columns frequency and heading_deg and at least one row");
    return std::nullopt;
  }
  const auto conv = read_conventions(file_conv, scene_conv, ptr, diag);
  if (!conv) return std::nullopt;
  return b.finish(*conv, where, ptr, diag);
}

}  // namespace

std::optional<RaoTable> RaoTable::read(const std::filesystem::path& file, const json& scene_conv,
                                       const std::string& ptr, Diagnostics& diag) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    diag.error(ptr, "cannot open RAO table '" + file.string() + "'", file.string(), "an existing .json or .csv file");
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (file.extension() == ".csv") return read_csv(file, ss.str(), scene_conv, ptr, diag);
  return read_json(file, ss.str(), scene_conv, ptr, diag);
}

RaoSample RaoTable::grid(int dof, std::size_t f, double beta) const {
  const std::size_t nh = beta_.size();
  const double* A = amp_[dof].data() + f * nh;
  const double* P = phase_[dof].data() + f * nh;
  if (nh == 1) return {A[0], P[0]};
  std::size_t j0, j1;
  double w;
  if (conv_.symmetric_xz) {  // headings within [0, pi]: clamp
    if (beta <= beta_.front()) return {A[0], P[0]};
    if (beta >= beta_.back()) return {A[nh - 1], P[nh - 1]};
    j1 = std::size_t(std::upper_bound(beta_.begin(), beta_.end(), beta) - beta_.begin());
    j0 = j1 - 1;
    w = (beta - beta_[j0]) / (beta_[j1] - beta_[j0]);
  } else {  // periodic
    j1 = std::size_t(std::upper_bound(beta_.begin(), beta_.end(), beta) - beta_.begin());
    double b0, b1;
    if (j1 == 0 || j1 == nh) {
      j0 = nh - 1, j1 = 0;
      b0 = beta_[j0] - (beta < beta_.front() ? 2 * M_PI : 0.0);
      b1 = beta_[0] + (beta < beta_.front() ? 0.0 : 2 * M_PI);
    } else {
      j0 = j1 - 1, b0 = beta_[j0], b1 = beta_[j1];
    }
    w = (beta - b0) / (b1 - b0);
  }
  const double p1 = P[j0] + std::remainder(P[j1] - P[j0], 2 * M_PI);
  return {(1 - w) * A[j0] + w * A[j1], (1 - w) * P[j0] + w * p1};
}

RaoSample RaoTable::sample(int dof, double omega, double beta) const {
  if (!present_[dof]) return {};
  beta = std::fmod(std::fmod(beta, 2 * M_PI) + 2 * M_PI, 2 * M_PI);
  double sign = 1;
  if (conv_.symmetric_xz && beta > M_PI) {  // mirror: sway, roll and yaw change sign
    beta = 2 * M_PI - beta;
    if (dof == 1 || dof == 3 || dof == 5) sign = -1;
  }
  auto apply_sign = [&](RaoSample s) {
    if (sign < 0) s.phase += M_PI;
    return s;
  };
  const std::size_t nf = omega_.size();
  if (omega <= omega_.front()) return apply_sign(grid(dof, 0, beta));
  if (omega >= omega_.back()) return apply_sign(grid(dof, nf - 1, beta));
  const std::size_t f1 = std::size_t(std::upper_bound(omega_.begin(), omega_.end(), omega) - omega_.begin());
  const RaoSample a = grid(dof, f1 - 1, beta), b = grid(dof, f1, beta);
  const double w = (omega - omega_[f1 - 1]) / (omega_[f1] - omega_[f1 - 1]);
  const double pb = a.phase + std::remainder(b.phase - a.phase, 2 * M_PI);
  return apply_sign({(1 - w) * a.amplitude + w * b.amplitude, (1 - w) * a.phase + w * pb});
}

}  // namespace offdyn
