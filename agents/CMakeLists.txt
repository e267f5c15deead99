add_executable(auv_agent main.cpp agent_node.cpp)
auvsim_include_folders(auv_agent PRIVATE agents)
target_link_libraries(auv_agent PRIVATE auvsim::core auvsim::runtime auvsim::dds spdlog::spdlog CLI11::CLI11)
auvsim_warnings(auv_agent)
