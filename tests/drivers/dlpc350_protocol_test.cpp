// DLPC350 message layouts against byte strings worked out by hand from the command descriptions in
// shared/FACTS.md (TI DLPU010). Each expected report names its fields, so a reader can check the
// bytes without the driver's code.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/dlpc350_protocol.hpp"
#include "drivers/dlpc350_sequence.hpp"

namespace procam::drivers::dlpc350 {
namespace {

std::vector<std::uint8_t> padded(std::vector<std::uint8_t> head) {
  head.resize(64, 0);
  return head;
}

std::vector<std::uint8_t> bytes(const Report& r) {
  return {r.begin(), r.end()};
}

TEST(Dlpc350Protocol, WriteDisplayModePattern) {
  const std::uint8_t mode = 1;
  const auto reports = encodeMessage(false, 0x05, kDisplayMode, {&mode, 1});
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(bytes(reports[0]), padded({
                                   0x40,        // flags: write (bit 7 = 0), reply wanted (bit 6)
                                   0x05,        // sequence
                                   0x03, 0x00,  // length 3 = 2 command bytes + 1 parameter
                                   0x1B, 0x1A,  // command 0x1A1B little-endian: CMD3, CMD2
                                   0x01,        // pattern display mode
                               }));
}

TEST(Dlpc350Protocol, ReadValidationStatus) {
  const auto reports = encodeMessage(true, 0x11, kValidate, {});
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(bytes(reports[0]), padded({
                                   0xC0,        // flags: read (bit 7), reply wanted (bit 6)
                                   0x11,        // sequence
                                   0x02, 0x00,  // length: just the two command bytes
                                   0x1A, 0x1A,  // command 1A 1A
                               }));
}

TEST(Dlpc350Protocol, ExposureAndPeriodAreTwoLittleEndianWords) {
  std::vector<std::uint8_t> p;
  putU32(p, 694);  // exposure, us (0x2B6)
  putU32(p, 694);  // period, us
  const auto reports = encodeMessage(false, 0x07, kExposurePeriod, p);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(bytes(reports[0]), padded({0x40, 0x07, 0x0A, 0x00,     // length 10 = 2 + 8
                                       0x29, 0x1A,                 // command 1A 29
                                       0xB6, 0x02, 0x00, 0x00,     // exposure 694
                                       0xB6, 0x02, 0x00, 0x00}));  // period 694
}

TEST(Dlpc350Protocol, LedCurrentUsesCommandGroup0B) {
  const std::uint8_t rgb[3] = {0x10, 0x20, 0x30};
  const auto reports = encodeMessage(false, 0xFF, kLedCurrent, rgb);
  EXPECT_EQ(bytes(reports[0]), padded({0x40, 0xFF, 0x05, 0x00, 0x01, 0x0B, 0x10, 0x20, 0x30}));
}

TEST(Dlpc350Protocol, LongMessageIsCutIntoReportsWithOneHeader) {
  // 24 LUT entries: 72 parameter bytes, length 74 (0x4A), 78 bytes in all: two reports.
  std::vector<std::uint8_t> p(72);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(i + 1);
  const auto reports = encodeMessage(false, 0x20, kMailboxData, p);
  ASSERT_EQ(reports.size(), 2u);
  std::vector<std::uint8_t> first{0x40, 0x20, 0x4A, 0x00, 0x34, 0x1A};
  for (int i = 1; i <= 58; ++i) first.push_back(static_cast<std::uint8_t>(i));  // 64 - 6 bytes
  EXPECT_EQ(bytes(reports[0]), first);
  std::vector<std::uint8_t> second;  // no header: parameters 59..72 straight on, then zeros
  for (int i = 59; i <= 72; ++i) second.push_back(static_cast<std::uint8_t>(i));
  EXPECT_EQ(bytes(reports[1]), padded(second));
}

TEST(Dlpc350Protocol, MessageOfExactlyOneReport) {
  std::vector<std::uint8_t> p(58, 0xAA);  // 6 + 58 = 64
  EXPECT_EQ(encodeMessage(false, 1, kMailboxData, p).size(), 1u);
  p.push_back(0xAA);
  EXPECT_EQ(encodeMessage(false, 1, kMailboxData, p).size(), 2u);
}

TEST(Dlpc350Protocol, PatternLutEntryBits) {
  // Slot 0: VSYNC trigger (0), plane 0, 1 bit, green (LED bit 1), buffer swap (bit 18):
  // 0x100 (depth 1 << 8) | 0x2000 (2 << 12) | 0x40000 = 0x042100 -> 00 21 04.
  PatternEntry a{EntryTrigger::InternalOrVsync, 0, 1, 2, false, false, true, false};
  EXPECT_EQ(packEntry(a), (std::array<std::uint8_t, 3>{0x00, 0x21, 0x04}));
  // Slot 5: continue (3), plane 5 (5 << 2 = 0x14), 1 bit, white (7 << 12): 0x007117.
  PatternEntry b{EntryTrigger::Continue, 5, 1, 7, false, false, false, false};
  EXPECT_EQ(packEntry(b), (std::array<std::uint8_t, 3>{0x17, 0x71, 0x00}));
  // Plane 23, external falling (2), 1 bit, blue (4), invert (bit 16), insert black (bit 17),
  // TRIG_OUT_1 kept high (bit 19): 2 | 23 << 2 = 0x5E; 0x100 | 0x4000; 0x10000 | 0x20000 | 0x80000.
  PatternEntry c{EntryTrigger::ExternalFalling, 23, 1, 4, true, true, false, true};
  EXPECT_EQ(packEntry(c), (std::array<std::uint8_t, 3>{0x5E, 0x41, 0x0B}));
}

TEST(Dlpc350Protocol, TriggerDelayCodes) {
  EXPECT_EQ(trigDelayCode(sched::Nanos(0)).value(), 187);
  EXPECT_EQ(trigDelayCode(sched::Nanos(1072)).value(), 197);  // 10 steps of 107.2 ns
  EXPECT_EQ(trigDelayCode(sched::Nanos(-1072)).value(), 177);
  EXPECT_EQ(trigDelayCode(sched::Nanos(7289)).value(), 255);  // 68 steps: the largest code
  auto too_far = trigDelayCode(sched::Nanos(8000));
  ASSERT_FALSE(too_far.has_value());
  EXPECT_NE(too_far.error().find("8000 ns"), std::string::npos) << too_far.error();
}

TEST(Dlpc350Protocol, ReplyHeader) {
  Report r{};
  r[0] = 0xE0;  // read, reply, NACK
  r[1] = 0x42;
  r[2] = 0x10;
  r[3] = 0x00;
  const ReplyHeader h = decodeReplyHeader(r);
  EXPECT_TRUE(h.nack());
  EXPECT_EQ(h.sequence, 0x42);
  EXPECT_EQ(h.length, 16);
  EXPECT_EQ(reportsForReply(60), 1u);
  EXPECT_EQ(reportsForReply(61), 2u);
}

TEST(Dlpc350Protocol, ValidationFlagNames) {
  EXPECT_EQ(validationFlagNames(0x10), "period minus exposure under 230 us");
  EXPECT_EQ(validationFlagNames(0x03),
            "exposure or period out of range; pattern number out of range");
  EXPECT_EQ(validationFlagNames(0x04), "status bit 2");
}

}  // namespace
}  // namespace procam::drivers::dlpc350
