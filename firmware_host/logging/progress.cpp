#include "firmware_host/logging/progress.hpp"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <string>

#include "firmware_host/logging/log.hpp"
#include "firmware_host/logging/stderr_sink.hpp"

namespace procam::logging {
namespace {

constexpr std::chrono::minutes kInfoEvery{1};

// The default logger's sink when it draws on a terminal; nullptr otherwise (a pipe, the
// journal, or spdlog's own default logger in a program that never called setupLogging).
StderrSink* terminalSink(spdlog::logger& logger) {
  for (const auto& sink : logger.sinks())
    if (auto* s = dynamic_cast<StderrSink*>(sink.get()); s != nullptr && s->terminal()) return s;
  return nullptr;
}

// Off a terminal: which updates are worth an info line. Updates come from the job's thread and
// from the diagnostics task's worker, so the choice is made under a lock.
struct InfoPace {
  std::mutex mutex;
  std::string stage;
  bool any = false;
  std::chrono::steady_clock::time_point last{};

  spdlog::level::level_enum levelFor(std::string_view now_stage) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex);
    if (any && now_stage == stage && now - last < kInfoEvery) return spdlog::level::debug;
    any = true;
    stage = now_stage;
    last = now;
    return spdlog::level::info;
  }
};

InfoPace& pace() {
  static InfoPace p;
  return p;
}

// Off a terminal, a count's info lines: the stage's last tenth logged.
struct TenthPace {
  std::mutex mutex;
  std::string stage;
  std::int64_t tenth = -1;

  spdlog::level::level_enum levelFor(std::string_view now_stage, std::int64_t now_tenth) {
    std::lock_guard lock(mutex);
    if (now_stage != stage) {
      stage = now_stage;
      tenth = -1;
    }
    if (now_tenth <= tenth) return spdlog::level::debug;
    tenth = now_tenth;
    return spdlog::level::info;
  }
};

TenthPace& tenths() {
  static TenthPace p;
  return p;
}

}  // namespace

void progress(std::string_view stage, std::string_view text) {
  spdlog::logger& logger = *spdlog::default_logger_raw();
  const std::string what =
      stage.empty() ? std::string(text) : "[" + std::string(stage) + "] " + std::string(text);
  if (StderrSink* sink = terminalSink(logger)) {
    if (logger.should_log(spdlog::level::info)) sink->drawProgress(logger.name() + ": " + what);
    return;
  }
  logger.log(pace().levelFor(stage), "{}", what);
}

void progressCount(std::string_view stage, std::string_view what, std::int64_t done,
                   std::int64_t total, double elapsed_s) {
  done = std::clamp<std::int64_t>(done, 0, std::max<std::int64_t>(total, 0));
  const double share = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  std::string text =
      fmt::format("{} {} of {} ({:.0f} %), {:.1f} s", what, done, total, 100.0 * share, elapsed_s);
  if (done > 0 && done < total)
    text += fmt::format(", about {:.0f} s left", elapsed_s * (1.0 - share) / share);
  spdlog::logger& logger = *spdlog::default_logger_raw();
  const std::string line = stage.empty() ? text : "[" + std::string(stage) + "] " + text;
  if (StderrSink* sink = terminalSink(logger)) {
    if (logger.should_log(spdlog::level::info)) sink->drawProgress(logger.name() + ": " + line);
    return;
  }
  const std::int64_t tenth = total > 0 ? 10 * done / total : 10;
  logger.log(tenths().levelFor(stage, tenth), "{}", line);
}

bool progressDrawn() {
  spdlog::logger& logger = *spdlog::default_logger_raw();
  return terminalSink(logger) != nullptr && logger.should_log(spdlog::level::info);
}

void endProgress() {
  if (StderrSink* sink = terminalSink(*spdlog::default_logger_raw())) sink->endProgress();
}

}  // namespace procam::logging
