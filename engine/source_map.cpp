// A tolerant scanner that records where each JSON value starts. It runs only
// after nlohmann::json accepted the text, so it can assume well-formed input
// (with // and /* */ comments) and never needs to report errors itself.
#include <string>

#include "engine/diagnostics.hpp"

namespace offdyn {
namespace {

class Scanner {
 public:
  Scanner(const std::string& text, std::unordered_map<std::string, SourcePos>& out,
          std::vector<std::pair<std::string, SourcePos>>& duplicates)
      : s_(text), out_(out), dup_(duplicates) {}

  void run() {
    skip();
    value("");
  }

 private:
  const std::string& s_;
  std::unordered_map<std::string, SourcePos>& out_;
  std::vector<std::pair<std::string, SourcePos>>& dup_;
  std::size_t i_ = 0;
  int line_ = 1, col_ = 1;

  bool at_end() const { return i_ >= s_.size(); }
  void advance() {
    if (s_[i_] == '\n') ++line_, col_ = 1;
    else ++col_;
    ++i_;
  }
  void skip() {  // whitespace and comments
    while (!at_end()) {
      const char c = s_[i_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        advance();
      } else if (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '/') {
        while (!at_end() && s_[i_] != '\n') advance();
      } else if (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '*') {
        advance(), advance();
        while (!at_end() && !(s_[i_] == '*' && i_ + 1 < s_.size() && s_[i_ + 1] == '/')) advance();
        if (!at_end()) advance(), advance();
      } else {
        return;
      }
    }
  }
  std::string string_literal() {  // at the opening quote; returns the raw content
    std::string out;
    advance();
    while (!at_end() && s_[i_] != '"') {
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) {
        advance();
        const char e = s_[i_];
        out += (e == 'n' ? '\n' : e == 't' ? '\t' : e);
      } else {
        out += s_[i_];
      }
      advance();
    }
    if (!at_end()) advance();
    return out;
  }
  void value(const std::string& pointer) {
    if (at_end()) return;
    out_[pointer] = {line_, col_};
    const char c = s_[i_];
    if (c == '{') {
      advance();
      skip();
      while (!at_end() && s_[i_] != '}') {
        if (s_[i_] != '"') { advance(); continue; }
        const SourcePos key_pos{line_, col_};
        const std::string key = string_literal();
        skip();
        if (!at_end() && s_[i_] == ':') advance();
        skip();
        const std::string child = pointer + "/" + pointer_token(key);
        if (out_.count(child)) dup_.push_back({child, key_pos});
        value(child);
        skip();
        if (!at_end() && s_[i_] == ',') advance(), skip();
      }
      if (!at_end()) advance();
    } else if (c == '[') {
      advance();
      skip();
      for (int k = 0; !at_end() && s_[i_] != ']'; ++k) {
        value(pointer + "/" + std::to_string(k));
        skip();
        if (!at_end() && s_[i_] == ',') advance(), skip();
      }
      if (!at_end()) advance();
    } else if (c == '"') {
      string_literal();
    } else {
      while (!at_end() && std::string_view(",]} \t\r\n/").find(s_[i_]) == std::string_view::npos)
        advance();
    }
  }
};

}  // namespace

SourceMap SourceMap::build(const std::string& text) {
  SourceMap map;
  Scanner(text, map.positions_, map.duplicates_).run();
  return map;
}

SourcePos SourceMap::find_exact(const std::string& pointer) const {
  auto it = positions_.find(pointer);
  return it == positions_.end() ? SourcePos{} : it->second;
}

SourcePos SourceMap::find(const std::string& pointer) const {
  std::string p = pointer;
  for (;;) {
    auto it = positions_.find(p);
    if (it != positions_.end()) return it->second;
    if (p.empty()) return {};
    p.erase(p.rfind('/'));
  }
}

}  // namespace offdyn
