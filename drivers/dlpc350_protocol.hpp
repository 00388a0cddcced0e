#pragma once
// The DLPC350 (DLP LightCrafter 4500) USB HID message layer, written from the facts in
// shared/FACTS.md (TI DLPC350 programmer's guide, DLPU010): 64-byte reports; byte 0 flags, byte 1
// sequence, bytes 2-3 payload length (LE, including the two command bytes), bytes 4-5 the command
// (LE (CMD2 << 8) | CMD3), then parameters; longer messages continue in further 64-byte reports
// that carry no header. Pure functions only: the driver (dlpc350.hpp) does the I/O.
#include <array>
#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sched/time.hpp"

namespace procam::drivers::dlpc350 {

inline constexpr std::uint16_t kVendorId = 0x0451;
inline constexpr std::uint16_t kProductId = 0x6401;
inline constexpr std::uint8_t kEndpointOut = 0x01;
inline constexpr std::uint8_t kEndpointIn = 0x81;
inline constexpr std::size_t kReportSize = 64;
inline constexpr std::size_t kHeaderSize = 4;
using Report = std::array<std::uint8_t, kReportSize>;

// Byte 0 of every message.
inline constexpr std::uint8_t kFlagRead = 0x80;   // bit 7: read (1) or write (0)
inline constexpr std::uint8_t kFlagReply = 0x40;  // bit 6: host wants a reply
inline constexpr std::uint8_t kFlagNack = 0x20;   // bit 5: set by the device on error
inline constexpr std::uint8_t kDestMask = 0x07;   // bits 2:0: destination (0: the DLPC350)

struct Command {
  std::uint8_t cmd2;
  std::uint8_t cmd3;
  std::string_view name;
  constexpr std::uint16_t code() const { return static_cast<std::uint16_t>((cmd2 << 8) | cmd3); }
};

inline constexpr Command kDisplayMode{0x1A, 0x1B, "display mode"};
inline constexpr Command kPatternSource{0x1A, 0x22, "pattern source"};
inline constexpr Command kTriggerMode{0x1A, 0x23, "pattern trigger mode"};
inline constexpr Command kExposurePeriod{0x1A, 0x29, "exposure and frame period"};
inline constexpr Command kLutConfig{0x1A, 0x31, "pattern LUT configuration"};
inline constexpr Command kMailboxAddress{0x1A, 0x32, "mailbox address"};
inline constexpr Command kMailboxControl{0x1A, 0x33, "mailbox open/close"};
inline constexpr Command kMailboxData{0x1A, 0x34, "mailbox data"};
inline constexpr Command kValidate{0x1A, 0x1A, "validate sequence"};
inline constexpr Command kSequenceControl{0x1A, 0x24, "pattern start/pause/stop"};
inline constexpr Command kTrigOut1{0x1A, 0x1D, "TRIG_OUT_1 configuration"};
inline constexpr Command kTrigOut2{0x1A, 0x1E, "TRIG_OUT_2 configuration"};
inline constexpr Command kLedEnable{0x1A, 0x07, "LED enable"};
inline constexpr Command kLedCurrent{0x0B, 0x01, "LED current"};
inline constexpr Command kHardwareStatus{0x1A, 0x0C, "hardware status"};
inline constexpr Command kSystemStatus{0x1A, 0x0A, "system status"};
inline constexpr Command kMainStatus{0x1A, 0x0B, "main status"};
inline constexpr Command kVersion{0x02, 0x05, "firmware version"};

// Parameter values.
inline constexpr std::uint8_t kModeVideo = 0, kModePattern = 1;
inline constexpr std::uint8_t kSourceVideoPort = 0, kSourceFlash = 3;
inline constexpr std::uint8_t kTriggerVsync = 0, kTriggerInternalExternal = 1;
inline constexpr std::uint8_t kMailboxClose = 0, kMailboxImageLut = 1, kMailboxPatternLut = 2;
inline constexpr std::uint8_t kSequenceStop = 0, kSequencePause = 1, kSequenceStart = 2;

// Validation status (read of 1A 1A).
inline constexpr std::uint8_t kValidBadExposurePeriod = 0x01;  // bit 0
inline constexpr std::uint8_t kValidBadPatternNumber = 0x02;   // bit 1
inline constexpr std::uint8_t kValidDarkGapTooShort = 0x10;    // bit 4: period - exposure < 230 us
inline constexpr std::uint8_t kValidBusy = 0x80;               // bit 7
// "bad exposure or period; period minus exposure under 230 us" for the set bits (busy excluded).
std::string validationFlagNames(std::uint8_t status);

// The 64-byte reports of one message. Writes and reads alike ask for a reply (so that every
// command's NACK and sequence echo can be checked).
std::vector<Report> encodeMessage(bool read, std::uint8_t sequence, Command command,
                                  std::span<const std::uint8_t> params);

struct ReplyHeader {
  std::uint8_t flags = 0;
  std::uint8_t sequence = 0;
  std::uint16_t length = 0;  // data bytes after the 4-byte header
  bool nack() const { return (flags & kFlagNack) != 0; }
};
ReplyHeader decodeReplyHeader(const Report& report);
// Reports needed for a reply of `length` data bytes.
std::size_t reportsForReply(std::size_t length);

// One entry of the pattern LUT (24 bits, LE on the wire).
enum class EntryTrigger : std::uint8_t {
  InternalOrVsync = 0,
  ExternalRising = 1,
  ExternalFalling = 2,
  Continue = 3
};
struct PatternEntry {
  EntryTrigger trigger = EntryTrigger::Continue;
  std::uint8_t pattern = 0;    // 6 bits: bit-plane 0-23 for 1-bit patterns
  std::uint8_t bit_depth = 1;  // 4 bits: 1-8
  std::uint8_t leds = 0;       // 3 bits: bit 0 red, 1 green, 2 blue
  bool invert = false;
  bool insert_black = false;
  bool buffer_swap = false;
  bool trig_out_prev = false;  // keep TRIG_OUT_1 high into the next pattern
  friend bool operator==(const PatternEntry&, const PatternEntry&) = default;
};
std::array<std::uint8_t, 3> packEntry(const PatternEntry& e);

// TRIG_OUT delays are codes in steps of 107.2 ns with 187 meaning zero delay.
inline constexpr double kTrigDelayStepNs = 107.2;
inline constexpr int kTrigDelayZeroCode = 187;
std::expected<std::uint8_t, std::string> trigDelayCode(sched::Nanos delay);

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v);
std::string hexBytes(std::span<const std::uint8_t> bytes, std::size_t max = 16);
std::string commandText(Command c);  // "'mailbox data' (1A 34)"

}  // namespace procam::drivers::dlpc350
