#pragma once
// Numbers as text for messages and tables: printf's %g with a chosen number of significant digits.
#include <cstdio>
#include <string>

namespace ets {

/// Significant digits of tables compared byte for byte (scan.csv, sensitivity.csv).
inline constexpr int kTableDigits = 12;

/// v with `digits` significant digits (%.<digits>g): 6 to recognise a value in a message, 12 for
/// tables that are compared byte for byte (the same on every machine with IEEE doubles).
inline std::string format_g(double v, int digits = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace ets
