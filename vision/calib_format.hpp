#pragma once
// A small stand-in for std::format (not in GCC 12's library): "{}" and "{:.Ng}"/"{:.Nf}"
// placeholders, filled in order through iostreams. Used for the error messages of calibration and
// triangulation.
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>

namespace procam::vision::detail {

inline void formatRest(std::ostringstream& out, std::string_view f) {
  out << f;
}

template <class T, class... Rest>
void formatRest(std::ostringstream& out, std::string_view f, const T& v, const Rest&... rest) {
  const auto open = f.find('{');
  if (open == std::string_view::npos) {
    out << f;
    return;
  }
  const auto close = f.find('}', open);
  if (close == std::string_view::npos) {
    out << f;
    return;
  }
  out << f.substr(0, open);
  const std::string_view spec = f.substr(open + 1, close - open - 1);
  std::ostringstream one;
  if (spec.size() >= 3 && spec[0] == ':' && spec[1] == '.') {
    const int precision = std::stoi(std::string(spec.substr(2, spec.size() - 3)));
    if (spec.back() == 'f') one << std::fixed;
    one << std::setprecision(precision);
  }
  one << v;
  out << one.str();
  formatRest(out, f.substr(close + 1), rest...);
}

template <class... Args>
std::string format(std::string_view f, const Args&... args) {
  std::ostringstream out;
  formatRest(out, f, args...);
  return out.str();
}

}  // namespace procam::vision::detail
