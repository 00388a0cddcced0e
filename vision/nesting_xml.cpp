// The XML depth scanner: each opening tag (<name ...>) opens a level, its closing tag (</name>)
// ends one, an empty tag (<name/>) neither. A tag runs to the first '>' outside its quoted
// attribute values; comments (<!-- -->), the declaration (<?xml ?>) and other declarations
// (<!DOCTYPE ...>, with nested <...>) hold no tags. Text between tags needs no care: OpenCV
// refuses a '<' inside a string of its XML, so any '<' there starts a tag or an error.
#include "vision/nesting_depth.hpp"

namespace procam::vision {
namespace {

class XmlScanner {
 public:
  XmlScanner(std::string_view text, int limit) : t_(text), limit_(limit) {}

  NestingScan run() {
    while (p_ < t_.size() && !out_.tooDeep()) {
      if (cur() != '<') {
        step();
      } else if (t_.substr(p_, 4) == "<!--") {
        skipPast("-->");
      } else if (at(p_ + 1) == '?') {
        skipTag();
      } else if (at(p_ + 1) == '!') {
        skipDeclaration();
      } else if (at(p_ + 1) == '/') {
        skipTag();
        if (depth_ > 0) --depth_;
      } else if (isNameStart(at(p_ + 1))) {
        const int line = line_;
        if (!skipTag()) open(line);
      } else {
        step();  // a '<' that starts no tag
      }
    }
    return out_;
  }

 private:
  static bool isNameStart(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  }
  char at(std::size_t i) const { return i < t_.size() ? t_[i] : '\0'; }
  char cur() const { return at(p_); }
  void step() {
    if (cur() == '\n') ++line_;
    ++p_;
  }
  void skipPast(std::string_view end) {
    while (p_ < t_.size() && t_.substr(p_, end.size()) != end) step();
    p_ += end.size();
  }
  // From '<' past its '>'; whether it was an empty tag ("/>").
  bool skipTag() {
    char last = '\0';
    step();
    while (p_ < t_.size()) {
      const char c = cur();
      if (c == '>') {
        ++p_;
        return last == '/';
      }
      if (c == '"' || c == '\'') {
        step();
        while (p_ < t_.size() && cur() != c) step();
      }
      last = c;
      step();
    }
    return false;
  }
  void skipDeclaration() {
    int level = 0;
    while (p_ < t_.size()) {
      const char c = cur();
      step();
      if (c == '<') ++level;
      if (c == '>' && --level == 0) return;
    }
  }
  void open(int line) {
    ++depth_;
    if (depth_ > out_.depth) out_.depth = depth_;
    if (depth_ > limit_) out_.line = line;
  }

  std::string_view t_;
  int limit_;
  std::size_t p_ = 0;
  int line_ = 1;
  int depth_ = 0;
  NestingScan out_;
};

}  // namespace

NestingScan scanXmlNesting(std::string_view text, int limit) {
  return XmlScanner(text, limit).run();
}

}  // namespace procam::vision
