#include "engine/events.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

namespace offdyn {
namespace {

const char* const kConditions[] = {"below", "above", "rate_below", "rate_above"};

std::string condition_text(const EventSpec& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s%s %.6g", s.rate ? "rate_" : "", s.kind == EventSpec::Kind::Below ? "below" : "above",
                s.threshold);
  return buf;
}

// What to suggest for a column that does not exist: the nearest name, and
// the columns of the object it names where that object exists.
std::string near_columns(const std::string& name, const Model& m, const std::vector<std::string>& known) {
  std::string out;
  if (const std::string g = did_you_mean(name, known); !g.empty()) out = "did you mean '" + g + "'?";
  const std::string object = name.substr(0, name.find('.'));
  std::vector<std::string> own;
  for (const auto& c : m.channels)
    if (c.object == object)
      for (const auto& col : column_names(c)) own.push_back(col);
  if (!own.empty()) {
    out += std::string(out.empty() ? "" : " ") + "columns of '" + object + "':";
    for (std::size_t i = 0; i < own.size() && i < 8; ++i) out += " " + own[i];
    if (own.size() > 8) out += " ... (" + std::to_string(own.size()) + " in all)";
  }
  return out.empty() ? "a column listed by offdyn validate --channels" : out;
}

// The time at which the segment (a, b) crosses `level` (a on one side, b on or past it).
double crossing(const EventDetectors::Point& a, double tb, double vb, double level) {
  if (!a.valid || !(vb != a.v)) return tb;
  const double f = std::clamp((level - a.v) / (vb - a.v), 0.0, 1.0);
  return a.t + f * (tb - a.t);
}

nlohmann::json or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

std::vector<ParamSpec> event_fields() {
  return {
      param("name", PType::String, "the event's name in summary.json").req(),
      param("channel", PType::String, "an output column: a scalar channel (\"E.tension\") or one component "
            "(\"reel.angular_velocity.y\", \"pipe.tension.12\"); need not be in output.channels").req(),
      param("below", PType::Number, "an episode while the value is below this"),
      param("above", PType::Number, "an episode while the value is above this"),
      param("rate_below", PType::Number, "an episode while the rate (per second, from consecutive output "
            "samples) is below this"),
      param("rate_above", PType::Number, "an episode while the rate is above this"),
      param("clear", PType::Number, "hysteresis: the episode ends only where the value (or rate) is back past "
            "this; default the threshold"),
      param("min_duration", PType::Number, "shorter episodes are not reported").u("s").ge(0).def(0.0),
  };
}

void read_events(Model& m, const ParamReader& out, const std::function<bool(const std::string&)>& failed) {
  if (!out.has("events")) return;
  std::vector<std::string> known;
  for (const auto& c : m.channels)
    for (const auto& col : column_names(c)) known.push_back(col);
  std::vector<std::string> names;
  for (const ParamReader& r : out.items("events")) {
    EventSpec s;
    s.name = r.str("name");
    s.column = r.str("channel");
    bool ok = r.valid();
    if (r.has("name") && std::find(names.begin(), names.end(), s.name) != names.end()) {
      r.error("name", "two events named '" + s.name + "'", "\"" + s.name + "\"", "a name of its own per event");
      ok = false;
    }
    names.push_back(s.name);
    std::vector<std::string> given;
    for (const char* k : kConditions)
      if (r.has(k)) given.push_back(k);
    if (given.empty()) {
      r.error("", "event '" + s.name + "' has no condition", "", "one of below, above, rate_below, rate_above");
      ok = false;
    } else if (given.size() > 1) {
      r.error(given[1], "event '" + s.name + "' has two conditions", given[0] + " and " + given[1],
              "one condition per event (list another event for the other)");
      ok = false;
    } else {
      const std::string& k = given[0];
      s.rate = k.compare(0, 5, "rate_") == 0;
      s.kind = k == "below" || k == "rate_below" ? EventSpec::Kind::Below : EventSpec::Kind::Above;
      s.threshold = r.number(k);
      s.clear = r.has("clear") ? r.number("clear") : s.threshold;
      const bool below = s.kind == EventSpec::Kind::Below;
      if (ok && (below ? s.clear < s.threshold : s.clear > s.threshold)) {  // (a bad number is reported already)
        char found[128], expected[160];
        std::snprintf(found, sizeof found, "clear %g with %s %g", s.clear, k.c_str(), s.threshold);
        std::snprintf(expected, sizeof expected, "clear %s %g (the episode ends when the %s is back %s it)",
                      below ? ">=" : "<=", s.threshold, s.rate ? "rate" : "value", below ? "above" : "below");
        r.error("clear", "clear is on the wrong side of the threshold", found, expected);
        ok = false;
      }
    }
    s.min_duration = r.number("min_duration");
    if (r.has("channel")) {
      for (std::size_t i = 0; i < m.channels.size() && s.channel < 0; ++i) {
        const auto cols = column_names(m.channels[i]);
        for (std::size_t j = 0; j < cols.size(); ++j)
          if (cols[j] == s.column) s.channel = int(i), s.component = int(j);
      }
      const Channel* whole = m.find_channel(s.column);
      const bool lost = failed(s.column) && std::none_of(m.channels.begin(), m.channels.end(), [&](const Channel& c) {
        return s.column.compare(0, c.object.size() + 1, c.object + ".") == 0;
      });
      if (s.channel < 0 && whole) {
        const auto cols = column_names(*whole);
        r.error("channel", "channel '" + s.column + "' has " + std::to_string(cols.size()) + " columns: an event "
                "watches one", "\"" + s.column + "\"", "one of its columns: " + cols.front() + " ... " + cols.back());
      } else if (s.channel < 0 && !lost) {
        r.error("channel", "no output column named '" + s.column + "'", "\"" + s.column + "\"",
                near_columns(s.column, m, known));
      }
      ok = ok && s.channel >= 0;
    }
    if (ok) m.events.push_back(std::move(s));
  }
}

EventDetectors::EventDetectors(const Model& m) {
  for (const auto& s : m.events) {
    Detector d;
    d.spec = s;
    d.channel = &m.channels[s.channel];
    dets_.push_back(std::move(d));
  }
}

std::vector<const Channel*> EventDetectors::channels() const {
  std::vector<const Channel*> out;
  for (const auto& d : dets_)
    if (std::find(out.begin(), out.end(), d.channel) == out.end()) out.push_back(d.channel);
  return out;
}

void EventDetectors::bind(const std::function<int(const Channel*)>& first_column) {
  for (auto& d : dets_) d.column = first_column(d.channel) + d.spec.component;
}

void EventDetectors::observe(double t, const double* row) {
  if (stopped_) return;
  for (auto& d : dets_) {
    const double v = row[d.column];
    d.last_t = t, ++d.samples;
    if (!std::isfinite(v)) {  // a sample without a value: nothing to compare, nothing to difference
      d.raw.valid = d.prev.valid = false;
      continue;
    }
    if (!d.spec.rate) {
      feed(d, t, v);
      continue;
    }
    // The difference quotient of two samples estimates the rate at their
    // midpoint to O(dt^2); a repeated time (a stage's first sample) gives none.
    if (d.raw.valid && t > d.raw.t) feed(d, 0.5 * (t + d.raw.t), (v - d.raw.v) / (t - d.raw.t));
    d.raw = {t, v, true};
  }
}

void EventDetectors::stage_break() {
  for (auto& d : dets_) d.raw.valid = d.prev.valid = false;
}

void EventDetectors::feed(Detector& d, double t, double v) {
  const EventSpec& s = d.spec;
  const bool below = s.kind == EventSpec::Kind::Below;
  if (!d.active) {
    if (below ? v < s.threshold : v > s.threshold) {
      d.active = true;
      d.current = {crossing(d.prev, t, v, s.threshold), 0, v, t};
    }
  } else if (below ? v >= s.clear : v <= s.clear) {
    d.active = false;
    Episode e = d.current;
    e.end = std::max(e.start, crossing(d.prev, t, v, s.clear));
    if (e.end - e.start >= s.min_duration) {
      ++d.count, d.total += e.end - e.start;
      if (d.episodes.size() < kMaxEpisodes) d.episodes.push_back(e);
    }
  } else if (below ? v < d.current.extreme : v > d.current.extreme) {
    d.current.extreme = v, d.current.extreme_time = t;
  }
  d.prev = {t, v, true};
}

namespace {
nlohmann::json episode_json(const EventDetectors::Episode& e, bool open) {
  nlohmann::json j = {{"start", e.start}, {"end", open ? nlohmann::json() : nlohmann::json(e.end)},
                      {"duration", e.end - e.start}, {"extreme", or_null(e.extreme)},
                      {"extreme_time", e.extreme_time}};
  if (open) j["open"] = true;
  return j;
}
}  // namespace

nlohmann::json EventDetectors::summary() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& d : dets_) {
    long count = d.count;
    double total = d.total;
    nlohmann::json eps = nlohmann::json::array();
    for (const auto& e : d.episodes) eps.push_back(episode_json(e, false));
    // An episode still going on at the end: reported once it has lasted min_duration.
    if (d.active && d.last_t - d.current.start >= d.spec.min_duration) {
      Episode e = d.current;
      e.end = std::max(e.start, d.last_t);
      ++count, total += e.end - e.start;
      if (eps.size() < kMaxEpisodes) eps.push_back(episode_json(e, true));
    }
    const double first = eps.empty() ? std::numeric_limits<double>::quiet_NaN() : eps[0]["start"].get<double>();
    out[d.spec.name] = {{"channel", d.spec.column},
                        {"condition", condition_text(d.spec)},
                        {"clear", d.spec.clear},
                        {"min_duration", d.spec.min_duration},
                        {"samples", d.samples},
                        {"count", count},
                        {"first", or_null(first)},
                        {"total_duration", total},
                        {"episodes", eps},
                        {"truncated", long(eps.size()) < count}};
  }
  return out;
}

std::vector<std::string> EventDetectors::report_lines() const {
  std::vector<std::string> out;
  const nlohmann::json s = summary();
  for (const auto& d : dets_) {
    const nlohmann::json& e = s[d.spec.name];
    const long n = e["count"].get<long>();
    if (n == 0) continue;
    char buf[512];
    std::snprintf(buf, sizeof buf, "event %s: %ld episode%s, first at %.6g s (%s %s)%s", d.spec.name.c_str(), n,
                  n == 1 ? "" : "s", e["first"].get<double>(), d.spec.column.c_str(), condition_text(d.spec).c_str(),
                  d.active && e["episodes"].back().contains("open") ? ", the last still going on at the end" : "");
    out.push_back(buf);
  }
  return out;
}

nlohmann::json EventDetectors::state() const {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : dets_) {
    nlohmann::json eps = nlohmann::json::array();
    for (const auto& e : d.episodes) eps.push_back({e.start, e.end, e.extreme, e.extreme_time});
    const Episode& c = d.current;
    out.push_back({{"name", d.spec.name},
                   {"raw", {d.raw.t, d.raw.v, d.raw.valid}},
                   {"prev", {d.prev.t, d.prev.v, d.prev.valid}},
                   {"active", d.active},
                   {"current", {c.start, c.end, c.extreme, c.extreme_time}},
                   {"last_t", d.last_t},
                   {"samples", d.samples},
                   {"count", d.count},
                   {"total", d.total},
                   {"episodes", eps}});
  }
  return {{"detectors", out}, {"stopped", stopped_}};
}

bool EventDetectors::restore(const nlohmann::json& s) {
  if (s.is_null()) return dets_.empty();  // a checkpoint without them (of a build before output.events)
  try {
    const auto& list = s.at("detectors");
    if (list.size() != dets_.size()) return false;
    auto point = [](const nlohmann::json& j) { return Point{j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<bool>()}; };
    auto episode = [](const nlohmann::json& j) {
      return Episode{j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>(), j.at(3).get<double>()};
    };
    for (std::size_t i = 0; i < dets_.size(); ++i) {
      const auto& j = list[i];
      Detector& d = dets_[i];
      if (j.at("name").get<std::string>() != d.spec.name) return false;
      d.raw = point(j.at("raw")), d.prev = point(j.at("prev"));
      d.active = j.at("active").get<bool>();
      d.current = episode(j.at("current"));
      d.last_t = j.at("last_t").get<double>();
      d.samples = j.at("samples").get<long>();
      d.count = j.at("count").get<long>();
      d.total = j.at("total").get<double>();
      d.episodes.clear();
      for (const auto& e : j.at("episodes")) d.episodes.push_back(episode(e));
    }
    stopped_ = s.at("stopped").get<bool>();
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return true;
}

}  // namespace offdyn
