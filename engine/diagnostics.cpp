#include "engine/diagnostics.hpp"

#include <algorithm>
#include <sstream>

namespace offdyn {

void Diagnostics::error(std::string pointer, std::string message, std::string found,
                        std::string expected) {
  items_.push_back({std::move(pointer), std::move(message), std::move(found),
                    std::move(expected), case_, SourcePos{}});
}

void Diagnostics::error_at(SourcePos pos, std::string message, std::string pointer) {
  Diagnostic d;
  d.pointer = std::move(pointer);
  d.message = std::move(message);
  d.pos = pos;
  d.case_name = case_;
  items_.push_back(std::move(d));
}

std::string Diagnostics::format(const std::string& file, const SourceMap& map) const {
  std::ostringstream out;
  for (const auto& d : items_) {
    SourcePos pos = d.pos;
    if (pos.line == 0 && !d.case_name.empty())
      pos = map.find_exact("/cases/" + pointer_token(d.case_name) + d.pointer);
    if (pos.line == 0) pos = map.find(d.pointer);
    out << file;
    if (pos.line > 0) out << ':' << pos.line << ':' << pos.column;
    out << ": error: ";
    if (!d.case_name.empty()) out << "[case " << d.case_name << "] ";
    if (!d.pointer.empty()) out << d.pointer << ": ";
    out << d.message;
    if (!d.found.empty() || !d.expected.empty()) {
      out << " (";
      if (!d.found.empty()) out << "found " << d.found;
      if (!d.found.empty() && !d.expected.empty()) out << "; ";
      const bool hint = d.expected.rfind("did you mean", 0) == 0;
      if (!d.expected.empty()) out << (hint ? "" : "expected ") << d.expected;
      out << ')';
    }
    out << '\n';
  }
  return out.str();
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
