#pragma once
// The layer table (docs/ARCHITECTURE.md, between <!-- layers:begin --> and <!-- layers:end -->)
// and a checker that holds every quoted #include of the tree against it. The table is the one
// statement of which folder may include which; the checker makes it binding instead of advice.
#include <expected>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace procam::layering {

struct LayerRow {
  std::string folder;                    // repo-relative with a trailing slash: "hw/sim/"
  std::string target;                    // the CMake target column, as written (not checked)
  bool everything = false;               // "everything": may include any folder of ours
  std::vector<std::string> may_include;  // folders of other rows; empty: nothing of ours
  int line = 0;                          // line of the row in the markdown file
};

struct LayerTable {
  std::vector<LayerRow> rows;

  // The row whose folder is the longest prefix of a repo-relative path, nullptr when none.
  const LayerRow* rowFor(std::string_view path) const;
};

// Parses the table out of a markdown text; the error names the source, line and problem (every
// problem found, one per line).
std::expected<LayerTable, std::string> parseLayerTable(std::string_view markdown,
                                                       std::string_view source_name);
std::expected<LayerTable, std::string> readLayerTable(const std::filesystem::path& file);

struct Violation {
  std::string file;         // repo-relative path of the includer
  int line = 0;             // 1-based line of the #include; 0 for a file in no row
  std::string included;     // the include path as written; empty for a file in no row
  std::string from_folder;  // the includer's row
  std::string to_folder;    // the included file's row; empty when unknown
  std::string message;      // "file:line: ..." ready to print
};

// Scans every .cpp/.hpp/.h/.inl under root (skipping dot folders, and build*/ and out/ at the
// top) and returns every include the table does not allow, in path and line order.
std::vector<Violation> checkLayers(const std::filesystem::path& root, const LayerTable& table);

}  // namespace procam::layering
