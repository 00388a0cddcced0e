#include "firmware_host/cli/numbers.hpp"

#include <cmath>

namespace procam::cli {
namespace {

// The whole text as one finite number; from_chars takes no sign '+', no spaces and no locale.
std::optional<double> finite(const std::string& text) {
  double v = 0;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(text.data(), last, v);
  if (text.empty() || ec != std::errc() || end != last || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::string badValue(const std::string& opt, const std::string& text, const std::string& expected) {
  return opt + " '" + text + "': expected " + expected;
}

ValueParser<double> decimal(double lo, double hi, std::string expected, Ends ends) {
  return [lo, hi, expected, ends](const std::string& opt,
                                  const std::string& text) -> std::expected<double, std::string> {
    const auto v = finite(text);
    const bool inside = v && (ends == Ends::kOpen ? *v > lo && *v < hi : *v >= lo && *v <= hi);
    if (!inside) return std::unexpected(badValue(opt, text, expected));
    return *v;
  };
}

std::optional<std::vector<double>> decimalList(const std::string& text) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const auto v = finite(text.substr(pos, comma == std::string::npos ? comma : comma - pos));
    if (!v) return std::nullopt;
    out.push_back(*v);
    if (comma == std::string::npos) return out;
    pos = comma + 1;
  }
}

}  // namespace procam::cli
