#include "hw/sim/sim_gpio.hpp"

#include <algorithm>

namespace procam::hw::sim {

using drivers::ErrorCode;
using drivers::fail;

struct SimGpioChip::EdgeQueue {
  unsigned line = 0;
  drivers::EdgeKind kind = drivers::EdgeKind::Rising;
  bool active_low = false;
  std::deque<drivers::GpioEdge> edges;  // in stamp order
};

namespace {

class SimOutputs final : public drivers::GpioOutputs {
 public:
  SimOutputs(SimGpioChip& chip, std::vector<unsigned> lines, bool active_low, std::string what)
      : chip_(chip), lines_(std::move(lines)), active_low_(active_low), what_(std::move(what)) {}
  ~SimOutputs() override { chip_.release(lines_, nullptr); }
  drivers::LineStatus set(std::uint64_t values) noexcept override {
    chip_.setFromRequest(lines_, active_low_, values);
    return {};
  }
  std::size_t size() const override { return lines_.size(); }
  std::string describe() const override { return what_; }

 private:
  SimGpioChip& chip_;
  std::vector<unsigned> lines_;
  bool active_low_;
  std::string what_;
};

class SimEdgeInput final : public drivers::GpioEdgeInput {
 public:
  SimEdgeInput(SimGpioChip& chip, std::unique_ptr<SimGpioChip::EdgeQueue> q, std::string what)
      : chip_(chip), q_(std::move(q)), what_(std::move(what)) {}
  ~SimEdgeInput() override { chip_.release({q_->line}, q_.get()); }
  std::expected<bool, std::errc> poll(drivers::GpioEdge* edge) noexcept override {
    return chip_.popEdge(q_.get(), edge);
  }
  std::string describe() const override { return what_; }

 private:
  SimGpioChip& chip_;
  std::unique_ptr<SimGpioChip::EdgeQueue> q_;
  std::string what_;
};

}  // namespace

SimGpioChip::SimGpioChip(const sched::Clock& clock, SimGpioConfig config)
    : clock_(clock),
      cfg_(std::move(config)),
      level_(cfg_.lines, false),
      requested_(cfg_.lines, false),
      history_(cfg_.lines),
      rng_(cfg_.seed) {}

SimGpioChip::~SimGpioChip() = default;

sched::Nanos SimGpioChip::jitter(sched::Nanos max) {
  if (max.count() <= 0) return sched::Nanos(0);
  std::uniform_int_distribution<std::int64_t> d(0, max.count());
  return sched::Nanos(d(rng_));
}

drivers::Result<std::unique_ptr<drivers::GpioOutputs>> SimGpioChip::requestOutputs(
    const drivers::OutputRequest& r) {
  std::lock_guard lock(mu_);
  std::string what = describe() + " lines";
  for (unsigned l : r.lines) what += " " + std::to_string(l);
  if (r.lines.empty() || r.lines.size() > 64)
    return fail(ErrorCode::InvalidArgument, what + ": expected 1 to 64 lines");
  for (unsigned l : r.lines) {
    if (l >= cfg_.lines)
      return fail(ErrorCode::InvalidArgument, what + ": line " + std::to_string(l) +
                                                  " out of range, expected 0-" +
                                                  std::to_string(cfg_.lines - 1));
    if (requested_[l])
      return fail(ErrorCode::Busy, what + ": line " + std::to_string(l) + " already requested");
  }
  for (unsigned l : r.lines) requested_[l] = true;
  const sched::TimePoint now = clock_.now();
  for (std::size_t i = 0; i < r.lines.size(); ++i) {
    const bool active = ((r.initial >> i) & 1) != 0;
    changeLocked(r.lines[i], active != r.active_low, now);
  }
  return std::unique_ptr<drivers::GpioOutputs>(new SimOutputs(*this, r.lines, r.active_low, what));
}

drivers::Result<std::unique_ptr<drivers::GpioEdgeInput>> SimGpioChip::requestEdges(
    const drivers::EdgeRequest& r) {
  std::lock_guard lock(mu_);
  const std::string what = describe() + " line " + std::to_string(r.line);
  if (r.line >= cfg_.lines)
    return fail(ErrorCode::InvalidArgument,
                what + ": out of range, expected 0-" + std::to_string(cfg_.lines - 1));
  if (requested_[r.line]) return fail(ErrorCode::Busy, what + ": already requested");
  requested_[r.line] = true;
  auto q = std::make_unique<EdgeQueue>();
  q->line = r.line;
  q->kind = r.edges;
  q->active_low = r.active_low;
  edge_queues_[r.line] = q.get();
  return std::unique_ptr<drivers::GpioEdgeInput>(new SimEdgeInput(*this, std::move(q), what));
}

void SimGpioChip::release(const std::vector<unsigned>& lines, EdgeQueue* q) {
  std::lock_guard lock(mu_);
  for (unsigned l : lines) requested_[l] = false;
  if (q != nullptr) edge_queues_.erase(q->line);
}

void SimGpioChip::setFromRequest(const std::vector<unsigned>& lines, bool active_low,
                                 std::uint64_t values) {
  std::lock_guard lock(mu_);
  ++set_calls_;
  const sched::TimePoint at = clock_.now() + cfg_.output_latency + jitter(cfg_.output_jitter);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const bool active = ((values >> i) & 1) != 0;
    changeLocked(lines[i], active != active_low, at);
  }
}

void SimGpioChip::changeLocked(unsigned line, bool lvl, sched::TimePoint at) {
  if (line >= cfg_.lines || level_[line] == lvl) return;
  level_[line] = lvl;
  auto& history = history_[line];
  if (cfg_.history_limit > 0 && history.size() >= 2 * cfg_.history_limit)
    history.erase(history.begin(),
                  history.begin() + static_cast<std::ptrdiff_t>(cfg_.history_limit));
  history.push_back(SimLineTransition{lvl, at});
  if (auto it = edge_queues_.find(line); it != edge_queues_.end()) {
    EdgeQueue& q = *it->second;
    const bool rising = lvl != q.active_low;  // as the consumer sees the line
    const bool wanted =
        q.kind == drivers::EdgeKind::Both || (q.kind == drivers::EdgeKind::Rising) == rising;
    if (wanted) {
      const sched::TimePoint stamp = at + cfg_.input_latency + jitter(cfg_.input_jitter);
      // Keep stamp order (jitter may reorder two close edges' stamps; the kernel never does).
      drivers::GpioEdge e{q.edges.empty() ? stamp : std::max(stamp, q.edges.back().timestamp),
                          rising};
      q.edges.push_back(e);
    }
  }
  if (auto w = wires_.find(line); w != wires_.end())
    for (unsigned to : w->second) changeLocked(to, lvl, at);
}

bool SimGpioChip::popEdge(EdgeQueue* q, drivers::GpioEdge* edge) {
  std::lock_guard lock(mu_);
  if (q->edges.empty() || q->edges.front().timestamp > clock_.now()) return false;
  *edge = q->edges.front();
  q->edges.pop_front();
  return true;
}

void SimGpioChip::drive(unsigned line, bool lvl, sched::TimePoint at) {
  std::lock_guard lock(mu_);
  changeLocked(line, lvl, at);
}

void SimGpioChip::drivePulses(unsigned line, sched::TimePoint first, sched::Nanos period, int count,
                              sched::Nanos width) {
  std::lock_guard lock(mu_);
  for (int i = 0; i < count; ++i) {
    const sched::TimePoint t = first + period * i;
    changeLocked(line, true, t);
    changeLocked(line, false, t + width);
  }
}

void SimGpioChip::connect(unsigned from, unsigned to) {
  std::lock_guard lock(mu_);
  wires_[from].push_back(to);
}

std::vector<SimLineTransition> SimGpioChip::transitions(unsigned line) const {
  std::lock_guard lock(mu_);
  return line < cfg_.lines ? history_[line] : std::vector<SimLineTransition>{};
}

bool SimGpioChip::level(unsigned line) const {
  std::lock_guard lock(mu_);
  return line < cfg_.lines && level_[line];
}

std::uint64_t SimGpioChip::setCalls() const {
  std::lock_guard lock(mu_);
  return set_calls_;
}

}  // namespace procam::hw::sim
