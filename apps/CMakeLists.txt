file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)

# The experiment's plotting script is compiled into the binary, so that an installed semloc
# needs no source tree (apps/cmd_experiment.cc writes it out and runs it).
set(plot_script ${PROJECT_SOURCE_DIR}/scripts/plot_experiment.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${plot_script})
file(READ ${plot_script} SEMLOC_PLOT_EXPERIMENT_PY)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/plot_experiment_script.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/apps/plot_experiment_script.h @ONLY)

add_executable(semloc ${app_sources})
target_include_directories(semloc PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(semloc PRIVATE semloc_localization semloc_sim semloc_render semloc_robot
                      semloc_worlds CLI11::CLI11 nlohmann_json::nlohmann_json)
