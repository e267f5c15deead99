add_executable(auvsim auvsim.cpp sim_command.cpp run_command.cpp soak_command.cpp
               sweep_command.cpp medium_sweep_command.cpp report_command.cpp
               scenario_command.cpp security_command.cpp design_command.cpp sweep_tasks.cpp
               run_store.cpp task_runner.cpp view_command.cpp)
target_link_libraries(auvsim PRIVATE auvsim::launcher auvsim::core auvsim::runtime
                      auvsim::recording auvsim::topics auvsim::view
                      CLI11::CLI11 yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
auvsim_include_folders(auvsim PRIVATE tools)
auvsim_warnings(auvsim)
# `auvsim --version`: the project version; the build id is the executable's GNU build ID.
target_compile_definitions(auvsim PRIVATE AUVSIM_VERSION="${PROJECT_VERSION}")
# `auvsim link set|clear|show` talks DDS: only with the DDS build. The front end links no
# middleware (the in-process commands start without loading Fast DDS or OpenSSL): it parses
# `link` and execs auvsim-dds, built next to it, which runs the command.
if(AUVSIM_BUILD_DDS)
  target_sources(auvsim PRIVATE link_options.cpp)
  target_compile_definitions(auvsim PRIVATE AUVSIM_HAVE_DDS=1)
  add_executable(auvsim-dds auvsim_dds.cpp link_options.cpp link_command.cpp)
  target_link_libraries(auvsim-dds PRIVATE auvsim::launcher auvsim::core auvsim::runtime auvsim::dds CLI11::CLI11
                        yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
  auvsim_include_folders(auvsim-dds PRIVATE tools)
  auvsim_warnings(auvsim-dds)
  add_dependencies(auvsim auvsim-dds)
endif()

# Data the executables find next to themselves: build/share/auvsim/...
set(AUVSIM_SHARE ${CMAKE_BINARY_DIR}/share/auvsim)
add_custom_target(auvsim_share ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AUVSIM_SHARE}/profiles
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/python/auvsim_py
          ${AUVSIM_SHARE}/auvsim_py
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/README.md
          ${AUVSIM_SHARE}/
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/deploy/profiles
          ${AUVSIM_SHARE}/profiles
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/deploy/schedules
          ${AUVSIM_SHARE}/schedules
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/deploy/thresholds
          ${AUVSIM_SHARE}/thresholds
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/deploy/vehicles
          ${AUVSIM_SHARE}/vehicles
  COMMENT "Copying the Python package (auvsim_py), profiles, schedules, thresholds, vehicles to share/auvsim")
add_dependencies(auvsim auvsim_share)
