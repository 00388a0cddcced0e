#include "drivers/gpiod_chip.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <gpiod.hpp>
#include <system_error>

namespace procam::drivers {
namespace {

std::errc errcOf(const std::system_error& e) {
  return static_cast<std::errc>(e.code().value());
}

Error fromException(const std::exception& e, const std::string& what) {
  if (const auto* se = dynamic_cast<const std::system_error*>(&e)) {
    const int err = se->code().value();
    return Error{codeForErrno(err), what + ": " + se->what(), static_cast<std::uint32_t>(err)};
  }
  return Error{ErrorCode::Io, what + ": " + e.what()};
}

std::string linesText(const std::vector<unsigned>& lines) {
  std::string s;
  for (unsigned l : lines) s += (s.empty() ? "" : ",") + std::to_string(l);
  return s;
}

class GpiodOutputs final : public GpioOutputs {
 public:
  GpiodOutputs(gpiod::line_bulk bulk, std::string what)
      : bulk_(std::move(bulk)), values_(bulk_.size(), 0), what_(std::move(what)) {}
  ~GpiodOutputs() override {
    try {
      bulk_.release();
    } catch (...) {
      // Released with the chip's fd anyway; nothing to report from a destructor.
    }
  }
  LineStatus set(std::uint64_t v) noexcept override {
    for (std::size_t i = 0; i < values_.size(); ++i) values_[i] = static_cast<int>((v >> i) & 1);
    try {
      bulk_.set_values(values_);
    } catch (const std::system_error& e) {
      return std::unexpected(errcOf(e));
    } catch (...) {
      return std::unexpected(std::errc::io_error);
    }
    return {};
  }
  std::size_t size() const override { return values_.size(); }
  std::string describe() const override { return what_; }

 private:
  gpiod::line_bulk bulk_;
  std::vector<int> values_;  // reused by set(): no allocation per edge
  std::string what_;
};

class GpiodEdgeInput final : public GpioEdgeInput {
 public:
  GpiodEdgeInput(gpiod::line line, std::string what)
      : line_(std::move(line)), fd_(line_.event_get_fd()), what_(std::move(what)) {}
  ~GpiodEdgeInput() override {
    try {
      line_.release();
    } catch (...) {
    }
  }
  std::expected<bool, std::errc> poll(GpioEdge* edge) noexcept override {
    pollfd p{fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, 0);
    if (n < 0) return std::unexpected(static_cast<std::errc>(errno));
    if (n == 0) return false;
    try {
      const gpiod::line_event ev = line_.event_read();
      edge->timestamp = sched::TimePoint(ev.timestamp);
      edge->rising = ev.event_type == gpiod::line_event::RISING_EDGE;
    } catch (const std::system_error& e) {
      return std::unexpected(errcOf(e));
    } catch (...) {
      return std::unexpected(std::errc::io_error);
    }
    return true;
  }
  std::string describe() const override { return what_; }

 private:
  gpiod::line line_;
  int fd_;
  std::string what_;
};

class GpiodChip final : public GpioChip {
 public:
  explicit GpiodChip(gpiod::chip chip) : chip_(std::move(chip)) {}
  GpiodChip(const GpiodChip&) = delete;
  GpiodChip& operator=(const GpiodChip&) = delete;

  Result<std::unique_ptr<GpioOutputs>> requestOutputs(const OutputRequest& r) override {
    const std::string what =
        describe() + " lines " + linesText(r.lines) + " (outputs for '" + r.consumer + "')";
    if (r.lines.empty() || r.lines.size() > 64)
      return fail(ErrorCode::InvalidArgument, what + ": expected 1 to 64 lines");
    try {
      gpiod::line_bulk bulk = chip_.get_lines(r.lines);
      std::vector<int> initial(r.lines.size());
      for (std::size_t i = 0; i < initial.size(); ++i)
        initial[i] = static_cast<int>((r.initial >> i) & 1);
      gpiod::line_request req{
          r.consumer, gpiod::line_request::DIRECTION_OUTPUT,
          r.active_low ? gpiod::line_request::FLAG_ACTIVE_LOW : std::bitset<32>()};
      bulk.request(req, initial);
      return std::unique_ptr<GpioOutputs>(new GpiodOutputs(std::move(bulk), what));
    } catch (const std::exception& e) {
      return std::unexpected(fromException(e, what + ": request failed"));
    }
  }

  Result<std::unique_ptr<GpioEdgeInput>> requestEdges(const EdgeRequest& r) override {
    const std::string what =
        describe() + " line " + std::to_string(r.line) + " (edges for '" + r.consumer + "')";
    try {
      gpiod::line line = chip_.get_line(r.line);
      const int type = r.edges == EdgeKind::Rising    ? gpiod::line_request::EVENT_RISING_EDGE
                       : r.edges == EdgeKind::Falling ? gpiod::line_request::EVENT_FALLING_EDGE
                                                      : gpiod::line_request::EVENT_BOTH_EDGES;
      line.request({r.consumer, type,
                    r.active_low ? gpiod::line_request::FLAG_ACTIVE_LOW : std::bitset<32>()});
      return std::unique_ptr<GpioEdgeInput>(new GpiodEdgeInput(std::move(line), what));
    } catch (const std::exception& e) {
      return std::unexpected(fromException(e, what + ": request failed"));
    }
  }

  unsigned lineCount() const override {
    try {
      return chip_.num_lines();
    } catch (...) {
      return 0;
    }
  }

  std::string describe() const override {
    try {
      return "GPIO chip " + chip_.name() + " (" + chip_.label() + ")";
    } catch (...) {
      return "GPIO chip";
    }
  }

 private:
  gpiod::chip chip_;
};

}  // namespace

Result<std::unique_ptr<GpioChip>> openGpiodChip(const std::string& device) {
  try {
    gpiod::chip chip(device, gpiod::chip::OPEN_LOOKUP);
    return std::unique_ptr<GpioChip>(new GpiodChip(std::move(chip)));
  } catch (const std::exception& e) {
    Error err = fromException(e, "GPIO chip '" + device + "': cannot open");
    if (err.code == ErrorCode::Permission)
      err.message += " (add the user to the gpio group or install procam's udev rule)";
    return std::unexpected(err);
  }
}

std::vector<GpioChipInfo> listGpioChips() {
  std::vector<GpioChipInfo> out;
  std::error_code ec;
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("gpiochip", 0) == 0) paths.push_back(e.path().string());
  }
  std::sort(paths.begin(), paths.end());
  for (const std::string& path : paths) {
    GpioChipInfo info;
    info.path = path;
    try {
      gpiod::chip chip(path, gpiod::chip::OPEN_BY_PATH);
      info.name = chip.name();
      info.label = chip.label();
      info.lines = chip.num_lines();
      for (unsigned i = 0; i < info.lines; ++i) {
        const gpiod::line l = chip.get_line(i);
        info.line_info.push_back(GpioLineInfo{i, l.name(), l.consumer(), l.is_used(),
                                              l.direction() == gpiod::line::DIRECTION_OUTPUT});
      }
    } catch (const std::exception& e) {
      info.problem = fromException(e, path).message;
    }
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace procam::drivers
