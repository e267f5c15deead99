cmake_minimum_required(VERSION 3.25)
project(auvsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(AUVSIM_WERROR "Treat warnings as errors on the project's own targets" OFF)
option(AUVSIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AUVSIM_BUILD_TESTS "Build the test suite" ON)
option(AUVSIM_BUILD_BENCHMARKS "Build the benchmarks" ON)
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG" CACHE STRING "" FORCE)
option(AUVSIM_BUILD_DDS "Build the DDS processes (needs Fast DDS)" ON)
option(AUVSIM_TEST_LINE_TABLES_ONLY
       "Compile the tests' own objects with -g1 (line tables) instead of -g: a faster clean build"
       OFF)

include(cmake/Warnings.cmake)
include(cmake/IncludeFolders.cmake)

if(AUVSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# The layers, each a folder and a target: common (the pure core) <- runtime (DDS-free process
# glue) and recording <- view (the live view and the replay) and idl (messages and the DDS
# bridge) <- the run processes agents, link_emulator, monitor; the launcher of a distributed
# run (launcher) <- the command line (tools) on top. Each target exports only its own
# folder (cmake/IncludeFolders.cmake): a file reaches the headers of the targets it links and
# no other, so including from a layer not linked fails to compile (tests/layering checks a
# few); tests/unit/architecture_test.cpp checks the whole table of who may include whom.
add_subdirectory(common)
add_subdirectory(runtime)
add_subdirectory(recording)
add_subdirectory(view)  # the live view and the replay (no DDS)
if(AUVSIM_BUILD_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
endif()
add_subdirectory(idl)  # the topic names always; the messages and the bridge with DDS
if(AUVSIM_BUILD_DDS)
  add_subdirectory(agents)
  add_subdirectory(link_emulator)
  add_subdirectory(monitor)
endif()
add_subdirectory(launcher)  # starts a distributed run (`auvsim run`); no DDS of its own
add_subdirectory(tools)

if(AUVSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(AUVSIM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
