// Test helpers for hostile inputs (issue #20): shared by the module suites and the CLI suite.
#pragma once

#include <exception>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"

namespace keelson::testing {

// "Billion laughs": each level lists the previous one ten times, so level k expands to about
// 10^k nodes while the text grows by one line (nine levels: 10^9 nodes in under 700 bytes).
inline std::string alias_bomb(int levels = 9) {
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k <= levels; ++k) {
    const std::string level = std::to_string(k), prev = std::to_string(k - 1);
    text += "l";  // piece by piece: GCC 12 -O3 warns falsely on "lit" + string (bug 105329)
    text += level;
    text += ": &l";
    text += level;
    text += " [";
    for (int i = 0; i < 10; ++i) {
      text += i ? ", *l" : "*l";
      text += prev;
    }
    text += "]\n";
  }
  return text;
}

// Runs f; only the two documented error types may leave it (anything else is a test failure).
inline void survives(const std::string& what, const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const NumericalError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": unexpected exception " << e.what();
  }
}

}  // namespace keelson::testing
