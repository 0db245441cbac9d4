find_package(GTest REQUIRED)
include(GoogleTest)

# The unit tests need every layer (tools/test builds them in full; the reduced builds are
# checked by tests/reduced_build.sh).
if(NOT LEVYSIM_PHYSICS OR NOT LEVYSIM_RENDER)
  message(STATUS "levysim: the tests need LEVYSIM_PHYSICS and LEVYSIM_RENDER; tests/reduced_build.sh checks this build")
  return()
endif()
add_executable(levysim_tests
  agents.cpp
  aero_test.cpp
  battery_test.cpp
  imu_test.cpp
  agent_kinematic_test.cpp
  agent_quadrotor_test.cpp
  controller_test.cpp
  layers_test.cpp
  levy_test.cpp
  output_test.cpp
  physics_test.cpp
  obstacles_test.cpp
  obstacle_flight_test.cpp
  terrain_test.cpp
  render_test.cpp
  rewards_test.cpp
  search_test.cpp
  sweep_test.cpp
  team_test.cpp
  fleet_test.cpp
  trial_test.cpp
  vehicle_test.cpp
  wind_test.cpp
  world_io_test.cpp
)
target_link_libraries(levysim_tests PRIVATE levysim_sweep levysim_physics levysim_render levysim_io
  levysim_core GTest::gtest GTest::gtest_main SQLite::SQLite3)
target_compile_options(levysim_tests PRIVATE ${LEVYSIM_WARNINGS})
# Tests of internals (the sweep's database and pool) include src/ directly.
target_include_directories(levysim_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(levysim_tests PRIVATE LEVYSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(levysim_tests DISCOVERY_TIMEOUT 60)

# The CLI itself, end to end: every shipped world, bad input, help.
if(LEVYSIM_MPI)
  set(LEVYSIM_MPI_WORD ON)
else()
  set(LEVYSIM_MPI_WORD OFF)
endif()
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:levysim_cli> ${PROJECT_SOURCE_DIR} ${LEVYSIM_MPI_WORD})

# Signals sent to a running run, quadrotor run and sweep.
add_test(NAME interrupts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_test.sh $<TARGET_FILE:levysim_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(interrupts PROPERTIES TIMEOUT 300)

# Animations end to end, read back by an independent MP4/GIF parser (audit/video_check.py).
if(LEVYSIM_RENDER)
  add_test(NAME animation COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/animation_test.sh $<TARGET_FILE:levysim_cli> ${PROJECT_SOURCE_DIR})
endif()

# The independent run-folder audit (Python + numpy, written from docs/model.md alone):
# whole run folders over every foraging mode, boundary, dimension and collect rule, replayed
# by brute force, and injected faults it must catch.
add_test(NAME audit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/audit/audit_test.sh $<TARGET_FILE:levysim_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(audit PROPERTIES TIMEOUT 300)
# The same for the quadrotor's IMU estimate and battery (audit_vehicle.py, also written
# from the documentation alone), with its own injected faults.
add_test(NAME audit_vehicle COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/audit/audit_vehicle_test.sh $<TARGET_FILE:levysim_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(audit_vehicle PROPERTIES TIMEOUT 300)
# The same for teams (audit_team.py, written from docs/model.md section 9a alone): team run
# folders replayed rule by rule (collect: path included), and 49 injected faults that must
# each be reported.
add_test(NAME audit_team COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/audit/audit_team_test.sh $<TARGET_FILE_DIR:levysim_cli>)
set_tests_properties(audit_team PROPERTIES TIMEOUT 300)
# The same for teams of quadrotors (audit_fleet.py, from docs/model.md section 9b alone):
# 24 flown team runs (crashes, cut approaches, path, wind, 3D) and 42 injected faults.
add_test(NAME audit_fleet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/audit/audit_fleet_test.sh $<TARGET_FILE_DIR:levysim_cli>)
set_tests_properties(audit_fleet PROPERTIES TIMEOUT 300)

# Every input the fuzzer ever broke (fuzz/corpus/) and the shipped worlds, replayed.
add_test(NAME fuzz_regression COMMAND levysim_fuzz_replay ${PROJECT_SOURCE_DIR}/fuzz/corpus ${PROJECT_SOURCE_DIR}/worlds)
add_test(NAME run_fuzz_regression COMMAND levysim_run_fuzz_replay ${PROJECT_SOURCE_DIR}/fuzz/run_corpus)
add_test(NAME sweepdb_fuzz_regression COMMAND levysim_sweepdb_fuzz_replay ${PROJECT_SOURCE_DIR}/fuzz/sweepdb_corpus)

# The MPI sweep across 2 and 3 ranks on this machine.
if(LEVYSIM_MPI)
  add_test(NAME mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh $<TARGET_FILE:levysim_cli> ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR})
  set_tests_properties(mpi PROPERTIES TIMEOUT 300)
endif()

# Formatting is part of the build's contract: every C++ file as clang-format leaves it.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE LEVYSIM_CXX_FILES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/include/*.hpp ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp
    ${PROJECT_SOURCE_DIR}/examples/*.cpp ${PROJECT_SOURCE_DIR}/python/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp ${PROJECT_SOURCE_DIR}/fuzz/*.cpp)
  add_test(NAME clang_format COMMAND ${CLANG_FORMAT} --dry-run --Werror ${LEVYSIM_CXX_FILES})
endif()
