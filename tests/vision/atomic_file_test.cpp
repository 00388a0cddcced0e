// Files appear whole or not at all (vision/atomic_file.hpp): a failed write leaves the target as
// it was and no temporary beside it.
#include "vision/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/temp_dir.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  std::size_t entries() const { return tmp_.entries(); }
  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  test::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

TEST_F(AtomicFile, WritesTheBytesAndNothingElse) {
  const fs::path target = dir_ / "a.txt";
  ASSERT_TRUE(writeBytesAtomically(target, "hello"));
  EXPECT_EQ(read(target), "hello");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFile, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const fs::path target = dir_ / "calib.yml";
  ASSERT_TRUE(writeBytesAtomically(target, "old"));
  const auto r =
      writeAtomically(target, [](const fs::path& tmp) -> std::expected<void, std::string> {
        std::ofstream(tmp) << "half of the new";
        return std::unexpected("encoder refused");
      });
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), "encoder refused");
  EXPECT_EQ(read(target), "old");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AtomicFile, TheTemporaryKeepsTheExtensionAndSitsBesideTheTarget) {
  const fs::path tmp = temporaryPathFor(dir_ / "model.ply");
  EXPECT_EQ(tmp.parent_path(), dir_);
  EXPECT_EQ(tmp.extension(), ".ply");
  EXPECT_EQ(tmp.filename().string().front(), '.');
}

TEST_F(AtomicFile, AMissingFolderIsRefusedNamingThePath) {
  const fs::path target = dir_ / "no-such-folder" / "x.txt";
  const auto r = writeBytesAtomically(target, "x");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find(target.string()), std::string::npos) << r.error();
  EXPECT_EQ(entries(), 0u);
}

}  // namespace
}  // namespace procam::vision
