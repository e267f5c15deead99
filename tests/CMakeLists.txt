# The tiers (docs/reference.md "Tests"): label `fast` (unit, golden and bad-input tests, Python, layering,
# the quick dds_* tests: `deploy/test.sh --fast`) and label `realtime` (the run_* tests, whole
# distributed runs). `unit` and `integration` say what a test is, as before.
#
# gtest_discover_tests hands a list-valued property on as separate words (CMake 3.25), so its
# PROPERTIES cannot give a test two labels: auvsim_discovered_list(target PROPERTY values...) sets
# a list property of the tests discovered in `target` from a file ctest reads after theirs
# (TEST_INCLUDE_FILES keep their order).
function(auvsim_discovered_list target property)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/${target}_${property}.cmake)
  file(WRITE ${file} "if(${target}_TESTS)\n  set_tests_properties(\${${target}_TESTS} PROPERTIES "
                     "${property} \"${ARGN}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
endfunction()

# Test objects get line tables only (-g1: backtraces keep file and line, no locals): full debug
# information made a test object a third slower to compile, and test objects are most of a
# clean build. The code under test keeps the build type's -g; -g levels change no generated code.
function(auvsim_test_debug_info target)
  if(CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo" AND AUVSIM_TEST_LINE_TABLES_ONLY)
    target_compile_options(${target} PRIVATE -g1)
  endif()
endfunction()

# One test executable per test file (tests/unit/<unit>_test.cpp).
file(GLOB AUVSIM_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(src IN LISTS AUVSIM_UNIT_TESTS)
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^relay_" AND NOT TARGET link_emulator_core)
    continue()  # built without DDS
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE auvsim::core GTest::gtest_main yaml-cpp
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    AUVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AUVSIM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(name MATCHES "^relay_")  # the link emulator's DDS-free core
    target_link_libraries(${name} PRIVATE link_emulator_core)
  endif()
  # The launcher's tests link its library; the few tests of the command line's parts (an
  # executable, no target to link) reach tools/ explicitly: the engine's stage pool and the
  # sweep's job pool (headers), the sweeps' tasks and run store, sim's run-directory stream
  # (compiled in).
  if(name MATCHES "^run_(capacity|certificates|domain)_test$")
    target_link_libraries(${name} PRIVATE auvsim::launcher)
  endif()
  set(folders tests/unit)
  if(name MATCHES "^(scale_scenario|sweep|sweep_tasks|run_stream)_test$")
    list(APPEND folders tools)
  endif()
  auvsim_include_folders(${name} PRIVATE ${folders})
  if(name MATCHES "^sweep_tasks_")  # the sweeps' tasks, records and run store
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tools/sweep_tasks.cpp
                   ${PROJECT_SOURCE_DIR}/tools/run_store.cpp)
  endif()
  if(name MATCHES "^run_stream_")  # sim's run directory written during the run
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tools/run_stream.cpp)
  endif()
  if(name MATCHES "^process_cli_")  # the run processes' command line (header only, CLI11)
    target_link_libraries(${name} PRIVATE auvsim::runtime)
  endif()
  if(name MATCHES "^command_guard_")  # what the emulator and the monitor make of a command
    target_link_libraries(${name} PRIVATE auvsim::runtime)
  endif()
  if(name MATCHES "^formation_status_")  # the monitor's DDS-free tracker
    target_link_libraries(${name} PRIVATE auvsim::recording)
  endif()
  if(name MATCHES "^run_output_")  # trajectory.csv's numbers against fmt's "{}"
    target_link_libraries(${name} PRIVATE fmt::fmt)
  endif()
  if(name MATCHES "^view_")  # the live view and the replay
    target_link_libraries(${name} PRIVATE auvsim::view)
  endif()
  auvsim_warnings(${name})
  auvsim_test_debug_info(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
  auvsim_discovered_list(${name} LABELS unit fast)
endforeach()

add_subdirectory(layering)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

# The Python tools' own tests (Debian's Python: it carries python3-matplotlib), a ctest test per
# file so that they overlap under -j2 (one after another they took 54 s, test_report.py 33 s).
find_program(AUVSIM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
file(GLOB AUVSIM_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
if(AUVSIM_PYTHON3)
  foreach(py IN LISTS AUVSIM_PYTHON_TESTS)
    get_filename_component(file ${py} NAME)
    string(REGEX REPLACE "^test_(.*)\\.py$" "python_\\1" name ${file})
    add_test(NAME ${name} COMMAND ${AUVSIM_PYTHON3} -m unittest discover -s
             ${CMAKE_CURRENT_SOURCE_DIR}/python -p ${file})
    set_tests_properties(${name} PROPERTIES LABELS "unit;fast" TIMEOUT 300
                         ENVIRONMENT "AUVSIM_BIN=${CMAKE_BINARY_DIR}/bin/auvsim")
  endforeach()
  # The longest of the fast tier: started first (a fresh build has no timings of earlier runs).
  if(TEST python_report)
    set_tests_properties(python_report PROPERTIES COST 1000)
  endif()
endif()
