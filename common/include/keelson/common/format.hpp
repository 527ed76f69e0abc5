// keelson/common/format.hpp: numbers printed so that they round-trip.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

namespace keelson {

// Significant digits of the shortest decimal that reads back to `value` (std::to_chars, exact):
// where the search below starts, so that a number costs one or two snprintf calls, not up to 17
// (a streamed 1e6-sample simulation is mostly number formatting).
inline int shortest_digits(double value) {
  char buffer[40];
  const std::to_chars_result r =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::scientific);
  if (r.ec != std::errc()) return 1;
  int digits = 0;
  for (const char* c = buffer; c != r.ptr && *c != 'e'; ++c) digits += (*c >= '0' && *c <= '9');
  return std::max(digits, 1);
}

// Shortest decimal form that reads back to the same double (fewest "%.*g" digits that
// round-trip), so that files written by keelson are reproducible and lossless. Numbers of
// ordinary size are never written in exponent form (2500, not 2.5e+03).
inline std::string format_double(double value) {
  char buffer[40];
  const double magnitude = std::fabs(value);
  const bool plain = magnitude == 0.0 || (magnitude >= 1e-5 && magnitude < 1e15);
  for (int digits = shortest_digits(value); digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
    if (std::strtod(buffer, nullptr) != value) continue;
    if (!plain || std::strchr(buffer, 'e') == nullptr) return buffer;
  }
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace keelson
