#pragma once
// GPIO lines as procam uses them: groups of output lines requested once and kept (camera
// triggers: one bulk request, so lines that change together change in one ioctl), and edge inputs
// whose events carry CLOCK_MONOTONIC timestamps (the projector's frame start). The libgpiod 1.6
// backend (gpiod_chip.hpp) and hw/sim's line-level simulated chip implement it; libgpiod 2.x would
// be a third backend behind the same interface.
//
// The per-edge calls (set, poll) run on the real-time thread: they neither allocate nor throw and
// report failure as an errno-style code.
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "drivers/error.hpp"
#include "sched/time.hpp"

namespace procam::drivers {

using LineStatus = std::expected<void, std::errc>;

class GpioOutputs {
 public:
  virtual ~GpioOutputs() = default;
  // Sets every line of the group at once: bit i is line i of the request (1 = active). One caller
  // at a time.
  virtual LineStatus set(std::uint64_t values) noexcept = 0;
  virtual std::size_t size() const = 0;
  virtual std::string describe() const = 0;
};

struct GpioEdge {
  sched::TimePoint timestamp{};  // kernel's estimate of when the line changed (monotonic)
  bool rising = true;
};

class GpioEdgeInput {
 public:
  virtual ~GpioEdgeInput() = default;
  // Non-blocking: the oldest queued edge into *edge and true, or false when none is queued.
  virtual std::expected<bool, std::errc> poll(GpioEdge* edge) noexcept = 0;
  virtual std::string describe() const = 0;
};

enum class EdgeKind : std::uint8_t { Rising, Falling, Both };

struct OutputRequest {
  std::vector<unsigned> lines;  // offsets on the chip, bit i of set() is lines[i]
  std::string consumer = "procam";
  bool active_low = false;
  std::uint64_t initial = 0;
};

struct EdgeRequest {
  unsigned line = 0;
  std::string consumer = "procam";
  EdgeKind edges = EdgeKind::Rising;
  bool active_low = false;
};

class GpioChip {
 public:
  virtual ~GpioChip() = default;
  // Each line may be requested once (Busy otherwise); the request lasts as long as the object.
  virtual Result<std::unique_ptr<GpioOutputs>> requestOutputs(const OutputRequest& request) = 0;
  virtual Result<std::unique_ptr<GpioEdgeInput>> requestEdges(const EdgeRequest& request) = 0;
  virtual unsigned lineCount() const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace procam::drivers
