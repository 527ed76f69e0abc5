// format_double: the shortest round-trip form, with the search started at std::to_chars's digit
// count. Oracle: the definition itself, searched from one digit (the form before the speed-up).
#include "keelson/common/format.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace keelson {
namespace {

std::string fewest_digits_from_one(double value) {
  char buffer[40];
  const double magnitude = std::fabs(value);
  const bool plain = magnitude == 0.0 || (magnitude >= 1e-5 && magnitude < 1e15);
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
    if (std::strtod(buffer, nullptr) != value) continue;
    if (!plain || std::strchr(buffer, 'e') == nullptr) return buffer;
  }
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

TEST(FormatDouble, EqualsTheFewestDigitsSearchAndRoundTrips) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -0.0, 1.0, 2500.0, 1e15, 1e-5, 9.999999e-6, 1e300, 5e-324, 0.1, 1.0 / 3,
                   123456789012345.0, inf, -inf})
    EXPECT_EQ(format_double(v), fewest_digits_from_one(v)) << v;
  EXPECT_EQ(format_double(2500.0), "2500");
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(std::nan("")), fewest_digits_from_one(std::nan("")));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::uniform_int_distribution<int> E(-30, 30);
  for (int i = 0; i < 20000; ++i) {
    const double v = U(rng) * std::pow(10.0, E(rng));
    const double w = std::round(v * 1000) / 1000;  // few digits: the search must stop early
    for (double x : {v, w}) {
      ASSERT_EQ(format_double(x), fewest_digits_from_one(x)) << x;
      ASSERT_EQ(std::strtod(format_double(x).c_str(), nullptr), x);
    }
  }
}

}  // namespace
}  // namespace keelson
