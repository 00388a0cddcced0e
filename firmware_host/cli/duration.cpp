#include "firmware_host/cli/duration.hpp"

#include <cmath>
#include <cstdlib>

namespace procam::cli {

std::expected<sched::Nanos, std::string> parseDuration(const std::string& option,
                                                       const std::string& text) {
  const auto bad = [&] {
    return std::unexpected(
        option + " '" + text +
        "': expected a positive duration with a unit (ns, us, ms or s), e.g. 694us");
  };
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(value) || value <= 0) return bad();
  const std::string unit(end);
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
