#include "vision/model_units.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

namespace procam::vision {

std::expected<double, std::string> parseLengthMm(std::string_view text) {
  const std::string shown = "'" + std::string(text) + "'";
  const std::string expected = ", expected a positive length such as 1mm, 0.5mm, 2cm or 0.001m";
  std::size_t b = 0;
  while (b < text.size() && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data() + b, text.data() + text.size(), value);
  if (ec != std::errc()) return std::unexpected("length " + shown + " has no number" + expected);
  std::string unit(end, text.data() + text.size());
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.front()))) unit.erase(0, 1);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.back()))) unit.pop_back();
  double scale = 0;
  if (unit.empty() || unit == "mm")
    scale = 1;
  else if (unit == "um")
    scale = 1e-3;
  else if (unit == "cm")
    scale = 10;
  else if (unit == "m")
    scale = 1000;
  else
    return std::unexpected("length " + shown + " has unknown unit '" + unit + "'" + expected);
  const double mm = value * scale;
  if (!std::isfinite(mm) || mm <= 0)
    return std::unexpected("length " + shown + " is not positive" + expected);
  return mm;
}

}  // namespace procam::vision
