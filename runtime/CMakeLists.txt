# auvsim::runtime — the DDS-free glue of the run processes: the sim clock, the launcher's
# start-up handshake, the options every run process takes, exit codes, the stop signals,
# the security file layout, the guard on live commands and the rejection counters.
add_library(auvsim_runtime INTERFACE)
add_library(auvsim::runtime ALIAS auvsim_runtime)
auvsim_include_folders(auvsim_runtime INTERFACE runtime)
target_link_libraries(auvsim_runtime INTERFACE auvsim::core CLI11::CLI11 nlohmann_json::nlohmann_json)
