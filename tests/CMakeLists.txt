# One GoogleTest executable per module: tests/<module>/*_test.cpp.
find_package(GTest REQUIRED)
include(GoogleTest)

function(keelson_test_suite module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${module}_tests ${srcs})
  target_link_libraries(${module}_tests PRIVATE ${ARGN} GTest::gtest_main keelson_warnings)
  target_include_directories(${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${module}_tests PRIVATE
    KEELSON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KEELSON_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    KEELSON_CLI="${PROJECT_BINARY_DIR}/cli/keelson")
  if(module STREQUAL "cli" OR module STREQUAL "mpi")  # the suites that run the executable
    add_dependencies(${module}_tests keelson)
    # Not in unity batches (yet): its files share helper names (slurp, free_port, kSpec).
    set_target_properties(${module}_tests PROPERTIES UNITY_BUILD OFF)
  endif()
  # The module as a label: `ctest -L modeling` runs one suite (scripts/sanitize.sh).
  # One OpenBLAS thread: the tests run two at a time on two cores, and LAPACK's results must not
  # depend on a thread count (docs/performance.md).
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${KEELSON_TEST_TIMEOUT} LABELS ${module}
                       ENVIRONMENT OPENBLAS_NUM_THREADS=1)
endfunction()

keelson_test_suite(common keelson_common ZLIB::ZLIB)  # zlib: the compressed .mat patches
keelson_test_suite(modeling keelson_modeling)
keelson_test_suite(lti keelson_lti)
keelson_test_suite(linearize keelson_linearize)
keelson_test_suite(synthesis keelson_synthesis keelson_linearize)
keelson_test_suite(identification keelson_identification)
keelson_test_suite(verification keelson_verification keelson_linearize)
keelson_test_suite(export keelson_export keelson_linearize keelson_modeling keelson_verification)
keelson_test_suite(studies keelson_studies)
# sweep_cases_test.cpp drives the sweep's internal case loop (studies/src/sweep_cases.hpp).
target_include_directories(studies_tests PRIVATE ${PROJECT_SOURCE_DIR}/studies/src)
keelson_test_suite(cli keelson_studies keelson_verification keelson_modeling keelson_export keelson_hil)
keelson_test_suite(hil keelson_hil)
# `mpirun -n N keelson sweep` (docs/scaling.md), label "mpi": in a build with MPI only.
if(KEELSON_MPI)
  keelson_test_suite(mpi keelson_studies)
  target_compile_definitions(mpi_tests PRIVATE KEELSON_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
# The HIL codec as generated code will hold it: C++17, -pedantic, no keelson header, inside a
# namespace of its own (tests/hil/standalone_codec.cpp, linked into hil_tests).
add_library(hil_standalone_codec OBJECT hil/standalone_codec.cpp)
set_target_properties(hil_standalone_codec PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
target_include_directories(hil_standalone_codec PRIVATE ${PROJECT_SOURCE_DIR}/hil/include/keelson/hil
                                                   ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hil_standalone_codec PRIVATE -pedantic)
target_link_libraries(hil_standalone_codec PRIVATE keelson_warnings)
target_link_libraries(hil_tests PRIVATE hil_standalone_codec)

# Allocation counting replaces the global operator new and malloc: a binary of its own.
add_executable(modeling_allocation_tests modeling/allocation/step_allocation_test.cpp)
target_link_libraries(modeling_allocation_tests PRIVATE keelson_modeling GTest::gtest_main
                                                        keelson_warnings)
gtest_discover_tests(modeling_allocation_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT ${KEELSON_TEST_TIMEOUT} LABELS modeling)

# The installed package (docs/cmake.md): a fresh `cmake --install` of this tree into a prefix
# under it (fixture keelson_package), then the installed headers checked, examples/cmake-consumer
# configured, built and run with find_package(keelson), and its main.cpp built with pkg-config.
# Cost: two compilations of one file and one CMake configure, 58 s on the loaded 2-core machine
# with -j2 (17 s when ccache has the compilations); label "package": `ctest -L package`.
set(package_dir ${PROJECT_BINARY_DIR}/package-test)
set(consumer_flags "")
if(KEELSON_SANITIZE)  # the installed libraries are instrumented: so must the consumer be
  set(consumer_flags "-fsanitize=${KEELSON_SANITIZE} -fno-sanitize-recover=undefined")
endif()
add_test(NAME package.install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${package_dir}/prefix
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/install.cmake)
add_test(NAME package.headers
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${package_dir}/prefix
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/headers.cmake)
add_test(NAME package.cmake_consumer
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/cmake-consumer
                 -DWORK_DIR=${package_dir}/cmake-consumer -DPREFIX=${package_dir}/prefix
                 -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DFLAGS=${consumer_flags}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/cmake_consumer.cmake)
add_test(NAME package.pkg_config_consumer
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}/examples/cmake-consumer/main.cpp
                 -DWORK_DIR=${package_dir}/pkg-config-consumer -DPREFIX=${package_dir}/prefix
                 -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DCXX=${CMAKE_CXX_COMPILER}
                 -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DFLAGS=${consumer_flags}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/pkg_config_consumer.cmake)
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP keelson_package)
set_tests_properties(package.headers package.cmake_consumer package.pkg_config_consumer
                     PROPERTIES FIXTURES_REQUIRED keelson_package)
set_tests_properties(package.install package.headers package.cmake_consumer
                     package.pkg_config_consumer
                     PROPERTIES LABELS package TIMEOUT ${KEELSON_TEST_TIMEOUT})

# The Python module (python/, docs/python.md): the pytest suite of tests/python, one ctest per
# file, label "python", run on the module in the build tree (PYTHONPATH) with numpy / scipy
# oracles computed in the tests; and package.python_module, the module installed by the
# package fixture above imported from its prefix. Cost: about 10 s (docs/python.md; the PID
# tunings of test_control and test_docs 3 s of it).
if(KEELSON_PYTHON)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(t ${python_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python.${name} PROPERTIES
      LABELS python TIMEOUT ${KEELSON_TEST_TIMEOUT}
      ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;KEELSON_CLI=${PROJECT_BINARY_DIR}/cli/keelson;KEELSON_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  add_test(NAME package.python_module
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/package/python_module.py
                   ${package_dir}/prefix/${KEELSON_PYTHON_INSTALL_DIR})
  set_tests_properties(package.python_module PROPERTIES
    FIXTURES_REQUIRED keelson_package LABELS "package;python" TIMEOUT ${KEELSON_TEST_TIMEOUT})
endif()
