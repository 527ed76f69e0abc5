// The message of the InputError that `call` throws, or "(no InputError)", so that a test can check
// both that bad input is refused and that the message names the cause.
#pragma once

#include <string>

#include "keelson/common/error.hpp"

namespace keelson::testing {

template <typename F>
std::string input_error(F&& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace keelson::testing
