# The pure core, in rooms (no DDS, no clocks, no threads, no logger), each a target that
# exports only its own folder and links the rooms below it:
#   base (math types, histograms, the random numbers, the YAML reader and its errors, the plain
#   message and run-record structs) <- model (vehicle, controllers, actuators, navigation,
#   current, trajectories, the scenario structs, the agent, the leader input, the formation)
#   <- channel (the pipe and medium models, one Channel over them, link schedules) <- config
#   (the scenario schema: reading, checking, dumping) and engine (the in-process engine) <-
#   experiments (metrics, sweeps, soak, the design search, the run directory).
# auvsim::core is all of them, for the processes and tools that use the whole core.
function(auvsim_core_room room)
  cmake_parse_arguments(ARG "" "" "LINKS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/*.cpp)
  set(target auvsim_${room})
  if(sources)
    add_library(${target} STATIC ${sources})
    set(scope PUBLIC)
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(auvsim::${room} ALIAS ${target})
  auvsim_include_folders(${target} ${scope} common/${room})
  target_link_libraries(${target} ${scope} ${ARG_LINKS})
  if(sources)
    target_link_libraries(${target} PRIVATE yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
    auvsim_warnings(${target})
    # The model never reads errno: let sqrt and friends inline (measurably faster RK4 stages).
    # No multiply-add is fused: the core's doubles do not depend on the instruction set it is
    # built for (the FleetKernel's AVX2 and AVX-512 builds compute what the scalar path does).
    target_compile_options(${target} PRIVATE -fno-math-errno -ffp-contract=off)
  endif()
endfunction()

auvsim_core_room(base LINKS Eigen3::Eigen)
target_compile_definitions(auvsim_base PUBLIC EIGEN_MPL2_ONLY)
auvsim_core_room(model LINKS auvsim::base)
auvsim_core_room(channel LINKS auvsim::model auvsim::base)
auvsim_core_room(config LINKS auvsim::channel auvsim::model auvsim::base)
auvsim_core_room(engine LINKS auvsim::channel auvsim::model auvsim::base)
auvsim_core_room(experiments
                 LINKS auvsim::engine auvsim::config auvsim::channel auvsim::model auvsim::base)

# The RK4 stage path of a vehicle (agent -> controller + vehicle model -> trajectory) is
# compiled as one translation unit, so the optimiser inlines across it as link-time
# optimisation would, without making every executable that links the core an LTO link.
set(AUVSIM_RK4_PATH agent.cpp controller.cpp vehicle.cpp trajectory.cpp)
list(TRANSFORM AUVSIM_RK4_PATH PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/model/)
set_target_properties(auvsim_model PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(${AUVSIM_RK4_PATH} PROPERTIES UNITY_GROUP rk4_path)

add_library(auvsim_core INTERFACE)
add_library(auvsim::core ALIAS auvsim_core)
target_link_libraries(auvsim_core INTERFACE auvsim::experiments auvsim::engine auvsim::config
                      auvsim::channel auvsim::model auvsim::base)
