# The installed headers are the public set and complete: every "keelson/..." header an installed
# header includes is installed too, and the internal headers are not (docs/cmake.md, "Public
# headers"). A header that included an internal one would compile in the build tree and fail
# in every consumer.
#   cmake -DPREFIX=... -P headers.cmake
set(include_dir ${PREFIX}/include)
file(GLOB_RECURSE headers RELATIVE ${include_dir} ${include_dir}/*)
list(LENGTH headers count)
if(count LESS 50)
  message(FATAL_ERROR "only ${count} headers installed under ${include_dir}")
endif()
set(problems "")
foreach(h IN LISTS headers)
  if(h MATCHES "/internal/")
    string(APPEND problems "\n  ${h}: an internal header is installed")
  endif()
  file(STRINGS ${include_dir}/${h} lines REGEX "^#include \"keelson/")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS ${include_dir}/${included})
      string(APPEND problems "\n  ${h} includes ${included}, which is not installed")
    endif()
  endforeach()
endforeach()
if(problems)
  message(FATAL_ERROR "installed headers:${problems}")
endif()
message(STATUS "${count} installed headers, every keelson include resolved")
