// Patterns: a repeated part written once. In an array of named objects
// (bodies, assemblies, joints, forces, probes) an entry
//   { "pattern": { "i": "1:4", "side": ["port", "starboard"] }, "template": {...} or [{...}, ...] }
// stands for the template instantiated for every combination of the
// variables (JSON objects have no order: the variables vary in the
// alphabetical order of their names, the last fastest), or, with "pattern": [ {row}, ... ],
// once per row of values. In the template's strings (keys too) "${i}" is the
// variable's value and "${expr}" an expression over the variables and the
// scene parameters; a string that is only "${...}" takes the value's type.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/diagnostics.hpp"
#include "engine/expression.hpp"

namespace offdyn {

// One item of an expanded array and where it was written.
struct WrittenItem {
  nlohmann::json item;
  std::vector<std::string> written;  // pointers where its keys were written, searched in order
  std::string shown;                 // pointer printed in errors ("" = the resolved one)
  std::string note;                  // which instance of a pattern ("" for a plain item)
  std::string template_name;         // a pattern instance's name as the template writes it ("m${i}")
};

// Items of `array` (written at `pointer`) with its patterns expanded;
// problems go to `diag` under `pointer`.
std::vector<WrittenItem> expand_patterns(const nlohmann::json& array, const std::string& pointer,
                                         const Parameters& params, Diagnostics& diag);

// True where an entry of an array is a pattern.
bool is_pattern(const nlohmann::json& item);

}  // namespace offdyn
