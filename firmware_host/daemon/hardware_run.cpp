#include "firmware_host/daemon/hardware_run.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/daemon/hardware_display.hpp"
#include "firmware_host/daemon/hardware_stages.hpp"
#include "firmware_host/daemon/hardware_technician.hpp"
#include "firmware_host/daemon/job_report.hpp"
#include "firmware_host/daemon/output_dir.hpp"
#include "firmware_host/daemon/signals.hpp"
#include "firmware_host/daemon/test_card.hpp"
#include "firmware_host/logging/log.hpp"
#include "firmware_host/logging/progress.hpp"
#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "firmware_host/surface_model/hidden_scan_stream.hpp"
#include "firmware_host/unit/cpu_frame_composer.hpp"
#include "firmware_host/unit/hardware_unit.hpp"
#include "firmware_host/unit/rig_plane_capture.hpp"
#include "hw/unit_description.hpp"
#include "sched/frame_grid.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_validator.hpp"

namespace procam::host {
namespace {

// The unit's counters share UnitStats with the simulated unit (so reports and the console read
// one type); its report's first line names the simulated unit, which this one is not.
std::string unitReport(const unit::UnitStats& s) {
  std::string r = s.report();
  const std::string sim = "simulated unit:";
  if (r.rfind(sim, 0) == 0) r.replace(0, sim.size(), "hardware unit:");
  return r;
}

struct ScanFigures {
  std::uint64_t sets = 0;
  std::vector<std::string> written;
  std::string error;
};

// Decoded maps of each (camera, projector) pair's newest code set: the column and row maps as
// 16-bit PNGs (projector coordinate x 16, 0 where not decoded) and the mask.
std::expected<void, std::string> writeSet(const OutputDir& out, const unit::DecodedSet& s,
                                          const hw::UnitDescription& u, ScanFigures& fig) {
  const std::string stem = "codes_" + u.cameras[static_cast<std::size_t>(s.camera)].name + "_" +
                           u.projectors[static_cast<std::size_t>(s.projector)].name;
  auto as16 = [](const cv::Mat& f) {
    cv::Mat clean = f.clone();
    cv::patchNaNs(clean, 0.0);
    cv::Mat wide;
    clean.convertTo(wide, CV_16U, 16.0);
    return wide;
  };
  if (!s.maps->col.empty()) {
    if (auto r = out.writePng(stem + "_col.png", as16(s.maps->col)); !r) return r;
    fig.written.push_back(stem + "_col.png");
  }
  if (!s.maps->row.empty()) {
    if (auto r = out.writePng(stem + "_row.png", as16(s.maps->row)); !r) return r;
    fig.written.push_back(stem + "_row.png");
  }
  if (auto r = out.writePng(stem + "_mask.png", s.maps->mask); !r) return r;
  fig.written.push_back(stem + "_mask.png");
  return {};
}

int scanOrRun(const HardwareRunOptions& o, unit::HardwareUnit& hu, std::int64_t frames) {
  auto out = OutputDir::open(o.out_dir);
  if (!out) {
    spdlog::error("--out: {}", out.error());
    return OutputDir::openFailureCode(o.out_dir);
  }
  const hw::UnitDescription& u = hu.unit();
  if (o.mode == "run")
    for (std::size_t j = 0; j < u.projectors.size(); ++j) {
      const cv::Size size(u.projectors[j].width, u.projectors[j].height);
      // The composer drives one grey level per pixel (its planes are monochrome).
      cv::Mat grey;
      cv::cvtColor(makeTestCard(size), grey, cv::COLOR_BGR2GRAY);
      if (auto r = hu.composer().setImage(static_cast<int>(j), grey); !r) {
        spdlog::error("test card: {}", r.error());
        return cli::kExitFailure;
      }
    }
  ScanFigures fig;
  std::vector<std::pair<int, int>> done;
  auto stream =
      unit::HiddenScanStream::forUnit(hu, vision::DecodeOptions{}, [&](const unit::DecodedSet& s) {
        ++fig.sets;
        if (auto r = writeSet(*out, s, u, fig); !r && fig.error.empty()) fig.error = r.error();
      });
  if (!stream) {
    spdlog::error("{}: {}", o.unit_file, stream.error());
    return cli::kExitBadInput;
  }
  unit::RunHooks hooks;
  hooks.on_capture = [&](const unit::MatchedCapture& c) { stream->consume(c); };
  hooks.on_diagnostics = [&](const unit::UnitStats& s) {
    if (stopRequested()) hu.requestStop();
    if (o.progress)
      logging::progress(o.mode,
                        fmt::format("frame {} of {}, {} code sets", s.frames, frames, fig.sets));
  };
  std::printf("procamd: %s on hardware: %lld frames (plan cycle %zu frames)\n", o.mode.c_str(),
              static_cast<long long>(frames), hu.plan().frames.size());
  auto r = hu.run(frames, hooks);
  if (o.progress) logging::endProgress();
  const unit::UnitStats s = hu.stats();
  const auto& c = stream->counters();
  std::string md = "# procamd " + o.mode + " on hardware: " + u.name + "\n\n";
  md += "Unit file " + o.unit_file + ". Devices:\n\n";
  for (const auto& d : hu.devices()) md += "- " + d + "\n";
  char line[512];
  std::snprintf(
      line, sizeof line,
      "\nCode sets decoded: %llu (captures accepted %llu, rejected %llu, ignored %llu, "
      "sets restarted %llu, decoder errors %llu).\n\n",
      static_cast<unsigned long long>(c.completed), static_cast<unsigned long long>(c.accepted),
      static_cast<unsigned long long>(c.rejected), static_cast<unsigned long long>(c.ignored),
      static_cast<unsigned long long>(c.restarted), static_cast<unsigned long long>(c.errors));
  md += line;
  md += "```\n" + unitReport(s) + hu.counters().report() + s.last_run.report() + "```\n";
  if (!fig.written.empty()) {
    md += "\nDecoded maps (projector coordinate x 16 as 16-bit PNG, 0 undecoded):\n\n";
    std::sort(fig.written.begin(), fig.written.end());
    fig.written.erase(std::unique(fig.written.begin(), fig.written.end()), fig.written.end());
    for (const auto& w : fig.written) md += "- " + w + "\n";
  }
  if (!r) md += "\nStopped by an error: " + r.error() + "\n";
  if (stopRequested()) md += "\nStopped by a signal.\n";
  if (auto w = out->writeText("report.md", md); !w) {
    spdlog::error("{}", w.error());
    return cli::kExitFailure;
  }
  std::fputs(unitReport(s).c_str(), stdout);
  std::printf("code sets decoded: %llu; report: %s\n", static_cast<unsigned long long>(c.completed),
              (o.out_dir / "report.md").c_str());
  if (!r) {
    spdlog::error("{}", r.error());
    return cli::kExitFailure;
  }
  if (!fig.error.empty()) {
    spdlog::error("{}", fig.error);
    return cli::kExitFailure;
  }
  return cli::kExitOk;
}

void progressLine(bool on, const std::string& stage, const std::string& text) {
  if (on) logging::progress(stage, text);
}

std::string runReport(const HardwareRunOptions& o, unit::HardwareUnit& hu) {
  std::string md = "Unit file " + o.unit_file + ". Devices:\n\n";
  for (const auto& d : hu.devices()) md += "- " + d + "\n";
  const unit::UnitStats s = hu.stats();
  md += "\n```\n" + unitReport(s) + hu.counters().report() + s.last_run.report() + "```\n";
  return md;
}

// Writes report.md and says where; the exit code of the stages.
int finish(const HardwareRunOptions& o, const OutputDir& out, JobReport& report,
           unit::HardwareUnit& hu, const std::expected<void, std::string>& done) {
  if (o.progress) logging::endProgress();
  report.section("The unit", runReport(o, hu));
  if (!done) report.section("Stopped by an error", done.error() + "\n");
  if (stopRequested()) report.section("Stopped", "A signal asked the unit to stop.\n");
  if (auto w = report.write(out); !w) {
    spdlog::error("{}", w.error());
    return cli::kExitFailure;
  }
  std::fputs(unitReport(hu.stats()).c_str(), stdout);
  std::printf("report: %s\n", (o.out_dir / "report.md").c_str());
  if (!done) {
    spdlog::error("{}", done.error());
    return cli::kExitFailure;
  }
  return cli::kExitOk;
}

int calibrateMode(const HardwareRunOptions& o, unit::HardwareUnit& hu, const OutputDir& out) {
  unit::RigPlaneCapture capture(hu);
  std::expected<unit::BoardSession, std::string> session =
      std::unexpected(std::string("no board session"));
  if (o.board_session) {
    session = o.board_session(hu.unit());
  } else {
    auto board = vision::parseBoardSpec(o.board);
    if (!board) {
      spdlog::error("--board: {}", board.error());
      return cli::kExitBadInput;
    }
    TechnicianOptions t;
    t.board = *board;
    t.views_per_projector = o.views;
    session =
        technicianBoardSession(capture, hu.unit(), t, o.input ? *o.input : std::cin, std::cerr);
  }
  if (!session) {
    spdlog::error("{}", session.error());
    return cli::kExitBadInput;
  }
  JobReport report("procamd calibrate on hardware: " + hu.unit().name);
  HardwareCalibrateOptions copt;
  copt.progress = [&](const std::string& l) { progressLine(o.progress, "calibrate", l); };
  auto cal = calibrateOnUnit(hu, *session, copt, out);
  std::expected<void, std::string> done;
  if (cal)
    report.section("Calibration", cal->markdown);
  else
    done = std::unexpected(cal.error());
  return finish(o, out, report, hu, done);
}

int calibratedMode(const HardwareRunOptions& o, unit::HardwareUnit& hu, sched::Clock& clock,
                   const unit::UnitCalibration& calib, const OutputDir& out) {
  JobReport report("procamd " + o.mode + " on hardware: " + hu.unit().name);
  auto scan = scanOnUnit(hu, calib, out,
                         [&](const std::string& l) { progressLine(o.progress, "scan", l); });
  std::expected<void, std::string> done;
  if (!scan) return finish(o, out, report, hu, std::unexpected(scan.error()));
  report.section("Scan and surface model", scan->markdown);
  if (o.mode == "run" && !stopRequested()) {
    auto tracker = unitViewerTracker(hu.unit(), o.tracker_listen);
    if (!tracker) {
      spdlog::error("{}", tracker.error());
      return cli::kExitBadInput;
    }
    HardwareDisplayOptions d;
    d.frames = o.frames;
    d.render_every = o.render_every;
    d.content = o.content;
    d.look_at_mm = o.look_at_mm;
    d.on_frame = o.on_display_frame;
    d.progress = [&](const std::string& l) { progressLine(o.progress, "run", l); };
    // Each drift and autocalibration as it happens, on a line of its own (a progress line
    // shown is cleared first and drawn again by the next progress call).
    d.on_event = [&](const std::string& l) { spdlog::info("[run] {}", l); };
    auto shown = displayOnUnit(hu, clock, calib, scan->model, **tracker, d);
    if (shown) {
      std::string md = shown->markdown;
      // The poses autocalibration recovered, for the technician to compare or take as --calib
      // (the next run scans afresh either way).
      const bool recovered = std::any_of(shown->drifts.begin(), shown->drifts.end(),
                                         [](const auto& e) { return e.recovered; });
      if (recovered) {
        auto written = out.writeWith("calib_recovered.yml", [&](const std::filesystem::path& tmp) {
          return unit::writeUnitCalibration(tmp, shown->calibration, hu.unit().name);
        });
        if (written)
          md += "\nWritten: calib_recovered.yml (the calibration with the recovered poses).\n";
        else
          done = std::unexpected(written.error());
      }
      report.section("Display", md);
    } else {
      done = std::unexpected(shown.error());
    }
  }
  return finish(o, out, report, hu, done);
}

}  // namespace

int runHardware(const HardwareRunOptions& o) {
  sched::MonotonicClock clock;
  return runHardware(o, unit::realHardwareDevices(), clock);
}

int runHardware(const HardwareRunOptions& o, const unit::HardwareDevices& devices,
                sched::Clock& clock) {
  if (o.mode != "timing" && o.mode != "calibrate" && o.mode != "scan" && o.mode != "run") {
    spdlog::error("--mode {} without --simulate: expected timing, calibrate, scan or run", o.mode);
    return cli::kExitBadInput;
  }
  if (o.mode == "calibrate" && o.board.empty() && !o.board_session) {
    spdlog::error(
        "--mode calibrate without --simulate needs --board chess:COLSxROWS:MM (the printed "
        "board's inner corners and square size)");
    return cli::kExitBadInput;
  }
  if (o.mode == "calibrate" && !o.board.empty())
    if (auto b = vision::parseBoardSpec(o.board); !b) {
      spdlog::error("--board: {}", b.error());
      return cli::kExitBadInput;
    }
  auto u = hw::loadUnitFile(o.unit_file);
  if (!u) {
    spdlog::error("{}", u.error());
    return cli::kExitBadInput;
  }
  // A given calibration is read and checked before any device is opened or anything written.
  std::optional<unit::UnitCalibration> calib;
  if (!o.calibration_file.empty() && (o.mode == "scan" || o.mode == "run")) {
    auto c = unit::readUnitCalibration(o.calibration_file);
    if (!c) {
      spdlog::error("--calib: {}", c.error());
      return cli::kExitBadInput;
    }
    if (auto ok = checkCalibrationForUnit(*c, *u, o.calibration_file); !ok) {
      spdlog::error("{}", ok.error());
      return cli::kExitBadInput;
    }
    calib = std::move(*c);
  }
  auto plan = sched::buildPlan(u->plan, u->timing);
  if (!plan) {
    spdlog::error("{}: plan: {}", o.unit_file, plan.error());
    return cli::kExitBadInput;
  }
  const auto violations = sched::validatePlan(*plan, u->timing);
  if (!violations.empty()) {
    // One message, a rule a line: one journal entry, the text it always was on a terminal.
    std::string message =
        fmt::format("{}: the plan breaks {} timing rule(s):", o.unit_file, violations.size());
    for (const auto& v : violations) message += "\n  " + v.describe();
    spdlog::error("{}", message);
    return cli::kExitFailure;
  }
  unit::HardwareUnitOptions hopt;
  hopt.v4l2_trigger_control = o.trigger_control;
  auto hu = unit::HardwareUnit::open(*u, clock, devices, hopt);
  if (!hu) {
    spdlog::error("{}", hu.error());
    return cli::kExitFailure;
  }
  std::printf(
      "unit %s (%s) on hardware: %zu projector(s), %zu camera(s), plan '%s' of %zu "
      "frame(s)\n",
      u->name.c_str(), o.unit_file.c_str(), u->projectors.size(), u->cameras.size(),
      std::string(sched::planKindName(plan->kind)).c_str(), plan->frames.size());
  for (const auto& d : (*hu)->devices()) std::printf("  %s\n", d.c_str());

  const sched::Nanos period = sched::framePeriodForRate(u->timing.frame_rate_hz);
  if (o.mode == "calibrate" || calib) {
    auto out = OutputDir::open(o.out_dir);
    if (!out) {
      spdlog::error("--out: {}", out.error());
      return OutputDir::openFailureCode(o.out_dir);
    }
    if (o.mode == "calibrate") return calibrateMode(o, **hu, *out);
    return calibratedMode(o, **hu, clock, *calib, *out);
  }
  if (o.mode == "scan") {
    // Two cycles: the frame lock locks within the first, so at least one whole code set of
    // every pair follows it.
    const auto cycle = static_cast<std::int64_t>(plan->frames.size());
    return scanOrRun(o, **hu, 2 * cycle + 60);
  }
  if (o.mode == "run") return scanOrRun(o, **hu, o.frames);

  const std::int64_t frames =
      std::max<std::int64_t>(1, (o.duration.count() + period.count() / 2) / period.count());
  unit::RunHooks hooks;
  hooks.on_diagnostics = [&](const unit::UnitStats&) {
    if (stopRequested()) (*hu)->requestStop();
  };
  std::printf("running %lld frames (%.3f s) on the %s clock\n", static_cast<long long>(frames),
              static_cast<double>(frames * period.count()) / 1e9,
              clock.simulated() ? "simulated" : "monotonic");
  auto r = (*hu)->run(frames, hooks);
  // The unit runs on without real-time scheduling: degraded, not failed.
  if (!(*hu)->realtimeWarning().empty()) spdlog::warn("{}", (*hu)->realtimeWarning());
  const unit::UnitStats s = (*hu)->stats();
  std::fputs(s.last_run.report().c_str(), stdout);
  std::fputs(unitReport(s).c_str(), stdout);
  std::fputs((*hu)->counters().report().c_str(), stdout);
  if (!r) {
    spdlog::error("{}", r.error());
    return cli::kExitFailure;
  }
  if (s.last_run.lock_state != sched::LockState::Locked) {
    spdlog::error(
        "{}: the frame lock ended '{}' after {} frames: expected it locked to projector {}'s "
        "frame-start edges ({} edges seen on its frame_start_line)",
        o.unit_file, sched::lockStateName(s.last_run.lock_state), frames,
        u->projectors[static_cast<std::size_t>((*hu)->edgeProjector())].name,
        (*hu)->counters().frame_edges);
    return cli::kExitFailure;
  }
  return cli::kExitOk;
}

}  // namespace procam::host
