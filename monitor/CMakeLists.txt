# formation_monitor: the run process that records truth and link_stats (auvsim::recording),
# shows the formation error live (and with --view serves the live view, auvsim::view) and writes
# the run directory at the end.
add_executable(formation_monitor main.cpp monitor_node.cpp monitor_readers.cpp)
target_link_libraries(formation_monitor PRIVATE auvsim::recording auvsim::runtime auvsim::dds
                      auvsim::view spdlog::spdlog CLI11::CLI11)
auvsim_include_folders(formation_monitor PRIVATE monitor)
auvsim_warnings(formation_monitor)
