#pragma once
// The readers of each section of a unit file (internal to hw: unit_description.cpp calls them in
// order). Each reads what it can, reports every problem to the map's Diagnostics, and leaves
// defaults where a value is missing or wrong so that later sections can still be checked.
#include <string>

#include "hw/unit_description.hpp"
#include "hw/unit_description_reader.hpp"
#include "hw/yaml_sections.hpp"  // isName, kNameExpected, section, forEachItem

namespace procam::hw {

void readTiming(MapReader& m, sched::UnitTiming& t);
void readPlan(MapReader& m, const sched::UnitTiming& t, bool has_cameras, sched::PlanRequest& p);
void readProjector(MapReader& m, ProjectorDescription& d, sched::ProjectorTiming& timing);
void readCamera(MapReader& m, const sched::UnitTiming& t, CameraDescription& d,
                sched::CameraTiming& timing);
void readViewer(MapReader& m, ViewerDescription& v);
void readFrameLock(MapReader& m, sched::FrameLockConfig& c);
void readRealtime(MapReader& m, sched::RealtimeOptions& r);
void readTask(MapReader& m, sched::TaskSpec& task);
// `folder`: the unit file's, which the section's paths are relative to.
void readSimulation(MapReader& m, const std::string& folder, SimulationDescription& s);
void readTarget(MapReader& m, TargetDescription& t);

double framePeriodMicros(const sched::UnitTiming& t);
// The shortest slot of the grid (I1 makes slots floor(P/S) or one nanosecond longer).
double slotMicros(const sched::UnitTiming& t);

}  // namespace procam::hw
