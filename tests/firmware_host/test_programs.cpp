// The programs as a user runs them: --help everywhere, exit codes, and the main job on the
// simulated default unit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::test {
namespace {

const std::string kProcam = PROCAM_BIN;
const std::string kProcamd = PROCAMD_BIN;

TEST(Programs, HelpOnEveryProgramAndSubcommand) {
  auto top = runCommand(kProcam + " --help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("timing"), std::string::npos);
  // Every subcommand the top-level help lists answers --help with exit 0 and a usage line.
  std::size_t pos = top.out.find("commands:");
  ASSERT_NE(pos, std::string::npos);
  std::istringstream lines(top.out.substr(pos));
  std::string line;
  std::getline(lines, line);
  int checked = 0;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name;
    if (!(words >> name)) continue;
    auto sub = runCommand(kProcam + " " + name + " --help");
    EXPECT_EQ(sub.exit_code, 0) << name << ": " << sub.out;
    EXPECT_NE(sub.out.find("usage: procam " + name), std::string::npos) << sub.out;
    ++checked;
  }
  EXPECT_GE(checked, 1);
  auto daemon = runCommand(kProcamd + " --help");
  EXPECT_EQ(daemon.exit_code, 0);
  EXPECT_NE(daemon.out.find("--simulate"), std::string::npos);
}

TEST(Programs, UsageErrorsExitTwoWithOneClearLine) {
  auto unknown = runCommand(kProcam + " frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("unknown command 'frobnicate'"), std::string::npos);
  auto bad_period = runCommand(kProcam + " timing --period 5parsecs");
  EXPECT_EQ(bad_period.exit_code, 2);
  EXPECT_NE(bad_period.out.find("--period '5parsecs': expected a positive duration"),
            std::string::npos)
      << bad_period.out;
  auto bad_count = runCommand(kProcam + " timing --count -3");
  EXPECT_EQ(bad_count.exit_code, 2);
  auto missing = runCommand(kProcamd + " --simulate");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("missing required option --unit"), std::string::npos);
  auto no_file = runCommand(kProcamd + " --unit /nonexistent/unit.yaml --simulate");
  EXPECT_EQ(no_file.exit_code, 2);
  EXPECT_NE(no_file.out.find("/nonexistent/unit.yaml"), std::string::npos) << no_file.out;
}

// README.md's one exit-code rule, in every program: 0 done, 2 bad input (an unknown option, a
// file that is not there), 1 the machine failed it (an output that cannot be written, a peer
// that does not answer); never a signal.
TEST(Programs, EveryProgramFollowsTheExitCodeRule) {
  const std::string unit = (sourceDir() / "hw/units/default.yaml").string();
  const std::string none = "/nonexistent/procam_input";
  struct Case {
    std::string command;
    int code;
    std::string phrase;
  };
  const std::vector<Case> cases = {
      {"calibrate --board chess:9x7:75 --captures " + none +
           " --layout opencv --proj 64x48 --out /tmp/c.yml",
       2, none},
      {"decode --layout opencv --proj 64x48 --images " + none + " --out /tmp/d", 2, none},
      {"devices", 0, "no DLPC350"},
      {"model --points " + none + ".tiff --out /tmp/m.ply", 2, none},
      {"patterns --layout opencv --proj 64x48 --out /proc/procam_patterns", 1,
       "/proc/procam_patterns"},
      {"plan --unit " + none + ".yaml", 2, none},
      {"register --clouds " + none + ".ply " + none + "2.ply --out /tmp/r.ply", 2, none},
      {"render --calib " + none + ".yml --mesh " + none + ".ply --eye 0,0,0 --scene " + none +
           ".png --out /tmp/r",
       2, none},
      {"scan --calib " + none + ".yml --images /tmp --layout opencv --proj 64x48 --out /tmp/c.ply",
       2, none},
      {"status --connect 127.0.0.1:1", 1, "127.0.0.1:1"},
      {"timing --period 1ms --count 10 --histogram /proc/procam_hist.txt", 1,
       "/proc/procam_hist.txt"},
      {"track-send --path " + none + ".csv --to 127.0.0.1:9", 2, none},
  };
  for (const auto& c : cases) {
    const auto r = runCommand("timeout -k 5 60 " + kProcam + " " + c.command);
    EXPECT_EQ(r.exit_code, c.code) << "procam " << c.command << "\n" << r.out;
    EXPECT_NE(r.out.find(c.phrase), std::string::npos) << "procam " << c.command << "\n" << r.out;
  }
  // Every program and subcommand: an unknown option is bad input, with one line and a pointer
  // to --help.
  for (const std::string& program :
       {kProcam + " calibrate", kProcam + " decode", kProcam + " devices", kProcam + " model",
        kProcam + " patterns", kProcam + " plan", kProcam + " register", kProcam + " render",
        kProcam + " scan", kProcam + " status", kProcam + " timing", kProcam + " track-send",
        kProcamd}) {
    const auto r = runCommand(program + " --no-such-option");
    EXPECT_EQ(r.exit_code, 2) << program << "\n" << r.out;
    EXPECT_NE(r.out.find("unknown option '--no-such-option'"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--help)"), std::string::npos) << r.out;
  }
  // procamd: a unit file that is not there is bad input; an output folder it cannot make is the
  // machine's; --out where the mode writes nothing is refused, not ignored.
  auto missing = runCommand(kProcamd + " --unit " + none + ".yaml --simulate --mode timing");
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  auto unwritable = runCommand(kProcamd + " --unit " + unit +
                               " --simulate --mode calibrate --out /proc/procam_out");
  EXPECT_EQ(unwritable.exit_code, 1) << unwritable.out;
  EXPECT_NE(unwritable.out.find("/proc/procam_out"), std::string::npos) << unwritable.out;
  auto ignored = runCommand(kProcamd + " --unit " + unit +
                            " --simulate --mode timing --duration 1s --out /tmp/procam_t");
  EXPECT_EQ(ignored.exit_code, 2) << ignored.out;
  EXPECT_NE(ignored.out.find("--out '/tmp/procam_t': expected no --out"), std::string::npos)
      << ignored.out;
}

TEST(Programs, TimingRunsTheWakeLoopOnTheMonotonicClock) {
  auto r = runCommand(kProcam + " timing --period 1ms --count 50");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("wakes: 50"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Avg:"), std::string::npos);
  EXPECT_NE(r.out.find("slots missed:"), std::string::npos);
}

TEST(Programs, DevicesReportsEveryKindOfDevice) {
  auto r = runCommand(kProcam + " devices --no-dlp-version");
  // 0: all present devices usable; 1: something present but not usable (reported, not hidden).
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;
  for (const char* kind : {"v4l2", "libcamera", "gpio", "dlpc350", "kms"})
    EXPECT_NE(r.out.find(kind), std::string::npos) << kind << " missing from:\n" << r.out;
}

// --clock monotonic: the executive alone in real time, every frame accounted for (run or
// skipped: how many it skips depends on this machine, so only that they add up is checked);
// the job is refused (the simulated office cannot light its captures in real time).
TEST(Programs, DaemonRunsTheExecutiveInRealTime) {
  const std::string unit = (sourceDir() / "hw/units/default.yaml").string();
  const std::string base = kProcamd + " --unit " + unit + " --simulate --clock monotonic";
  auto r = runCommand(base + " --mode timing --duration 1s");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("running 60 frames (1.000 s in real time) on the host's clock"),
            std::string::npos)
      << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(frames (\d+) \(skipped (\d+)\))")))
      << r.out;
  EXPECT_EQ(std::stoi(m[1]) + std::stoi(m[2]), 60) << m[0];
  auto job = runCommand(base + " --mode run --calib x.yml");
  EXPECT_EQ(job.exit_code, 2) << job.out;
  EXPECT_NE(job.out.find("--clock"), std::string::npos) << job.out;
  EXPECT_NE(job.out.find("monotonic only with --mode timing"), std::string::npos) << job.out;
}

// A signal during the job's calibration stops it within the frame in progress (during the scan
// too): exit 0, a stop message naming the stage and how far it got, a report that says so, no
// calibration written, and nothing saying "done". A second signal ends the process at once
// (128 + its number).
TEST(Programs, DaemonStopsOnASignalAndSaysWhere) {
  // A folder of this run's own: two runs of the suite on one machine must not share it.
  const TempDir temp;
  const auto& dir = temp.path();
  const std::string unit = (sourceDir() / "hw/units/default.yaml").string();
  // The shell starts the job, waits for `line` in its output, then sends `signals`.
  auto stopWith = [&](const std::string& name, const std::string& signals,
                      const std::string& line = "board pose 1 of") {
    const auto out = dir / name, log = dir / (name + ".log");
    return runCommand(
        "sh -c '" + kProcamd + " --unit " + unit + " --simulate --clock free --mode all --out " +
        out.string() + " > " + log.string() + " 2>&1 & pid=$!; n=0; until grep -q \"" + line +
        "\" " + log.string() +
        "; do kill -0 $pid || break; sleep 0.1; n=$((n+1)); [ $n -lt 3000 ] || break; done; " +
        signals + "; wait $pid; echo rc=$?; cat " + log.string() + "'");
  };
  auto once = stopWith("once", "kill -TERM $pid");
  EXPECT_NE(once.out.find("rc=0"), std::string::npos) << once.out;
  EXPECT_NE(once.out.find("procamd: stopped by a signal after"), std::string::npos) << once.out;
  EXPECT_NE(once.out.find("calibrate: stopped after "), std::string::npos) << once.out;
  EXPECT_EQ(once.out.find("done in"), std::string::npos) << once.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "once" / "calibration.yml"));
  std::ifstream report(dir / "once" / "report.md");
  std::stringstream text;
  text << report.rdbuf();
  EXPECT_NE(text.str().find("A signal asked the unit to stop: calibrate: stopped after"),
            std::string::npos)
      << text.str();
  // TERM and INT (two of one kind may merge while the first is pending; pending ones are taken
  // in either order): 128 + the second one's number.
  auto twice = stopWith("twice", "kill -TERM $pid; kill -INT $pid");
  EXPECT_TRUE(twice.out.find("rc=130") != std::string::npos ||
              twice.out.find("rc=143") != std::string::npos)
      << twice.out;
  EXPECT_EQ(twice.out.find("procamd: stopped by a signal"), std::string::npos) << twice.out;
  // During the scan (after the calibration, written): in the second projector's planes, no model.
  auto scan = stopWith("scan", "kill -TERM $pid", "scan] projector 1 of");
  EXPECT_NE(scan.out.find("rc=0"), std::string::npos) << scan.out;
  EXPECT_NE(scan.out.find("(scan: stopped after 1 of 4 projectors, no model built (wall_east: "),
            std::string::npos)
      << scan.out;
  EXPECT_NE(scan.out.find("planes of projector wall_east"), std::string::npos) << scan.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "scan" / "calibration.yml"));
  EXPECT_FALSE(std::filesystem::exists(dir / "scan" / "model.ply"));
}

TEST(Programs, DaemonRunsTenSimulatedSecondsOnTheDefaultUnit) {
  const std::string unit = (sourceDir() / "hw/units/default.yaml").string();
  const std::string timing = kProcamd + " --unit " + unit + " --simulate --mode timing";
  // The default, charged clock: the no-op tasks cost their microseconds (what they cost varies
  // with the host, so only that it ran on that clock is checked here; sched's tests hold the
  // mechanism).
  auto charged = runCommand(timing + " --duration 10s");
  ASSERT_EQ(charged.exit_code, 0) << charged.out;
  EXPECT_NE(charged.out.find("running 600 frames (10.000 s simulated) on the simulated clock, "
                             "charged"),
            std::string::npos)
      << charged.out;
  EXPECT_NE(charged.out.find("frames "), std::string::npos) << charged.out;
  auto r = runCommand(timing + " --duration 10s --clock free");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("on the simulated clock, free"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames 600 (skipped 0)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wake latency:"), std::string::npos);
  EXPECT_NE(r.out.find("event trace hash"), std::string::npos);
  // Same config, same seed, free clock: the same trace (I9), through the whole program.
  auto again = runCommand(timing + " --duration 10s --clock free");
  auto hash = [](const std::string& out) { return out.substr(out.find("event trace hash")); };
  EXPECT_EQ(hash(r.out), hash(again.out));
  // A charged run's task costs, recorded, drive a modelled run: the same trace from the same
  // seed and profile, through the whole program; a profile is required and checked.
  const std::string costs = ::testing::TempDir() + "procamd_costs.txt";
  auto recorded = runCommand(timing + " --duration 2s --record-costs " + costs);
  ASSERT_EQ(recorded.exit_code, 0) << recorded.out;
  const std::string modelled = timing + " --duration 2s --clock modelled --costs " + costs;
  auto m1 = runCommand(modelled);
  auto m2 = runCommand(modelled);
  ASSERT_EQ(m1.exit_code, 0) << m1.out;
  EXPECT_NE(m1.out.find("on the simulated clock, modelled"), std::string::npos) << m1.out;
  EXPECT_EQ(hash(m1.out), hash(m2.out));
  auto no_profile = runCommand(timing + " --clock modelled");
  EXPECT_EQ(no_profile.exit_code, 2) << no_profile.out;
  EXPECT_NE(no_profile.out.find("modelled together with --costs FILE"), std::string::npos)
      << no_profile.out;
  { std::ofstream(costs) << "task render 1 2 3\n"; }
  auto bad_profile = runCommand(modelled);
  EXPECT_EQ(bad_profile.exit_code, 2) << bad_profile.out;
  EXPECT_NE(bad_profile.out.find(costs + ":1: task 'render': 3 run times, expected 101"),
            std::string::npos)
      << bad_profile.out;
  // Hardware runs on CLOCK_MONOTONIC: a simulated clock asked for there is refused, not ignored.
  auto hw = runCommand(kProcamd + " --unit " + unit + " --mode scan --clock charged");
  EXPECT_EQ(hw.exit_code, 2) << hw.out;
  EXPECT_NE(hw.out.find("--clock 'charged': expected to be given with --simulate"),
            std::string::npos)
      << hw.out;
}

}  // namespace
}  // namespace procam::test
