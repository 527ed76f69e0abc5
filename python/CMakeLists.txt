# python/: the Python module `keelson` (docs/python.md). A thin pure-Python package over the
# compiled extension `keelson._keelson` (pybind11), whose sources are split by library: vehicle
# (modeling + linearize), lti, synthesis, studies; errors maps keelson's two failure kinds to Python
# exceptions. The bindings call the libraries' functions; they implement no algorithm.
#
# Importable from the build tree (PYTHONPATH=<build>/python: tests/python and the ctest label
# `python`) and installed by `cmake --install` under the prefix in KEELSON_PYTHON_INSTALL_DIR.

# The extension is a shared object: the static libraries it links are compiled as
# position-independent code (-fPIC; Debian's default -fPIE objects cannot go into a shared object:
# their thread-local variables and global data use executable-only relocations).
set(keelson_python_libraries keelson_common keelson_modeling keelson_lti keelson_linearize
                             keelson_synthesis keelson_export keelson_hil keelson_identification
                             keelson_verification keelson_studies)
set_target_properties(${keelson_python_libraries} PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB binding_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (the libraries are not LTO objects; it would only add
# link time) and no stripping.
pybind11_add_module(_keelson MODULE NO_EXTRAS ${binding_srcs})
target_link_libraries(_keelson PRIVATE keelson_studies keelson_warnings)
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/keelson)
set_target_properties(_keelson PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The pure-Python files beside the extension in the build tree, copied again when they change.
file(GLOB python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/keelson/*.py)
set(copied "")
foreach(f ${python_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${package_dir}/${name}
                     DEPENDS ${f} VERBATIM)
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(keelson_python_files ALL DEPENDS ${copied})
add_dependencies(_keelson keelson_python_files)

# Debian's interpreter reads <prefix>/lib/python3.X/dist-packages for /usr/local (PEP 668: no pip
# into the system; `cmake --install` puts the package there, or under any prefix given).
set(KEELSON_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where the Python package `keelson` is installed, relative to the prefix")
install(TARGETS _keelson LIBRARY DESTINATION ${KEELSON_PYTHON_INSTALL_DIR}/keelson)
install(FILES ${python_files} DESTINATION ${KEELSON_PYTHON_INSTALL_DIR}/keelson)
if(BUILD_SHARED_LIBS)
  # The installed extension finds the installed keelson libraries from wherever the prefix is.
  file(RELATIVE_PATH to_lib /${KEELSON_PYTHON_INSTALL_DIR}/keelson /${CMAKE_INSTALL_LIBDIR})
  set_target_properties(_keelson PROPERTIES INSTALL_RPATH "$ORIGIN/${to_lib}")
endif()
