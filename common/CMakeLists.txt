# auvsim::core — every pure part: math, vehicle, controllers, formation, trajectories,
# channel models, metrics, config loading and the in-process engine. No DDS, no clocks.
file(GLOB AUVSIM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/channel/*.cpp)
add_library(auvsim_core STATIC ${AUVSIM_CORE_SOURCES})
add_library(auvsim::core ALIAS auvsim_core)
target_include_directories(auvsim_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvsim_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(auvsim_core PUBLIC EIGEN_MPL2_ONLY)
auvsim_warnings(auvsim_core)
# The model never reads errno: let sqrt and friends inline (measurably faster RK4 stages).
target_compile_options(auvsim_core PRIVATE -fno-math-errno)
