# link_emulator: the relay process around the pure channel model (common/channel/link.hpp).
find_package(Threads REQUIRED)

# The core (relay + delivery thread) has no DDS and is a library of its own so tests can use it.
add_library(link_emulator_core STATIC relay.cpp delivery_thread.cpp)
auvsim_include_folders(link_emulator_core PUBLIC link_emulator)
target_link_libraries(link_emulator_core PUBLIC auvsim::core auvsim::runtime Threads::Threads)
auvsim_warnings(link_emulator_core)

add_executable(link_emulator main.cpp emulator_node.cpp)
target_link_libraries(link_emulator PRIVATE link_emulator_core auvsim::runtime auvsim::dds spdlog::spdlog
                      CLI11::CLI11)
auvsim_warnings(link_emulator)
