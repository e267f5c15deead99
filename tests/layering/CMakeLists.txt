# A file that includes a header of a target its target does not link fails to compile (each
# target exports only its own folder: cmake/IncludeFolders.cmake). A probe is a source of two
# lines compiled with one target's usage requirements, what a file of that target sees: first
# a header it may include, then one it may not. The probes are never part of `all`: the test
# `layering_forbidden_includes` builds each and passes when each fails on its second line
# (check_probes.cmake), so a target that reached a folder it does not link would fail it.
#   target | a header it reaches | a header it must not reach
set(AUVSIM_LAYER_PROBES
    "auvsim::core|common/base/types.hpp|launcher/run_launcher.hpp"
    "auvsim::model|common/model/vehicle.hpp|common/channel/link.hpp"
    "auvsim::engine|common/engine/engine.hpp|common/config/config.hpp"
    "auvsim::config|common/config/config.hpp|common/experiments/metrics.hpp"
    "auvsim::launcher|launcher/run_launcher.hpp|tools/run_command.hpp"
    "auvsim::core|common/base/types.hpp|runtime/exit_status.hpp"
    "auvsim::runtime|runtime/exit_status.hpp|recording/recording.hpp"
    "auvsim::recording|recording/recording.hpp|idl/bridge/topics.hpp"
    "auvsim::topics|idl/bridge/topics.hpp|idl/bridge/participant.hpp")
if(TARGET auvsim::dds)
  list(APPEND AUVSIM_LAYER_PROBES
       "auvsim::dds|idl/bridge/topics.hpp|agents/agent_node.hpp"
       "link_emulator_core|link_emulator/relay.hpp|idl/bridge/participant.hpp")
endif()

set(checks "")
set(index 0)
foreach(probe IN LISTS AUVSIM_LAYER_PROBES)
  string(REPLACE "|" ";" fields "${probe}")
  list(GET fields 0 target)
  list(GET fields 1 allowed)
  list(GET fields 2 forbidden)
  math(EXPR index "${index} + 1")
  set(name layering_probe_${index})
  set(src ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  file(CONFIGURE OUTPUT ${src}
       CONTENT "// ${target} may include ${allowed}, not ${forbidden}.\n#include \"${allowed}\"\n#include \"${forbidden}\"\n")
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${src})
  target_link_libraries(${name} PRIVATE ${target})
  list(APPEND checks "${name}|${target}|${forbidden}")
endforeach()

string(REPLACE ";" "," checks "${checks}")
add_test(NAME layering_forbidden_includes
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} "-DPROBES=${checks}" -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_probes.cmake)
# It runs the build tool in the build tree: never alongside another build of it.
set_tests_properties(layering_forbidden_includes PROPERTIES LABELS "unit;fast" TIMEOUT 300
                     RESOURCE_LOCK build_tree)
