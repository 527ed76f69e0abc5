# modeling/: the nonlinear vehicle model, vehicle files, simulation and manoeuvres, waves,
# guidance and navigation sensors. Built-in data files (vehicles, scenarios, RAO sets, sensor
# suites) are embedded in the library as string constants, one generated source per folder.
set(embedded "")
function(keelson_embed folder function)
  file(GLOB files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.yaml)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${function}.cpp)
  # The file list goes through the command line as one argument: its semicolons must not split it.
  string(REPLACE ";" "$<SEMICOLON>" list "${files}")
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} "-DFILES=${list}" -DFUNCTION=${function}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding built-in ${folder} files"
    VERBATIM)
  set(embedded ${embedded} ${out} PARENT_SCOPE)
endfunction()
keelson_embed(vehicles builtin_vehicle_files)
keelson_embed(scenarios builtin_scenario_files)
keelson_embed(rao builtin_rao_files)
keelson_embed(sensors builtin_sensor_files)

file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(keelson_modeling ${srcs} ${embedded})  # static unless BUILD_SHARED_LIBS
target_include_directories(keelson_modeling
                           PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(keelson_modeling PUBLIC keelson_common Ceres::ceres yaml-cpp
                                       PRIVATE $<BUILD_INTERFACE:keelson_warnings>)
keelson_package_module(keelson_modeling ${CMAKE_CURRENT_SOURCE_DIR}/include)
