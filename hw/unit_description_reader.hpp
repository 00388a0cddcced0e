#pragma once
// Strict reading of YAML maps for description files: every value is checked for type and range,
// every key the schema does not know is an error, and every problem becomes one line
// "FILE:LINE: key 'a.b[2].c': value 'X': expected ..." collected in a Diagnostics so a file's
// errors are reported together. Only this file and its .cpp see yaml-cpp's exceptions' types.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sched/time.hpp"

namespace procam::hw {

class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}

  // `subject` is "key 'PATH'" or another short noun; `problem` is "value 'X'", "missing", ...
  void add(const YAML::Mark& mark, const std::string& subject, const std::string& problem,
           const std::string& expected);
  void addAt(int line, const std::string& subject, const std::string& problem,
             const std::string& expected);
  bool empty() const { return lines_.empty(); }
  std::size_t count() const { return lines_.size(); }
  // All lines, one per problem, in file order.
  std::string text() const;
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<std::pair<int, std::string>> lines_;  // (line, message) to sort by line
};

// How a value looks in a message: the scalar's text, or a word for other node kinds.
std::string describeValue(const YAML::Node& node);
std::string formatNumber(double v);

// One YAML map being read. Each getter looks a key up (remembering it as known), checks its
// value and stores it in `out`, leaving `out` (the default) alone when the key is absent or wrong.
// finish() then reports the keys nobody asked for.
class MapReader {
 public:
  // `path` names the map in messages ("" for the root, "cameras[1]"); `mark` is where to point
  // when the map itself is wrong or a required key is missing from it.
  MapReader(Diagnostics& diag, const YAML::Node& node, std::string path, YAML::Mark mark);

  bool isMap() const { return is_map_; }
  YAML::Mark mark() const { return mark_; }
  std::string keyPath(std::string_view key) const;
  Diagnostics& diagnostics() { return diag_; }

  // The value node of `key` or nullopt when absent; reports "missing" when required.
  std::optional<YAML::Node> find(std::string_view key, bool required = false,
                                 std::string_view expected_when_missing = "");
  YAML::Mark keyMark(std::string_view key) const;
  bool has(std::string_view key) const { return entry(key) != nullptr; }

  // Each returns true when the key was present and its value accepted.
  bool integer(std::string_view key, int& out, int lo, int hi, bool required = false);
  bool number(std::string_view key, double& out, double lo, double hi, bool required = false);
  // Microseconds in the file (key ends in _us), integer nanoseconds in memory.
  bool micros(std::string_view key, sched::Nanos& out, double lo_us, double hi_us,
              bool required = false);
  bool boolean(std::string_view key, bool& out, bool required = false);
  // Any scalar, as written. `expected` says what a good value looks like (for messages).
  bool string(std::string_view key, std::string& out, std::string_view expected,
              bool required = false);
  bool choice(std::string_view key, std::string& out, const std::vector<std::string>& allowed,
              bool required = false);
  // A list of exactly N numbers in [lo, hi].
  bool numbers(std::string_view key, double* out, std::size_t n, double lo, double hi,
               bool required = false);

  // Reports a value of `key` that passed its own checks but breaks a rule involving others.
  void reject(std::string_view key, const std::string& expected);

  // Unknown keys and keys given twice.
  void finish();

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };
  const Entry* entry(std::string_view key) const;
  void wrong(std::string_view key, const YAML::Node& value, const std::string& expected);
  std::optional<YAML::Node> scalarOf(std::string_view key, bool required,
                                     const std::string& expected);

  Diagnostics& diag_;
  std::string path_;
  YAML::Mark mark_;
  bool is_map_ = false;
  std::vector<Entry> entries_;
  std::vector<std::string> known_;
};

// Checks a list node; reports at `mark` when it is something else. Null (an empty value) is an
// empty list.
bool isListOrReport(Diagnostics& diag, const YAML::Node& node, const std::string& path,
                    YAML::Mark mark, const std::string& expected);

}  // namespace procam::hw
