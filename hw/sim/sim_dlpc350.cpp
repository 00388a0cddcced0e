#include "hw/sim/sim_dlpc350.hpp"

#include <algorithm>
#include <cstdio>

namespace procam::hw::sim {
namespace {

using drivers::ErrorCode;
using drivers::fail;

// Command codes, (CMD2 << 8) | CMD3, as DLPU010 lists them (written out here, not taken from the
// driver, so that a driver mistake cannot be mirrored by the simulator).
constexpr std::uint16_t kDisplayMode = 0x1A1B, kSource = 0x1A22, kTrigMode = 0x1A23,
                        kExpPeriod = 0x1A29, kLutCfg = 0x1A31, kMbAddr = 0x1A32, kMbCtl = 0x1A33,
                        kMbData = 0x1A34, kValidate = 0x1A1A, kSeqCtl = 0x1A24, kTrig1 = 0x1A1D,
                        kTrig2 = 0x1A1E, kLedEnable = 0x1A07, kLedCurrent = 0x0B01,
                        kHwStatus = 0x1A0C, kSysStatus = 0x1A0A, kMainStatus = 0x1A0B,
                        kVersion = 0x0205;

std::uint32_t le32(const std::vector<std::uint8_t>& p, std::size_t i) {
  return static_cast<std::uint32_t>(p[i]) | (static_cast<std::uint32_t>(p[i + 1]) << 8) |
         (static_cast<std::uint32_t>(p[i + 2]) << 16) |
         (static_cast<std::uint32_t>(p[i + 3]) << 24);
}

std::string codeHex(std::uint16_t code) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02X %02X", code >> 8, code & 0xFF);
  return buf;
}

// Settings that only change while the sequence is stopped.
bool sequenceSetting(std::uint16_t code) {
  switch (code) {
    case kDisplayMode:
    case kSource:
    case kTrigMode:
    case kExpPeriod:
    case kLutCfg:
    case kMbAddr:
    case kMbCtl:
    case kMbData:
    case kTrig1:
    case kTrig2:
      return true;
    default:
      return false;
  }
}

// Parameter bytes of each write (-3: any positive multiple of 3).
int writeParams(std::uint16_t code) {
  switch (code) {
    case kDisplayMode:
    case kSource:
    case kTrigMode:
    case kMbAddr:
    case kMbCtl:
    case kSeqCtl:
    case kLedEnable:
      return 1;
    case kExpPeriod:
      return 8;
    case kLutCfg:
      return 4;
    case kTrig1:
      return 3;
    case kTrig2:
      return 2;
    case kLedCurrent:
      return 3;
    case kValidate:
      return 0;
    case kMbData:
      return -3;
    default:
      return -1;
  }
}

// Forwards to the device; what the driver owns.
class SimDlpc350Port final : public drivers::UsbTransport {
 public:
  explicit SimDlpc350Port(SimDlpc350& dev) : dev_(dev) {}
  drivers::Result<void> open() override { return dev_.open(); }
  void close() override { dev_.close(); }
  bool isOpen() const override { return dev_.isOpen(); }
  drivers::Result<void> write(const drivers::UsbReport& r, sched::Nanos t) override {
    return dev_.write(r, t);
  }
  drivers::Result<void> read(drivers::UsbReport& r, sched::Nanos t) override {
    return dev_.read(r, t);
  }
  std::string describe() const override { return dev_.describe(); }

 private:
  SimDlpc350& dev_;
};

}  // namespace

std::unique_ptr<drivers::UsbTransport> SimDlpc350::port() {
  return std::make_unique<SimDlpc350Port>(*this);
}

SimDlpc350::SimDlpc350(const sched::Clock& clock, SimDlpc350Config config)
    : clock_(clock), cfg_(config) {
  powerOn();
}

void SimDlpc350::powerOn() {
  state_ = SimSequenceState::Stopped;
  display_mode_ = 0;
  source_ = 0;
  trigger_mode_ = 0;
  exposure_us_ = period_us_ = 0;
  lut_config_ = {};
  trig_out1_ = {0, 187, 187};
  trig_out2_ = {0, 187};
  mailbox_ = 0;
  mailbox_address_ = 0;
  lut_.fill(0);
  led_enable_ = 0;
  led_current_ = {};
  validating_ = false;
  validation_result_ = 0;
  assembling_.clear();
  assemble_total_ = 0;
  replies_.clear();
  held_.clear();
}

drivers::Result<void> SimDlpc350::open() {
  std::lock_guard lock(mu_);
  if (!plugged_) return fail(ErrorCode::NotFound, "simulated DLPC350: not attached (unplugged)");
  open_ = true;
  return {};
}

void SimDlpc350::close() {
  std::lock_guard lock(mu_);
  open_ = false;
}

bool SimDlpc350::isOpen() const {
  std::lock_guard lock(mu_);
  return open_;
}

drivers::Result<void> SimDlpc350::write(const drivers::UsbReport& report, sched::Nanos) {
  std::lock_guard lock(mu_);
  if (!open_) return fail(ErrorCode::Disconnected, "simulated DLPC350: not open");
  if (!plugged_) {
    open_ = false;
    return fail(ErrorCode::Disconnected, "simulated DLPC350: interrupt OUT: device unplugged");
  }
  if (unplug_after_ >= 0 && unplug_after_-- == 0) {
    plugged_ = false;
    open_ = false;
    return fail(ErrorCode::Disconnected, "simulated DLPC350: interrupt OUT: device unplugged");
  }
  ++reports_;
  if (assemble_total_ == 0) {
    // A first report: the header says how many bytes the message has in all.
    const std::size_t length = static_cast<std::size_t>(report[2] | (report[3] << 8));
    assemble_total_ = 4 + length;
    assembling_.clear();
  }
  const std::size_t take = std::min<std::size_t>(64, assemble_total_ - assembling_.size());
  assembling_.insert(assembling_.end(), report.begin(), report.begin() + static_cast<long>(take));
  if (assembling_.size() < assemble_total_) return {};
  const std::vector<std::uint8_t> msg = std::move(assembling_);
  assembling_.clear();
  assemble_total_ = 0;
  handleMessage(msg[0], msg[1], std::vector<std::uint8_t>(msg.begin() + 4, msg.end()));
  return {};
}

drivers::Result<void> SimDlpc350::read(drivers::UsbReport& report, sched::Nanos) {
  std::lock_guard lock(mu_);
  if (!open_ || !plugged_) {
    open_ = false;
    return fail(ErrorCode::Disconnected, "simulated DLPC350: interrupt IN: device unplugged");
  }
  // Replies are queued as soon as a message is handled, so an empty queue means none is coming:
  // answering Timeout at once keeps tests fast and never hangs.
  if (replies_.empty()) {
    if (!held_.empty()) {
      replies_.insert(replies_.end(), held_.begin(), held_.end());
      held_.clear();
    }
    return fail(ErrorCode::Timeout, "simulated DLPC350: no reply");
  }
  report = replies_.front();
  replies_.pop_front();
  return {};
}

void SimDlpc350::reply(std::uint8_t flags, std::uint8_t seq,
                       const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> bytes{flags, seq, static_cast<std::uint8_t>(data.size() & 0xFF),
                                  static_cast<std::uint8_t>(data.size() >> 8)};
  bytes.insert(bytes.end(), data.begin(), data.end());
  for (std::size_t at = 0; at < bytes.size(); at += 64) {
    drivers::UsbReport r{};
    std::copy_n(bytes.begin() + static_cast<long>(at), std::min<std::size_t>(64, bytes.size() - at),
                r.begin());
    replies_.push_back(r);
  }
}

void SimDlpc350::handleMessage(std::uint8_t flags, std::uint8_t seq,
                               const std::vector<std::uint8_t>& body) {
  SimDlpCommand cmd;
  const bool read = (flags & 0x80) != 0;
  const bool wants_reply = (flags & 0x40) != 0;
  cmd.read = read;
  if (body.size() < 2) {
    cmd.nacked = true;
    cmd.why = "message shorter than its two command bytes";
  } else {
    cmd.code = static_cast<std::uint16_t>(body[0] | (body[1] << 8));
    cmd.params.assign(body.begin() + 2, body.end());
  }
  std::vector<std::uint8_t> data;
  if (!cmd.nacked) {
    if (nack_count_ > 0 && (nack_code_ == 0 || nack_code_ == cmd.code)) {
      --nack_count_;
      cmd.nacked = true;
      cmd.why = "injected NACK";
    } else {
      cmd.why = execute(read, cmd.code, cmd.params, data);
      cmd.nacked = !cmd.why.empty();
    }
  }
  log_.push_back(cmd);
  if (!wants_reply) return;
  if (drop_count_ > 0) {
    --drop_count_;
    return;
  }
  std::uint8_t echo = seq;
  if (corrupt_count_ > 0) {
    --corrupt_count_;
    echo = static_cast<std::uint8_t>(seq + 0x55);
  }
  const std::uint8_t out_flags =
      static_cast<std::uint8_t>((flags & 0xC7) | (cmd.nacked ? 0x20 : 0));
  const std::size_t before = replies_.size();
  reply(out_flags, echo, cmd.nacked ? std::vector<std::uint8_t>{} : data);
  if (late_count_ > 0) {
    --late_count_;
    held_.insert(held_.end(), replies_.begin() + static_cast<long>(before), replies_.end());
    replies_.resize(before);
  }
}

std::string SimDlpc350::execute(bool read, std::uint16_t code, const std::vector<std::uint8_t>& p,
                                std::vector<std::uint8_t>& out) {
  if (read) {
    switch (code) {
      case kValidate:
        out = {validationStatus()};
        return {};
      case kHwStatus:
        out = {0x01};
        return {};  // bit 0: initialisation done
      case kSysStatus:
        out = {0x01};
        return {};  // bit 0: internal memory test passed
      case kMainStatus:
        // bit 1: sequencer running; bit 3 (assumed): video port locked in video-port source
        out = {static_cast<std::uint8_t>((state_ == SimSequenceState::Running ? 0x02 : 0) |
                                         (source_ == 0 ? 0x08 : 0))};
        return {};
      case kVersion:
        for (std::uint32_t v : cfg_.version)
          for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
        return {};
      case kDisplayMode:
        out = {display_mode_};
        return {};
      case kSource:
        out = {source_};
        return {};
      case kTrigMode:
        out = {trigger_mode_};
        return {};
      case kSeqCtl:
        out = {static_cast<std::uint8_t>(state_ == SimSequenceState::Running  ? 2
                                         : state_ == SimSequenceState::Paused ? 1
                                                                              : 0)};
        return {};
      case kExpPeriod:
        for (std::uint32_t v : {exposure_us_, period_us_})
          for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
        return {};
      case kLutCfg:
        out.assign(lut_config_.begin(), lut_config_.end());
        return {};
      case kLedCurrent:
        out.assign(led_current_.begin(), led_current_.end());
        return {};
      case kLedEnable:
        out = {led_enable_};
        return {};
      default:
        return "read of unknown command " + codeHex(code);
    }
  }
  const int want = writeParams(code);
  if (want == -1) return "write of unknown command " + codeHex(code);
  if (want >= 0 && p.size() != static_cast<std::size_t>(want))
    return codeHex(code) + ": " + std::to_string(p.size()) + " parameter bytes, expected " +
           std::to_string(want);
  if (want == -3 && (p.empty() || p.size() % 3 != 0))
    return codeHex(code) + ": " + std::to_string(p.size()) +
           " parameter bytes, expected a multiple of 3";
  if (sequenceSetting(code) && state_ != SimSequenceState::Stopped)
    return codeHex(code) + " while the sequence runs: stop it first";
  if (sequenceSetting(code)) validating_ = false;  // any change needs a new validation
  switch (code) {
    case kDisplayMode:
      if (p[0] > 1) return "display mode " + std::to_string(p[0]) + ": expected 0 or 1";
      display_mode_ = p[0];
      return {};
    case kSource:
      if (p[0] != 0 && p[0] != 3)
        return "pattern source " + std::to_string(p[0]) + ": expected 0 or 3";
      source_ = p[0];
      return {};
    case kTrigMode:
      if (p[0] > 1) return "trigger mode " + std::to_string(p[0]) + ": expected 0 or 1";
      trigger_mode_ = p[0];
      return {};
    case kExpPeriod:
      exposure_us_ = le32(p, 0);
      period_us_ = le32(p, 4);
      return {};
    case kLutCfg:
      if (p[0] > 127) return "LUT entries-1 " + std::to_string(p[0]) + ": expected 0-127";
      std::copy(p.begin(), p.end(), lut_config_.begin());
      return {};
    case kTrig1:
      std::copy(p.begin(), p.end(), trig_out1_.begin());
      return {};
    case kTrig2:
      std::copy(p.begin(), p.end(), trig_out2_.begin());
      return {};
    case kMbCtl:
      if (p[0] > 2) return "mailbox " + std::to_string(p[0]) + ": expected 0, 1 or 2";
      mailbox_ = p[0];
      mailbox_address_ = 0;
      return {};
    case kMbAddr:
      if (mailbox_ != 2) return "mailbox address with the pattern LUT mailbox closed";
      if (p[0] > 127) return "mailbox address " + std::to_string(p[0]) + ": expected 0-127";
      mailbox_address_ = p[0];
      return {};
    case kMbData:
      if (mailbox_ != 2) return "mailbox data with the pattern LUT mailbox closed";
      if (mailbox_address_ + p.size() / 3 > lut_.size()) return "mailbox data past entry 127";
      for (std::size_t i = 0; i < p.size(); i += 3)
        lut_[mailbox_address_++] =
            static_cast<std::uint32_t>(p[i] | (p[i + 1] << 8) | (p[i + 2] << 16));
      return {};
    case kValidate:
      if (mailbox_ != 0) return "validate with the mailbox open: close it first";
      validating_ = true;
      validation_done_ = clock_.now() + cfg_.validation_time;
      validation_result_ = computeValidation();
      return {};
    case kSeqCtl:
      if (p[0] > 2) return "sequence control " + std::to_string(p[0]) + ": expected 0, 1 or 2";
      if (p[0] == 2) {
        if (display_mode_ != 1) return "start in video mode: select pattern mode first";
        if (validationStatus() & 0x80) return "start while validating";
        if (!validating_ || validation_result_ != 0)
          return "start without a passed validation since the last change";
        state_ = SimSequenceState::Running;
      } else {
        state_ = p[0] == 1 ? SimSequenceState::Paused : SimSequenceState::Stopped;
      }
      return {};
    case kLedEnable:
      led_enable_ = p[0];
      return {};
    case kLedCurrent:
      std::copy(p.begin(), p.end(), led_current_.begin());
      return {};
    default:
      return "unhandled " + codeHex(code);
  }
}

std::uint8_t SimDlpc350::validationStatus() const {
  if (!validating_) return validation_result_;
  if (clock_.now() < validation_done_) return 0x80;
  return validation_result_;
}

std::uint8_t SimDlpc350::computeValidation() const {
  std::uint8_t status = 0;
  const std::size_t entries = static_cast<std::size_t>(lut_config_[0]) + 1;
  std::uint32_t min_exposure = cfg_.min_exposure_us_1bit;
  std::uint64_t run_us = 0, worst_run_us = 0;  // periods between VSYNC-triggered entries
  for (std::size_t i = 0; i < entries; ++i) {
    const std::uint32_t e = lut_[i];
    const int trigger = static_cast<int>(e & 0x3);
    const int pattern = static_cast<int>((e >> 2) & 0x3F);
    const int depth = static_cast<int>((e >> 8) & 0xF);
    if (depth < 1 || depth > 8 || pattern >= 24 / depth) status |= 0x02;
    if (depth > 1) min_exposure = std::max<std::uint32_t>(min_exposure, 8333);
    if (trigger == 0 && trigger_mode_ == 0) run_us = 0;
    run_us += period_us_;
    worst_run_us = std::max(worst_run_us, run_us);
  }
  if (period_us_ == 0 || exposure_us_ > period_us_ || exposure_us_ < min_exposure) status |= 0x01;
  const auto frame_us = static_cast<std::uint64_t>(cfg_.video_frame_period.count() / 1000);
  if (trigger_mode_ == 0 && source_ == 0 && worst_run_us > frame_us) status |= 0x01;
  if (exposure_us_ < period_us_ && period_us_ - exposure_us_ < cfg_.min_dark_gap_us) status |= 0x10;
  return status;
}

void SimDlpc350::nackNext(std::uint16_t code, int count) {
  std::lock_guard lock(mu_);
  nack_code_ = code;
  nack_count_ = count;
}
void SimDlpc350::dropReplies(int count) {
  std::lock_guard lock(mu_);
  drop_count_ = count;
}
void SimDlpc350::corruptEcho(int count) {
  std::lock_guard lock(mu_);
  corrupt_count_ = count;
}
void SimDlpc350::lateReplies(int count) {
  std::lock_guard lock(mu_);
  late_count_ = count;
}
void SimDlpc350::unplug() {
  std::lock_guard lock(mu_);
  plugged_ = false;
}
void SimDlpc350::unplugAfterReports(int reports) {
  std::lock_guard lock(mu_);
  unplug_after_ = reports;
}
void SimDlpc350::replug(bool power_cycle) {
  std::lock_guard lock(mu_);
  plugged_ = true;
  open_ = false;  // the host must open the new device
  unplug_after_ = -1;
  if (power_cycle) {
    powerOn();
    ++power_cycles_;
  }
}

std::vector<SimDlpCommand> SimDlpc350::log() const {
  std::lock_guard lock(mu_);
  return log_;
}
void SimDlpc350::clearLog() {
  std::lock_guard lock(mu_);
  log_.clear();
}
std::vector<SimDlpLutEntry> SimDlpc350::lut() const {
  std::lock_guard lock(mu_);
  std::vector<SimDlpLutEntry> out;
  for (std::size_t i = 0; i <= lut_config_[0]; ++i) {
    const std::uint32_t e = lut_[i];
    out.push_back(SimDlpLutEntry{static_cast<int>(e & 3), static_cast<int>((e >> 2) & 0x3F),
                                 static_cast<int>((e >> 8) & 0xF), static_cast<int>((e >> 12) & 7),
                                 ((e >> 16) & 1) != 0, ((e >> 17) & 1) != 0, ((e >> 18) & 1) != 0,
                                 ((e >> 19) & 1) != 0});
  }
  return out;
}
SimSequenceState SimDlpc350::state() const {
  std::lock_guard lock(mu_);
  return state_;
}
std::uint32_t SimDlpc350::exposureUs() const {
  std::lock_guard lock(mu_);
  return exposure_us_;
}
std::uint32_t SimDlpc350::periodUs() const {
  std::lock_guard lock(mu_);
  return period_us_;
}
std::uint8_t SimDlpc350::displayMode() const {
  std::lock_guard lock(mu_);
  return display_mode_;
}
std::uint8_t SimDlpc350::triggerMode() const {
  std::lock_guard lock(mu_);
  return trigger_mode_;
}
std::array<std::uint8_t, 3> SimDlpc350::ledCurrents() const {
  std::lock_guard lock(mu_);
  return led_current_;
}
int SimDlpc350::reportsReceived() const {
  std::lock_guard lock(mu_);
  return reports_;
}
int SimDlpc350::powerCycles() const {
  std::lock_guard lock(mu_);
  return power_cycles_;
}

}  // namespace procam::hw::sim
