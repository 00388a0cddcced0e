#pragma once
// The DLPC350 driver: every command goes out as one message (chunked into 64-byte reports) and
// waits for its reply, whose sequence echo and NACK bit are checked. After a timeout or a wrong
// echo, late replies are flushed before the next command; after an unplug the transport is
// reopened on the next command. Programming follows the controller's working order
// (shared/FACTS.md): stop; display mode pattern; source; LUT config; trigger mode;
// exposure/period; trigger outputs; open mailbox 2; address 0; entries; close; validate and poll
// until not busy; (start).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "drivers/dlpc350_protocol.hpp"
#include "drivers/dlpc350_sequence.hpp"
#include "drivers/projector_controller.hpp"
#include "drivers/usb_transport.hpp"
#include "sched/clock.hpp"

namespace procam::drivers {

struct Dlpc350Options {
  sched::Nanos write_timeout{100'000'000};
  sched::Nanos reply_timeout{200'000'000};
  sched::Nanos validate_timeout{2'000'000'000};
  sched::Nanos validate_poll{10'000'000};
  sched::Nanos flush_timeout{1'000'000};  // per read while flushing late replies
};

struct Dlpc350Version {
  std::uint32_t application = 0, api = 0, software_config = 0, sequencer_config = 0;
  std::string text() const;  // "application 3.0.0, API 2.0.0, ..."
};

struct Dlpc350Counters {
  std::uint64_t commands = 0;
  std::uint64_t reconnects = 0;
  std::uint64_t flushed_replies = 0;  // late replies discarded before a command
  std::uint64_t validation_polls = 0;
};

class Dlpc350 final : public ProjectorController {
 public:
  // `clock` paces validation polls (the simulated clock in tests).
  Dlpc350(std::unique_ptr<UsbTransport> transport, sched::Clock& clock,
          Dlpc350Options options = {});
  Dlpc350(const Dlpc350&) = delete;
  Dlpc350& operator=(const Dlpc350&) = delete;

  // ProjectorController
  Result<void> programPlan(const sched::SlotPlan& plan, int projector,
                           const SequenceTiming& timing) override;
  Result<void> validate() override;
  Result<void> start() override;
  Result<void> stop() override;
  Result<ProjectorStatus> status() override;
  Result<void> setLedCurrents(const LedCurrents& currents) override;
  Result<std::string> firmwareVersion() override;
  std::string describe() const override;

  Result<void> pause();
  Result<void> program(const dlpc350::Sequence& sequence);
  Result<Dlpc350Version> version();
  // bit 0 red, 1 green, 2 blue; `sequencer`: the pattern sequence switches them.
  Result<void> setLedEnable(std::uint8_t leds, bool sequencer);

  // One command: a write with its parameters, or a read returning `length` data bytes.
  Result<void> write(dlpc350::Command command, std::span<const std::uint8_t> params);
  Result<std::vector<std::uint8_t>> read(dlpc350::Command command, std::size_t length,
                                         std::span<const std::uint8_t> params = {});

  const Dlpc350Counters& counters() const { return counters_; }

 private:
  Result<std::vector<std::uint8_t>> transact(bool is_read, dlpc350::Command command,
                                             std::span<const std::uint8_t> params,
                                             std::size_t length);
  Result<void> ensureOpen();
  void flushLateReplies();
  Result<std::uint8_t> readByte(dlpc350::Command command);
  std::string where(dlpc350::Command command) const;

  std::unique_ptr<UsbTransport> transport_;
  sched::Clock& clock_;
  Dlpc350Options opt_;
  std::uint8_t sequence_ = 0;
  bool resync_ = false;
  bool was_open_ = false;
  Dlpc350Counters counters_;
};

}  // namespace procam::drivers
