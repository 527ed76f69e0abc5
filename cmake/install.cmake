# The installed package (docs/cmake.md): `cmake --install build --prefix P` puts the public headers
# in P/include/keelson/<module>/, the libraries in P/lib, the command in P/bin, and
#   P/lib/cmake/keelson/keelsonConfig.cmake, keelsonConfigVersion.cmake, keelsonTargets*.cmake
#   P/lib/pkgconfig/keelson.pc
# The targets (keelson::common ... keelson::studies, keelson::keelson for all) are exported with
# the names of their dependencies' own packages; keelsonConfig.cmake finds those again.
include(CMakePackageConfigHelpers)

set(KEELSON_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/keelson)
install(EXPORT keelsonTargets NAMESPACE keelson:: DESTINATION ${KEELSON_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/keelsonConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/package/keelsonConfig.cmake
                              INSTALL_DESTINATION ${KEELSON_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_BINDIR)
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/keelsonConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/keelsonConfig.cmake
              ${PROJECT_BINARY_DIR}/package/keelsonConfigVersion.cmake
        DESTINATION ${KEELSON_CMAKE_DIR})

# pkg-config: the libraries in link order (a library before the ones it uses), then what they use
# that has no .pc file of its own (Ceres, CHOLMOD).
if(BUILD_SHARED_LIBS)
  set(KEELSON_PC_REQUIRES_KEYWORD "Requires.private")
else()
  set(KEELSON_PC_REQUIRES_KEYWORD "Requires")
endif()
file(RELATIVE_PATH KEELSON_PC_PREFIX_FROM_PCFILEDIR /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" KEELSON_PC_PREFIX_FROM_PCFILEDIR "${KEELSON_PC_PREFIX_FROM_PCFILEDIR}")
set(KEELSON_PC_MPI "")
if(KEELSON_MPI)  # keelson_studies's MPI sweeps (studies/src/sweep_mpi.cpp)
  set(KEELSON_PC_MPI " mpi-c")
endif()
get_filename_component(KEELSON_CHOLMOD_LIBDIR ${CHOLMOD_LIBRARY} DIRECTORY)
configure_file(${PROJECT_SOURCE_DIR}/cmake/keelson.pc.in ${PROJECT_BINARY_DIR}/package/keelson.pc
               @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/package/keelson.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
