#pragma once
// The readers of each section of an installation file (internal to hw/sim: installation_reader.cpp
// calls them). Each reads what it can and reports every problem to the map's Diagnostics, leaving
// defaults where a value is missing or wrong so that the rest of the file is still checked.
#include <functional>
#include <optional>
#include <string>

#include "hw/sim/installation.hpp"
#include "hw/unit_description_reader.hpp"
#include "hw/yaml_sections.hpp"

namespace procam::hw::sim::detail {

// The readers shared with unit descriptions (hw/yaml_sections.hpp).
using hw::forEachItem;
using hw::isName;
using hw::kNameExpected;
using hw::resolveIn;
using hw::section;

bool readVec3(MapReader& m, const std::string& key, cv::Vec3d& out, double lo, double hi,
              bool required);
void readObject(MapReader& m, const std::string& base_dir, ObjectSpec& o);
void readPath(MapReader& m, PathSpec& p);
void readProjector(MapReader& m, ProjectorSpec& p);
void readCamera(MapReader& m, CameraSpec& c);

}  // namespace procam::hw::sim::detail
