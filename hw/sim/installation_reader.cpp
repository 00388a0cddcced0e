// Top level of an installation file: the document, the room, the clock, and the cross-checks
// between sections (unique names). Objects and devices are read in their own files; the file,
// document, section and list handling is hw/yaml_sections.hpp's, shared with unit files.
#include <filesystem>

#include "hw/sim/installation.hpp"
#include "hw/sim/installation_sections.hpp"

namespace procam::hw::sim {
namespace detail {

bool readVec3(MapReader& m, const std::string& key, cv::Vec3d& out, double lo, double hi,
              bool required) {
  double v[3];
  if (!m.numbers(key, v, 3, lo, hi, required)) return false;
  out = {v[0], v[1], v[2]};
  return true;
}

}  // namespace detail

namespace {

using namespace detail;

constexpr double kMaxCoord = 100000;  // 100 m: far beyond any office, still catches unit slips

void readRoom(MapReader& m, RoomSpec& r) {
  readVec3(m, "size_mm", r.size_mm, 500, kMaxCoord, true);
  m.number("floor_albedo", r.floor_albedo, 0, 1);
  m.number("ceiling_albedo", r.ceiling_albedo, 0, 1);
  m.number("wall_albedo", r.wall_albedo, 0, 1);
  m.finish();
}

void readClock(MapReader& m, FrameClockSpec& c) {
  m.number("rate_hz", c.rate_hz, 1, 1000);
  m.integer("slots_per_frame", c.slots_per_frame, 1, 64);
  m.number("rate_error_ppm", c.rate_error_ppm, -10000, 10000);
  m.number("phase_us", c.phase_us, 0, 1e6);
  m.number("jitter_us", c.jitter_us, 0, 10000);
  m.finish();
}

void readDocument(MapReader& top, const std::string& base_dir, Installation& inst) {
  if (top.string("name", inst.name, kNameExpected, true) && !isName(inst.name))
    top.reject("name", kNameExpected);
  top.string("description", inst.description, "free text");
  if (top.string("unit", inst.unit, kNameExpected) && !isName(inst.unit))
    top.reject("unit", kNameExpected);
  double seed = 1998;
  if (top.number("seed", seed, 0, 9007199254740992.0)) {
    if (seed != static_cast<double>(static_cast<std::uint64_t>(seed)))
      top.reject("seed", "a whole number");
    inst.seed = static_cast<std::uint64_t>(seed);
  }
  top.number("ambient", inst.ambient, 0, 100);
  top.number("motion_step_us", inst.motion_step_us, 1, 1e7);

  if (auto room = section(top, "room", true)) readRoom(*room, inst.room);
  if (auto clock = section(top, "frame_clock")) readClock(*clock, inst.clock);
  if (auto viewer = section(top, "viewer")) {
    if (auto path = section(*viewer, "path", true)) readPath(*path, inst.viewer);
    viewer->finish();
  }

  std::vector<std::pair<std::string, std::string>> names;
  forEachItem(top, "objects", false, 0, 256, "a list of at most 256 objects", [&](MapReader& m) {
    ObjectSpec o;
    readObject(m, base_dir, o);
    checkUnique(m, names, o.name, "object");
    inst.objects.push_back(std::move(o));
  });
  // Projectors and cameras share one name space: the unit file's device names.
  std::vector<std::pair<std::string, std::string>> devices;
  forEachItem(top, "projectors", true, 1, 16, "a list of 1 to 16 projectors", [&](MapReader& m) {
    ProjectorSpec p;
    readProjector(m, p);
    checkUnique(m, devices, p.name, "projector or camera");
    inst.projectors.push_back(std::move(p));
  });
  forEachItem(top, "cameras", true, 1, 16, "a list of 1 to 16 cameras", [&](MapReader& m) {
    CameraSpec c;
    readCamera(m, c);
    checkUnique(m, devices, c.name, "projector or camera");
    inst.cameras.push_back(std::move(c));
  });
  top.finish();
}

}  // namespace

std::expected<Installation, std::string> parseInstallationText(const std::string& text,
                                                               const std::string& name_for_messages,
                                                               const std::string& base_dir) {
  Diagnostics diag(name_for_messages);
  Installation inst;
  inst.source_file = name_for_messages;
  parseDocument(text, diag,
                "a map of installation settings with at least 'name', 'room', 'projectors' and "
                "'cameras'",
                "an installation description that can be read",
                [&](MapReader& top) { readDocument(top, base_dir, inst); });
  if (!diag.empty()) return std::unexpected(diag.text());
  return inst;
}

std::expected<Installation, std::string> loadInstallationFile(const std::string& path) {
  auto text = readDescriptionFile(path, "a readable YAML installation file");
  if (!text) return std::unexpected(text.error());
  const std::string base = std::filesystem::path(path).parent_path().string();
  return parseInstallationText(*text, path, base);
}

std::expected<void, std::string> checkAgainstUnit(const Installation& inst,
                                                  const hw::UnitDescription& unit) {
  std::string errors;
  auto add = [&](const std::string& line) { errors += (errors.empty() ? "" : "\n") + line; };
  const std::string where = inst.source_file + ": ";
  if (!inst.unit.empty() && inst.unit != unit.name)
    add(where + "key 'unit': value '" + inst.unit + "': expected '" + unit.name + "' (the unit " +
        unit.source_file + " describes)");
  auto check = [&](const std::string& kind, const std::string& name, int w, int h,
                   const auto& list) {
    for (const auto& d : list)
      if (d.name == name) {
        if (d.model.size != cv::Size(w, h))
          add(where + kind + " '" + name + "': size " + std::to_string(d.model.size.width) + "x" +
              std::to_string(d.model.size.height) + ": expected " + std::to_string(w) + "x" +
              std::to_string(h) + " as in " + unit.source_file);
        return;
      }
    add(where + kind + " '" + name + "': missing: expected its geometry (the unit " +
        unit.source_file + " has it)");
  };
  for (const auto& p : unit.projectors)
    check("projector", p.name, p.width, p.height, inst.projectors);
  for (const auto& c : unit.cameras) check("camera", c.name, c.width, c.height, inst.cameras);
  if (std::abs(inst.clock.rate_hz - unit.timing.frame_rate_hz) > 1e-9)
    add(where + "key 'frame_clock.rate_hz': value '" + formatNumber(inst.clock.rate_hz) +
        "': expected " + formatNumber(unit.timing.frame_rate_hz) + " as in " + unit.source_file);
  if (inst.clock.slots_per_frame != unit.timing.slots_per_frame)
    add(where + "key 'frame_clock.slots_per_frame': value '" +
        std::to_string(inst.clock.slots_per_frame) + "': expected " +
        std::to_string(unit.timing.slots_per_frame) + " as in " + unit.source_file);
  if (!errors.empty()) return std::unexpected(errors);
  return {};
}

}  // namespace procam::hw::sim
