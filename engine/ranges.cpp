#include "engine/ranges.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

namespace offdyn {

RangeRecorder::RangeRecorder(const Model& model) : times_(model.range_times), taken_(model.range_times.size(), 0) {
  for (std::size_t e = 0; e < model.forces.size(); ++e) {
    const ForceElement& f = *model.forces[e];
    const auto s = f.range_abscissa();
    if (s.empty()) continue;
    Line line;
    line.name = f.name;
    line.s = s;
    int offset = model.force_output_offset[e];
    for (const auto& c : f.channels()) {
      if (c.along && c.size == int(s.size())) line.quantities.push_back(c.quantity), line.offsets.push_back(offset);
      offset += c.size;
    }
    const std::size_t nq = line.quantities.size();
    line.lo.assign(nq, std::vector<double>(s.size(), std::numeric_limits<double>::infinity()));
    line.hi.assign(nq, std::vector<double>(s.size(), -std::numeric_limits<double>::infinity()));
    lines_.push_back(std::move(line));
  }
}

void RangeRecorder::observe(double t, const double* out, double dt_out) {
  for (auto& l : lines_)
    for (std::size_t q = 0; q < l.quantities.size(); ++q)
      for (std::size_t k = 0; k < l.s.size(); ++k) {
        const double v = out[l.offsets[q] + k];
        if (!std::isfinite(v)) continue;
        l.lo[q][k] = std::min(l.lo[q][k], v);
        l.hi[q][k] = std::max(l.hi[q][k], v);
      }
  for (std::size_t i = 0; i < times_.size(); ++i)
    if (!taken_[i] && std::abs(t - times_[i]) <= 0.5 * dt_out) {
      taken_[i] = 1;
      snapshot("at", t, out);
    }
}

void RangeRecorder::snapshot(const std::string& kind, double t, const double* out) {
  Snapshot s{kind, t, {}};
  for (const auto& l : lines_) {
    s.values.emplace_back();
    for (std::size_t q = 0; q < l.quantities.size(); ++q)
      s.values.back().emplace_back(out + l.offsets[q], out + l.offsets[q] + l.s.size());
  }
  snaps_.push_back(std::move(s));
}

void RangeRecorder::write(const std::filesystem::path& file) const {
  // Lines with the quantities of the first share ranges.csv; any other kind
  // of range element gets ranges_NAME.csv.
  std::map<std::string, std::ofstream> files;
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    const Line& l = lines_[i];
    const bool same = l.quantities == lines_.front().quantities;
    const std::string key = same ? "" : l.name;
    auto [it, fresh] = files.try_emplace(key);
    std::ofstream& csv = it->second;
    if (fresh) {
      csv.open(same ? file : file.parent_path() / ("ranges_" + l.name + ".csv"));
      csv << std::setprecision(10) << "line,kind,time,arc_length";
      for (const auto& q : l.quantities) csv << ',' << q;
      csv << '\n';
    }
    auto row = [&](const std::string& kind, const std::string& t, auto value) {
      for (std::size_t k = 0; k < l.s.size(); ++k) {
        csv << l.name << ',' << kind << ',' << t << ',' << l.s[k];
        for (std::size_t q = 0; q < l.quantities.size(); ++q) csv << ',' << value(q, k);
        csv << '\n';
      }
    };
    for (const auto& s : snaps_) {
      std::ostringstream t;
      t << std::setprecision(10) << s.t;
      row(s.kind, t.str(), [&](std::size_t q, std::size_t k) { return s.values[i][q][k]; });
    }
    row("min", "", [&](std::size_t q, std::size_t k) { return l.lo[q][k]; });
    row("max", "", [&](std::size_t q, std::size_t k) { return l.hi[q][k]; });
  }
}

nlohmann::json RangeRecorder::state() const {
  nlohmann::json lines = nlohmann::json::array(), snaps = nlohmann::json::array();
  for (const auto& l : lines_) lines.push_back({{"lo", l.lo}, {"hi", l.hi}});
  for (const auto& s : snaps_) snaps.push_back({{"kind", s.kind}, {"t", s.t}, {"values", s.values}});
  return {{"lines", lines}, {"snapshots", snaps}, {"taken", taken_}};
}

bool RangeRecorder::restore(const nlohmann::json& s) {
  try {
    const auto& lines = s.at("lines");
    if (lines.size() != lines_.size()) return false;
    for (std::size_t i = 0; i < lines_.size(); ++i) {
      auto lo = lines[i].at("lo").get<std::vector<std::vector<double>>>();
      auto hi = lines[i].at("hi").get<std::vector<std::vector<double>>>();
      if (lo.size() != lines_[i].lo.size() || hi.size() != lines_[i].hi.size()) return false;
      lines_[i].lo = std::move(lo), lines_[i].hi = std::move(hi);
    }
    snaps_.clear();
    for (const auto& j : s.at("snapshots"))
      snaps_.push_back({j.at("kind").get<std::string>(), j.at("t").get<double>(),
                        j.at("values").get<std::vector<std::vector<std::vector<double>>>>()});
    auto taken = s.at("taken").get<std::vector<char>>();
    if (taken.size() != taken_.size()) return false;
    taken_ = std::move(taken);
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return true;
}

}  // namespace offdyn
