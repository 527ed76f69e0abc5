# Instrumentation for the libFuzzer targets (fuzz/CMakeLists.txt, scripts/fuzz.sh).
#
# Project code is compiled with coverage feedback for libFuzzer (fuzzer-no-link) and, through
# KEELSON_SANITIZE (top-level CMakeLists.txt), with AddressSanitizer and UndefinedBehaviorSanitizer
# whose reports abort, so that libFuzzer records them as crashes. The optimisation level and debug
# information come from the build type (scripts/sanitize.sh: -O1, line tables only, which name
# file and line in stack traces without the full debug information of the Eigen and Ceres
# templates). NDEBUG stays unset so that Eigen's and nlohmann's assertions (an index out of
# range) are findings too. The same tree builds the test suite (scripts/sanitize.sh): the coverage
# callbacks have default implementations in the sanitizer runtime, so the tests link without
# libFuzzer.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "KEELSON_BUILD_FUZZERS needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
if(NOT KEELSON_SANITIZE)
  set(KEELSON_SANITIZE address,undefined)
endif()
add_compile_options(-fsanitize=fuzzer-no-link -UNDEBUG)
