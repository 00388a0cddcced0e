#pragma once
// How deeply a YAML, JSON or XML text nests, found without recursion before a recursive parser
// (OpenCV's FileStorage, yaml-cpp, tinygltf's JSON) sees it, so a hostile file cannot overflow
// the stack. Each scanner follows the grammar of the parser it guards closely enough to see every
// level that parser would open: brackets and braces only where a value starts (not inside quoted
// strings, comments, keys or plain text), block collections by their indentation and indicators
// ("- ", "key:"), XML tags outside comments, declarations and quoted attribute values. Where the
// text is malformed the scanner keeps counting rather than stop, since it cannot know where the
// parser gives up: a broken file may be counted deeper than it is, never shallower.
#include <string_view>

namespace procam::vision {

enum class NestedSyntax {
  kYaml,        // OpenCV FileStorage YAML (and yaml-cpp's, which it over-approximates)
  kJson,        // OpenCV FileStorage JSON: comments allowed, keys end at the first quote
  kStrictJson,  // RFC 8259 JSON as tinygltf reads it: keys with escapes as any string
  kXml,         // OpenCV FileStorage XML
};

struct NestingScan {
  int depth = 0;  // the deepest level seen; stops growing one past the limit
  int line = 0;   // 1-based line where the limit was first passed; 0 when it never was
  // YAML only: the line of a document that OpenCV's parser would loop on forever (after a
  // finished document, one that opens with '-' but not "---"); 0 when there is none. The scan
  // stops there.
  int stall_line = 0;
  bool tooDeep() const { return line != 0; }
};

// Stops at the first level past `limit`.
NestingScan scanNesting(std::string_view text, NestedSyntax syntax, int limit);

// The scanners behind scanNesting, one per file.
NestingScan scanYamlNesting(std::string_view text, int limit);
NestingScan scanJsonNesting(std::string_view text, int limit, bool escaped_keys);
NestingScan scanXmlNesting(std::string_view text, int limit);

}  // namespace procam::vision
