#pragma once
// What each task of a unit's table costs, as a charged run measured it: per task its run times
// at the percentiles 0, 1, ..., 100, recorded from the executive's run-time histograms
// (`procamd --record-costs FILE`) and drawn from on a modelled clock (`--clock modelled --costs
// FILE`): each run's cost by inverse transform sampling from its task's percentiles, with a
// generator per task seeded from the run's seed, so the same seed and profile give the same
// trace.
//
// File format (text, one task a line; '#' starts a comment):
//   task <name> <p0 us> <p1 us> ... <p100 us>
#include <cstdint>
#include <expected>
#include <random>
#include <string>
#include <vector>

#include "sched/task_stats.hpp"
#include "sched/time.hpp"

namespace procam::sched {

class CostProfile {
 public:
  static constexpr int kPoints = 101;

  static CostProfile fromStats(const std::vector<TaskStats>& tasks);
  // Strict: every line names the file, the line, what it holds and what was expected. The text
  // comes from the caller, which reads files through procam's bounded reader.
  static std::expected<CostProfile, std::string> parse(const std::string& text,
                                                       const std::string& name_for_messages);
  std::string text() const;  // the file's text (its writer is the caller's)

  // The percentiles of a task (nullptr when the profile does not have it).
  const std::vector<double>* task(const std::string& name) const;
  // A run's cost from percentiles, for a uniform draw u in [0, 1).
  static Nanos draw(const std::vector<double>& percentiles_us, double u);

 private:
  struct Task {
    std::string name;
    std::vector<double> us;  // kPoints, non-decreasing
  };
  std::vector<Task> tasks_;
};

}  // namespace procam::sched
