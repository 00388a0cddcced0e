// A command's outputs appear together or not at all (vision/output_set.hpp): committed, every
// target holds its new bytes and nothing else is in the folder; a failed rename or a set never
// committed leaves the folder exactly as it was.
#include "vision/output_set.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/temp_dir.hpp"
#include "vision/atomic_file.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

class OutputSetTest : public ::testing::Test {
 protected:
  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void put(const fs::path& p, const std::string& bytes) {
    ASSERT_TRUE(writeBytesAtomically(p, bytes));
  }
  test::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

TEST_F(OutputSetTest, CommitPutsEveryOutputInPlaceAndNothingElse) {
  put(dir_ / "cloud.ply", "old cloud");
  OutputSet set;
  const fs::path a = set.stage(dir_ / "cloud.ply");
  const fs::path b = set.stage(dir_ / "depth.tiff");
  EXPECT_EQ(a.extension(), ".ply");  // writers pick the format from it
  EXPECT_EQ(b.extension(), ".tiff");
  put(a, "new cloud");
  put(b, "depth");
  EXPECT_EQ(read(dir_ / "cloud.ply"), "old cloud");  // nothing changes before the commit
  EXPECT_FALSE(fs::exists(dir_ / "depth.tiff"));
  ASSERT_TRUE(set.commit());
  EXPECT_EQ(read(dir_ / "cloud.ply"), "new cloud");
  EXPECT_EQ(read(dir_ / "depth.tiff"), "depth");
  EXPECT_EQ(tmp_.entries(), 2u);
}

TEST_F(OutputSetTest, ASetNotCommittedLeavesNothing) {
  put(dir_ / "cloud.ply", "old cloud");
  {
    OutputSet set;
    put(set.stage(dir_ / "cloud.ply"), "new cloud");
    put(set.stage(dir_ / "depth.tiff"), "depth");
    // The command failed at its third output and returns without committing.
  }
  EXPECT_EQ(read(dir_ / "cloud.ply"), "old cloud");
  EXPECT_EQ(tmp_.entries(), 1u);
}

TEST_F(OutputSetTest, AFailedRenameRestoresTheTargetsAlreadyReplaced) {
  put(dir_ / "a.ply", "old a");
  // The second target is a folder that is not empty: rename(2) refuses to replace it.
  fs::create_directory(dir_ / "b.png");
  put(dir_ / "b.png" / "keep", "x");
  OutputSet set;
  put(set.stage(dir_ / "a.ply"), "new a");
  put(set.stage(dir_ / "new.tiff"), "new");
  put(set.stage(dir_ / "b.png"), "new b");
  auto r = set.commit();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("b.png"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("no output was changed"), std::string::npos) << r.error();
  EXPECT_EQ(read(dir_ / "a.ply"), "old a");
  EXPECT_FALSE(fs::exists(dir_ / "new.tiff"));
  EXPECT_EQ(tmp_.entries(), 2u);  // a.ply and the folder b.png: no hidden files left
}

TEST_F(OutputSetTest, AnOutputNeverWrittenIsRefusedAndChangesNothing) {
  OutputSet set;
  put(set.stage(dir_ / "a.ply"), "a");
  set.stage(dir_ / "b.tiff");  // its writer returned early
  auto r = set.commit();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("b.tiff"), std::string::npos) << r.error();
  EXPECT_FALSE(fs::exists(dir_ / "a.ply"));
}

}  // namespace
}  // namespace procam::vision
