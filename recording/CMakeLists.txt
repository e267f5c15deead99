# auvsim::recording — the run's recording (SQLite) and the live formation status, without DDS:
# written by the formation monitor, read back by `auvsim report` and `auvsim soak`.
find_package(SQLite3 REQUIRED)

add_library(auvsim_recording STATIC recording.cpp formation_status.cpp)
add_library(auvsim::recording ALIAS auvsim_recording)
auvsim_include_folders(auvsim_recording PUBLIC recording)
target_link_libraries(auvsim_recording PUBLIC auvsim::core auvsim::runtime SQLite::SQLite3
                      PRIVATE nlohmann_json::nlohmann_json)
auvsim_warnings(auvsim_recording)
