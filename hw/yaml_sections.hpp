#pragma once
// What the unit-description and installation readers share above MapReader: reading the file,
// parsing its one YAML document into a Diagnostics, nested sections, lists of maps, names and
// their uniqueness. Every problem stays one "FILE:LINE: key 'a.b': value 'X': expected ..." line.
#include <cstddef>
#include <expected>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hw/unit_description_reader.hpp"

namespace procam::hw {

// Names of units, devices, tasks and objects: letters, digits, '_', '-', '.', 1 to 64 characters.
bool isName(const std::string& s);
inline constexpr const char* kNameExpected = "a name of 1 to 64 letters, digits, '_', '-' or '.'";

// The text of a description file (vision::readInputFile: a regular file of at most
// kMaxDescriptionBytes), or "PATH: why: expected <expected>".
std::expected<std::string, std::string> readDescriptionFile(const std::string& path,
                                                            const std::string& expected);

// `path` as written in a description file, resolved against `folder` (the file's own folder, itself
// relative to the working directory unless absolute; "" is the working directory): absolute and
// normalised, so it names the same file whatever the working directory is later. An absolute
// `path` ignores `folder`.
std::string resolveIn(const std::string& folder, const std::string& path);

// Parses `text` as exactly one YAML document whose root is read by `read`; reports an empty
// document ("expected <empty_expected>"), a second document, YAML syntax errors and anything
// else thrown ("expected <readable_expected>") to `diag`.
void parseDocument(const std::string& text, Diagnostics& diag, const std::string& empty_expected,
                   const std::string& readable_expected,
                   const std::function<void(MapReader&)>& read);

// A nested map `key` of `m`: nullopt when absent (reported when required) or not a map.
std::optional<MapReader> section(MapReader& m, std::string_view key, bool required = false);

// Calls `fn` on each map of the list `key`, after checking that it is a list of `lo` to `hi`
// items. False when the list was absent or wrong.
bool forEachItem(MapReader& m, std::string_view key, bool required, std::size_t lo, std::size_t hi,
                 const std::string& expected, const std::function<void(MapReader&)>& fn);

// Reports `name` (key 'name' of the item `m`) when an earlier item in `seen` has it:
// "expected a name no other <noun> has ('X' is already <path>)". `seen` holds (name, path).
void checkUnique(MapReader& m, std::vector<std::pair<std::string, std::string>>& seen,
                 const std::string& name, const std::string& noun);

}  // namespace procam::hw
