# formation_monitor: records truth and link_stats to SQLite, shows the formation error live,
# writes the run directory at the end. The recording code (no DDS) is its own library so the
# report command can read recordings back.
find_package(SQLite3 REQUIRED)

add_library(auvsim_recording STATIC recording.cpp formation_status.cpp)
add_library(auvsim::recording ALIAS auvsim_recording)
target_include_directories(auvsim_recording PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvsim_recording PUBLIC auvsim::core SQLite::SQLite3
                      PRIVATE nlohmann_json::nlohmann_json)
auvsim_warnings(auvsim_recording)

if(AUVSIM_BUILD_DDS)
  add_executable(formation_monitor main.cpp monitor_node.cpp)
  target_link_libraries(formation_monitor PRIVATE auvsim_recording auvsim::dds spdlog::spdlog
                        CLI11::CLI11)
  auvsim_warnings(formation_monitor)
endif()
