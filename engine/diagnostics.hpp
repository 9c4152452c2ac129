// Collected diagnostics: every problem in a scene is reported at once, each
// with its JSON pointer, source line and column, what was found and what was
// expected (Drake-style collection instead of throwing at the first error).
#pragma once
#include <string>
#include <unordered_map>
#include <vector>

namespace offdyn {

struct SourcePos {
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based
};

// Maps JSON pointers ("/bodies/0/mass") to where their value starts in the text.
class SourceMap {
 public:
  static SourceMap build(const std::string& text);
  // Position of the pointer, else of its nearest ancestor that is known.
  SourcePos find(const std::string& pointer) const;
  // Position of exactly this pointer, or line 0.
  SourcePos find_exact(const std::string& pointer) const;
  bool empty() const { return positions_.empty(); }
  // Keys written twice in one object ("/bodies/0/mass"): JSON parsers keep
  // only one of them silently, so the loader reports them.
  const std::vector<std::pair<std::string, SourcePos>>& duplicate_keys() const { return duplicates_; }

 private:
  std::unordered_map<std::string, SourcePos> positions_;
  std::vector<std::pair<std::string, SourcePos>> duplicates_;
};

struct Diagnostic {
  std::string pointer;   // JSON pointer into the scene, "" for the whole file
  std::string message;   // what is wrong
  std::string found;     // the offending value, as written
  std::string expected;  // what would be accepted
  std::string case_name;  // set when the problem is in a case of the scene
  SourcePos pos;          // explicit position (syntax errors); else looked up by pointer
  std::string note;        // which instance of a pattern, where the pointer is as written
  bool as_written = false;  // the pointer is into the text as written (a pattern, a case), not the resolved scene
};

// Where an item of the resolved scene was written. Case patches by name and
// patterns move items to other indices than the text has, so a pointer into
// the resolved scene ("/forces/7/gap") is mapped back to what the user wrote.
struct Origin {
  std::string resolved;              // the item in the resolved scene: "/forces/7"
  std::vector<std::string> written;  // where to look, in order: "/cases/C/forces/hoist", "/forces/2/template"
  std::string shown;                 // pointer to print instead of `resolved` ("" keeps it)
  std::string note;                  // "pattern instance i=3": printed with the error
  // A pattern instance's name and its template's ("m3", "m${i}"): messages name
  // the template, so one problem of every instance is one line.
  std::string name, template_name;
};

class Diagnostics {
 public:
  void error(std::string pointer, std::string message, std::string found = {},
             std::string expected = {});
  void add(const Diagnostic& d) {  // tagged with the current case unless it has one
    items_.push_back(d);
    if (items_.back().case_name.empty()) items_.back().case_name = case_;
  }
  // An error whose pointer is into the text as written (a pattern's template, a
  // case's patch), not into the resolved scene; `note` names a pattern instance.
  void error_as_written(std::string pointer, std::string message, std::string found = {},
                        std::string expected = {}, std::string note = {});
  // An error at a known position in the text (a JSON syntax error).
  void error_at(SourcePos pos, std::string message, std::string pointer = {});
  bool ok() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  // Case name put on every diagnostic added from now on ("" for the base scene).
  void set_case(std::string name) { case_ = std::move(name); }
  // Origins of the resolved scene's items (set by apply_case), used by format().
  void set_origins(std::vector<Origin> o) { origins_ = std::move(o); }
  const std::vector<Origin>& origins() const { return origins_; }

  // "file:line:col: error: /bodies/0/mass: ... (found -5; expected a number > 0)".
  // Pointers are looked up in `map`; for a case, first under /cases/NAME.
  std::string format(const std::string& file, const SourceMap& map) const;
  // One line per diagnostic, as format() writes it but without the "[case X] "
  // tag (grouping by case is the caller's: format_by_case).
  std::vector<std::string> lines(const std::string& file, const SourceMap& map) const;
  // The lines of format(), in parts (the Python module's exception carries them).
  struct Reported {
    std::string case_name;  // "" for the base scene
    std::string pointer;    // as printed (where it was written, for a case's patch or a pattern)
    SourcePos pos;          // as printed; line 0 where unknown
    std::string message;    // as printed after the pointer: "... (found X; expected Y)"
    std::string note;       // "pattern instance i=3", as printed in parentheses
    std::string text;       // the whole line of format()
  };
  std::vector<Reported> reported(const std::string& file, const SourceMap& map) const;

 private:
  struct Line {
    std::string where, note, what;  // "file:l:c: error: [case] /pointer: ", which instance, the problem
    std::string shown;              // the pointer printed
    SourcePos pos;                  // the position printed
    std::string case_name;
  };
  // The lines, one problem at one written place once, with the notes of its instances merged.
  std::vector<std::pair<Line, std::string>> merged(const std::string& file, const SourceMap& map,
                                                   bool with_case) const;
  Line line(const Diagnostic& d, const std::string& file, const SourceMap& map, bool with_case) const;
  std::vector<std::string> merged_lines(const std::string& file, const SourceMap& map, bool with_case) const;
  std::vector<Diagnostic> items_;
  std::string case_;
  std::vector<Origin> origins_;
};

// The diagnostics of several configurations of one scene (the base scene "",
// then its cases), each problem written once: a problem common to several
// configurations names them ("[cases A, B]", "[the base scene and all 6 cases]").
std::string format_by_case(const std::vector<std::pair<std::string, Diagnostics>>& runs, const std::string& file,
                           const SourceMap& map);

// Closest candidate by edit distance, or "" if none is plausibly meant.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

// JSON pointer escaping of one reference token (RFC 6901).
std::string pointer_token(const std::string& key);

}  // namespace offdyn
