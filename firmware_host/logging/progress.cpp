#include "firmware_host/logging/progress.hpp"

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

bool progressDrawn() {
  spdlog::logger& logger = *spdlog::default_logger_raw();
  return terminalSink(logger) != nullptr && logger.should_log(spdlog::level::info);
}

void endProgress() {
  if (StderrSink* sink = terminalSink(*spdlog::default_logger_raw())) sink->endProgress();
}

}  // namespace procam::logging
