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
  # The few tests of a part of the command line (an executable, no target to link) reach
  # tools/ explicitly: the launcher's capacity check and domain locks (compiled in), the
  # engine's stage pool and the sweep's job pool (headers).
  set(folders tests/unit)
  if(name MATCHES "^(run_capacity|run_domain|scale_scenario|sweep)_test$")
    list(APPEND folders tools)
  endif()
  auvsim_include_folders(${name} PRIVATE ${folders})
  if(name MATCHES "^run_capacity_")
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tools/run_capacity.cpp)
  endif()
  if(name MATCHES "^run_domain_")  # the launcher's domain locks and size-dependent settings
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tools/run_domain.cpp)
  endif()
  if(name MATCHES "^formation_status_")  # the monitor's DDS-free tracker
    target_link_libraries(${name} PRIVATE auvsim::recording)
  endif()
  auvsim_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
endforeach()

add_subdirectory(layering)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

# The plotting script's own tests (Debian's Python: it carries python3-matplotlib).
find_program(AUVSIM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(AUVSIM_PYTHON3 AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python_tools COMMAND ${AUVSIM_PYTHON3} -m unittest discover -s
           ${CMAKE_CURRENT_SOURCE_DIR}/python -p "test_*.py")
  set_tests_properties(python_tools PROPERTIES LABELS unit TIMEOUT 300
                       ENVIRONMENT "AUVSIM_BIN=${CMAKE_BINARY_DIR}/bin/auvsim")
endif()
