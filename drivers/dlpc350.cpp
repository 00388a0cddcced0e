#include "drivers/dlpc350.hpp"

#include <cstdio>

namespace procam::drivers {

using namespace dlpc350;

namespace {

std::string versionText(std::uint32_t v) {
  // Bytes 3, 2 and 1:0 are major, minor and patch (DLPU010, "Read Firmware Version").
  return std::to_string(v >> 24) + "." + std::to_string((v >> 16) & 0xFF) + "." +
         std::to_string(v & 0xFFFF);
}

std::uint32_t u32At(const std::vector<std::uint8_t>& b, std::size_t i) {
  return static_cast<std::uint32_t>(b[i]) | (static_cast<std::uint32_t>(b[i + 1]) << 8) |
         (static_cast<std::uint32_t>(b[i + 2]) << 16) |
         (static_cast<std::uint32_t>(b[i + 3]) << 24);
}

}  // namespace

std::string Dlpc350Version::text() const {
  return "application " + versionText(application) + ", API " + versionText(api) +
         ", software config " + versionText(software_config) + ", sequencer config " +
         versionText(sequencer_config);
}

Dlpc350::Dlpc350(std::unique_ptr<UsbTransport> transport, sched::Clock& clock,
                 Dlpc350Options options)
    : transport_(std::move(transport)), clock_(clock), opt_(options) {}

std::string Dlpc350::describe() const {
  return transport_->describe();
}

std::string Dlpc350::where(Command command) const {
  return transport_->describe() + ": command " + commandText(command);
}

Result<void> Dlpc350::ensureOpen() {
  if (transport_->isOpen()) return {};
  auto opened = transport_->open();
  if (!opened) return std::unexpected(opened.error());
  if (was_open_) ++counters_.reconnects;
  was_open_ = true;
  // A fresh connection may still hold a reply meant for the old one.
  resync_ = true;
  return {};
}

void Dlpc350::flushLateReplies() {
  UsbReport r;
  for (int i = 0; i < 16; ++i) {
    if (!transport_->read(r, opt_.flush_timeout)) break;
    ++counters_.flushed_replies;
  }
  resync_ = false;
}

Result<std::vector<std::uint8_t>> Dlpc350::transact(bool is_read, Command command,
                                                    std::span<const std::uint8_t> params,
                                                    std::size_t length) {
  if (auto ok = ensureOpen(); !ok) {
    Error e = ok.error();
    e.message = where(command) + ": " + e.message;
    return std::unexpected(e);
  }
  if (resync_) flushLateReplies();
  const std::uint8_t seq = ++sequence_;
  ++counters_.commands;
  const auto reports = encodeMessage(is_read, seq, command, params);
  for (std::size_t i = 0; i < reports.size(); ++i) {
    auto w = transport_->write(reports[i], opt_.write_timeout);
    if (!w) {
      resync_ = true;
      return fail(w.error().code, where(command) + " value [" + hexBytes(params) + "]: report " +
                                      std::to_string(i + 1) + " of " +
                                      std::to_string(reports.size()) + ": " + w.error().message);
    }
  }
  UsbReport first;
  auto r = transport_->read(first, opt_.reply_timeout);
  if (!r) {
    resync_ = true;
    const auto ms = opt_.reply_timeout.count() / 1'000'000;
    return fail(r.error().code, where(command) + " value [" + hexBytes(params) + "]: " +
                                    (r.error().code == ErrorCode::Timeout
                                         ? "no reply within " + std::to_string(ms) + " ms"
                                         : r.error().message));
  }
  const ReplyHeader h = decodeReplyHeader(first);
  if (h.sequence != seq) {
    resync_ = true;
    return fail(ErrorCode::SequenceMismatch, where(command) + ": reply echoed sequence " +
                                                 std::to_string(h.sequence) + ", expected " +
                                                 std::to_string(seq));
  }
  if (h.nack())
    return fail(ErrorCode::Nack, where(command) + " value [" + hexBytes(params) +
                                     "]: controller answered NACK (refused)");
  if (!is_read) return std::vector<std::uint8_t>{};
  if (h.length < length)
    return fail(ErrorCode::Protocol, where(command) + ": reply has " + std::to_string(h.length) +
                                         " data bytes, expected " + std::to_string(length));
  std::vector<std::uint8_t> data(first.begin() + kHeaderSize, first.end());
  for (std::size_t i = 1; i < reportsForReply(h.length); ++i) {
    UsbReport more;
    auto m = transport_->read(more, opt_.reply_timeout);
    if (!m) {
      resync_ = true;
      return fail(m.error().code, where(command) + ": reply report " + std::to_string(i + 1) +
                                      " missing: " + m.error().message);
    }
    data.insert(data.end(), more.begin(), more.end());
  }
  data.resize(length);
  return data;
}

Result<void> Dlpc350::write(Command command, std::span<const std::uint8_t> params) {
  auto r = transact(false, command, params, 0);
  if (!r) return std::unexpected(r.error());
  return {};
}

Result<std::vector<std::uint8_t>> Dlpc350::read(Command command, std::size_t length,
                                                std::span<const std::uint8_t> params) {
  return transact(true, command, params, length);
}

Result<std::uint8_t> Dlpc350::readByte(Command command) {
  auto r = read(command, 1);
  if (!r) return std::unexpected(r.error());
  return (*r)[0];
}

Result<void> Dlpc350::stop() {
  const std::uint8_t v = kSequenceStop;
  return write(kSequenceControl, {&v, 1});
}

Result<void> Dlpc350::pause() {
  const std::uint8_t v = kSequencePause;
  return write(kSequenceControl, {&v, 1});
}

Result<void> Dlpc350::start() {
  const std::uint8_t v = kSequenceStart;
  return write(kSequenceControl, {&v, 1});
}

Result<void> Dlpc350::validate() {
  if (auto w = write(kValidate, {}); !w) return w;
  // Validation runs in the controller; poll the status on our clock until it is done.
  const sched::TimePoint deadline = clock_.now() + opt_.validate_timeout;
  while (true) {
    auto s = readByte(kValidate);
    ++counters_.validation_polls;
    if (!s) return std::unexpected(s.error());
    if ((*s & kValidBusy) == 0) {
      if (*s != 0) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", *s);
        return fail(ErrorCode::ValidationFailed,
                    where(kValidate) + ": sequence rejected, status " + hex + ": " +
                        validationFlagNames(*s) + " (expected 0x00)",
                    *s);
      }
      return {};
    }
    const sched::TimePoint now = clock_.now();
    if (now >= deadline)
      return fail(ErrorCode::ValidationBusy,
                  where(kValidate) + ": still busy (bit 7) after " +
                      std::to_string(opt_.validate_timeout.count() / 1'000'000) + " ms",
                  *s);
    clock_.sleepUntil(std::min(deadline, now + opt_.validate_poll));
  }
}

Result<void> Dlpc350::program(const Sequence& s) {
  auto one = [&](Command c, std::uint8_t v) { return write(c, {&v, 1}); };
  if (auto r = stop(); !r) return r;
  if (auto r = one(kDisplayMode, kModePattern); !r) return r;
  if (auto r = one(kPatternSource, kSourceVideoPort); !r) return r;
  const std::uint8_t lut[4] = {s.lut.entries_minus_1, s.lut.repeat,
                               s.lut.patterns_per_trig_out2_minus_1, s.lut.images_minus_1};
  if (auto r = write(kLutConfig, lut); !r) return r;
  if (auto r = one(kTriggerMode, kTriggerVsync); !r) return r;
  std::vector<std::uint8_t> ep;
  putU32(ep, s.exposure_us);
  putU32(ep, s.period_us);
  if (auto r = write(kExposurePeriod, ep); !r) return r;
  const std::uint8_t t1[3] = {s.trig_out1.invert, s.trig_out1.rising, s.trig_out1.falling};
  if (auto r = write(kTrigOut1, t1); !r) return r;
  const std::uint8_t t2[2] = {s.trig_out2.invert, s.trig_out2.rising};
  if (auto r = write(kTrigOut2, t2); !r) return r;
  if (auto r = one(kMailboxControl, kMailboxPatternLut); !r) return r;
  auto entries = [&]() -> Result<void> {
    if (auto r = one(kMailboxAddress, 0); !r) return r;
    std::vector<std::uint8_t> data;
    for (const PatternEntry& e : s.entries) {
      const auto b = packEntry(e);
      data.insert(data.end(), b.begin(), b.end());
    }
    return write(kMailboxData, data);
  }();
  if (!entries) {
    // Leave the mailbox closed where the controller still listens; the original error stands.
    (void)one(kMailboxControl, kMailboxClose);
    return entries;
  }
  if (auto r = one(kMailboxControl, kMailboxClose); !r) return r;
  return validate();
}

Result<void> Dlpc350::programPlan(const sched::SlotPlan& plan, int projector,
                                  const SequenceTiming& timing) {
  auto seq = sequenceFromPlan(plan, projector, timing);
  if (!seq) return fail(ErrorCode::InvalidArgument, describe() + ": " + seq.error());
  return program(*seq);
}

Result<ProjectorStatus> Dlpc350::status() {
  ProjectorStatus st;
  auto hw = readByte(kHardwareStatus);
  if (!hw) return std::unexpected(hw.error());
  auto sys = readByte(kSystemStatus);
  if (!sys) return std::unexpected(sys.error());
  auto mainst = readByte(kMainStatus);
  if (!mainst) return std::unexpected(mainst.error());
  st.hardware = *hw;
  st.system = *sys;
  st.main = *mainst;
  // Main status bit 1: sequencer running (DLPU010 "Read Main Status"; unconfirmed).
  st.running = (st.main & 0x02) != 0;
  char buf[96];
  std::snprintf(buf, sizeof buf, "hardware 0x%02X%s, system 0x%02X, main 0x%02X (%s)", st.hardware,
                (st.hardware & 0x01) ? " init ok" : " init NOT done", st.system, st.main,
                st.running ? "sequencer running" : "sequencer stopped");
  st.text = buf;
  return st;
}

Result<void> Dlpc350::setLedCurrents(const LedCurrents& c) {
  const std::uint8_t v[3] = {c.red, c.green, c.blue};
  return write(kLedCurrent, v);
}

Result<void> Dlpc350::setLedEnable(std::uint8_t leds, bool sequencer) {
  // Bit 3 selects manual control from bits 2:0 (DLPU010 "LED Enable"; unconfirmed): clear it so
  // that the pattern sequence switches the LEDs per plane.
  const std::uint8_t v = static_cast<std::uint8_t>((leds & 0x7) | (sequencer ? 0 : 0x08));
  return write(kLedEnable, {&v, 1});
}

Result<Dlpc350Version> Dlpc350::version() {
  auto r = read(kVersion, 16);
  if (!r) return std::unexpected(r.error());
  return Dlpc350Version{u32At(*r, 0), u32At(*r, 4), u32At(*r, 8), u32At(*r, 12)};
}

Result<std::string> Dlpc350::firmwareVersion() {
  auto v = version();
  if (!v) return std::unexpected(v.error());
  return v->text();
}

}  // namespace procam::drivers
