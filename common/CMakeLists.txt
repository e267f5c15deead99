# auvsim::core — every pure part: math, vehicle, controllers, formation, trajectories,
# channel models, metrics, config loading and the in-process engine. No DDS, no clocks.
file(GLOB AUVSIM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/channel/*.cpp)
add_library(auvsim_core STATIC ${AUVSIM_CORE_SOURCES})
add_library(auvsim::core ALIAS auvsim_core)
auvsim_include_folders(auvsim_core PUBLIC common)
target_link_libraries(auvsim_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(auvsim_core PUBLIC EIGEN_MPL2_ONLY)
auvsim_warnings(auvsim_core)
# The model never reads errno: let sqrt and friends inline (measurably faster RK4 stages).
target_compile_options(auvsim_core PRIVATE -fno-math-errno)
# The RK4 stage path (engine -> agent -> controller + vehicle model -> trajectory) is compiled
# as one translation unit, so the optimiser inlines across it as link-time optimisation would,
# without making every executable that links the core an LTO link (bench/engine_bench.cpp:
# the paper scenario 52 -> 40 ms).
set(AUVSIM_RK4_PATH engine.cpp agent.cpp controller.cpp vehicle.cpp trajectory.cpp)
list(TRANSFORM AUVSIM_RK4_PATH PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set_target_properties(auvsim_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(${AUVSIM_RK4_PATH} PROPERTIES UNITY_GROUP rk4_path)
