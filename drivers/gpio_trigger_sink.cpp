#include "drivers/gpio_trigger_sink.hpp"

#include <algorithm>

namespace procam::drivers {

GpioTriggerSink::GpioTriggerSink(sched::Clock& clock, std::unique_ptr<GpioOutputs> outputs,
                                 std::vector<TriggerLine> lines, GpioTriggerOptions options)
    : clock_(clock),
      out_(std::move(outputs)),
      opt_(options),
      wake_(clock.makeSignal()),
      done_(clock.makeSignal()) {
  bit_of_camera_.fill(-1);
  width_of_bit_.fill(opt_.default_width);
  const std::size_t n = std::min<std::size_t>({lines.size(), out_ ? out_->size() : 0, 64});
  for (std::size_t i = 0; i < n; ++i) {
    const int cam = lines[i].camera;
    if (cam >= 0 && cam < 64)
      bit_of_camera_[static_cast<std::size_t>(cam)] = static_cast<std::int8_t>(i);
    if (lines[i].width.count() > 0) width_of_bit_[i] = lines[i].width;
  }
  // The seat is taken here so that, on the simulated clock, time cannot run past a pulse's end
  // before the lowering thread exists.
  seat_ = clock_.reserveSeat();
  lowerer_ = std::thread([this] { lowerLoop(); });
}

GpioTriggerSink::~GpioTriggerSink() {
  stop_.store(true, std::memory_order_release);
  wake_->notify();
  // A clock wait, not just join(): a destroying thread seated on the simulated clock must let
  // time pass for the lowering thread to finish.
  done_->wait();
  lowerer_.join();
}

void GpioTriggerSink::write() {
  // One writer at a time holds the token; a thread that finds it taken leaves its change to the
  // holder, which re-reads the wanted mask after its ioctl and writes again if it moved. Both the
  // token and the mask use sequentially consistent operations: each side stores one and then
  // loads the other, which weaker orderings would let pass each other.
  while (true) {
    if (writing_.exchange(true)) return;
    const std::uint64_t v = wanted_.load();
    if (!out_->set(v)) write_errors_.fetch_add(1, std::memory_order_relaxed);
    writing_.store(false);
    if (wanted_.load() == v) return;
  }
}

void GpioTriggerSink::fire(const sched::TriggerEvent& ev) {
  // A full log ring counts the loss itself (counters().log_dropped); the pulse still goes out.
  (void)fired_.push(ev);
  const int bit =
      ev.camera >= 0 && ev.camera < 64 ? bit_of_camera_[static_cast<std::size_t>(ev.camera)] : -1;
  if (bit < 0) {
    unknown_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (!ev.valid && !opt_.pulse_invalid) {
    skipped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::uint64_t mask = std::uint64_t{1} << bit;
  wanted_.fetch_or(mask);
  write();
  const sched::TimePoint rose = clock_.now();
  pulses_.fetch_add(1, std::memory_order_relaxed);
  if (!falls_.push(Fall{mask, rose + width_of_bit_[static_cast<std::size_t>(bit)]})) {
    // No room to schedule the fall: a pulse cut short beats a line stuck high.
    full_.fetch_add(1, std::memory_order_relaxed);
    wanted_.fetch_and(~mask);
    write();
    return;
  }
  wake_->notify();
}

void GpioTriggerSink::lowerLoop() {
  seat_->enter();
  std::vector<Fall> pending;
  pending.reserve(falls_.capacity());
  while (true) {
    while (auto f = falls_.pop()) pending.push_back(*f);
    // Stopping waits for the pulses in flight to end on time: none is cut short, none outlives
    // the sink.
    if (pending.empty() && stop_.load(std::memory_order_acquire)) break;
    sched::TimePoint next = sched::TimePoint::max();
    for (const Fall& f : pending) next = std::min(next, f.at);
    wake_->waitUntil(next);
    while (auto f = falls_.pop()) pending.push_back(*f);
    const sched::TimePoint now = clock_.now();
    std::uint64_t due = 0, later = 0;
    for (const Fall& f : pending) (f.at <= now ? due : later) |= f.bits;
    // A line raised again before its first pulse ended stays high until the later pulse ends.
    due &= ~later;
    std::erase_if(pending, [&](const Fall& f) { return f.at <= now; });
    if (due != 0) {
      wanted_.fetch_and(~due);
      write();
    }
  }
  done_->notify();
  seat_.reset();
}

bool GpioTriggerSink::nextFired(sched::TriggerEvent* event) {
  auto e = fired_.pop();
  if (!e) return false;
  *event = *e;
  return true;
}

GpioTriggerCounters GpioTriggerSink::counters() const {
  GpioTriggerCounters c;
  c.pulses = pulses_.load(std::memory_order_relaxed);
  c.skipped_invalid = skipped_.load(std::memory_order_relaxed);
  c.unknown_camera = unknown_.load(std::memory_order_relaxed);
  c.write_errors = write_errors_.load(std::memory_order_relaxed);
  c.fall_queue_full = full_.load(std::memory_order_relaxed);
  c.log_dropped = fired_.dropped();
  return c;
}

}  // namespace procam::drivers
