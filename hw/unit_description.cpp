#include "hw/unit_description.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "hw/unit_defaults.hpp"
#include "hw/unit_description_reader.hpp"
#include "hw/unit_description_sections.hpp"
#include "sched/frame_grid.hpp"

namespace procam::hw {
namespace {

constexpr std::size_t kMaxProjectors = 8;
constexpr std::size_t kMaxCameras = 8;
constexpr std::size_t kMaxTasks = 64;
constexpr std::uintmax_t kMaxFileBytes = 1 << 20;

// An optional sub-map of the root. Absent: nullopt, and the caller keeps the defaults.
std::optional<MapReader> section(MapReader& top, const char* key) {
  auto node = top.find(key);
  if (!node) return std::nullopt;
  MapReader m(top.diagnostics(), *node, key, top.keyMark(key));
  if (!m.isMap()) return std::nullopt;
  return m;
}

// The items of a list under `key`, each read as a map by `read`. Reports a list that is not one,
// has fewer than `min` or more than `max` items. False when the list was absent or wrong.
template <typename Read>
bool forEachItem(MapReader& top, const char* key, bool required, std::size_t min, std::size_t max,
                 const std::string& expected, Read read) {
  auto node = top.find(key, required, expected);
  if (!node) return false;
  if (!isListOrReport(top.diagnostics(), *node, key, top.keyMark(key), expected)) return false;
  if (node->size() < min || node->size() > max) {
    top.reject(key, expected + " (" + std::to_string(node->size()) + " given)");
    return false;
  }
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node item = (*node)[i];
    MapReader m(top.diagnostics(), item, std::string(key) + "[" + std::to_string(i) + "]",
                item.Mark().is_null() ? top.keyMark(key) : item.Mark());
    if (m.isMap()) read(m);
  }
  return true;
}

// Reports a name that an earlier item of the same list already has.
void checkUnique(MapReader& m, std::vector<std::string>& seen, const std::string& name,
                 const char* list) {
  if (name.empty()) return;
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (seen[i] == name) {
      m.reject("name", std::string("a name no other item of '") + list + "' has ('" + name +
                           "' is already " + list + "[" + std::to_string(i) + "])");
      break;
    }
  seen.push_back(name);
}

void readDocument(MapReader& top, UnitDescription& u) {
  if (top.string("name", u.name, kNameExpected, true) && !isName(u.name))
    top.reject("name", kNameExpected);
  top.string("description", u.description, "free text");

  auto timing = section(top, "timing");
  if (timing) readTiming(*timing, u.timing);
  u.lock.nominal_period = sched::framePeriodForRate(u.timing.frame_rate_hz);

  std::vector<std::string> names;
  forEachItem(
      top, "projectors", true, 1, kMaxProjectors, "a list of 1 to 8 projectors", [&](MapReader& m) {
        ProjectorDescription d;
        sched::ProjectorTiming t;
        readProjector(m, d, t);
        checkUnique(m, names, d.name, "projectors");
        // Every plan shows a plane in every slot, so the controller must take them all.
        if (u.timing.slots_per_frame > t.max_planes_per_frame) {
          const std::string why = "at most " + std::to_string(t.max_planes_per_frame) +
                                  ": projector '" + d.name + "' (" + d.controller +
                                  ") shows at most " + std::to_string(t.max_planes_per_frame) +
                                  " planes a frame";
          if (timing && timing->has("slots_per_frame"))
            timing->reject("slots_per_frame", why);
          else
            m.reject("max_planes_per_frame", "at least timing.slots_per_frame (" +
                                                 std::to_string(u.timing.slots_per_frame) + ")");
        }
        u.projectors.push_back(std::move(d));
        u.timing.projectors.push_back(std::move(t));
      });

  names.clear();
  forEachItem(top, "cameras", false, 0, kMaxCameras, "a list of 0 to 8 cameras", [&](MapReader& m) {
    CameraDescription d;
    sched::CameraTiming t;
    readCamera(m, u.timing, d, t);
    checkUnique(m, names, d.name, "cameras");
    u.cameras.push_back(std::move(d));
    u.timing.cameras.push_back(std::move(t));
  });

  if (auto plan = section(top, "plan")) readPlan(*plan, u.timing, !u.cameras.empty(), u.plan);
  if (auto viewer = section(top, "viewer")) readViewer(*viewer, u.viewer);
  if (auto lock = section(top, "frame_lock")) readFrameLock(*lock, u.lock);
  if (auto realtime = section(top, "realtime")) readRealtime(*realtime, u.realtime);

  names.clear();
  const bool listed =
      forEachItem(top, "tasks", false, 1, kMaxTasks, "a list of 1 to 64 tasks", [&](MapReader& m) {
        sched::TaskSpec task;
        readTask(m, task);
        checkUnique(m, names, task.name, "tasks");
        u.timing.tasks.push_back(std::move(task));
      });
  if (!listed && !top.has("tasks")) u.timing.tasks = defaultTasks();
  top.finish();
}

}  // namespace

std::expected<UnitDescription, std::string> parseUnitText(const std::string& text,
                                                          const std::string& name_for_messages) {
  Diagnostics diag(name_for_messages);
  UnitDescription u;
  u.source_file = name_for_messages;
  try {
    const std::vector<YAML::Node> docs = YAML::LoadAll(text);
    if (docs.empty() || (docs.size() == 1 && docs[0].IsNull())) {
      diag.addAt(1, "document", "empty",
                 "a map of unit settings with at least 'name' and 'projectors'");
    } else {
      if (docs.size() > 1)
        diag.add(docs[1].Mark(), "document", "a second YAML document",
                 "one document (no second '---')");
      MapReader top(diag, docs[0], "", docs[0].Mark());
      if (top.isMap()) readDocument(top, u);
    }
  } catch (const YAML::Exception& e) {
    diag.add(e.mark, "YAML syntax (column " + std::to_string(e.mark.column + 1) + ")", e.msg,
             "well-formed YAML");
  } catch (const std::exception& e) {
    diag.addAt(1, "document", e.what(), "a unit description that can be read");
  }
  if (!diag.empty()) return std::unexpected(diag.text());
  return u;
}

std::expected<UnitDescription, std::string> loadUnitFile(const std::string& path) {
  auto fail = [&](const std::string& why) {
    return std::unexpected(path + ": " + why + ": expected a readable YAML unit description");
  };
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec) return fail("cannot read (" + ec.message() + ")");
  if (std::filesystem::is_directory(status)) return fail("is a directory");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes) return fail("is " + std::to_string(size) + " bytes, over 1 MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot read (" + std::string(std::strerror(errno)) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return fail("cannot read (" + std::string(std::strerror(errno)) + ")");
  return parseUnitText(text.str(), path);
}

}  // namespace procam::hw
