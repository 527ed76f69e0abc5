// The term expression language of vehicle files (modeling/expression.hpp): parse over the symbols
// a vehicle model knows, then evaluate at an arbitrary state (a NumericalError for a point outside
// the term's domain is allowed, a crash or an out-of-bounds stack access is not).
#include <vector>

#include "fuzz_input.hpp"
#include "keelson/modeling/expression.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace keelson;
  static const std::vector<std::string> symbols = {
      "u", "v", "w", "p", "q", "r", "U", "phi", "theta", "psi", "z", "delta_r", "delta_s", "n"};
  static const std::vector<double> values = {1.5, -0.2, 0.1, 0.0,  0.05, -0.03, 1.52,
                                             0.0, 0.1,  3.0, 10.0, 0.2,  -0.1,  1500.0};
  fuzz::expect_clean([&] {
    const modeling::Expression e(fuzz::text_of(data, size), symbols, "fuzz");
    e.evaluate(values.data());
  });
  return 0;
}
