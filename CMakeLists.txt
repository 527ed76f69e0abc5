cmake_minimum_required(VERSION 3.20)
project(keelson VERSION 0.1.0 LANGUAGES CXX)

# keelson: optimisation and control design for marine craft.
# Data flow (DESIGN.md): modeling -> identification / linearize -> synthesis -> export -> reports;
# lti (the LTI toolbox: state space, transfer functions, norms, Riccati and Lyapunov equations)
# lies beneath linearize and synthesis, studies on top of them all; hil (hardware in the loop:
# the NMEA and seed-003 protocols) needs only common.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KEELSON_WERROR "Treat warnings in project code as errors" OFF)
option(KEELSON_BUILD_TESTS "Build the test suite" ON)
option(KEELSON_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(KEELSON_SANITIZE "" CACHE STRING
    "Sanitizers for project code, e.g. address,undefined (scripts/sanitize.sh)")
# ctest's limit per test: a property of every discovered test, which `ctest --timeout` does not
# lift. scripts/configure_sanitized.sh raises it for the ASan + UBSan tree.
set(KEELSON_TEST_TIMEOUT 900 CACHE STRING "ctest time limit per test, in seconds")
# Libraries are static by default; -DBUILD_SHARED_LIBS=ON builds (and installs) them shared, as
# position-independent code (docs/cmake.md).
option(BUILD_SHARED_LIBS "Build the keelson libraries as shared libraries" OFF)
# Unity builds: each target's sources are compiled in batches of 8, one translation unit per
# batch. Most of a keelson source's compile time is the instantiation and code generation of the
# same Eigen, gtest and nlohmann templates in every file; a batch does it once. Measured on the
# 2-core machine (docs/performance.md, "Build"): 8 test sources of the studies suite under ASan +
# UBSan, 43 s one by one, 19 s as one batch. The file-local names of the sources of one target
# must therefore differ (a helper two sources need belongs in a shared header); the command's
# sources are the exception (cli/CMakeLists.txt).
option(KEELSON_UNITY_BUILD "Compile each target's sources in unity batches" ON)
if(KEELSON_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
option(KEELSON_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(KEELSON_BUILD_FUZZERS)
  # Every project target is instrumented (the parsers live in the module libraries); see fuzz/.
  include(cmake/fuzzing.cmake)
endif()

# Third-party code comes as prebuilt libraries, so directory-wide flags reach project code only.
# UBSan findings abort (no recover) so that ctest reports them as failures.
if(KEELSON_SANITIZE)
  add_compile_options(-fsanitize=${KEELSON_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${KEELSON_SANITIZE})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # One check in one Eigen header only; why: cmake/ubsan_ignorelist.txt.
    add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/ubsan_ignorelist.txt)
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math (studies/)
find_package(PkgConfig REQUIRED)
# LAPACK (Debian's OpenBLAS build, libopenblas-dev): the ordered real Schur and QZ forms and the
# quasi-triangular Sylvester solver behind the Lyapunov and Riccati equations (lti/internal/lapack.hpp).
find_package(LAPACK REQUIRED)
# Ceres pulls in ATLAS's generic libf77blas, and which BLAS a LAPACK call (drot, daxpy, dgemm)
# binds to was the link order's choice: ATLAS made DARE at n = 100 3x slower, and two binaries
# binding differently gave Kalman gains 1e-11 apart. OpenBLAS (BLAS and LAPACK in one library)
# is therefore the first library of every target, kept even where --as-needed would drop it.
add_link_options(LINKER:--no-as-needed)
link_libraries(${LAPACK_LIBRARIES})
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# MATLAB .mat files (common/mat_file.hpp); Debian's matio is built with HDF5, for v7.3 files.
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# zlib: the v7 .mat checks inflate each compressed variable themselves (common/src/mat_v5.cpp).
find_package(ZLIB REQUIRED)
# Debian ships two NLoptConfig.cmake (C and C++); the C++ one defines NLopt::nlopt_cxx.
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/x86_64-linux-gnu/cmake/nlopt_cxx /usr/lib/aarch64-linux-gnu/cmake/nlopt_cxx NO_DEFAULT_PATH)
if(NOT TARGET NLopt::nlopt_cxx)
  message(FATAL_ERROR "keelson needs the C++ NLopt library (Debian package libnlopt-cxx-dev)")
endif()

# CHOLMOD (SuiteSparse) for the sparse MPC path; Debian puts its headers under suitesparse/.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(keelson_cholmod INTERFACE)
target_include_directories(keelson_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(keelson_cholmod INTERFACE ${CHOLMOD_LIBRARY})

# Warnings for project targets only (third-party headers are included as SYSTEM).
add_library(keelson_warnings INTERFACE)
target_compile_options(keelson_warnings INTERFACE -Wall -Wextra -Wshadow)
# GCC's -Wconversion: implicit conversions that may change a value (double to int or float,
# 64-bit to 32-bit integers). Not clang's: there it also enables -Wsign-conversion, which flags
# every int index into a std::array or std::vector (docs/reliability.md, "Warnings").
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(keelson_warnings INTERFACE -Wconversion)
  # GCC's -Wsubobject-linkage warns of a class with a member of an anonymous-namespace type
  # defined in an included file, a header's defect; a unity batch includes the sources
  # themselves, where such members are what a source-local type is for.
  if(KEELSON_UNITY_BUILD)
    target_compile_options(keelson_warnings INTERFACE -Wno-subobject-linkage)
  endif()
endif()
if(KEELSON_WERROR)
  target_compile_options(keelson_warnings INTERFACE -Werror)
endif()

include(GNUInstallDirs)
if(BUILD_SHARED_LIBS AND NOT CMAKE_INSTALL_RPATH)
  # The installed command finds the installed libraries beside it, wherever the prefix is moved.
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# keelson_package_module(TARGET INCLUDE_DIR): TARGET is installed and exported as keelson::<name>
# (keelson_modeling -> keelson::modeling, also an alias in this tree), with the public headers of
# INCLUDE_DIR; a folder named internal/ holds headers for the module and its tests only and is
# not installed (cmake/install.cmake writes the package files).
function(keelson_package_module target include_dir)
  string(REPLACE "keelson_" "" short ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${short})
  add_library(keelson::${short} ALIAS ${target})
  # The public headers are C++17 (the libraries themselves are built as C++20).
  target_compile_features(${target} INTERFACE cxx_std_17)
  install(TARGETS ${target} EXPORT keelsonTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${include_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN internal EXCLUDE)
endfunction()

# keelson_module(NAME DIR DEPS...): a library from DIR/src/*.cpp with public headers in
# DIR/include, static unless BUILD_SHARED_LIBS. New source files are picked up without editing
# this file. The warnings are a build-tree-only requirement (not part of the installed package).
function(keelson_module name dir)
  set(include_dir ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/include)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/src/*.cpp)
  if(NOT srcs)  # a module whose sources have not landed yet
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE $<BUILD_INTERFACE:${include_dir}>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${name} INTERFACE ${ARGN})
    keelson_package_module(${name} ${include_dir})
    return()
  endif()
  add_library(${name} ${srcs})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${include_dir}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/src)
  target_link_libraries(${name} PUBLIC ${ARGN} PRIVATE $<BUILD_INTERFACE:keelson_warnings>)
  keelson_package_module(${name} ${include_dir})
endfunction()

keelson_module(keelson_common common Eigen3::Eigen nlohmann_json::nlohmann_json)
# The version in output-folder markers (common/src/output_folder.cpp).
target_compile_definitions(keelson_common PRIVATE KEELSON_VERSION="${PROJECT_VERSION}")
# matio (and HDF5, whose error printing mat_file.cpp silences) inside common's sources only: no
# public header names them.
target_link_libraries(keelson_common PRIVATE PkgConfig::MATIO ZLIB::ZLIB)

add_subdirectory(modeling)
# The LTI toolbox needs only Eigen and LAPACK (and the JSON reader of common/); trim and linearisation,
# which solve with Ceres and Ipopt, are a library of their own on top of it and the model.
keelson_module(keelson_lti lti keelson_common LAPACK::LAPACK)
keelson_module(keelson_linearize linearize keelson_lti keelson_modeling Ceres::ceres PkgConfig::IPOPT)
# CHOLMOD's include and library paths are found again by the installed package (keelsonConfig.cmake).
keelson_module(keelson_synthesis synthesis keelson_lti keelson_modeling NLopt::nlopt_cxx PkgConfig::IPOPT
               $<BUILD_INTERFACE:keelson_cholmod> $<INSTALL_INTERFACE:keelson::cholmod>)
keelson_module(keelson_export export keelson_synthesis)
# One QP source: the generated MPC embeds the kernel file the library compiles (export/src/
# codegen_mpc.cpp reads it from keelson::exporting::detail::embedded_sources()).
set(qp_kernel ${CMAKE_CURRENT_SOURCE_DIR}/synthesis/include/keelson/synthesis/qp_kernel.inc)
# One thrust inversion: the generated force allocation embeds the bilinear inverse the library
# compiles (synthesis/src/allocation.cpp includes it).
set(thrust_kernel ${CMAKE_CURRENT_SOURCE_DIR}/synthesis/src/thrust_kernel.inc)
# The HIL codec and link system calls that `export --hil` writes into the autopilot program.
set(hil_codec ${CMAKE_CURRENT_SOURCE_DIR}/hil/include/keelson/hil/nmea_codec.inc)
set(hil_link ${CMAKE_CURRENT_SOURCE_DIR}/hil/include/keelson/hil/link_posix.inc)
set(embedded_sources ${CMAKE_CURRENT_BINARY_DIR}/export/embedded_sources.cpp)
add_custom_command(
  OUTPUT ${embedded_sources}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded_sources} "-DFILES=${qp_kernel}|${thrust_kernel}|${hil_codec}|${hil_link}"
          -DFUNCTION=embedded_sources -DNAMESPACE=keelson::exporting::detail
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${qp_kernel} ${thrust_kernel} ${hil_codec} ${hil_link}
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the QP and thrust kernels for generated code"
  VERBATIM)
target_sources(keelson_export PRIVATE ${embedded_sources})
# Hardware in the loop (issue 26): the wire protocols, one dependency-free codec (nmea_codec.inc)
# that the generated autopilot program will embed as export/ embeds qp_kernel.inc.
keelson_module(keelson_hil hil keelson_modeling keelson_common)
keelson_module(keelson_identification identification keelson_modeling Ceres::ceres)
# verification closes the exported state-space law (export/controller.hpp) around the model.
keelson_module(keelson_verification verification keelson_export keelson_synthesis keelson_modeling)
# Studies: a spec in, a result out (design, PID tuning, identification); the command prints them.
keelson_module(keelson_studies studies keelson_verification keelson_export keelson_hil
               keelson_identification keelson_linearize keelson_modeling)
# Boost.Math (header-only, libboost-dev) for the sampler's inverse normal CDF and the sweep
# statistics' t, beta and chi-square quantiles; inside the .cpp files only, so the installed
# package needs no Boost.
target_link_libraries(keelson_studies PRIVATE $<BUILD_INTERFACE:Boost::headers>)
# MPI (Open MPI from Debian, libopenmpi-dev): `mpirun -n N keelson sweep` spreads a sweep's cases
# over processes (docs/scaling.md). Only studies/src/sweep_mpi.cpp includes mpi.h; no public
# header names MPI, and MPI is initialised only in a process that mpirun started. The C API from
# C++ (MPI_CXX_SKIP_MPICXX: the C++ bindings left the standard in MPI 3.0).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(KEELSON_MPI "Sweeps across processes with MPI (mpirun -n N keelson sweep)" ${MPI_CXX_FOUND})
if(KEELSON_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "KEELSON_MPI needs the Debian packages libopenmpi-dev and openmpi-bin "
                        "(scripts/setup.sh), or -DKEELSON_MPI=OFF")
  endif()
  target_link_libraries(keelson_studies PRIVATE MPI::MPI_CXX)
  target_compile_definitions(keelson_studies PRIVATE KEELSON_MPI=1)
endif()
add_subdirectory(cli)
# The Python module `keelson` (python/, docs/python.md): built with the rest when pybind11
# (python3-pybind11) and the headers of Debian's /usr/bin/python3 (python3-dev) are found;
# -DKEELSON_PYTHON=OFF leaves it out (the sanitized tree does: scripts/configure_sanitized.sh).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # not a pyenv interpreter earlier on PATH
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.10 CONFIG QUIET)
set(keelson_python_found OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(keelson_python_found ON)
endif()
option(KEELSON_PYTHON "Build the Python module keelson (python/)" ${keelson_python_found})
if(KEELSON_PYTHON)
  if(NOT keelson_python_found)
    message(FATAL_ERROR "KEELSON_PYTHON needs the Debian packages python3-dev and "
                        "python3-pybind11 (scripts/setup.sh), or -DKEELSON_PYTHON=OFF")
  endif()
  add_subdirectory(python)
endif()
# keelson::keelson: every library (the installed package's "all of it" target).
add_library(keelson_keelson INTERFACE)
target_link_libraries(keelson_keelson INTERFACE keelson_studies keelson_verification keelson_export
                      keelson_identification keelson_linearize keelson_synthesis keelson_modeling
                      keelson_hil keelson_lti keelson_common)
set_target_properties(keelson_keelson PROPERTIES EXPORT_NAME keelson)
add_library(keelson::keelson ALIAS keelson_keelson)
install(TARGETS keelson_keelson EXPORT keelsonTargets)
include(cmake/install.cmake)

if(KEELSON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KEELSON_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(KEELSON_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
