# Instrumentation for the libFuzzer targets (fuzz/CMakeLists.txt, scripts/fuzz.sh).
#
# Project code is compiled with coverage feedback for libFuzzer (fuzzer-no-link) and, through
# KEELSON_SANITIZE (top-level CMakeLists.txt), with AddressSanitizer and UndefinedBehaviorSanitizer
# whose reports abort, so that libFuzzer records them as crashes. -O1 with line tables only:
# stack traces name file and line without the full debug information of the Eigen and Ceres
# templates, which slows the build. NDEBUG stays unset so that Eigen's and nlohmann's assertions
# (an index out of range) are findings too.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "KEELSON_BUILD_FUZZERS needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
set(KEELSON_SANITIZE address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link -O1 -gline-tables-only -UNDEBUG)
