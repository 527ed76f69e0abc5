// MATLAB .mat files (common/mat_file.hpp) and the models read from them (lti/lti_mat.hpp): bytes
// to variables, then to a validated model, a transfer matrix and a trial table's columns; each
// returns or throws InputError / NumericalError. matio itself is not instrumented (a Debian
// library): a crash inside it is still a crash here, and is reported as one.
#include "fuzz_input.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/lti/lti_mat.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace keelson;
  fuzz::expect_clean([&] {
    const MatFile f = parse_mat_bytes(fuzz::text_of(data, size), "fuzz.mat");
    fuzz::expect_clean([&] { lti::lti_from_mat(f); });
    fuzz::expect_clean([&] { lti::transfer_matrix_from_mat(f); });
    for (const auto& variable : f.variables) {  // clang 14 captures no structured binding
      fuzz::expect_clean([&] { mat_matrix(variable.second, variable.first); });
      fuzz::expect_clean([&] { mat_names(variable.second, variable.first); });
    }
  });
  return 0;
}
