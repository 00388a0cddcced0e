#include "tests/layering/layer_table.hpp"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

namespace procam::layering {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kBegin = "<!-- layers:begin -->";
constexpr std::string_view kEnd = "<!-- layers:end -->";

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> splitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const auto nl = text.find('\n');
    lines.push_back(text.substr(0, nl));
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  return lines;
}

// "| a | b |" -> {"a", "b"}; the outer pipes are optional on the right, as markdown allows.
std::vector<std::string> splitCells(std::string_view row) {
  row.remove_prefix(1);
  if (row.ends_with('|')) row.remove_suffix(1);
  std::vector<std::string> cells;
  for (;;) {
    const auto bar = row.find('|');
    cells.emplace_back(trim(row.substr(0, bar)));
    if (bar == std::string_view::npos) break;
    row.remove_prefix(bar + 1);
  }
  return cells;
}

bool isSeparator(const std::vector<std::string>& cells) {
  return std::ranges::all_of(cells, [](const std::string& c) {
    return !c.empty() && c.find_first_not_of("-: ") == std::string::npos;
  });
}

// The texts between pairs of backticks, in order.
std::vector<std::string> backticked(std::string_view cell) {
  std::vector<std::string> out;
  for (;;) {
    const auto open = cell.find('`');
    if (open == std::string_view::npos) break;
    const auto close = cell.find('`', open + 1);
    if (close == std::string_view::npos) break;
    out.emplace_back(cell.substr(open + 1, close - open - 1));
    cell.remove_prefix(close + 1);
  }
  return out;
}

bool isFolder(std::string_view f) {
  return f.size() > 1 && f.ends_with('/') && !f.starts_with('/') &&
         f.find("..") == std::string_view::npos && f.find(' ') == std::string_view::npos;
}

std::string joined(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += sep;
    out += item;
  }
  return out;
}

bool isSourceFile(const fs::path& p) {
  const auto ext = p.extension();
  return ext == ".cpp" || ext == ".hpp" || ext == ".h" || ext == ".inl";
}

// Repo-relative paths of every source file, sorted so reports are stable. Build trees are
// skipped wherever they sit (a CMakeCache.txt marks one), dot folders (.git, editor state)
// anywhere; build*/ and out/ only at the top, so a source folder named build_x/ deeper down is
// still checked.
std::vector<fs::path> sourceFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const auto name = it->path().filename().string();
    if (it->is_directory()) {
      const bool top = it.depth() == 0;
      if (name.starts_with('.') || (top && (name.starts_with("build") || name == "out")) ||
          fs::exists(it->path() / "CMakeCache.txt")) {
        it.disable_recursion_pending();
      }
    } else if (it->is_regular_file() && isSourceFile(it->path())) {
      files.push_back(it->path().lexically_relative(root));
    }
  }
  std::ranges::sort(files);
  return files;
}

// The path of a `#include "..."` line; nullopt for any other line (angle includes included).
std::optional<std::string> quotedInclude(std::string_view line) {
  line = trim(line);
  if (!line.starts_with('#')) return std::nullopt;
  line = trim(line.substr(1));
  if (!line.starts_with("include")) return std::nullopt;
  line = trim(line.substr(7));
  if (!line.starts_with('"')) return std::nullopt;
  const auto close = line.find('"', 1);
  if (close == std::string_view::npos) return std::nullopt;
  return std::string(line.substr(1, close - 1));
}

bool goesUp(const fs::path& include) {
  return include.is_absolute() ||
         std::ranges::any_of(include, [](const fs::path& part) { return part == ".."; });
}

// Where the include lands, repo-relative: from the root first (the project's convention), then
// beside the includer; nullopt when neither exists (a system or third-party header in quotes).
std::optional<fs::path> resolve(const fs::path& root, const fs::path& includer,
                                const fs::path& include) {
  std::error_code ec;
  if (!include.is_absolute() && fs::is_regular_file(root / include, ec)) {
    return include.lexically_normal();
  }
  const auto local = (includer.parent_path() / include).lexically_normal();
  if (fs::is_regular_file(root / local, ec)) return local;
  return std::nullopt;
}

bool allows(const LayerRow& from, const LayerRow& to) {
  return &from == &to || from.everything ||
         std::ranges::find(from.may_include, to.folder) != from.may_include.end();
}

}  // namespace

const LayerRow* LayerTable::rowFor(std::string_view path) const {
  const LayerRow* best = nullptr;
  for (const auto& row : rows) {
    if (path.starts_with(row.folder) && (!best || row.folder.size() > best->folder.size())) {
      best = &row;
    }
  }
  return best;
}

std::expected<LayerTable, std::string> parseLayerTable(std::string_view markdown,
                                                       std::string_view source_name) {
  const auto lines = splitLines(markdown);
  const auto at = [&](std::size_t i) {
    return std::string(source_name) + ":" + std::to_string(i + 1);
  };
  const auto begin = std::ranges::find_if(lines, [](auto l) { return trim(l) == kBegin; });
  if (begin == lines.end()) {
    return std::unexpected(std::string(source_name) + ": no " + std::string(kBegin) +
                           " line: the layer table goes between it and " + std::string(kEnd));
  }
  const auto end = std::find_if(begin + 1, lines.end(), [](auto l) { return trim(l) == kEnd; });
  if (end == lines.end()) {
    return std::unexpected(at(begin - lines.begin()) + ": " + std::string(kBegin) + " without a " +
                           std::string(kEnd) + " line after it");
  }

  LayerTable table;
  std::vector<std::string> errors;
  bool in_body = false;  // past the header and its |---| row
  for (auto it = begin + 1; it != end; ++it) {
    const auto i = static_cast<std::size_t>(it - lines.begin());
    const auto text = trim(*it);
    if (text.empty()) continue;
    if (!text.starts_with('|')) {
      errors.push_back(at(i) + ": not a table row (only the table goes between the markers)");
      continue;
    }
    const auto cells = splitCells(text);
    if (!in_body) {
      in_body = isSeparator(cells);
      continue;
    }
    if (cells.size() < 3) {
      errors.push_back(at(i) + ": a row needs 3 columns (folder | CMake target | may include)");
      continue;
    }
    LayerRow row;
    row.line = static_cast<int>(i + 1);
    row.target = cells[1];
    const auto folder = backticked(cells[0]);
    if (folder.size() != 1 || cells[0] != "`" + folder[0] + "`" || !isFolder(folder[0])) {
      errors.push_back(at(i) + ": first column '" + cells[0] +
                       "' must be one folder in backticks with a trailing slash, like `sched/`");
      continue;
    }
    row.folder = folder[0];
    row.everything = cells[2] == "everything";
    if (!row.everything) row.may_include = backticked(cells[2]);
    for (const auto& f : row.may_include) {
      if (!isFolder(f)) {
        errors.push_back(at(i) + ": may include `" + f +
                         "` is not a folder with a trailing slash, like `sched/`");
      }
    }
    if (const auto* same = table.rowFor(row.folder); same && same->folder == row.folder) {
      errors.push_back(at(i) + ": folder `" + row.folder + "` has a row already");
      continue;
    }
    table.rows.push_back(std::move(row));
  }
  if (table.rows.empty() && errors.empty()) {
    errors.push_back(at(begin - lines.begin()) + ": the layer table has no rows");
  }
  // Only now are all folders known; a name without a row is a typo or a row that went missing.
  for (const auto& row : table.rows) {
    for (const auto& f : row.may_include) {
      if (isFolder(f) && !std::ranges::any_of(table.rows, [&](auto& r) { return r.folder == f; })) {
        errors.push_back(std::string(source_name) + ":" + std::to_string(row.line) + ": `" +
                         row.folder + "` may include `" + f + "`, which has no row");
      }
    }
  }
  if (!errors.empty()) return std::unexpected(joined(errors, "\n"));
  return table;
}

std::expected<LayerTable, std::string> readLayerTable(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return std::unexpected(file.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return parseLayerTable(text.str(), file.string());
}

std::vector<Violation> checkLayers(const std::filesystem::path& root, const LayerTable& table) {
  std::vector<Violation> out;
  for (const auto& file : sourceFiles(root)) {
    const auto name = file.generic_string();
    const LayerRow* from = table.rowFor(name);
    if (!from) {
      out.push_back(
          {name, 0, "", "", "", name + ": not in the layer table (add a row for its folder)"});
      continue;
    }
    std::ifstream in(root / file);
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      const auto include = quotedInclude(line);
      if (!include) continue;
      const auto at = name + ":" + std::to_string(line_no) + ": includes \"" + *include + "\"";
      const auto target = resolve(root, file, *include);
      const LayerRow* to = target ? table.rowFor(target->generic_string()) : nullptr;
      const auto to_folder = to ? to->folder : std::string();
      // A path that climbs hides which layer it reaches, whatever it reaches.
      if (goesUp(*include)) {
        out.push_back(
            {name, line_no, *include, from->folder, to_folder,
             at + ", a path that goes up: include it by its path from the repository root"});
        continue;
      }
      // Unresolved: not ours. Resolved into no row: that file is reported on its own.
      if (!to || allows(*from, *to)) continue;
      const auto may =
          from->may_include.empty() ? "no folder of ours" : joined(from->may_include, ", ");
      out.push_back({name, line_no, *include, from->folder, to_folder,
                     at + " (" + to_folder + "), which " + from->folder +
                         " may not include (may include: " + may + ")"});
    }
  }
  return out;
}

}  // namespace procam::layering
