#pragma once
// The sink behind the log on a terminal or a pipe (log.hpp): one line a message,
// "NAME: message", "NAME: warning: message" or "NAME: error: message", written and flushed at
// once, after stdout is flushed, so it keeps its place among the program's stdout lines. The
// one live progress line (progress.hpp) is drawn here too, under the same lock, so that a
// message written while it is shown clears it first instead of running on after it; on a pipe
// nothing draws one, so no escape code is ever written there.
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>

#include <spdlog/sinks/base_sink.h>

namespace procam::logging {

// What a program passes to rewrite each message: procamd passes cli::printableMessage, as
// messages quote values from files and peers that must not drive the terminal. This library
// includes nothing of procam's, so the caller supplies it.
using MessageFilter = std::string (*)(std::string_view);

class StderrSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  // `filter`, when given, rewrites each message before it is written.
  StderrSink(std::FILE* out, bool terminal, MessageFilter filter = nullptr)
      : out_(out), terminal_(terminal), filter_(filter) {}

  bool terminal() const { return terminal_; }
  // Terminal only: `line` in place of the progress line shown (the cursor stays after it).
  void drawProgress(std::string_view line);
  // Terminal only: the progress line shown, if any, stays on a line of its own.
  void endProgress();

 protected:
  // The format is fixed (set_pattern is not used): the line the programs always wrote.
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;

 private:
  std::FILE* out_;
  const bool terminal_;
  const MessageFilter filter_;
  bool progress_shown_ = false;
};

// The level's word after the program's name, "" for info and below; "" too when the message
// already starts with it (sched's real-time set-up writes its own "warning: ").
std::string_view levelPrefix(spdlog::level::level_enum level, std::string_view message);

}  // namespace procam::logging
