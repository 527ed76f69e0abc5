# The consumer's main.cpp compiled and linked with `pkg-config --cflags --libs keelson` alone, as
# C++17 (the standard the headers promise), against the installed package in PREFIX, then run.
#   cmake -DSOURCE=... -DWORK_DIR=... -DPREFIX=... -DLIBDIR=... -DCXX=... [-DLAUNCHER=...] [-DFLAGS=...]
#         -P pkg_config_consumer.cmake
find_program(PKG_CONFIG pkg-config REQUIRED)
set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs keelson RESULT_VARIABLE rc
                OUTPUT_VARIABLE flags ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs keelson: ${err}")
endif()
separate_arguments(flags UNIX_COMMAND "${flags}")
separate_arguments(extra UNIX_COMMAND "${FLAGS}")
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
# Compiled and linked apart, so that a compiler launcher (ccache) can cache the compilation. The
# rpath finds shared keelson libraries (BUILD_SHARED_LIBS) in the prefix; unused when static.
execute_process(COMMAND ${LAUNCHER} ${CXX} -std=c++17 -O1 ${extra} -c ${SOURCE}
                        -o ${WORK_DIR}/main.o ${flags}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0)
  execute_process(COMMAND ${CXX} ${extra} ${WORK_DIR}/main.o -o ${WORK_DIR}/remus_lqr ${flags}
                          -Wl,-rpath,${PREFIX}/${LIBDIR}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
endif()
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compiling with pkg-config's flags failed:\n${err}")
endif()
execute_process(COMMAND ${WORK_DIR}/remus_lqr RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "remus_lqr failed (${rc})")
endif()
