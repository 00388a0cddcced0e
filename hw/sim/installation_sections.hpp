#pragma once
// The readers of each section of an installation file (internal to hw/sim: installation_reader.cpp
// calls them). Each reads what it can and reports every problem to the map's Diagnostics, leaving
// defaults where a value is missing or wrong so that the rest of the file is still checked.
#include <functional>
#include <optional>
#include <string>

#include "hw/sim/installation.hpp"
#include "hw/unit_description_reader.hpp"

namespace procam::hw::sim::detail {

// A nested map `key` of `m`, or nullopt (reported) when it is something else, or absent.
std::optional<MapReader> section(MapReader& m, const std::string& key, bool required = false);
// Calls `fn` on each map of the list `key`, checking its length against [lo, hi].
void forEachItem(MapReader& m, const std::string& key, bool required, std::size_t lo,
                 std::size_t hi, const std::string& expected,
                 const std::function<void(MapReader&)>& fn);

bool isName(const std::string& s);
inline constexpr const char* kNameExpected = "a name of 1 to 64 letters, digits, '_', '-' or '.'";

bool readVec3(MapReader& m, const std::string& key, cv::Vec3d& out, double lo, double hi,
              bool required);
void readObject(MapReader& m, const std::string& base_dir, ObjectSpec& o);
void readPath(MapReader& m, PathSpec& p);
void readProjector(MapReader& m, ProjectorSpec& p);
void readCamera(MapReader& m, CameraSpec& c);

}  // namespace procam::hw::sim::detail
