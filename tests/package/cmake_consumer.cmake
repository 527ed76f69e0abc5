# examples/cmake-consumer configured, built and run against the installed package in PREFIX
# (fixture keelson_package): find_package(keelson CONFIG REQUIRED), then the program's own checks
# of its LQR design (Riccati residual, stable closed loop, Kalman's margins; see its main.cpp).
#   cmake -DSOURCE_DIR=... -DWORK_DIR=... -DPREFIX=... -DCXX=... [-DLAUNCHER=...] [-DFLAGS=...]
#         -P cmake_consumer.cmake
file(REMOVE_RECURSE ${WORK_DIR})
set(configure ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${FLAGS}")
if(LAUNCHER)
  list(APPEND configure -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
foreach(step IN ITEMS configure build run)
  if(step STREQUAL "build")
    set(command ${CMAKE_COMMAND} --build ${WORK_DIR})
  elseif(step STREQUAL "run")
    set(command ${WORK_DIR}/remus_lqr remus100)
  else()
    set(command ${configure})
  endif()
  execute_process(COMMAND ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer ${step} failed (${rc})")
  endif()
endforeach()
# Four checks passed, none failed (the program's exit code says the same; the lines say which).
string(REGEX MATCHALL "\nok    " passed "\n${out}")
list(LENGTH passed n)
if(NOT n EQUAL 4)
  message(FATAL_ERROR "expected 4 passed checks, got ${n}")
endif()
# Bad input is exit 2 with the reason (keelson's InputError through the installed library).
execute_process(COMMAND ${WORK_DIR}/remus_lqr no-such-vehicle RESULT_VARIABLE rc
                OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "no-such-vehicle")
  message(FATAL_ERROR "remus_lqr no-such-vehicle: expected exit 2 naming it, got ${rc}: ${err}")
endif()
