// The programs' log (firmware_host/logging/): levels from PROCAM_LOG_LEVEL, the "procamd: ..."
// lines on a terminal or pipe (written into a temporary file standing in for stderr), the
// progress line that only a terminal gets, and the choice of the journal from $JOURNAL_STREAM
// against what stderr really is. Nothing is sent to a journal.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>

#include <spdlog/sinks/systemd_sink.h>

#include "firmware_host/logging/log.hpp"
#include "firmware_host/logging/progress.hpp"

namespace procam::logging {
namespace {

// Restores the environment variable and spdlog's default logger a test changed.
class LoggingTest : public testing::Test {
 protected:
  void SetUp() override {
    saved_logger_ = spdlog::default_logger();
    for (const char* name : {"PROCAM_LOG_LEVEL", "JOURNAL_STREAM"})
      if (const char* v = std::getenv(name)) saved_env_.emplace_back(name, v);
  }
  void TearDown() override {
    spdlog::set_default_logger(saved_logger_);
    ::unsetenv("PROCAM_LOG_LEVEL");
    ::unsetenv("JOURNAL_STREAM");
    for (const auto& [name, value] : saved_env_) ::setenv(name.c_str(), value.c_str(), 1);
  }

  // A temporary file in place of stderr, and everything written to it so far.
  std::FILE* file() {
    if (!file_) file_.reset(std::tmpfile());
    return file_.get();
  }
  std::string written() {
    std::fflush(file_.get());
    std::rewind(file_.get());
    std::string text;
    for (int c; (c = std::fgetc(file_.get())) != EOF;) text += static_cast<char>(c);
    return text;
  }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::shared_ptr<spdlog::logger> saved_logger_;
  std::vector<std::pair<std::string, std::string>> saved_env_;
  std::unique_ptr<std::FILE, Closer> file_;
};

TEST_F(LoggingTest, LevelNamesAreTheSixDocumentedOnesAndUnsetIsInfo) {
  EXPECT_EQ(parseLevel("trace"), spdlog::level::trace);
  EXPECT_EQ(parseLevel("debug"), spdlog::level::debug);
  EXPECT_EQ(parseLevel("info"), spdlog::level::info);
  EXPECT_EQ(parseLevel("warn"), spdlog::level::warn);
  EXPECT_EQ(parseLevel("error"), spdlog::level::err);
  EXPECT_EQ(parseLevel("off"), spdlog::level::off);
  EXPECT_EQ(parseLevel(""), spdlog::level::info);
}

TEST_F(LoggingTest, AnUnknownLevelIsRefusedNotTakenAsOff) {
  // spdlog's own from_str would make each of these "off" and silence the program.
  for (const char* bad : {"loud", "WARN", "warning", "err", "info "}) {
    const auto level = parseLevel(bad);
    ASSERT_FALSE(level.has_value()) << bad;
    EXPECT_EQ(level.error(), "PROCAM_LOG_LEVEL '" + std::string(bad) +
                                 "': expected trace, debug, info, warn, error or off");
  }
}

TEST_F(LoggingTest, SetupTakesTheLevelFromTheEnvironmentAndNamesTheLogger) {
  ::setenv("PROCAM_LOG_LEVEL", "debug", 1);
  ASSERT_TRUE(setupLogging("procamd").has_value());
  EXPECT_EQ(spdlog::default_logger()->name(), "procamd");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::debug);

  ::setenv("PROCAM_LOG_LEVEL", "error", 1);
  ASSERT_TRUE(setupLogging("procamd").has_value());
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::err);

  ::unsetenv("PROCAM_LOG_LEVEL");
  ASSERT_TRUE(setupLogging("procamd").has_value());
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::info);
}

TEST_F(LoggingTest, SetupWithABadLevelSaysSoAndStillLogsAtInfo) {
  ::setenv("PROCAM_LOG_LEVEL", "chatty", 1);
  const auto r = setupLogging("procamd");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error(),
            "PROCAM_LOG_LEVEL 'chatty': expected trace, debug, info, warn, error or off");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::info);
}

TEST_F(LoggingTest, LinesKeepTheProgramsTextWithTheLevelOnlyForProblems) {
  auto logger = makeLogger("procamd", Output::Pipe, file());
  logger->info("done in {:.1f} s", 2.5);
  logger->debug("not at info");
  logger->warn("no progress line: no task 'diagnostics'");
  logger->error("unit.yaml: key 'plan': missing");
  // A message that carries its level already does not get it twice.
  logger->warn("warning: real-time set-up incomplete");
  EXPECT_EQ(written(),
            "procamd: done in 2.5 s\n"
            "procamd: warning: no progress line: no task 'diagnostics'\n"
            "procamd: error: unit.yaml: key 'plan': missing\n"
            "procamd: warning: real-time set-up incomplete\n");
}

TEST_F(LoggingTest, OnATerminalTheProgressLineRewritesItselfAndMessagesClearItFirst) {
  spdlog::set_default_logger(makeLogger("procamd", Output::Terminal, file()));
  EXPECT_TRUE(progressDrawn());
  progress("scan", "wall_north");
  progress("scan", "wall_south");
  spdlog::info("[run] frame 122: drift of projector wall_north");
  progress("run", "frame 130 of 600");
  endProgress();
  endProgress();  // nothing shown any more: no empty line
  EXPECT_EQ(written(),
            "\r\033[Kprocamd: [scan] wall_north"
            "\r\033[Kprocamd: [scan] wall_south"
            "\r\033[Kprocamd: [run] frame 122: drift of projector wall_north\n"
            "\r\033[Kprocamd: [run] frame 130 of 600\n");
}

TEST_F(LoggingTest, OnATerminalAboveInfoTheProgressLineIsHidden) {
  auto logger = makeLogger("procamd", Output::Terminal, file());
  logger->set_level(spdlog::level::warn);
  spdlog::set_default_logger(logger);
  EXPECT_FALSE(progressDrawn());
  progress("scan", "wall_north");
  endProgress();
  EXPECT_EQ(written(), "");
}

TEST_F(LoggingTest, OffATerminalProgressIsInfoOncePerStageAndDebugOtherwise) {
  // Stage names of this test only: which update was a stage's first outlives a logger.
  spdlog::set_default_logger(makeLogger("procamd", Output::Pipe, file()));
  EXPECT_FALSE(progressDrawn());
  progress("pipe-calibrate", "planning board poses");
  progress("pipe-calibrate", "view 1 of 5");
  progress("pipe-scan", "wall_north");
  spdlog::default_logger()->set_level(spdlog::level::debug);
  progress("pipe-scan", "wall_south");
  progress("", "simulated frame 6 of 600");
  endProgress();
  const std::string text = written();
  EXPECT_EQ(text,
            "procamd: [pipe-calibrate] planning board poses\n"
            "procamd: [pipe-scan] wall_north\n"
            "procamd: [pipe-scan] wall_south\n"
            "procamd: simulated frame 6 of 600\n");
  EXPECT_EQ(text.find('\033'), std::string::npos);
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

// A count through a stage says how far, how long and about how long still; off a terminal it
// is an info line at each tenth of the stage (the job's 600 frames in ten lines, not 20 or 600).
TEST_F(LoggingTest, OffATerminalACountIsALineATenthWithElapsedAndWhatIsLeft) {
  spdlog::set_default_logger(makeLogger("procamd", Output::Pipe, file()));
  for (std::int64_t frame = 0; frame <= 600; frame += 30)
    progressCount("pipe-run", "frame", frame, 600, 0.05 * static_cast<double>(frame));
  const std::string text = written();
  std::size_t lines = 0;
  for (char ch : text) lines += ch == '\n';
  EXPECT_EQ(lines, 11u) << text;  // 0 %, 10 %, ..., 100 %
  EXPECT_NE(text.find("procamd: [pipe-run] frame 0 of 600 (0 %), 0.0 s\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("procamd: [pipe-run] frame 120 of 600 (20 %), 6.0 s, about 24 s left\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("frame 150 of 600"), std::string::npos) << text;  // 25 %: no new tenth
  EXPECT_NE(text.find("frame 600 of 600 (100 %), 30.0 s\n"), std::string::npos) << text;
}

TEST_F(LoggingTest, JournalStreamIsDeviceColonInodeInDecimal) {
  EXPECT_TRUE(journalStreamNames("2049:131077", 2049, 131077));
  EXPECT_FALSE(journalStreamNames("2049:131078", 2049, 131077));
  EXPECT_FALSE(journalStreamNames("2048:131077", 2049, 131077));
  for (const char* bad : {"", ":", "2049", "2049:", ":131077", "2049:131077x", " 2049:131077",
                          "2049:-131077", "0x801:131077"})
    EXPECT_FALSE(journalStreamNames(bad, 2049, 131077)) << "'" << bad << "'";
}

TEST_F(LoggingTest, TheJournalIsChosenOnlyWhenJournalStreamNamesStderr) {
  struct stat st {};
  ASSERT_EQ(::fstat(STDERR_FILENO, &st), 0);
  const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  const std::string other = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1);
  const Output without = ::isatty(STDERR_FILENO) ? Output::Terminal : Output::Pipe;

  ::unsetenv("JOURNAL_STREAM");
  EXPECT_EQ(stderrOutput(), without);
  // Another stream than stderr's: a shell started from a systemd service, stderr redirected.
  ::setenv("JOURNAL_STREAM", other.c_str(), 1);
  EXPECT_EQ(stderrOutput(), without);
  ::setenv("JOURNAL_STREAM", mine.c_str(), 1);
  EXPECT_EQ(stderrOutput(), Output::Journal);
}

TEST_F(LoggingTest, TheJournalLoggerSendsThroughSpdlogsSystemdSinkUnderTheProgramsName) {
  auto logger = makeLogger("procamd", Output::Journal);
  EXPECT_EQ(logger->name(), "procamd");
  ASSERT_EQ(logger->sinks().size(), 1u);
  EXPECT_NE(dynamic_cast<spdlog::sinks::systemd_sink_mt*>(logger->sinks()[0].get()), nullptr);
  auto piped = makeLogger("procamd", Output::Pipe, file());
  EXPECT_EQ(dynamic_cast<spdlog::sinks::systemd_sink_mt*>(piped->sinks()[0].get()), nullptr);
}

}  // namespace
}  // namespace procam::logging
