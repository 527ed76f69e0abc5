// fuzz/fuzz_input.hpp: what every fuzz target treats as the expected outcome of bad input.
//
// A parser documents two failures (keelson/common/error.hpp): InputError and NumericalError.
// Those are caught here; any other exception escapes LLVMFuzzerTestOneInput, terminates the
// process and is recorded by libFuzzer as a crash, as are sanitizer reports and time-outs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "keelson/common/error.hpp"

namespace keelson::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `parse`, accepting its documented errors.
template <typename F>
void expect_clean(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const NumericalError&) {
  }
}

}  // namespace keelson::fuzz
