#include "engine/diagnostics.hpp"

#include <algorithm>
#include <sstream>

namespace offdyn {

void Diagnostics::error(std::string pointer, std::string message, std::string found,
                        std::string expected) {
  Diagnostic d;
  d.pointer = std::move(pointer), d.message = std::move(message);
  d.found = std::move(found), d.expected = std::move(expected);
  d.case_name = case_;
  items_.push_back(std::move(d));
}

void Diagnostics::error_as_written(std::string pointer, std::string message, std::string found,
                                   std::string expected, std::string note) {
  error(std::move(pointer), std::move(message), std::move(found), std::move(expected));
  items_.back().note = std::move(note);
  items_.back().as_written = true;
}

void Diagnostics::error_at(SourcePos pos, std::string message, std::string pointer) {
  Diagnostic d;
  d.pointer = std::move(pointer);
  d.message = std::move(message);
  d.pos = pos;
  d.case_name = case_;
  items_.push_back(std::move(d));
}

namespace {

// The origin whose resolved item holds `pointer` (at a token boundary), the deepest one.
const Origin* origin_of(const std::vector<Origin>& origins, const std::string& pointer) {
  const Origin* best = nullptr;
  for (const auto& o : origins) {
    const std::string& r = o.resolved;
    if (pointer.compare(0, r.size(), r) != 0 || (pointer.size() > r.size() && pointer[r.size()] != '/')) continue;
    if (!best || r.size() > best->resolved.size()) best = &o;
  }
  return best;
}

}  // namespace

Diagnostics::Line Diagnostics::line(const Diagnostic& d, const std::string& file, const SourceMap& map,
                                    bool with_case) const {
  SourcePos pos = d.pos;
  std::string shown = d.pointer, note = d.note;
  const Origin* o = pos.line == 0 && !d.as_written ? origin_of(origins_, d.pointer) : nullptr;
  if (o) {
    const std::string rest = d.pointer.substr(o->resolved.size());
    for (const auto& w : o->written)  // the key itself where it was written (a case's patch first)
      if (pos.line == 0) pos = map.find_exact(w + rest);
    for (const auto& w : o->written)  // else the nearest enclosing value that was written
      if (pos.line == 0 && map.find_exact(w).line > 0) pos = map.find(w + rest);
    if (!o->shown.empty()) shown = o->shown + rest;
    if (note.empty()) note = o->note;
  }
  if (pos.line == 0 && !o && !d.case_name.empty() && !d.as_written)
    pos = map.find_exact("/cases/" + pointer_token(d.case_name) + d.pointer);
  if (pos.line == 0 && !o) pos = map.find(d.pointer);
  std::ostringstream where, what;
  where << file;
  if (pos.line > 0) where << ':' << pos.line << ':' << pos.column;
  where << ": error: ";
  if (with_case && !d.case_name.empty()) where << "[case " << d.case_name << "] ";
  if (!shown.empty()) where << shown << ": ";
  what << d.message;
  if (!d.found.empty() || !d.expected.empty()) {
    what << " (";
    if (!d.found.empty()) what << "found " << d.found;
    if (!d.found.empty() && !d.expected.empty()) what << "; ";
    const bool hint = d.expected.rfind("did you mean", 0) == 0;
    if (!d.expected.empty()) what << (hint ? "" : "expected ") << d.expected;
    what << ')';
  }
  std::string text = what.str();
  if (o && !o->name.empty() && !o->template_name.empty())
    for (std::size_t p = 0; (p = text.find("'" + o->name + "'", p)) != std::string::npos; p += o->template_name.size() + 2)
      text.replace(p, o->name.size() + 2, "'" + o->template_name + "'");
  return {where.str(), note, text, shown, pos, d.case_name};
}

std::vector<std::pair<Diagnostics::Line, std::string>> Diagnostics::merged(const std::string& file,
                                                                          const SourceMap& map,
                                                                          bool with_case) const {
  // The same problem at the same written place in several pattern instances is one line naming them.
  std::vector<std::pair<Line, std::vector<std::string>>> merged;
  for (const auto& d : items_) {
    Line l = line(d, file, map, with_case);
    auto it = std::find_if(merged.begin(), merged.end(),
                           [&](const auto& m) { return m.first.where == l.where && m.first.what == l.what; });
    if (it == merged.end()) merged.push_back({l, {l.note}});
    else it->second.push_back(l.note);
  }
  std::vector<std::pair<Line, std::string>> out;
  const std::string instance = "pattern instance ";
  for (const auto& [l, notes] : merged) {
    std::string note = notes.front();
    if (notes.size() > 1) {
      bool instances = true;
      for (const auto& n : notes) instances = instances && n.rfind(instance, 0) == 0;
      note = instances ? "pattern instances " : "";
      for (std::size_t i = 0; i < notes.size() && i < 4; ++i)
        note += (i ? "; " : "") + (instances ? notes[i].substr(instance.size()) : notes[i]);
      if (notes.size() > 4) note += "; ... (" + std::to_string(notes.size()) + " instances)";
    }
    out.push_back({l, note});
  }
  return out;
}

std::vector<std::string> Diagnostics::merged_lines(const std::string& file, const SourceMap& map,
                                                   bool with_case) const {
  std::vector<std::string> out;
  for (const auto& [l, note] : merged(file, map, with_case))
    out.push_back(l.where + (note.empty() ? "" : "(" + note + ") ") + l.what);
  return out;
}

std::vector<Diagnostics::Reported> Diagnostics::reported(const std::string& file, const SourceMap& map) const {
  std::vector<Reported> out;
  for (const auto& [l, note] : merged(file, map, true))
    out.push_back({l.case_name, l.shown, l.pos, l.what, note,
                   l.where + (note.empty() ? "" : "(" + note + ") ") + l.what});
  return out;
}

std::string Diagnostics::format(const std::string& file, const SourceMap& map) const {
  std::string out;
  for (const auto& l : merged_lines(file, map, true)) out += l + '\n';
  return out;
}

std::vector<std::string> Diagnostics::lines(const std::string& file, const SourceMap& map) const {
  return merged_lines(file, map, false);
}

std::string format_by_case(const std::vector<std::pair<std::string, Diagnostics>>& runs, const std::string& file,
                           const SourceMap& map) {
  // Each distinct line, in the order first met, with the configurations that have it.
  std::vector<std::pair<std::string, std::vector<std::string>>> seen;
  for (const auto& [name, diag] : runs)
    for (const auto& l : diag.lines(file, map)) {
      auto it = std::find_if(seen.begin(), seen.end(), [&](const auto& s) { return s.first == l; });
      if (it == seen.end()) seen.push_back({l, {name}});
      else if (std::find(it->second.begin(), it->second.end(), name) == it->second.end()) it->second.push_back(name);
    }
  const std::size_t n_cases = runs.size() - (!runs.empty() && runs.front().first.empty() ? 1 : 0);
  std::string out;
  for (const auto& [l, where] : seen) {
    const bool base = where.front().empty();
    const std::size_t cases = where.size() - (base ? 1 : 0);
    std::string tag;
    if (runs.size() > 1) {
      if (base && cases == n_cases && n_cases > 0) tag = "[the base scene and all " + std::to_string(n_cases) + " cases] ";
      else if (base && cases == 0) tag = "[the base scene] ";
      else {
        tag = base ? "[the base scene, case" : "[case";
        tag += cases > 1 ? "s " : " ";
        for (std::size_t i = base ? 1 : 0, k = 0; i < where.size(); ++i, ++k) tag += (k ? ", " : "") + where[i];
        tag += "] ";
      }
    } else if (!where.front().empty()) {
      tag = "[case " + where.front() + "] ";
    }
    const auto p = l.find(": error: ");
    out += p == std::string::npos ? l : l.substr(0, p + 9) + tag + l.substr(p + 9);
    out += '\n';
  }
  return out;
}

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) != std::tolower(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

}  // namespace offdyn
