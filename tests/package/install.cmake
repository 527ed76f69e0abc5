# ctest fixture "keelson_package" (tests/CMakeLists.txt): a fresh install of this build tree into
# PREFIX, removed first so that a file no longer installed cannot linger from an earlier run.
#   cmake -DBUILD_DIR=... -DPREFIX=... -P install.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed (${rc}); build "
                      "every target first (cmake --build ${BUILD_DIR})")
endif()
