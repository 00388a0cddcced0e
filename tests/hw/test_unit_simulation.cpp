// The unit file's `simulation.installation` (issue 19): a path relative to the unit file's own
// folder, kept absolute so that procamd finds the office from any working directory; bad values
// are refused in the file's usual "FILE:LINE: key: value: expected" form.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hw/unit_description.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::hw {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

constexpr const char* kUnit = R"(name: bench
projectors:
  - {name: p0, width: 912, height: 1140, controller: dlpc350}
)";

// Runs a test body in another working directory and always comes back, so that the tests after it
// are not affected.
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const fs::path& to) : back_(fs::current_path()) {
    fs::current_path(to);
  }
  ~WorkingDirectory() {
    std::error_code ec;
    fs::current_path(back_, ec);
  }

 private:
  fs::path back_;
};

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string withInstallation(const std::string& value) {
  return std::string(kUnit) + "simulation:\n  installation: " + value + "\n";
}

TEST(UnitSimulation, ShippedSimulatedUnitsNameTheShippedOffice) {
  const fs::path office =
      fs::weakly_canonical(test::sourceDir() / "hw" / "installations") / "office1998.yaml";
  ASSERT_TRUE(fs::is_regular_file(office)) << office;
  for (const char* name : {"default", "office1998"}) {
    SCOPED_TRACE(name);
    auto u =
        loadUnitFile((test::sourceDir() / "hw" / "units" / (std::string(name) + ".yaml")).string());
    ASSERT_TRUE(u) << u.error();
    EXPECT_EQ(u->simulation.installation, office.string());
  }
  auto rig = loadUnitFile((test::sourceDir() / "hw" / "units" / "lc4500.yaml").string());
  ASSERT_TRUE(rig) << rig.error();
  EXPECT_EQ(rig->simulation.installation, "");
}

TEST(UnitSimulation, RelativeInstallationResolvesAgainstTheUnitFilesFolder) {
  TempDir dir;
  const fs::path unit = dir.path() / "units" / "bench.yaml";
  write(unit, withInstallation("../installations/./room.yaml"));
  auto u = loadUnitFile(unit.string());
  ASSERT_TRUE(u) << u.error();
  // The installation need not exist yet: a unit file is also read where no office is simulated.
  EXPECT_EQ(u->simulation.installation, (dir.path() / "installations" / "room.yaml").string());
}

TEST(UnitSimulation, ARelativeUnitPathGivesTheSameFileFromAnyWorkingDirectory) {
  TempDir dir;
  write(dir.path() / "units" / "bench.yaml", withInstallation("rooms/room.yaml"));
  const std::string expected = (dir.path() / "units" / "rooms" / "room.yaml").string();
  std::expected<UnitDescription, std::string> from_dir, from_units;
  {
    WorkingDirectory cwd(dir.path());
    from_dir = loadUnitFile("units/bench.yaml");
  }
  {
    WorkingDirectory cwd(dir.path() / "units");
    from_units = loadUnitFile("bench.yaml");
  }
  ASSERT_TRUE(from_dir) << from_dir.error();
  ASSERT_TRUE(from_units) << from_units.error();
  EXPECT_EQ(from_dir->simulation.installation, expected);
  EXPECT_EQ(from_units->simulation.installation, expected);
  EXPECT_EQ(from_dir->source_file, "units/bench.yaml");  // as given, for messages
}

TEST(UnitSimulation, DotDotAfterALinkedFolderGoesWhereTheSystemGoes) {
  TempDir dir;
  write(dir.path() / "real" / "units" / "bench.yaml", withInstallation("../office.yaml"));
  fs::create_directory_symlink(dir.path() / "real" / "units", dir.path() / "link");
  auto u = loadUnitFile((dir.path() / "link" / "bench.yaml").string());
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->simulation.installation, (dir.path() / "real" / "office.yaml").string());
  // A linked installation keeps the name written: its textures are looked for beside that name.
  write(dir.path() / "elsewhere" / "room.yaml", "");
  fs::create_symlink(dir.path() / "elsewhere" / "room.yaml", dir.path() / "real" / "office.yaml");
  u = loadUnitFile((dir.path() / "link" / "bench.yaml").string());
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->simulation.installation, (dir.path() / "real" / "office.yaml").string());
}

TEST(UnitSimulation, AbsoluteInstallationIsKeptNormalised) {
  auto u = parseUnitText(withInstallation("/no_such_dir/./rooms/../room.yaml"), "t.yaml");
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->simulation.installation, "/no_such_dir/room.yaml");
}

TEST(UnitSimulation, ParsedTextResolvesAgainstItsNamesFolderOrTheWorkingDirectory) {
  TempDir dir;
  WorkingDirectory cwd(dir.path());
  auto named = parseUnitText(withInstallation("room.yaml"), "units/t.yaml");
  ASSERT_TRUE(named) << named.error();
  EXPECT_EQ(named->simulation.installation, (dir.path() / "units" / "room.yaml").string());
  auto bare = parseUnitText(withInstallation("room.yaml"), "t.yaml");
  ASSERT_TRUE(bare) << bare.error();
  EXPECT_EQ(bare->simulation.installation, (dir.path() / "room.yaml").string());
}

TEST(UnitSimulation, WithoutTheSectionTheUnitNamesNoOffice) {
  auto u = parseUnitText(kUnit, "t.yaml");
  ASSERT_TRUE(u) << u.error();
  EXPECT_EQ(u->simulation.installation, "");
}

TEST(UnitSimulation, BadValuesAreRefusedWithFileLineKeyValueAndExpectation) {
  const std::string path_expected =
      "expected a path to an installation file (YAML), relative to the unit file's folder, e.g. "
      "../installations/office1998.yaml";
  struct Case {
    std::string simulation;  // the text after "simulation:"
    std::string message;
  };
  const Case cases[] = {
      {"\n  installation: \"\"\n",
       "t.yaml:5: key 'simulation.installation': value '\"\"': " + path_expected},
      {"\n  installation: [a.yaml]\n",
       "t.yaml:5: key 'simulation.installation': value (a list): " + path_expected},
      {"\n  installation: {file: a.yaml}\n",
       "t.yaml:5: key 'simulation.installation': value (a map): " + path_expected},
      {"\n  installation:\n",
       "t.yaml:5: key 'simulation.installation': value (empty): " + path_expected},
      {"\n  instalation: a.yaml\n",
       "t.yaml:5: key 'simulation.instalation': unknown key: expected one of installation in "
       "'simulation'"},
      {" ../installations/office1998.yaml\n",
       "t.yaml:4: key 'simulation': value '../installations/office1998.yaml': expected a map of "
       "settings"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.simulation);
    auto u = parseUnitText(std::string(kUnit) + "simulation:" + c.simulation, "t.yaml");
    ASSERT_FALSE(u);
    EXPECT_EQ(u.error(), c.message);
  }
}

}  // namespace
}  // namespace procam::hw
