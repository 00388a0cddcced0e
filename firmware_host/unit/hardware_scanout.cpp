#include "firmware_host/unit/hardware_scanout.hpp"

namespace procam::unit {

ScanoutHandoff::ScanoutHandoff(sched::Clock& clock, std::unique_ptr<drivers::Scanout> scanout,
                               int projector, sched::Nanos timeout)
    : clock_(clock),
      scanout_(std::move(scanout)),
      projector_(projector),
      timeout_(timeout),
      wake_(clock.makeSignal()),
      done_(clock.makeSignal()) {
  packed_.resize(std::size_t{scanout_->width()} * scanout_->height() * 3);
}

ScanoutHandoff::~ScanoutHandoff() {
  stop();
}

void ScanoutHandoff::start(FrameSource source) {
  stop();
  source_ = std::move(source);
  {
    std::lock_guard lk(mu_);
    stopping_ = false;
    has_pending_ = false;
  }
  // Reserved here, as GpioTriggerSink does, so simulated time cannot move before the thread is
  // on the clock.
  seat_ = clock_.reserveSeat();
  thread_ = std::thread([this] {
    seat_->enter();
    loop();
    done_->notify();
    seat_.reset();
  });
}

void ScanoutHandoff::publish(const FrameRequest& request) noexcept {
  requested_.fetch_add(1, std::memory_order_relaxed);
  std::unique_lock lk(mu_, std::try_to_lock);
  if (!lk.owns_lock()) {
    busy_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (has_pending_) superseded_.fetch_add(1, std::memory_order_relaxed);
  pending_ = request;
  has_pending_ = true;
  lk.unlock();
  wake_->notify();
}

void ScanoutHandoff::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lk(mu_);
    stopping_ = true;
  }
  wake_->notify();
  // A clock wait before join(): on the simulated clock the thread needs its turn to finish.
  done_->wait();
  thread_.join();
}

void ScanoutHandoff::loop() {
  while (true) {
    FrameRequest r;
    bool take = false, stopping = false;
    {
      std::lock_guard lk(mu_);
      take = has_pending_;
      stopping = stopping_;
      if (take) r = pending_;
      has_pending_ = false;
    }
    if (take)
      show(r);
    else if (stopping)
      return;  // nothing left
    else
      wake_->wait();
  }
}

void ScanoutHandoff::show(const FrameRequest& r) {
  auto fail = [&](std::string why) {
    errors_.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard lk(mu_);
    last_error_ = std::move(why);
  };
  cv::Mat words = source_ ? source_(r) : cv::Mat();
  if (words.empty()) {
    repeated_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (words.type() != CV_32SC1 || words.cols != static_cast<int>(scanout_->width()) ||
      words.rows != static_cast<int>(scanout_->height())) {
    fail("projector " + std::to_string(projector_) + ": packed frame " +
         std::to_string(words.cols) + "x" + std::to_string(words.rows) + ": expected CV_32SC1 " +
         std::to_string(scanout_->width()) + "x" + std::to_string(scanout_->height()) + " (" +
         scanout_->describe() + ")");
    return;
  }
  packSlotWords(words, packed_);
  drivers::PackedFrameView view{scanout_->width(), scanout_->height(), scanout_->width() * 3,
                                packed_};
  if (auto p = scanout_->present(view, timeout_); !p) {
    fail(p.error().message);
    return;
  }
  presented_.fetch_add(1, std::memory_order_relaxed);
}

ScanoutCounters ScanoutHandoff::counters() const {
  ScanoutCounters c;
  c.requested = requested_.load(std::memory_order_relaxed);
  c.presented = presented_.load(std::memory_order_relaxed);
  c.superseded = superseded_.load(std::memory_order_relaxed);
  c.repeated = repeated_.load(std::memory_order_relaxed);
  c.busy = busy_.load(std::memory_order_relaxed);
  c.errors = errors_.load(std::memory_order_relaxed);
  std::lock_guard lk(mu_);
  c.last_error = last_error_;
  return c;
}

void packSlotWords(const cv::Mat& words, std::vector<std::uint8_t>& out) {
  out.resize(words.total() * 3);
  std::size_t i = 0;
  for (int y = 0; y < words.rows; ++y) {
    const auto* row = words.ptr<std::int32_t>(y);
    for (int x = 0; x < words.cols; ++x) {
      const auto w = static_cast<std::uint32_t>(row[x]);
      out[i++] = static_cast<std::uint8_t>(w & 0xffu);
      out[i++] = static_cast<std::uint8_t>((w >> 8) & 0xffu);
      out[i++] = static_cast<std::uint8_t>((w >> 16) & 0xffu);
    }
  }
}

}  // namespace procam::unit
