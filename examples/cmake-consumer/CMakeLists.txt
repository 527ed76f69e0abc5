# A project of its own that uses an installed keelson (docs/cmake.md):
#
#   cmake --install build --prefix $HOME/keelson          # in the keelson tree
#   cmake -S examples/cmake-consumer -B consumer-build -DCMAKE_PREFIX_PATH=$HOME/keelson
#   cmake --build consumer-build && consumer-build/remus_lqr [VEHICLE]
#
# The test suite builds and runs it against a fresh install (tests/package/, ctest -L package).
cmake_minimum_required(VERSION 3.20)
project(keelson_cmake_consumer LANGUAGES CXX)

find_package(keelson 0.1 CONFIG REQUIRED)
# Every target the package promises (docs/cmake.md); the test suite relies on this check.
foreach(module IN ITEMS common modeling lti linearize synthesis identification verification
                        export studies keelson)
  if(NOT TARGET keelson::${module})
    message(FATAL_ERROR "the keelson package has no target keelson::${module}")
  endif()
endforeach()
message(STATUS "keelson ${keelson_VERSION}, command ${keelson_COMMAND}")

add_executable(remus_lqr main.cpp)
# keelson::linearize brings keelson::modeling, keelson::lti and keelson::common with it, and
# the dependencies (Eigen, Ceres, Ipopt, ...) through the package's own find_dependency calls.
target_link_libraries(remus_lqr PRIVATE keelson::linearize keelson::synthesis)
