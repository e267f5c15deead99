file(GLOB AUVSIM_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src IN LISTS AUVSIM_BENCHES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE auvsim::core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE AUVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  auvsim_warnings(${name})
endforeach()

# relay_latency: a bench command (not Google Benchmark) that starts a real link_emulator.
if(AUVSIM_BUILD_DDS)
  add_executable(relay_latency relay_latency.cpp)
  target_link_libraries(relay_latency PRIVATE auvsim::dds auvsim::core CLI11::CLI11)
  target_compile_definitions(relay_latency PRIVATE AUVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  auvsim_warnings(relay_latency)
  add_dependencies(relay_latency link_emulator)
endif()

# dds_floor: the middleware floor of an agent's traffic (deploy/bench.sh floor).
if(AUVSIM_BUILD_DDS)
  add_executable(dds_floor dds_floor.cpp)
  target_link_libraries(dds_floor PRIVATE auvsim::dds auvsim::core CLI11::CLI11)
  auvsim_warnings(dds_floor)
endif()
