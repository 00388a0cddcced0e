// `procam devices` data: every kind of device gets at least one line, present or not, and lines
// about problems say so. Runs on any host (label unit): with no devices each kind says "no ...".
#include <gtest/gtest.h>

#include <set>

#include "drivers/device_inventory.hpp"

namespace procam::drivers {
namespace {

TEST(DeviceInventory, EveryKindIsReported) {
  const auto lines = listDevices(InventoryOptions{false, false});
  std::set<std::string> kinds;
  for (const auto& l : lines) {
    kinds.insert(l.kind);
    EXPECT_FALSE(l.text.empty()) << l.kind;
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"v4l2", "libcamera", "gpio", "dlpc350", "kms"}));
}

}  // namespace
}  // namespace procam::drivers
