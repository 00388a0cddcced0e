#pragma once
// Shared by the simulated-office tests: the shipped 1998 office, and small hand-made scenes whose
// numbers can be worked out on paper.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "hw/sim/installation.hpp"
#include "hw/sim/light_transport.hpp"
#include "hw/sim/office_world.hpp"

namespace procam::hw::sim::test {

inline std::filesystem::path repoRoot() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
#ifdef PROCAM_SOURCE_ROOT
  return PROCAM_SOURCE_ROOT;
#else
  return std::filesystem::current_path();
#endif
}

inline std::string officeFile() {
  return (repoRoot() / "hw" / "installations" / "office1998.yaml").string();
}

// The shipped office; the test fails (not crashes) when it does not load.
inline Installation officeInstallation() {
  auto inst = loadInstallationFile(officeFile());
  if (!inst) throw std::runtime_error(inst.error());
  return *inst;
}

// Sensor without noise, blur or curve: levels are then exactly proportional to light.
inline CameraSensorSpec idealSensor(int bits = 16) {
  CameraSensorSpec s;
  s.shot_noise = false;
  s.read_noise_e = 0;
  s.defocus_px = 0;
  s.gamma = 1.0;
  s.bits = bits;
  return s;
}

inline std::unique_ptr<OfficeWorld> makeWorld(Installation inst) {
  auto w = OfficeWorld::create(std::move(inst));
  if (!w) throw std::runtime_error(w.error());
  return std::move(*w);
}

// An all-lit or all-dark packed frame (every slot's plane the same).
inline cv::Mat uniformFrame(cv::Size size, std::uint32_t word) {
  return cv::Mat(size, CV_32SC1, cv::Scalar(static_cast<int>(word)));
}

}  // namespace procam::hw::sim::test
