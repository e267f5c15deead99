# Integration tests: real DDS participants and processes on a private domain (from the test
# process id) with the shared-memory-only profile. One executable per test file.
if(NOT AUVSIM_BUILD_DDS)
  return()
endif()

# A suite whose SetUpTestSuite is a whole run is one ctest test per suite, its TESTs in one
# process, so the fixture runs once (gtest_discover_tests would run it once per TEST, in a
# process each): run_hostile_test's 45 s run ran six times. gtest still prints each TEST's result.
set(AUVSIM_SUITE_TESTS run_hostile_test)

# Of the run_* tests these are light (0.07-0.08 of a core over their run, measured), insecure,
# and judged on counts, on two followers alike, or on values equal to the run's own files, never
# against the in-process engine's figures: they may overlap each other and the fast tier, longest
# first (COST). Every other run_* test keeps the 2 cores to itself (RUN_SERIAL).
set(AUVSIM_LIGHT_RUN_TESTS run_agents_test run_hostile_test run_cyclone_test)
# A dds_* test takes its domain from its pid (dds_test_support.hpp), not through the launcher's
# domain locks, and its readers match any writer of that domain: it must not run beside a run of
# this suite. Each light run_* test holds a lock of its own; every dds_* test holds them all.
set(AUVSIM_RUN_LOCKS ${AUVSIM_LIGHT_RUN_TESTS})
list(TRANSFORM AUVSIM_RUN_LOCKS APPEND _domain)

# Registers one ctest test per gtest suite of `src` (its TEST / TEST_F lines), named after the
# suite and running `target --gtest_filter=SUITE.*`. A filter that matches no TEST fails.
function(auvsim_add_suite_tests target src)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "TIMEOUT;RUN_SERIAL;COST" "LABELS;RESOURCE_LOCK")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
  file(STRINGS ${src} lines REGEX "^(TEST|TEST_F|TEST_P|TYPED_TEST)\\(")
  set(suites "")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[A-Z_]+\\(([A-Za-z0-9_]+),.*" "\\1" suite "${line}")
    list(APPEND suites ${suite})
  endforeach()
  list(REMOVE_DUPLICATES suites)
  if(NOT suites)
    message(FATAL_ERROR "${src}: no TEST or TEST_F found")
  endif()
  foreach(suite IN LISTS suites)
    add_test(NAME ${suite} COMMAND ${target} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES TIMEOUT ${arg_TIMEOUT} RUN_SERIAL ${arg_RUN_SERIAL}
                         COST ${arg_COST} FAIL_REGULAR_EXPRESSION "Running 0 tests"
                         ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
    set_property(TEST ${suite} PROPERTY LABELS ${arg_LABELS})
    set_property(TEST ${suite} PROPERTY RESOURCE_LOCK ${arg_RESOURCE_LOCK})
  endforeach()
endfunction()

file(GLOB AUVSIM_DDS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds_*_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/run_*_test.cpp)
foreach(src IN LISTS AUVSIM_DDS_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE auvsim::dds auvsim::core GTest::gtest_main)
  auvsim_include_folders(${name} PRIVATE tests/integration)
  target_compile_definitions(${name} PRIVATE
    AUVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AUVSIM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(name STREQUAL "dds_monitor_test" AND TARGET auvsim_recording)
    target_link_libraries(${name} PRIVATE auvsim_recording)
  endif()
  auvsim_warnings(${name})
  auvsim_test_debug_info(${name})
  # dds_*: participants of the test's own, or one process it starts, for seconds (33 s for all
  # 21 one after another): the fast tier.
  set(timeout 60)
  set(serial FALSE)
  set(cost 0)
  set(labels integration fast)
  set(locks ${AUVSIM_RUN_LOCKS})
  if(name MATCHES "^run_")
    set(timeout 300)  # whole distributed runs, some in real time
    set(labels integration realtime)
    set(locks "")
    if(name IN_LIST AUVSIM_LIGHT_RUN_TESTS)
      set(cost 2000)
      set(locks ${name}_domain)
    else()
      # Their formation figures depend on meeting 100 Hz deadlines: never share the 2 cores
      # with another distributed run of the suite.
      set(serial TRUE)
    endif()
  endif()
  if(name IN_LIST AUVSIM_SUITE_TESTS)
    auvsim_add_suite_tests(${name} ${src} TIMEOUT ${timeout} RUN_SERIAL ${serial} COST ${cost}
                           LABELS ${labels} RESOURCE_LOCK ${locks})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
      PROPERTIES TIMEOUT ${timeout} RUN_SERIAL ${serial} COST ${cost}
      ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
    auvsim_discovered_list(${name} LABELS ${labels})
    if(locks)
      auvsim_discovered_list(${name} RESOURCE_LOCK ${locks})
    endif()
  endif()
endforeach()

# Tests that start the processes need them built.
foreach(pair IN ITEMS "dds_emulator_test:link_emulator" "dds_monitor_test:formation_monitor")
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 test_target)
  list(GET pair 1 process_target)
  if(TARGET ${test_target} AND TARGET ${process_target})
    add_dependencies(${test_target} ${process_target})
  endif()
endforeach()

# `auvsim run` end to end: the launcher and every process it starts.
foreach(t run_launcher_test run_soak_test run_agents_test run_event_log_test
        run_agreement_test run_cyclone_test run_hostile_test run_cleanup_test run_scale_test
        run_medium_agreement_test run_security_test run_multihost_test)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE nlohmann_json::nlohmann_json)
    add_dependencies(${t} auvsim auv_agent link_emulator formation_monitor)
    target_link_libraries(${t} PRIVATE auvsim::recording)
  endif()
endforeach()
if(TARGET dds_link_command_test)
  add_dependencies(dds_link_command_test link_emulator auvsim)  # auvsim link set
endif()

# The live view end to end (view/view_test.py): one real run with --view, its page in headless
# Chromium, a WebSocket client the project did not write (python3-websockets), hostile clients,
# then `auvsim view` replaying the run's recording. One run for all of it: about 40 s. It keeps
# the 2 cores to itself (Chromium is heavy). Skipped with a message without chromium,
# python3-websockets or python3-jsonschema (deploy/setup.sh installs them).
find_program(AUVSIM_VIEW_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(AUVSIM_VIEW_PYTHON3)
  add_test(NAME run_view_test COMMAND ${AUVSIM_VIEW_PYTHON3} -m unittest -v view_test
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/view)
  set_tests_properties(run_view_test PROPERTIES LABELS "integration;realtime" TIMEOUT 300
                       RUN_SERIAL TRUE ENVIRONMENT
                       "AUVSIM_BIN=${CMAKE_BINARY_DIR}/bin/auvsim;AUVSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# Another vendor on the wire: a Cyclone DDS subscriber whose types Cyclone's idlc generates from
# the project's IDL (run_cyclone_test; it skips with a message where Cyclone is missing).
find_package(CycloneDDS QUIET CONFIG)
find_program(AUVSIM_IDLC idlc)
if(TARGET run_cyclone_test AND CycloneDDS_FOUND AND AUVSIM_IDLC)
  enable_language(C)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_gen)
  add_custom_command(
    OUTPUT ${gen}/auvsim_msgs.c ${gen}/auvsim_msgs.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND ${AUVSIM_IDLC} -x final -o ${gen} ${PROJECT_SOURCE_DIR}/idl/auvsim_msgs.idl
    DEPENDS ${PROJECT_SOURCE_DIR}/idl/auvsim_msgs.idl
    COMMENT "idlc auvsim_msgs.idl (Cyclone DDS)"
    VERBATIM)
  add_executable(cyclone_truth_reader cyclone/truth_reader.c ${gen}/auvsim_msgs.c)
  target_include_directories(cyclone_truth_reader PRIVATE ${gen})
  target_link_libraries(cyclone_truth_reader PRIVATE CycloneDDS::ddsc)
  set_target_properties(cyclone_truth_reader PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(run_cyclone_test PRIVATE
    AUVSIM_CYCLONE_READER="${CMAKE_BINARY_DIR}/tests/cyclone_truth_reader")
  add_dependencies(run_cyclone_test cyclone_truth_reader)
elseif(TARGET run_cyclone_test)
  message(STATUS "Cyclone DDS not found (cyclonedds-dev, cyclonedds-tools): run_cyclone_test "
                 "will skip")
endif()
