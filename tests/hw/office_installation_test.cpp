// Installation files: the shipped 1998 office loads, matches its unit description and puts its
// devices where the file says; the corpus of bad files (tests/hw/bad_installations/) gives exactly
// the errors each file announces in "# expect: LINE | SUBJECT | PHRASE" comments, as
// "FILE:LINE: SUBJECT...: expected ...PHRASE", all at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hw/sim/installation.hpp"
#include "hw/unit_description.hpp"
#include "tests/hw/office_fixtures.hpp"

namespace procam::hw::sim {
namespace {

namespace fs = std::filesystem;

struct Expectation {
  int line = 0;
  std::string subject, phrase;
};

std::string trim(std::string s) {
  s.erase(0, s.find_first_not_of(' '));
  s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

std::vector<Expectation> expectationsOf(const fs::path& file) {
  std::vector<Expectation> out;
  std::ifstream in(file);
  const std::string tag = "# expect:";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(tag, 0) != 0) continue;
    std::istringstream fields(line.substr(tag.size()));
    std::string no, subject, phrase;
    std::getline(fields, no, '|');
    std::getline(fields, subject, '|');
    std::getline(fields, phrase);
    out.push_back({std::stoi(trim(no)), trim(subject), trim(phrase)});
  }
  return out;
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<fs::path> corpus() {
  std::vector<fs::path> files;
  for (const auto& e :
       fs::directory_iterator(test::repoRoot() / "tests" / "hw" / "bad_installations"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool matches(const std::string& message, const std::string& file, const Expectation& e) {
  const std::string head = file + ":" + std::to_string(e.line) + ": " + e.subject;
  if (message.rfind(head, 0) != 0) return false;
  const auto expected = message.find(": expected ", head.size());
  return expected != std::string::npos && message.find(e.phrase, expected) != std::string::npos;
}

TEST(OfficeInstallation, ShippedOfficeLoadsWithTheSeedsLayout) {
  auto inst = loadInstallationFile(test::officeFile());
  ASSERT_TRUE(inst) << inst.error();
  EXPECT_EQ(inst->name, "office1998");
  EXPECT_EQ(inst->projectors.size(), 5u);
  EXPECT_EQ(inst->cameras.size(), 2u);
  for (const auto& p : inst->projectors) {
    EXPECT_EQ(p.model.size, cv::Size(800, 600)) << p.name;
    EXPECT_GT(p.position_mm[2], 2500) << p.name << " hangs near the ceiling";
  }
  for (const auto& c : inst->cameras) {
    EXPECT_EQ(c.model.size, cv::Size(640, 480)) << c.name;
    EXPECT_GT(c.position_mm[2], 2500) << c.name;
  }
  EXPECT_NEAR(inst->room.size_mm[0], 3048, 1e-9);  // 10 ft
  EXPECT_FALSE(inst->viewer.waypoints.empty());
  std::vector<std::string> names;
  for (const auto& o : inst->objects) names.push_back(o.name);
  for (const char* n : {"desk", "board", "poster", "person"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(OfficeInstallation, MatchesItsUnitDescription) {
  auto inst = loadInstallationFile(test::officeFile());
  ASSERT_TRUE(inst) << inst.error();
  auto unit = loadUnitFile((test::repoRoot() / "hw" / "units" / "office1998.yaml").string());
  ASSERT_TRUE(unit) << unit.error();
  auto ok = checkAgainstUnit(*inst, *unit);
  EXPECT_TRUE(ok) << ok.error();
  // A camera renamed in the installation is reported by name.
  inst->cameras[1].name = "cam_elsewhere";
  ok = checkAgainstUnit(*inst, *unit);
  ASSERT_FALSE(ok);
  EXPECT_NE(ok.error().find("camera 'cam_right': missing"), std::string::npos) << ok.error();
}

TEST(OfficeInstallation, TexturesResolveBesideTheFileWhateverTheWorkingDirectory) {
  // Loaded by a path relative to the working directory: the texture is kept absolute, so it still
  // names the poster beside the file once the working directory is another.
  const fs::path back = fs::current_path();
  fs::current_path(test::repoRoot() / "hw");
  auto inst = loadInstallationFile("installations/office1998.yaml");
  fs::current_path(back);
  ASSERT_TRUE(inst) << inst.error();
  std::string texture;
  for (const auto& o : inst->objects)
    for (const auto& p : o.parts)
      if (!p.material.texture.empty()) texture = p.material.texture;
  EXPECT_EQ(
      texture,
      (fs::weakly_canonical(test::repoRoot() / "hw" / "installations") / "poster.png").string());
  EXPECT_TRUE(fs::is_regular_file(texture)) << texture;
}

TEST(OfficeInstallation, DevicePoseLooksAtItsTarget) {
  auto inst = parseInstallationText(R"(name: t
room: {size_mm: [3000, 3000, 3000]}
projectors:
  - {name: p, size_px: [800, 600], focal_px: [900, 900], position_mm: [1000, 500, 2000], look_at_mm: [1000, 2500, 2000]}
cameras:
  - {name: c, size_px: [640, 480], focal_px: [480, 470], principal_px: [300, 250], distortion: [0.1, 0.01, 0, 0],
     position_mm: [0, 0, 1000], look_at_mm: [1000, 0, 1000]}
)",
                                    "t.yaml", ".");
  ASSERT_TRUE(inst) << inst.error();
  const auto& p = inst->projectors[0];
  // Looking north, level: the target is on the optical axis, east is +x, up is -y.
  const cv::Vec3d target = p.world_to_device.apply({1000, 2500, 2000});
  EXPECT_NEAR(target[0], 0, 1e-9);
  EXPECT_NEAR(target[1], 0, 1e-9);
  EXPECT_NEAR(target[2], 2000, 1e-9);
  const cv::Vec3d east = p.world_to_device.apply({1100, 500, 2000});
  EXPECT_NEAR(east[0], 100, 1e-9);
  const cv::Vec3d up = p.world_to_device.apply({1000, 500, 2100});
  EXPECT_NEAR(up[1], -100, 1e-9);
  EXPECT_NEAR(p.model.cx(), 399.5, 1e-12);  // default principal point: the image centre
  const auto& c = inst->cameras[0];
  EXPECT_DOUBLE_EQ(c.model.fy(), 470);
  EXPECT_DOUBLE_EQ(c.model.cy(), 250);
  EXPECT_EQ(c.model.dist_count, 4);
  EXPECT_DOUBLE_EQ(c.model.dist[0], 0.1);
}

TEST(BadInstallations, CorpusCoversTheKindsOfMistake) {
  const auto files = corpus();
  EXPECT_GE(files.size(), 20u);
  for (const char* must : {"unknown_key", "yaml_syntax_error", "empty", "non_map_root",
                           "several_errors", "zero_area_quad", "texture_missing"})
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](auto& f) { return f.stem() == must; }))
        << must;
}

TEST(BadInstallations, EachFileGivesExactlyItsErrors) {
  for (const auto& file : corpus()) {
    SCOPED_TRACE(file.filename().string());
    const auto expectations = expectationsOf(file);
    ASSERT_FALSE(expectations.empty()) << "no '# expect:' line";
    const auto result = loadInstallationFile(file.string());
    ASSERT_FALSE(result) << "loaded without error";
    const auto messages = linesOf(result.error());
    EXPECT_EQ(messages.size(), expectations.size()) << result.error();
    for (const auto& e : expectations)
      EXPECT_TRUE(std::any_of(messages.begin(), messages.end(),
                              [&](const std::string& m) { return matches(m, file.string(), e); }))
          << "missing: line " << e.line << " | " << e.subject << " | " << e.phrase << "\ngot:\n"
          << result.error();
  }
}

TEST(BadInstallations, MissingFileAndFolderAreReportedNotThrown) {
  auto r = loadInstallationFile("/nonexistent/office.yaml");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("/nonexistent/office.yaml: cannot read"), std::string::npos);
  r = loadInstallationFile((test::repoRoot() / "hw" / "installations").string());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("is a directory"), std::string::npos);
}

}  // namespace
}  // namespace procam::hw::sim
