// `output.sums`: channels that add up element channels component by
// component (a gantry leg's support made of a contact, two lateral stops and
// an anti-lift stop gives one `leg1.force`). Computed when a row is sampled
// (System::sample), from the element outputs of that evaluation, so they cost
// nothing inside the solvers' right-hand sides.
#include <algorithm>

#include "engine/scene.hpp"

namespace offdyn {
namespace {

// Shell-style match with '*' (any run of characters, '.' included).
bool glob_match(const char* p, const char* s) {
  if (*p == '\0') return *s == '\0';
  if (*p == '*') return glob_match(p + 1, s) || (*s != '\0' && glob_match(p, s + 1));
  return *s != '\0' && *p == *s && glob_match(p + 1, s + 1);
}

}  // namespace

std::vector<std::string> add_sum_channels(Model& m, const json& sums, const std::string& ptr, Diagnostics& diag,
                                          const std::function<bool(const std::string&)>& failed) {
  std::vector<std::string> not_built;
  if (!sums.is_object()) return not_built;  // a wrong kind is reported by the reader
  std::vector<std::string> element_names;
  for (const auto& c : m.channels)
    if (c.source == Channel::Source::Element) element_names.push_back(c.name);
  for (const auto& [name, terms] : sums.items()) {
    const std::string p = ptr + "/" + pointer_token(name);
    const auto dot = name.rfind('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == name.size()) {
      diag.error(p, "a sum is named OBJECT.QUANTITY", "\"" + name + "\"", "a name such as \"leg1.force\"");
      not_built.push_back(name);
      continue;
    }
    if (m.find_channel(name)) {
      diag.error(p, "a channel named '" + name + "' exists already", "\"" + name + "\"",
                 "a name no body or element uses");
      continue;
    }
    if (!terms.is_array() || terms.empty()) {
      diag.error(p, "a sum lists the channels it adds", short_dump(terms),
                 "a non-empty array of channel names, e.g. [\"a.force\", \"b.force\"] ('*' matches any characters)");
      not_built.push_back(name);
      continue;
    }
    Channel sum;
    sum.name = name;
    sum.source = Channel::Source::Sum;
    sum.object = name.substr(0, dot);
    sum.object_type = "sum";
    std::vector<std::string> added;
    std::vector<int> offsets;
    bool ok = true;
    for (std::size_t i = 0; i < terms.size(); ++i) {
      const std::string tp = p + "/" + std::to_string(i);
      if (!terms[i].is_string()) {
        diag.error(tp, "a term of a sum is a channel name", short_dump(terms[i]), "a string");
        ok = false;
        continue;
      }
      const std::string pat = terms[i].get<std::string>();
      int matched = 0;
      for (const auto& c : m.channels) {
        if (c.source != Channel::Source::Element || !glob_match(pat.c_str(), c.name.c_str())) continue;
        ++matched;
        if (std::find(added.begin(), added.end(), c.name) != added.end()) {
          diag.error(tp, "channel '" + c.name + "' is in the sum twice", "\"" + pat + "\"", "each channel once");
          ok = false;
          continue;
        }
        if (added.empty()) {
          sum.size = c.size, sum.unit = c.unit, sum.indexed = c.indexed;
        } else if (c.size != sum.size || c.unit != sum.unit) {
          diag.error(tp, "channel '" + c.name + "' does not add to '" + added.front() + "'",
                     std::to_string(c.size) + " component(s) in " + c.unit,
                     std::to_string(sum.size) + " component(s) in " + sum.unit);
          ok = false;
          continue;
        }
        added.push_back(c.name);
        offsets.push_back(c.index);
      }
      if (matched > 0) continue;
      // A channel of an item that failed to build is a consequence, not a cause.
      if (failed(pat.substr(0, pat.find('.')))) {
        ok = false;
        continue;
      }
      const bool body = std::any_of(m.channels.begin(), m.channels.end(), [&](const Channel& c) {
        return c.source != Channel::Source::Element && glob_match(pat.c_str(), c.name.c_str());
      });
      const std::string g = did_you_mean(pat, element_names);
      diag.error(tp, body ? "only element channels (forces, joints) can be summed, not a body's"
                          : "no element channel matches '" + pat + "'",
                 "\"" + pat + "\"", g.empty() ? "a channel listed by offdyn validate --channels" : "did you mean '" + g + "'?");
      ok = false;
    }
    if (!ok) {
      not_built.push_back(name);
      continue;
    }
    sum.doc = "sum of " + std::to_string(added.size()) + " channel" + (added.size() == 1 ? "" : "s") + ": ";
    for (std::size_t i = 0; i < added.size(); ++i) sum.doc += (i ? " + " : "") + added[i];
    sum.index = int(m.sum_terms.size());
    m.sum_terms.push_back(std::move(offsets));
    m.channels.push_back(std::move(sum));
  }
  return not_built;
}

}  // namespace offdyn
