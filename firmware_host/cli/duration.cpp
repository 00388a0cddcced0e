#include "firmware_host/cli/duration.hpp"

#include <charconv>
#include <cmath>

#include "firmware_host/cli/numbers.hpp"

namespace procam::cli {

std::expected<sched::Nanos, std::string> parseDuration(const std::string& option,
                                                       const std::string& text) {
  const auto bad = [&] {
    return std::unexpected(
        badValue(option, text, "a positive duration with a unit (ns, us, ms or s), e.g. 694us"));
  };
  // The number as the other numeric options read it (no sign, no spaces), then the unit.
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || !std::isfinite(value) || value <= 0) return bad();
  const std::string unit(end, text.data() + text.size());
  double scale = 0;
  if (unit == "ns")
    scale = 1;
  else if (unit == "us")
    scale = 1e3;
  else if (unit == "ms")
    scale = 1e6;
  else if (unit == "s")
    scale = 1e9;
  else
    return bad();
  const double ns = value * scale;
  if (ns < 1 || ns > 1e18) return bad();
  return sched::Nanos(static_cast<std::int64_t>(std::llround(ns)));
}

}  // namespace procam::cli
