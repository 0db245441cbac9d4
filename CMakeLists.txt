cmake_minimum_required(VERSION 3.25)
project(levysim VERSION 0.6.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# Bullet's double-precision build; only src/physics.cpp includes it.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
# MPI sweeps (mpirun -np N levysim sweep): on when an MPI library is found.
# Only MPI's C API is used, from C++: skip the deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(LEVYSIM_MPI "Build the MPI sweep (needs an MPI library, e.g. libopenmpi-dev)" ${MPI_CXX_FOUND})
if(LEVYSIM_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "LEVYSIM_MPI is ON but no MPI library was found (apt-get install libopenmpi-dev)")
endif()

set(LEVYSIM_WARNINGS -Wall -Wextra -Wpedantic)

# The version every result records (include/levysim/version.hpp.in).
find_package(Git QUIET)
set(LEVYSIM_GIT_DESCRIBE "")
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=10
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE LEVYSIM_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
configure_file(include/levysim/version.hpp.in ${PROJECT_BINARY_DIR}/generated/levysim/version.hpp @ONLY)

# Sanitizers for every target (tools/test runs the suite under them in build-asan/):
# no recovery, so any report fails the test that triggered it.
option(LEVYSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer target levysim_fuzz over the world loader (clang only; tools/fuzz).
option(LEVYSIM_FUZZ "Build the libFuzzer target levysim_fuzz (needs clang++)" OFF)
if(LEVYSIM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LEVYSIM_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DLEVYSIM_FUZZ=ON")
endif()
if(LEVYSIM_SANITIZE OR LEVYSIM_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LEVYSIM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_library(levysim
  src/agent_kinematic.cpp
  src/agent_quadrotor.cpp
  src/bench.cpp
  src/controller.cpp
  src/csv.cpp
  src/gl_context_osmesa.cpp
  src/durable.cpp
  src/image.cpp
  src/metrics.cpp
  src/levy.cpp
  src/output.cpp
  src/physics.cpp
  src/quadrotor.cpp
  src/reference.cpp
  src/render.cpp
  src/rewards.cpp
  src/run_io.cpp
  src/search.cpp
  src/sweep.cpp
  src/trial.cpp
  src/vehicle.cpp
  src/wind.cpp
  src/world.cpp
  src/world_io.cpp
)
target_include_directories(levysim PUBLIC include)
if(LEVYSIM_MPI)
  target_sources(levysim PRIVATE src/sweep_mpi.cpp)
  target_link_libraries(levysim PRIVATE MPI::MPI_CXX)
  target_compile_definitions(levysim PRIVATE LEVYSIM_HAVE_MPI)
endif()
message(STATUS "levysim: MPI sweeps ${LEVYSIM_MPI}")
target_link_libraries(levysim PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json PRIVATE yaml-cpp PkgConfig::OSMESA PkgConfig::BULLET PNG::PNG Freetype::Freetype SQLite::SQLite3 Threads::Threads)
target_compile_options(levysim PRIVATE ${LEVYSIM_WARNINGS})
target_include_directories(levysim PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
# Where vehicle presets are found when a world file has none beside it.
target_compile_definitions(levysim PRIVATE LEVYSIM_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")

add_executable(levysim_cli tools/levysim.cpp)
set_target_properties(levysim_cli PROPERTIES OUTPUT_NAME levysim)
target_link_libraries(levysim_cli PRIVATE levysim CLI11::CLI11)
target_compile_options(levysim_cli PRIVATE ${LEVYSIM_WARNINGS})
target_compile_definitions(levysim_cli PRIVATE LEVYSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The fuzz target without libFuzzer: replays the regression corpus as an ordinary test.
add_executable(levysim_fuzz_replay fuzz/world_fuzz.cpp fuzz/replay.cpp)
target_link_libraries(levysim_fuzz_replay PRIVATE levysim)
target_compile_options(levysim_fuzz_replay PRIVATE ${LEVYSIM_WARNINGS})
add_executable(levysim_run_fuzz_replay fuzz/run_fuzz.cpp fuzz/replay.cpp)
target_link_libraries(levysim_run_fuzz_replay PRIVATE levysim)
target_compile_options(levysim_run_fuzz_replay PRIVATE ${LEVYSIM_WARNINGS})
add_executable(levysim_sweepdb_fuzz_replay fuzz/sweepdb_fuzz.cpp fuzz/replay.cpp)
target_link_libraries(levysim_sweepdb_fuzz_replay PRIVATE levysim SQLite::SQLite3)
target_compile_options(levysim_sweepdb_fuzz_replay PRIVATE ${LEVYSIM_WARNINGS})
if(LEVYSIM_FUZZ)
  # Only the readers and what they need, so the instrumented build stays small and fast.
  set(LEVYSIM_FUZZ_SOURCES src/world_io.cpp src/world.cpp src/vehicle.cpp src/wind.cpp
    src/controller.cpp src/rewards.cpp src/levy.cpp src/metrics.cpp)
  foreach(target levysim_fuzz levysim_run_fuzz)
    if(target STREQUAL levysim_fuzz)
      add_executable(${target} fuzz/world_fuzz.cpp ${LEVYSIM_FUZZ_SOURCES})
    else()
      add_executable(${target} fuzz/run_fuzz.cpp src/run_io.cpp ${LEVYSIM_FUZZ_SOURCES})
    endif()
    target_include_directories(${target} PRIVATE include)
    target_link_libraries(${target} PRIVATE Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json yaml-cpp)
    target_compile_definitions(${target} PRIVATE LEVYSIM_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # The sweep.db reader is header-only (src/sweep_internal.hpp) over SQLite.
  add_executable(levysim_sweepdb_fuzz fuzz/sweepdb_fuzz.cpp)
  target_include_directories(levysim_sweepdb_fuzz PRIVATE include)
  target_link_libraries(levysim_sweepdb_fuzz PRIVATE Eigen3::Eigen fmt::fmt
    nlohmann_json::nlohmann_json SQLite::SQLite3)
  target_link_options(levysim_sweepdb_fuzz PRIVATE -fsanitize=fuzzer)
endif()

option(LEVYSIM_TESTS "Build the tests" ON)
if(LEVYSIM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
