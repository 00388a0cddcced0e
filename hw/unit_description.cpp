#include "hw/unit_description.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hw/unit_defaults.hpp"
#include "hw/unit_description_reader.hpp"
#include "hw/unit_description_sections.hpp"
#include "hw/yaml_sections.hpp"
#include "sched/frame_grid.hpp"

namespace procam::hw {
namespace {

constexpr std::size_t kMaxProjectors = 8;
constexpr std::size_t kMaxCameras = 8;
constexpr std::size_t kMaxTasks = 64;

// Names of a list's items, each with the path of the item that has it.
using SeenNames = std::vector<std::pair<std::string, std::string>>;

void readDocument(MapReader& top, const std::string& folder, UnitDescription& u) {
  if (top.string("name", u.name, kNameExpected, true) && !isName(u.name))
    top.reject("name", kNameExpected);
  top.string("description", u.description, "free text");

  auto timing = section(top, "timing");
  if (timing) readTiming(*timing, u.timing);
  u.lock.nominal_period = sched::framePeriodForRate(u.timing.frame_rate_hz);

  SeenNames names;
  forEachItem(
      top, "projectors", true, 1, kMaxProjectors, "a list of 1 to 8 projectors", [&](MapReader& m) {
        ProjectorDescription d;
        sched::ProjectorTiming t;
        readProjector(m, d, t);
        checkUnique(m, names, d.name, "item of 'projectors'");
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
    checkUnique(m, names, d.name, "item of 'cameras'");
    u.cameras.push_back(std::move(d));
    u.timing.cameras.push_back(std::move(t));
  });

  if (auto plan = section(top, "plan")) readPlan(*plan, u.timing, !u.cameras.empty(), u.plan);
  if (auto viewer = section(top, "viewer")) readViewer(*viewer, u.viewer);
  if (auto lock = section(top, "frame_lock")) readFrameLock(*lock, u.lock);
  if (auto realtime = section(top, "realtime")) readRealtime(*realtime, u.realtime);
  if (auto simulation = section(top, "simulation"))
    readSimulation(*simulation, folder, u.simulation);
  if (auto target = section(top, "target")) readTarget(*target, u.target);

  names.clear();
  const bool listed =
      forEachItem(top, "tasks", false, 1, kMaxTasks, "a list of 1 to 64 tasks", [&](MapReader& m) {
        sched::TaskSpec task;
        readTask(m, task);
        checkUnique(m, names, task.name, "item of 'tasks'");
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
  const std::string folder = std::filesystem::path(name_for_messages).parent_path().string();
  parseDocument(text, diag, "a map of unit settings with at least 'name' and 'projectors'",
                "a unit description that can be read",
                [&](MapReader& top) { readDocument(top, folder, u); });
  if (!diag.empty()) return std::unexpected(diag.text());
  return u;
}

std::expected<UnitDescription, std::string> loadUnitFile(const std::string& path) {
  auto text = readDescriptionFile(path, "a readable YAML unit description");
  if (!text) return std::unexpected(text.error());
  return parseUnitText(*text, path);
}

}  // namespace procam::hw
