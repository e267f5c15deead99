add_executable(auvsim auvsim.cpp sim_command.cpp run_command.cpp soak_command.cpp
               sweep_command.cpp medium_sweep_command.cpp report_command.cpp
               scenario_command.cpp security_command.cpp design_command.cpp sweep_tasks.cpp
               run_store.cpp task_runner.cpp view_command.cpp run_stream.cpp)
target_link_libraries(auvsim PRIVATE auvsim::launcher auvsim::core auvsim::runtime
                      auvsim::recording auvsim::topics auvsim::view
                      CLI11::CLI11 yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
auvsim_include_folders(auvsim PRIVATE tools)
auvsim_warnings(auvsim)
# `auvsim --version`: the project version; the build id is the executable's GNU build ID.
target_compile_definitions(auvsim PRIVATE AUVSIM_VERSION="${PROJECT_VERSION}")
# Start-up: `auvsim` runs as a whole process once per simulation in sweeps, and its dynamic
# linking was most of its start (relocating libstdc++, yaml-cpp, SQLite, spdlog, fmt: 4.7 M of
# the 7.7 M instructions of `auvsim --version`). It takes yaml-cpp and SQLite from their static
# archives (whole, placed before the shared libraries the core's targets name, so that
# --as-needed drops those), compiles in the parts of fmt and spdlog it uses
# (static_fmt_spdlog.cpp) and links libstdc++ and libgcc statically: it needs libc and libm
# only, which a check after the link makes sure of (a C++ shared library still needed would bring a second libstdc++; a new
# use of fmt or spdlog may need its instantiation in static_fmt_spdlog.cpp). Not with the
# sanitizers, whose run-time replaces operator new and delete.
if(NOT AUVSIM_SANITIZE)
  find_library(AUVSIM_YAML_CPP_ARCHIVE libyaml-cpp.a REQUIRED)  # libyaml-cpp-dev
  find_library(AUVSIM_SQLITE3_ARCHIVE libsqlite3.a REQUIRED)  # libsqlite3-dev
  target_sources(auvsim PRIVATE static_fmt_spdlog.cpp)
  target_link_libraries(auvsim PRIVATE
    "$<LINK_LIBRARY:WHOLE_ARCHIVE,${AUVSIM_YAML_CPP_ARCHIVE},${AUVSIM_SQLITE3_ARCHIVE}>")
  target_link_options(auvsim PRIVATE -static-libstdc++ -static-libgcc LINKER:--as-needed
                      LINKER:--gc-sections)
  # It stays position independent (its image's address randomised), at 0.1 M instructions and
  # 16 page faults of relative relocations per start.
  add_custom_command(TARGET auvsim POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DREADELF=${CMAKE_READELF} -DEXECUTABLE=$<TARGET_FILE:auvsim>
            -DFORBIDDEN=libstdc++,libgcc_s,libyaml-cpp,libsqlite3,libspdlog,libfmt
            -P ${PROJECT_SOURCE_DIR}/cmake/CheckNeeded.cmake
    VERBATIM)
endif()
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
