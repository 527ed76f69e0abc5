// keelson/common/format.hpp: numbers printed so that they round-trip.
//
// The form (format_double, write_double): the fewest "%.*g" significant digits that read back to
// the same double, so that files written by keelson are reproducible and lossless; numbers of
// ordinary size (1e-5 <= |x| < 1e15) are never written in exponent form (2500, not 2.5e+03).
//
//   char row[64];
//   char* end = write_double(row, 0.1);  // "0.1", no allocation: the CSV writers' form
//   std::string s = format_double(2500);  // "2500"
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

namespace keelson {

// Room write_double needs: "-1.2345678901234567e-308" is 24 characters.
inline constexpr int kMaxDoubleChars = 32;

namespace format_detail {

inline bool plain_range(double value) {
  const double magnitude = std::fabs(value);
  return magnitude == 0.0 || (magnitude >= 1e-5 && magnitude < 1e15);
}

// The definition itself: "%.*g" with 1, 2, ... 17 digits until one reads back (and, in the plain
// range, has no exponent); "%.17g" otherwise. Used by write_double only where its shortcut does
// not hold (non-finite values, exact powers of two); costs microseconds.
inline char* write_double_by_search(char* first, double value) {
  char buffer[40];
  const bool plain = plain_range(value);
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
    if (std::strtod(buffer, nullptr) != value) continue;
    if (!plain || std::strchr(buffer, 'e') == nullptr) break;
  }  // not stopped: the buffer holds the "%.17g" form
  const size_t n = std::strlen(buffer);
  std::memcpy(first, buffer, n);
  return first + n;
}

}  // namespace format_detail

// Writes format_double(value) at `first` (room for kMaxDoubleChars) and returns the end; never
// allocates. One std::to_chars call (shortest round trip, exact: Ryu in libstdc++) and a layout
// by the rules of %g, instead of up to 17 snprintf/strtod pairs.
//
// Why the shortcut equals the search: std::to_chars gives the d-digit decimal D nearest to the
// value among the shortest that read back (C++17 [utility.to.chars]). "%.dg" gives the d-digit
// decimal C nearest to the value; |C - x| <= |D - x|, so C lies in x's rounding interval
// whenever that interval is symmetric (every finite x but the exact powers of two, whose lower
// neighbour is half as far), hence reads back, hence C = D (a tie between two d-digit decimals
// inside the interval is impossible: it needs an ulp of at least 10^j at a value whose factor of
// two is only 2^(j-1)). So the search stops at d digits, with %g's layout of D: fixed when
// -4 <= exponent < d, else exponent form. In the plain range an exponent form makes the search
// go on: for exponent >= d the value is the integer D 10^k < 1e15 (exact in a double), written
// whole at exponent + 1 digits; for exponent -5 %g always uses an exponent, and the search ends
// at "%.17g". Checked against the search itself in tests/common/format_test.cpp.
inline char* write_double(char* first, double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  const std::uint64_t exponent_bits = (bits >> 52) & 0x7ff;
  const bool zero = (bits << 1) == 0;
  if (exponent_bits == 0x7ff || (!zero && (bits & ((std::uint64_t{1} << 52) - 1)) == 0))
    return format_detail::write_double_by_search(first, value);
  if (zero) {
    char* out = first;
    if (bits != 0) *out++ = '-';
    *out++ = '0';
    return out;
  }
  const bool plain = format_detail::plain_range(value);
  // to_chars's scientific form "[-]D[.DDD]e+XX" is written in place and rearranged there.
  char* const end =
      std::to_chars(first, first + kMaxDoubleChars, value, std::chars_format::scientific).ptr;
  char* const s = first[0] == '-' ? first + 1 : first;  // the first significant digit
  char* e = end - 4;                                    // 'e' of a two- or three-digit exponent
  if (*e != 'e') --e;
  int exponent = 0;
  for (const char* c = e + 2; c < end; ++c) exponent = 10 * exponent + (*c - '0');
  if (e[1] == '-') exponent = -exponent;
  const int n = e - s > 1 ? static_cast<int>(e - s) - 1 : 1;  // significant digits
  if (plain && exponent == -5)
    return std::to_chars(first, first + kMaxDoubleChars, value, std::chars_format::general, 17).ptr;
  if (!(exponent >= -4 && (exponent < n || plain))) return end;  // %g's exponent form
  if (exponent < 0) {  // "0.", -exponent - 1 zeros, the digits
    if (n > 1) std::memmove(s + 2 - exponent, s + 2, static_cast<size_t>(n - 1));
    s[1 - exponent] = s[0];
    std::memset(s, '0', static_cast<size_t>(1 - exponent));
    s[1] = '.';
    return s + 1 - exponent + n;
  }
  // exponent + 1 digits before the point, the rest after it (where they are already).
  if (n > exponent + 1) {
    std::memmove(s + 1, s + 2, static_cast<size_t>(exponent));
    s[exponent + 1] = '.';
    return s + n + 1;
  }
  // An integer: its digits, then zeros up to exponent + 1 digits.
  if (n > 1) std::memmove(s + 1, s + 2, static_cast<size_t>(n - 1));
  std::memset(s + n, '0', static_cast<size_t>(exponent + 1 - n));
  return s + exponent + 1;
}

// The shortest round-trip form as a string (see write_double).
inline std::string format_double(double value) {
  char buffer[kMaxDoubleChars];
  return std::string(buffer, write_double(buffer, value));
}

// Text in a Markdown table cell: a '|' would end the cell (GitHub-flavoured Markdown, "Tables
// (extension)": a pipe inside a cell is written \|), a newline the row.
inline std::string markdown_cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out;
}

}  // namespace keelson
