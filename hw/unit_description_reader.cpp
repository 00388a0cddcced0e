#include "hw/unit_description_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "vision/printable_text.hpp"

namespace procam::hw {
namespace {

// A quoted scalar ("60") is a string to YAML; numbers and booleans must be written plain so
// that a quoted value never passes as a number by accident.
bool isPlain(const YAML::Node& node) {
  return node.Tag() == "?";
}

std::optional<long long> parseInteger(const std::string& s) {
  long long v = 0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || first == last) return std::nullopt;
  return v;
}

std::optional<double> parseNumber(const std::string& s) {
  double v = 0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || first == last || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string rangeText(double lo, double hi) {
  return formatNumber(lo) + " to " + formatNumber(hi);
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out;
}

}  // namespace

void Diagnostics::add(const YAML::Mark& mark, const std::string& subject,
                      const std::string& problem, const std::string& expected) {
  addAt(mark.is_null() ? 1 : mark.line + 1, subject, problem, expected);
}

void Diagnostics::addAt(int line, const std::string& subject, const std::string& problem,
                        const std::string& expected) {
  // Keys and values come from the file: shown printable, never as terminal controls.
  lines_.emplace_back(line, vision::printable(file_ + ":" + std::to_string(line) + ": " + subject +
                                              ": " + problem + ": expected " + expected));
}

std::string Diagnostics::text() const {
  auto sorted = lines_;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out;
  for (std::size_t i = 0; i < sorted.size(); ++i) out += (i ? "\n" : "") + sorted[i].second;
  return out;
}

std::string describeValue(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      std::string s = node.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      // Shown quoted when quoted in the file: "60" is a string, and the message should say so.
      return node.Tag() == "!" ? "value '\"" + s + "\"'" : "value '" + s + "'";
    }
    case YAML::NodeType::Sequence:
      return "value (a list)";
    case YAML::NodeType::Map:
      return "value (a map)";
    case YAML::NodeType::Null:
      return "value (empty)";
    case YAML::NodeType::Undefined:
      break;
  }
  return "value (undefined)";
}

std::string formatNumber(double v) {
  char buf[64];
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

MapReader::MapReader(Diagnostics& diag, const YAML::Node& node, std::string path, YAML::Mark mark)
    : diag_(diag), path_(std::move(path)), mark_(mark) {
  is_map_ = node.IsMap();
  if (!is_map_) {
    const std::string subject = path_.empty() ? "document" : "key '" + path_ + "'";
    diag_.add(mark_, subject, describeValue(node), "a map of settings");
    return;
  }
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) {
      diag_.add(it->first.Mark(), path_.empty() ? "document" : "key '" + path_ + "'",
                describeValue(it->first) + " as a key", "plain names as keys");
      continue;
    }
    const std::string key = it->first.Scalar();
    if (!seen.insert(key).second) {
      diag_.add(it->first.Mark(), "key '" + keyPath(key) + "'", "given twice",
                "each key once in a map");
      continue;
    }
    entries_.push_back(Entry{key, it->first, it->second});
  }
}

std::string MapReader::keyPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const MapReader::Entry* MapReader::entry(std::string_view key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}

YAML::Mark MapReader::keyMark(std::string_view key) const {
  const Entry* e = entry(key);
  return e ? e->key_node.Mark() : mark_;
}

std::optional<YAML::Node> MapReader::find(std::string_view key, bool required,
                                          std::string_view expected_when_missing) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  if (!is_map_) return std::nullopt;
  const Entry* e = entry(key);
  if (!e) {
    if (required)
      diag_.add(mark_, "key '" + keyPath(key) + "'", "missing", std::string(expected_when_missing));
    return std::nullopt;
  }
  return e->value;
}

void MapReader::wrong(std::string_view key, const YAML::Node& value, const std::string& expected) {
  diag_.add(keyMark(key), "key '" + keyPath(key) + "'", describeValue(value), expected);
}

void MapReader::reject(std::string_view key, const std::string& expected) {
  const Entry* e = entry(key);
  const YAML::Node value = e ? e->value : YAML::Node();
  diag_.add(keyMark(key), "key '" + keyPath(key) + "'",
            e ? describeValue(value) : std::string("missing"), expected);
}

std::optional<YAML::Node> MapReader::scalarOf(std::string_view key, bool required,
                                              const std::string& expected) {
  auto v = find(key, required, expected);
  if (!v) return std::nullopt;
  if (!v->IsScalar()) {
    wrong(key, *v, expected);
    return std::nullopt;
  }
  return v;
}

bool MapReader::integer(std::string_view key, int& out, int lo, int hi, bool required) {
  const std::string expected = "an integer " + rangeText(lo, hi);
  auto v = scalarOf(key, required, expected);
  if (!v) return false;
  const auto parsed = isPlain(*v) ? parseInteger(v->Scalar()) : std::nullopt;
  if (!parsed || *parsed < lo || *parsed > hi) {
    wrong(key, *v, expected);
    return false;
  }
  out = static_cast<int>(*parsed);
  return true;
}

bool MapReader::number(std::string_view key, double& out, double lo, double hi, bool required) {
  const std::string expected = "a number " + rangeText(lo, hi);
  auto v = scalarOf(key, required, expected);
  if (!v) return false;
  const auto parsed = isPlain(*v) ? parseNumber(v->Scalar()) : std::nullopt;
  if (!parsed || *parsed < lo || *parsed > hi) {
    wrong(key, *v, expected);
    return false;
  }
  out = *parsed;
  return true;
}

bool MapReader::micros(std::string_view key, sched::Nanos& out, double lo_us, double hi_us,
                       bool required) {
  const std::string expected = "microseconds " + rangeText(lo_us, hi_us) + " (a plain number)";
  auto v = scalarOf(key, required, expected);
  if (!v) return false;
  const auto parsed = isPlain(*v) ? parseNumber(v->Scalar()) : std::nullopt;
  if (!parsed || *parsed < lo_us || *parsed > hi_us) {
    wrong(key, *v, expected);
    return false;
  }
  out = sched::Nanos(std::llround(*parsed * 1000.0));
  return true;
}

bool MapReader::boolean(std::string_view key, bool& out, bool required) {
  const std::string expected = "true or false";
  auto v = scalarOf(key, required, expected);
  if (!v) return false;
  const std::string& s = v->Scalar();
  if (isPlain(*v) && (s == "true" || s == "True" || s == "TRUE")) {
    out = true;
    return true;
  }
  if (isPlain(*v) && (s == "false" || s == "False" || s == "FALSE")) {
    out = false;
    return true;
  }
  wrong(key, *v, expected);
  return false;
}

bool MapReader::string(std::string_view key, std::string& out, std::string_view expected,
                       bool required) {
  auto v = scalarOf(key, required, std::string(expected));
  if (!v) return false;
  out = v->Scalar();
  return true;
}

bool MapReader::choice(std::string_view key, std::string& out,
                       const std::vector<std::string>& allowed, bool required) {
  const std::string expected = "one of " + joined(allowed);
  auto v = scalarOf(key, required, expected);
  if (!v) return false;
  if (std::find(allowed.begin(), allowed.end(), v->Scalar()) == allowed.end()) {
    wrong(key, *v, expected);
    return false;
  }
  out = v->Scalar();
  return true;
}

bool MapReader::numbers(std::string_view key, double* out, std::size_t n, double lo, double hi,
                        bool required) {
  const std::string expected =
      "a list of " + std::to_string(n) + " numbers, each " + rangeText(lo, hi);
  auto v = find(key, required, expected);
  if (!v) return false;
  if (!v->IsSequence() || v->size() != n) {
    wrong(key, *v, expected);
    return false;
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < n; ++i) {
    const YAML::Node item = (*v)[i];
    const auto parsed =
        item.IsScalar() && isPlain(item) ? parseNumber(item.Scalar()) : std::nullopt;
    if (!parsed || *parsed < lo || *parsed > hi) {
      diag_.add(item.Mark().is_null() ? keyMark(key) : item.Mark(),
                "key '" + keyPath(key) + "[" + std::to_string(i) + "]'", describeValue(item),
                "a number " + rangeText(lo, hi));
      return false;
    }
    values.push_back(*parsed);
  }
  std::copy(values.begin(), values.end(), out);
  return true;
}

void MapReader::finish() {
  if (!is_map_) return;
  for (const auto& e : entries_)
    if (std::find(known_.begin(), known_.end(), e.key) == known_.end())
      diag_.add(e.key_node.Mark(), "key '" + keyPath(e.key) + "'", "unknown key",
                "one of " + joined(known_) + (path_.empty() ? "" : " in '" + path_ + "'"));
}

bool isListOrReport(Diagnostics& diag, const YAML::Node& node, const std::string& path,
                    YAML::Mark mark, const std::string& expected) {
  if (node.IsSequence() || node.IsNull()) return true;
  diag.add(mark, "key '" + path + "'", describeValue(node), expected);
  return false;
}

}  // namespace procam::hw
