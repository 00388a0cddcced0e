// The YAML depth scanner: OpenCV's FileStorage YAML grammar (persistence_yml.cpp, 4.x) replayed
// with a stack instead of recursion. Where that grammar and YAML 1.2 (yaml-cpp's) part ways the
// scanner takes the reading that opens more levels, and where OpenCV would stop with a syntax
// error it reads on leniently, so on any text OpenCV accepts it sees exactly OpenCV's levels and
// on others it can only count more. The details that matter, each from OpenCV's parser:
//  - '[' and '{' open a level only where a value starts: after indentation, "- ", a key's ':',
//    a tag ("!!opencv-matrix") or an anchor, and inside a flow after '[', '{' or ','.
//  - A block key runs up to the first ':' on its line whatever it holds (quotes, brackets), and
//    so does a key inside '{...}'; a plain value in block context that reaches a ':' is a key,
//    so "a: b: c" nests two maps.
//  - Quoted strings end at their closing quote or at the line end ('' and \" are escapes).
//  - '#' starts a comment only where a token may start; a value in a list after ", ]" ends the
//    list that holds it without consuming the ']'.
//  - After a finished root OpenCV skips three characters (expecting "..." or "---") and reads on
//    from there, and loops forever when what comes next starts with '-' but not "---" (reported
//    as stall_line); inside a root list at column 0, "---" is three nested lists.
#include <vector>

#include "vision/nesting_depth.hpp"

namespace procam::vision {
namespace {

enum class YamlLevel { kFlowSeq, kFlowMap, kBlockSeq, kBlockMap };
struct YamlOpen {
  YamlLevel level;
  int indent;
};
enum class YamlStep { kValue, kAfter, kFlowFirst, kFlowNext, kDone };

class YamlScanner {
 public:
  YamlScanner(std::string_view text, int limit) : t_(text), limit_(limit) {}

  NestingScan run() {
    if (t_.starts_with("\xEF\xBB\xBF")) p_ = line_start_ = 3;
    YamlStep next = startDocument();
    while (next != YamlStep::kDone && !out_.tooDeep()) {
      switch (next) {
        case YamlStep::kValue:
          next = value();
          break;
        case YamlStep::kAfter:
          next = after();
          break;
        case YamlStep::kFlowFirst:
          next = flowFirst();
          break;
        case YamlStep::kFlowNext:
          next = flowNext();
          break;
        case YamlStep::kDone:
          break;
      }
    }
    return out_;
  }

 private:
  static bool isFlow(YamlLevel l) { return l == YamlLevel::kFlowSeq || l == YamlLevel::kFlowMap; }
  // OpenCV ends every scalar and key at a character below ' ' (line ends, tabs, the end).
  static bool isControl(char c) { return static_cast<unsigned char>(c) < 0x20; }
  static bool isDigit(char c) { return c >= '0' && c <= '9'; }

  char at(std::size_t i) const { return i < t_.size() ? t_[i] : '\0'; }
  char cur() const { return at(p_); }
  bool eof() const { return p_ >= t_.size(); }
  int col() const { return static_cast<int>(p_ - line_start_); }
  bool flowContext() const { return !stack_.empty() && isFlow(stack_.back().level); }
  // '-' followed by a digit or '.' is a number to OpenCV, anything else a list entry.
  bool isDash() const { return cur() == '-' && !isDigit(at(p_ + 1)) && at(p_ + 1) != '.'; }

  bool push(YamlLevel level, int indent) {
    stack_.push_back({level, indent});
    const int depth = static_cast<int>(stack_.size());
    if (depth > out_.depth) out_.depth = depth;
    if (depth > limit_) out_.line = line_;
    return depth <= limit_;
  }

  void skipToLineEnd() {
    while (!eof() && cur() != '\n') ++p_;
  }
  void skipBlanks() {
    while (cur() == ' ' || cur() == '\t' || cur() == '\r') ++p_;
  }
  // Spaces, comments and line ends up to the next token; whether a line end was crossed.
  bool skipGap() {
    bool crossed = false;
    for (;;) {
      skipBlanks();
      if (cur() == '#') skipToLineEnd();
      if (eof() || cur() != '\n') return crossed;
      ++p_;
      ++line_;
      line_start_ = p_;
      crossed = true;
    }
  }
  bool onlyIndentBefore() const {
    for (std::size_t i = line_start_; i < p_; ++i)
      if (t_[i] != ' ' && t_[i] != '\t') return false;
    return true;
  }
  bool atMarker(std::string_view marker) const {
    const char after = at(p_ + 3);
    return col() == 0 && t_.substr(p_, 3) == marker && (after == ' ' || isControl(after));
  }

  void skipQuoted() {
    const char q = cur();
    ++p_;
    while (!eof() && cur() != '\n') {
      const char c = cur();
      if (q == '\'' && c == '\'') {
        if (at(p_ + 1) != '\'') {
          ++p_;
          return;
        }
        p_ += 2;
      } else if (q == '"' && c == '\\') {
        p_ += at(p_ + 1) == '\n' ? 1 : 2;
      } else {
        ++p_;
        if (q == '"' && c == '"') return;
      }
    }
  }
  void skipPlainInFlow() {
    while (!isControl(cur()) && cur() != ',' && cur() != ']' && cur() != '}') ++p_;
  }
  // To the first ':' of the line and past it, as OpenCV reads a key; stays put without one.
  // The stop found is kept: entries of a long line without ':' ("{a, b, c, ...}") would each
  // scan to its end again.
  bool skipKey() {
    if (!(key_from_ <= p_ && p_ <= key_stop_)) {
      key_from_ = p_;
      key_stop_ = p_;
      while (!isControl(at(key_stop_)) && at(key_stop_) != ':') ++key_stop_;
    }
    if (at(key_stop_) != ':') return false;
    p_ = key_stop_ + 1;
    return true;
  }
  // A literal or folded block ('|', '>'): its lines are those indented past the collection
  // that holds it, and blank ones; leaves the position at the start of the first other line.
  void skipBlockScalar() {
    const int parent = stack_.empty() ? -1 : stack_.back().indent;
    skipToLineEnd();
    while (!eof()) {
      ++p_;  // the line end
      ++line_;
      line_start_ = p_;
      std::size_t q = p_;
      while (at(q) == ' ') ++q;
      const bool blank = q >= t_.size() || at(q) == '\n' || at(q) == '\r';
      if (!blank && static_cast<int>(q - line_start_) <= parent) return;
      skipToLineEnd();
    }
  }

  // The start of the text (OpenCV's parse, first pass): directives, then "---" or a root.
  YamlStep startDocument() { return document(/*after_one=*/false); }

  // Directives, then "---" and a root. After a finished document (`after_one`) a '-' there is
  // the text OpenCV loops on; otherwise what follows is a root without "---" (after one, OpenCV
  // refuses it: read on as a new root).
  YamlStep document(bool after_one) {
    for (;;) {
      skipGap();
      if (eof()) return YamlStep::kDone;
      if (cur() == '%') {
        skipToLineEnd();
        continue;
      }
      if (t_.substr(p_, 3) == "---") {
        p_ += 3;
        return rootValue();
      }
      if (after_one && cur() == '-') {
        out_.stall_line = line_;
        return YamlStep::kDone;
      }
      return YamlStep::kValue;
    }
  }

  // After "---": a root, or "..." for none. Directives are no longer skipped here: to OpenCV a
  // '%' now starts plain text (and "%a: [" a map).
  YamlStep rootValue() {
    skipGap();
    if (eof()) return YamlStep::kDone;
    if (t_.substr(p_, 3) != "...") return YamlStep::kValue;
    p_ += 3;
    return nextDocument();
  }

  // Where a value may start, after a key's ':', a "- ", a tag or an anchor. In block context a
  // value on a later line belongs to the entry only when indented past it (or, as YAML allows, a
  // list at its key's own indent); otherwise the entry's value is empty.
  YamlStep valueStart() {
    const bool crossed = skipGap();
    if (eof()) return YamlStep::kDone;
    if (!crossed || stack_.empty() || flowContext()) return YamlStep::kValue;
    const YamlOpen& top = stack_.back();
    if (col() > top.indent) return YamlStep::kValue;
    const char after_dash = at(p_ + 1);
    if (col() == top.indent && top.level == YamlLevel::kBlockMap && cur() == '-' &&
        (after_dash == ' ' || isControl(after_dash)))
      return YamlStep::kValue;
    return YamlStep::kAfter;
  }

  YamlStep value() {
    const char c = cur();
    const int start = col();
    if (isControl(c)) {  // a character OpenCV refuses: step over it
      ++p_;
      return YamlStep::kAfter;
    }
    if (c == '!' || c == '&') {  // a tag or an anchor: the value follows it
      while (!isControl(cur()) && cur() != ' ') ++p_;
      return valueStart();
    }
    if (c == '[' || c == '{') {
      ++p_;
      return push(c == '[' ? YamlLevel::kFlowSeq : YamlLevel::kFlowMap, start)
                 ? YamlStep::kFlowFirst
                 : YamlStep::kDone;
    }
    if (c == '\'' || c == '"') {
      skipQuoted();
      if (flowContext()) return YamlStep::kAfter;
      skipBlanks();
      if (cur() != ':') return YamlStep::kAfter;
      // A quoted key starting a map (YAML's reading; OpenCV refuses it).
      if (!push(YamlLevel::kBlockMap, start)) return YamlStep::kDone;
      ++p_;
      return valueStart();
    }
    if (flowContext()) {
      skipPlainInFlow();
      return YamlStep::kAfter;
    }
    if (isDash()) {
      if (!push(YamlLevel::kBlockSeq, start)) return YamlStep::kDone;
      ++p_;
      return valueStart();
    }
    if (c == '|' || c == '>') {
      skipBlockScalar();
      return YamlStep::kAfter;
    }
    if (skipKey()) return push(YamlLevel::kBlockMap, start) ? valueStart() : YamlStep::kDone;
    skipToLineEnd();  // plain text to the line end
    return YamlStep::kAfter;
  }

  YamlStep after() {
    if (flowContext()) {
      skipGap();
      if (eof()) return YamlStep::kDone;
      const char c = cur();
      ++p_;
      if (c == ',') return YamlStep::kFlowNext;
      if (c == ']' || c == '}') {
        stack_.pop_back();
        return YamlStep::kAfter;
      }
      skipPlainInFlow();  // text after a finished value: refused by OpenCV, read on as plain
      return YamlStep::kAfter;
    }
    if (stack_.empty()) {
      skipGap();
      return eof() ? YamlStep::kDone : afterRoot();
    }
    // The value's line must end here; what OpenCV would refuse after it is passed over.
    skipBlanks();
    if (!eof() && cur() != '\n' && cur() != '#' && !onlyIndentBefore()) skipToLineEnd();
    for (;;) {
      skipGap();
      if (eof()) return YamlStep::kDone;
      const int c = col();
      const bool root_list =
          stack_.front().level == YamlLevel::kBlockSeq && stack_.front().indent == 0;
      if (atMarker("...")) {  // ends the root: OpenCV steps over it and reads on
        stack_.clear();
        p_ += 3;
        return nextDocument();
      }
      if (atMarker("---") && !root_list) {  // OpenCV refuses it under a map; YAML starts anew
        stack_.clear();
        p_ += 3;
        return rootValue();
      }
      while (!stack_.empty() && c < stack_.back().indent) stack_.pop_back();
      if (stack_.empty()) return afterRoot();
      const YamlOpen& top = stack_.back();
      if (c > top.indent) {  // a continuation line (YAML's multi-line plain text)
        skipToLineEnd();
        continue;
      }
      if (top.level == YamlLevel::kBlockSeq) {
        if (cur() == '-') {  // OpenCV takes any '-' here for the entry's, "-5" too
          ++p_;
          return valueStart();
        }
        stack_.pop_back();  // a list at its key's indent ends where the next key starts
        if (stack_.empty()) return afterRoot();
        continue;
      }
      if (skipKey()) return valueStart();
      skipToLineEnd();  // a map line without ':'
    }
  }

  // OpenCV steps three characters past a finished root (the "..." it expects) and goes on with
  // the next document from there.
  YamlStep afterRoot() {
    for (int i = 0; i < 3 && !eof() && cur() != '\n'; ++i) ++p_;
    return nextDocument();
  }

  // What OpenCV accepts after a finished document: directives, then "---" and the next root.
  YamlStep nextDocument() { return document(/*after_one=*/true); }

  YamlStep flowFirst() {
    skipGap();
    if (eof()) return YamlStep::kDone;
    if (cur() == ']' || cur() == '}') {
      ++p_;
      stack_.pop_back();
      return YamlStep::kAfter;
    }
    return flowEntry();
  }

  YamlStep flowNext() {
    skipGap();
    if (eof()) return YamlStep::kDone;
    if (stack_.back().level == YamlLevel::kFlowSeq && cur() == ']') {
      stack_.pop_back();  // "[a, ]": OpenCV ends the list and leaves the ']' to the level above
      return YamlStep::kAfter;
    }
    return flowEntry();
  }

  YamlStep flowEntry() {
    if (stack_.back().level == YamlLevel::kFlowSeq) return YamlStep::kValue;
    if (skipKey()) return valueStart();
    // A key without ':' on its line ("{a, b}" in YAML): read as plain text.
    if (isControl(cur())) ++p_;
    skipPlainInFlow();
    return YamlStep::kAfter;
  }

  std::string_view t_;
  int limit_;
  std::size_t p_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 1;
  std::vector<YamlOpen> stack_;
  // The last key scan: from key_from_, the first ':' or line end is at key_stop_.
  std::size_t key_from_ = 1;
  std::size_t key_stop_ = 0;
  NestingScan out_;
};

}  // namespace

NestingScan scanYamlNesting(std::string_view text, int limit) {
  return YamlScanner(text, limit).run();
}

}  // namespace procam::vision
