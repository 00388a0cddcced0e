#pragma once
// A simulated GPIO chip at line level, behind drivers::GpioChip: each line has a level and a
// history of transitions stamped on the (simulated) clock. Outputs change `output_latency` (+
// uniform jitter) after set(); an input line changes when driven from outside (the simulated
// projector's frame-start output) or through a wire from an output line, and its edge events carry
// the time the kernel would stamp: the change plus `input_latency` (+ jitter). An event becomes
// readable once the clock reaches its stamp. Lines are requested once (Busy otherwise), as on a
// real chip.
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "drivers/gpio.hpp"
#include "sched/clock.hpp"

namespace procam::hw::sim {

struct SimGpioConfig {
  std::string name = "sim-gpiochip0";
  unsigned lines = 32;
  sched::Nanos output_latency{0};
  sched::Nanos output_jitter{0};
  sched::Nanos input_latency{0};
  sched::Nanos input_jitter{0};
  std::uint64_t seed = 1;
  // Transitions kept per line for transitions() (0: all). Long runs set it: at least the newest
  // `history_limit` are kept, so memory stays bounded.
  std::size_t history_limit = 0;
};

struct SimLineTransition {
  bool level = false;
  sched::TimePoint at{};
};

class SimGpioChip final : public drivers::GpioChip {
 public:
  SimGpioChip(const sched::Clock& clock, SimGpioConfig config = {});
  ~SimGpioChip() override;
  SimGpioChip(const SimGpioChip&) = delete;
  SimGpioChip& operator=(const SimGpioChip&) = delete;

  drivers::Result<std::unique_ptr<drivers::GpioOutputs>> requestOutputs(
      const drivers::OutputRequest& request) override;
  drivers::Result<std::unique_ptr<drivers::GpioEdgeInput>> requestEdges(
      const drivers::EdgeRequest& request) override;
  unsigned lineCount() const override { return cfg_.lines; }
  std::string describe() const override { return "GPIO chip " + cfg_.name + " (simulated)"; }

  // The physical line changes at `at` (an input: the far end drives it).
  void drive(unsigned line, bool level, sched::TimePoint at);
  // A frame-start pulse train: `count` rising edges from `first`, `period` apart, `width` wide.
  void drivePulses(unsigned line, sched::TimePoint first, sched::Nanos period, int count,
                   sched::Nanos width);
  // A wire from an output line to an input line (camera trigger loopback, say).
  void connect(unsigned from, unsigned to);

  std::vector<SimLineTransition> transitions(unsigned line) const;
  bool level(unsigned line) const;
  std::uint64_t setCalls() const;

  // Internals for the request objects (public for them; not for tests).
  struct Line;
  struct EdgeQueue;
  void setFromRequest(const std::vector<unsigned>& lines, bool active_low, std::uint64_t values);
  bool popEdge(EdgeQueue* q, drivers::GpioEdge* edge);
  void release(const std::vector<unsigned>& lines, EdgeQueue* q);

 private:
  void changeLocked(unsigned line, bool level, sched::TimePoint at);
  sched::Nanos jitter(sched::Nanos max);

  const sched::Clock& clock_;
  SimGpioConfig cfg_;
  mutable std::mutex mu_;
  std::vector<bool> level_;
  std::vector<bool> requested_;
  std::vector<std::vector<SimLineTransition>> history_;
  std::map<unsigned, std::vector<unsigned>> wires_;
  std::map<unsigned, EdgeQueue*> edge_queues_;  // input line -> its request's queue
  std::mt19937_64 rng_;
  std::uint64_t set_calls_ = 0;
};

}  // namespace procam::hw::sim
