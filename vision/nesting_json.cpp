// The JSON depth scanner: '[' and '{' open a level where a value starts; strings (with their
// escapes, ending at the line end at the latest, as both parsers refuse a raw line break in one)
// and comments ("//", "/* */", which OpenCV allows) hide what they hold. A key is a string too;
// OpenCV's JSON parser ends a key at its first '"' whatever precedes it, tinygltf's (nlohmann)
// reads escapes in keys as in any string, so the scanner does whichever the guarded parser does.
// Malformed text is read on one character at a time.
#include <vector>

#include "vision/nesting_depth.hpp"

namespace procam::vision {
namespace {

enum class JsonStep { kValue, kAfter, kFirst, kKey, kDone };

class JsonScanner {
 public:
  JsonScanner(std::string_view text, int limit, bool escaped_keys)
      : t_(text), limit_(limit), escaped_keys_(escaped_keys) {}

  NestingScan run() {
    if (t_.starts_with("\xEF\xBB\xBF")) p_ = 3;
    JsonStep next = JsonStep::kValue;
    while (next != JsonStep::kDone && !out_.tooDeep()) {
      skipGap();
      if (p_ >= t_.size()) break;
      switch (next) {
        case JsonStep::kValue:
          next = value();
          break;
        case JsonStep::kAfter:
          next = after();
          break;
        case JsonStep::kFirst:
          next = first();
          break;
        case JsonStep::kKey:
          next = key();
          break;
        case JsonStep::kDone:
          break;
      }
    }
    return out_;
  }

 private:
  char at(std::size_t i) const { return i < t_.size() ? t_[i] : '\0'; }
  char cur() const { return at(p_); }
  bool inMap() const { return !maps_.empty() && maps_.back(); }

  void step() {
    if (cur() == '\n') ++line_;
    ++p_;
  }
  void skipGap() {
    for (;;) {
      const char c = cur();
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        step();
      } else if (c == '/' && at(p_ + 1) == '/') {
        while (p_ < t_.size() && cur() != '\n') ++p_;
      } else if (c == '/' && at(p_ + 1) == '*') {
        p_ += 2;
        while (p_ < t_.size() && !(cur() == '*' && at(p_ + 1) == '/')) step();
        p_ += 2;
      } else {
        return;
      }
    }
  }
  void skipString(bool escapes) {
    ++p_;
    while (p_ < t_.size() && cur() != '\n') {
      if (escapes && cur() == '\\' && at(p_ + 1) != '\n') {
        p_ += 2;
      } else if (cur() == '"') {
        ++p_;
        return;
      } else {
        ++p_;
      }
    }
  }
  bool push(bool map) {
    maps_.push_back(map);
    const int depth = static_cast<int>(maps_.size());
    if (depth > out_.depth) out_.depth = depth;
    if (depth > limit_) out_.line = line_;
    return depth <= limit_;
  }
  bool close() {
    const char c = cur();
    if (c != ']' && c != '}') return false;
    ++p_;
    if (!maps_.empty()) maps_.pop_back();
    return true;
  }

  JsonStep value() {
    const char c = cur();
    if (c == '[' || c == '{') {
      ++p_;
      return push(c == '{') ? JsonStep::kFirst : JsonStep::kDone;
    }
    if (c == '"') {
      skipString(true);
      return JsonStep::kAfter;
    }
    // A number, true, false, null or (malformed) anything else: one token.
    const std::size_t from = p_;
    while (p_ < t_.size() &&
           std::string_view(" \t\r\n,:[]{}\"/").find(cur()) == std::string_view::npos)
      ++p_;
    if (p_ == from && !close()) step();
    return JsonStep::kAfter;
  }

  JsonStep after() {
    if (cur() == ',') {
      ++p_;
      return inMap() ? JsonStep::kKey : JsonStep::kValue;
    }
    if (!close()) return JsonStep::kValue;  // malformed: read it as the next value
    return JsonStep::kAfter;
  }

  JsonStep first() {
    if (close()) return JsonStep::kAfter;
    return inMap() ? JsonStep::kKey : JsonStep::kValue;
  }

  JsonStep key() {
    if (cur() != '"') return close() ? JsonStep::kAfter : JsonStep::kValue;
    skipString(escaped_keys_);
    skipGap();
    if (cur() == ':') ++p_;
    return JsonStep::kValue;
  }

  std::string_view t_;
  int limit_;
  bool escaped_keys_;
  std::size_t p_ = 0;
  int line_ = 1;
  std::vector<bool> maps_;
  NestingScan out_;
};

}  // namespace

NestingScan scanJsonNesting(std::string_view text, int limit, bool escaped_keys) {
  return JsonScanner(text, limit, escaped_keys).run();
}

}  // namespace procam::vision
