#pragma once
// Up to five numbers formatted by a printf format into a string, for the reports' tables and
// sentences (every value is a double: "%.0f" for counts).
#include <cstdio>
#include <string>

namespace procam::host {

inline std::string formatNumbers(const char* format, double a = 0, double b = 0, double c = 0,
                                 double d = 0, double e = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c, d, e);
  return buf;
}

}  // namespace procam::host
