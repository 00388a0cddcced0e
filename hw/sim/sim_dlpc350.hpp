#pragma once
// A simulated DLPC350 at USB-report level. It is a drivers::UsbTransport, so the real driver
// (drivers/dlpc350.hpp) talks to it exactly as to the libusb backend: it reassembles the 64-byte
// reports into messages, parses them with its own decoder (not the driver's), keeps the register
// state, answers reads, and enforces the controller's rules from shared/FACTS.md:
//  - sequence settings (display mode, source, trigger mode, exposure/period, trigger outputs,
//    LUT configuration, mailbox) change only while stopped; otherwise NACK;
//  - mailbox data and address only while the pattern-LUT mailbox is open; validate only with it
//    closed; start only after a validation that passed, with nothing changed since;
//  - validation takes `validation_time` on the clock (status bit 7 busy), then flags bit 0 (bad
//    exposure or period, including 24 periods that overrun the video frame), bit 1 (bad pattern
//    number or bit depth), bit 4 (period minus exposure under 230 us).
// Faults for tests: NACKs, dropped replies (the host times out), wrong sequence echoes, unplug now
// or after N reports, replug with or without a power cycle.
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/usb_transport.hpp"
#include "sched/clock.hpp"

namespace procam::hw::sim {

struct SimDlpc350Config {
  sched::Nanos validation_time{30'000'000};
  sched::Nanos video_frame_period{16'666'667};
  std::uint32_t min_exposure_us_1bit = 235;  // 4225 Hz 1-bit rate (FACTS: unconfirmed)
  std::uint32_t min_dark_gap_us = 230;
  std::array<std::uint32_t, 4> version{0x03000000, 0x02000000, 0x00010000, 0x00010000};
};

// One decoded command as the controller received it.
struct SimDlpCommand {
  std::uint16_t code = 0;  // (CMD2 << 8) | CMD3
  bool read = false;
  std::vector<std::uint8_t> params;
  bool nacked = false;
  std::string why;  // the rule a NACK enforced
};

struct SimDlpLutEntry {
  int trigger = 0, pattern = 0, bit_depth = 0, leds = 0;
  bool invert = false, insert_black = false, buffer_swap = false, trig_out_prev = false;
};

enum class SimSequenceState : std::uint8_t { Stopped, Paused, Running };

class SimDlpc350 final : public drivers::UsbTransport {
 public:
  SimDlpc350(const sched::Clock& clock, SimDlpc350Config config = {});

  // drivers::UsbTransport: what the host sees.
  drivers::Result<void> open() override;
  void close() override;
  bool isOpen() const override;
  drivers::Result<void> write(const drivers::UsbReport& report, sched::Nanos timeout) override;
  drivers::Result<void> read(drivers::UsbReport& report, sched::Nanos timeout) override;
  std::string describe() const override { return "simulated DLPC350"; }

  // A transport for the driver to own (the device outlives it, like real hardware does).
  std::unique_ptr<drivers::UsbTransport> port();

  // Faults.
  void nackNext(std::uint16_t code, int count = 1);  // code 0: any command
  void dropReplies(int count);                       // executed, but no reply sent
  void corruptEcho(int count);                       // reply carries the wrong sequence
  // The reply comes just after the host's read gave up: it times out, and the reply then waits
  // in the IN queue for whatever the host reads next.
  void lateReplies(int count);
  void unplug();
  void unplugAfterReports(int reports);  // the OUT report that makes the count is lost
  void replug(bool power_cycle);

  // Observations.
  std::vector<SimDlpCommand> log() const;
  void clearLog();
  std::vector<SimDlpLutEntry> lut() const;  // the entries the LUT configuration covers
  SimSequenceState state() const;
  std::uint32_t exposureUs() const;
  std::uint32_t periodUs() const;
  std::uint8_t displayMode() const;
  std::uint8_t triggerMode() const;
  std::array<std::uint8_t, 3> ledCurrents() const;
  int reportsReceived() const;
  int powerCycles() const;

 private:
  void powerOn();
  void handleMessage(std::uint8_t flags, std::uint8_t seq, const std::vector<std::uint8_t>& body);
  // Returns "" when the command is accepted, else why it is refused.
  std::string execute(bool read, std::uint16_t code, const std::vector<std::uint8_t>& params,
                      std::vector<std::uint8_t>& reply);
  std::uint8_t validationStatus() const;
  std::uint8_t computeValidation() const;
  void reply(std::uint8_t flags, std::uint8_t seq, const std::vector<std::uint8_t>& data);

  const sched::Clock& clock_;
  SimDlpc350Config cfg_;
  mutable std::mutex mu_;

  // USB side.
  bool plugged_ = true;
  bool open_ = false;
  int unplug_after_ = -1;
  int reports_ = 0;
  std::vector<std::uint8_t> assembling_;
  std::size_t assemble_total_ = 0;
  std::deque<drivers::UsbReport> replies_;
  std::vector<SimDlpCommand> log_;
  int power_cycles_ = 0;

  // Faults.
  std::uint16_t nack_code_ = 0;
  int nack_count_ = 0;
  int drop_count_ = 0;
  int corrupt_count_ = 0;
  int late_count_ = 0;
  std::deque<drivers::UsbReport> held_;  // late replies not yet "arrived"

  // Controller state.
  SimSequenceState state_ = SimSequenceState::Stopped;
  std::uint8_t display_mode_ = 0, source_ = 0, trigger_mode_ = 0;
  std::uint32_t exposure_us_ = 0, period_us_ = 0;
  std::array<std::uint8_t, 4> lut_config_{};
  std::array<std::uint8_t, 3> trig_out1_{0, 187, 187};
  std::array<std::uint8_t, 2> trig_out2_{0, 187};
  std::uint8_t mailbox_ = 0;
  std::size_t mailbox_address_ = 0;
  std::array<std::uint32_t, 128> lut_{};
  std::uint8_t led_enable_ = 0;
  std::array<std::uint8_t, 3> led_current_{};
  // A validation was started and nothing changed since; it is done at validation_done_.
  bool validating_ = false;
  sched::TimePoint validation_done_{};
  std::uint8_t validation_result_ = 0;
};

}  // namespace procam::hw::sim
