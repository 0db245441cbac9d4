cmake_minimum_required(VERSION 3.25)
project(levysim VERSION 0.6.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(GNUInstallDirs)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the render module links the static layers

# The layers each build can leave out (README, Architecture). levysim::core, levysim::io and
# levysim::sweep are always built; core needs neither Bullet, GL, SQLite nor MPI.
option(LEVYSIM_PHYSICS "Build the Bullet quadrotor (levysim::physics; needs libbullet-dev)" ON)
option(LEVYSIM_RENDER "Build the off-screen renderer (levysim::render; needs OSMesa, libpng, FreeType)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
# Boost.Context: the stacks a team of flown vehicles runs on, in lockstep (src/core/lockstep).
find_package(Boost 1.74 REQUIRED COMPONENTS context)
if(LEVYSIM_PHYSICS)
  # Bullet's double-precision build; only src/physics/physics.cpp and obstacles.cpp include it.
  pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
endif()
if(LEVYSIM_RENDER)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  # Cairo writes the PDF figures (SVG is written directly: its text stays text).
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  # FFmpeg's libraries encode the animations (MP4 through libx264, and GIF).
  pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
  find_package(PNG REQUIRED)
  find_package(Freetype REQUIRED)
endif()
# MPI sweeps (mpirun -np N levysim sweep): on when an MPI library is found.
# Only MPI's C API is used, from C++: skip the deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(LEVYSIM_MPI "Build the MPI sweep (needs an MPI library, e.g. libopenmpi-dev)" ${MPI_CXX_FOUND})
if(LEVYSIM_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "LEVYSIM_MPI is ON but no MPI library was found (apt-get install libopenmpi-dev)")
endif()
message(STATUS "levysim: physics ${LEVYSIM_PHYSICS}, render ${LEVYSIM_RENDER}, MPI sweeps ${LEVYSIM_MPI}")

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

# Where the installed binary finds its data and the render module, relative to itself.
file(RELATIVE_PATH LEVYSIM_DATA_REL /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_DATADIR}/levysim)
file(RELATIVE_PATH LEVYSIM_RENDER_MODULE_REL /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR}/levysim)

# One static library per layer (src/<layer>/, include/levysim/<layer>/), each linking only
# what it needs; levysim::<layer> is the name in the build and in find_package(levysim).
function(levysim_layer name)
  add_library(levysim_${name} STATIC ${ARGN})
  add_library(levysim::${name} ALIAS levysim_${name})
  set_target_properties(levysim_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(levysim_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(levysim_${name} PRIVATE ${LEVYSIM_WARNINGS})
  set(LEVYSIM_LAYERS ${LEVYSIM_LAYERS} levysim_${name} PARENT_SCOPE)
endfunction()

# vehicle: the vehicle as equations (parameters, motors, drag, mixer, controller, legs,
# wind); core: the search model (worlds, rewards, policies, agents, trials, metrics).
levysim_layer(vehicle src/vehicle/vehicle.cpp src/vehicle/controller.cpp src/vehicle/battery.cpp src/vehicle/imu.cpp
  src/vehicle/reference.cpp src/vehicle/wind.cpp)
target_link_libraries(levysim_vehicle PUBLIC Eigen3::Eigen)
levysim_layer(core src/core/agent_kinematic.cpp src/core/levy.cpp src/core/metrics.cpp
  src/core/obstacles.cpp src/core/rewards.cpp src/core/search.cpp src/core/trial.cpp src/core/lockstep.cpp src/core/world.cpp)
target_link_libraries(levysim_core PUBLIC levysim_vehicle fmt::fmt PRIVATE Boost::context)
# io: world files (YAML), run folders, CSV, durable writes, the logger (spdlog).
levysim_layer(io src/io/csv.cpp src/io/durable.cpp src/io/log.cpp src/io/output.cpp
  src/io/run_io.cpp src/io/world_io.cpp)
target_link_libraries(levysim_io PUBLIC levysim_core nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp spdlog::spdlog)
target_compile_definitions(levysim_io PRIVATE LEVYSIM_DATA_REL="${LEVYSIM_DATA_REL}")
# sweep: threads, SQLite, MPI.
levysim_layer(sweep src/sweep/sweep.cpp)
target_link_libraries(levysim_sweep PUBLIC levysim_io PRIVATE SQLite::SQLite3 Threads::Threads)
if(LEVYSIM_MPI)
  target_sources(levysim_sweep PRIVATE src/sweep/sweep_mpi.cpp)
  target_link_libraries(levysim_sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(levysim_sweep PRIVATE LEVYSIM_HAVE_MPI)
endif()
# physics: Bullet, the simulated quadrotor and the agent that flies it.
if(LEVYSIM_PHYSICS)
  levysim_layer(physics src/physics/physics.cpp src/physics/quadrotor.cpp src/physics/obstacles.cpp
    src/physics/agent_quadrotor.cpp)
  target_link_libraries(levysim_physics PUBLIC levysim_core PRIVATE PkgConfig::BULLET)
endif()
# render: OSMesa, PNG, FreeType; and the module the CLI loads only when it draws.
if(LEVYSIM_RENDER)
  levysim_layer(render src/render/render.cpp src/render/image.cpp src/render/gl_context_osmesa.cpp
    src/render/figure.cpp src/render/video.cpp)
  target_link_libraries(levysim_render PUBLIC levysim_io
    PRIVATE PkgConfig::OSMESA PkgConfig::CAIRO PkgConfig::FFMPEG PNG::PNG Freetype::Freetype)
  add_library(levysim_render_module MODULE src/render/plugin.cpp)
  set_target_properties(levysim_render_module PROPERTIES OUTPUT_NAME levysim_render PREFIX ""
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  # Its own copies of the layers stay private to it: only the entry point is exported.
  target_link_libraries(levysim_render_module PRIVATE levysim_render)
  target_link_options(levysim_render_module PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  target_compile_options(levysim_render_module PRIVATE ${LEVYSIM_WARNINGS})
endif()

# The CLI: every layer but render, which it loads at run time (src/cli/render_loader.cpp).
add_executable(levysim_cli src/cli/main.cpp src/cli/common.cpp src/cli/render_loader.cpp
  src/cli/cmd_run.cpp src/cli/cmd_render.cpp src/cli/cmd_chart.cpp src/cli/cmd_sweep.cpp src/cli/cmd_bench.cpp
  src/cli/bench.cpp)
set_target_properties(levysim_cli PROPERTIES OUTPUT_NAME levysim)
target_link_libraries(levysim_cli PRIVATE levysim_sweep levysim_io levysim_core CLI11::CLI11
  ${CMAKE_DL_LIBS})
target_compile_options(levysim_cli PRIVATE ${LEVYSIM_WARNINGS})
target_compile_definitions(levysim_cli PRIVATE
  LEVYSIM_RENDER_MODULE_REL="${LEVYSIM_RENDER_MODULE_REL}")
if(LEVYSIM_PHYSICS)
  target_link_libraries(levysim_cli PRIVATE levysim_physics)
  target_compile_definitions(levysim_cli PRIVATE LEVYSIM_HAVE_PHYSICS)
endif()
if(LEVYSIM_RENDER)
  target_compile_definitions(levysim_cli PRIVATE LEVYSIM_HAVE_RENDER)
  add_dependencies(levysim_cli levysim_render_module)
endif()
# The Python extension levysim._levysim (pip install . builds it through setup.py; the
# package itself is python/levysim/). Debian's own interpreter, whatever is first on PATH.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(LEVYSIM_PYTHON_DEFAULT OFF)
if(pybind11_FOUND AND LEVYSIM_PHYSICS AND LEVYSIM_RENDER)
  set(LEVYSIM_PYTHON_DEFAULT ON)
endif()
option(LEVYSIM_PYTHON "Build the Python extension (needs pybind11-dev, python3-dev)" ${LEVYSIM_PYTHON_DEFAULT})
if(LEVYSIM_PYTHON)
  if(NOT LEVYSIM_PHYSICS OR NOT LEVYSIM_RENDER)
    message(FATAL_ERROR "LEVYSIM_PYTHON needs LEVYSIM_PHYSICS and LEVYSIM_RENDER")
  endif()
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  # NO_EXTRAS: no LTO (its link-time notes would break the warning-clean build).
  pybind11_add_module(levysim_python MODULE NO_EXTRAS python/src/module.cpp)
  set_target_properties(levysim_python PROPERTIES OUTPUT_NAME _levysim
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/levysim)
  target_include_directories(levysim_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(levysim_python PRIVATE levysim_sweep levysim_physics levysim_render
    levysim_io levysim_core SQLite::SQLite3)
  target_compile_options(levysim_python PRIVATE ${LEVYSIM_WARNINGS})
  message(STATUS "levysim: Python extension for ${Python_EXECUTABLE}")
endif()

# A build tree looks like an installed tree to the binary: share/levysim/worlds.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/levysim)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/worlds ${PROJECT_BINARY_DIR}/share/levysim/worlds SYMBOLIC)

# The fuzz target without libFuzzer: replays the regression corpus as an ordinary test.
add_executable(levysim_fuzz_replay fuzz/world_fuzz.cpp fuzz/replay.cpp)
target_link_libraries(levysim_fuzz_replay PRIVATE levysim_io)
target_compile_options(levysim_fuzz_replay PRIVATE ${LEVYSIM_WARNINGS})
add_executable(levysim_run_fuzz_replay fuzz/run_fuzz.cpp fuzz/replay.cpp)
target_link_libraries(levysim_run_fuzz_replay PRIVATE levysim_io)
target_compile_options(levysim_run_fuzz_replay PRIVATE ${LEVYSIM_WARNINGS})
add_executable(levysim_sweepdb_fuzz_replay fuzz/sweepdb_fuzz.cpp fuzz/replay.cpp)
target_link_libraries(levysim_sweepdb_fuzz_replay PRIVATE levysim_sweep SQLite::SQLite3)
target_compile_options(levysim_sweepdb_fuzz_replay PRIVATE ${LEVYSIM_WARNINGS})
if(LEVYSIM_FUZZ)
  # Only the readers and what they need, so the instrumented build stays small and fast.
  set(LEVYSIM_FUZZ_SOURCES src/io/world_io.cpp src/core/world.cpp src/vehicle/vehicle.cpp
    src/vehicle/wind.cpp src/vehicle/controller.cpp src/vehicle/battery.cpp src/vehicle/imu.cpp
    src/core/rewards.cpp src/core/levy.cpp src/core/obstacles.cpp
    src/core/metrics.cpp src/core/agent_kinematic.cpp src/core/search.cpp)
  foreach(target levysim_fuzz levysim_run_fuzz)
    if(target STREQUAL levysim_fuzz)
      add_executable(${target} fuzz/world_fuzz.cpp ${LEVYSIM_FUZZ_SOURCES})
    else()
      add_executable(${target} fuzz/run_fuzz.cpp src/io/run_io.cpp ${LEVYSIM_FUZZ_SOURCES})
    endif()
    target_include_directories(${target} PRIVATE include ${PROJECT_BINARY_DIR}/generated)
    target_link_libraries(${target} PRIVATE Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json yaml-cpp)
    target_compile_definitions(${target} PRIVATE LEVYSIM_DATA_REL="${LEVYSIM_DATA_REL}")
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # The sweep.db reader is header-only (src/sweep_internal.hpp) over SQLite.
  add_executable(levysim_sweepdb_fuzz fuzz/sweepdb_fuzz.cpp)
  target_include_directories(levysim_sweepdb_fuzz PRIVATE include ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(levysim_sweepdb_fuzz PRIVATE Eigen3::Eigen fmt::fmt
    nlohmann_json::nlohmann_json SQLite::SQLite3)
  target_link_options(levysim_sweepdb_fuzz PRIVATE -fsanitize=fuzzer)
endif()

option(LEVYSIM_TESTS "Build the tests" ON)
if(LEVYSIM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Install (cmake --install build --prefix P): P/bin/levysim, P/lib/levysim/levysim_render.so,
# the layers' static libraries and headers with a CMake package (find_package(levysim)),
# and P/share/levysim/worlds with the vehicle presets. The binary finds the module and the
# data relative to itself, so an installed tree moves as a whole.
include(CMakePackageConfigHelpers)
install(TARGETS levysim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${LEVYSIM_LAYERS} EXPORT levysimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(LEVYSIM_RENDER)
  install(TARGETS levysim_render_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/levysim)
endif()
install(DIRECTORY include/levysim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/levysim/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/levysim)
install(DIRECTORY worlds/ DESTINATION ${CMAKE_INSTALL_DATADIR}/levysim/worlds)
install(FILES README.md LICENSE CHANGELOG.md CITATION.cff docs/model.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
set(LEVYSIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/levysim)
install(EXPORT levysimTargets NAMESPACE levysim:: DESTINATION ${LEVYSIM_CMAKE_DIR})
configure_package_config_file(cmake/levysimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/levysimConfig.cmake INSTALL_DESTINATION ${LEVYSIM_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/levysimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/levysimConfig.cmake
  ${PROJECT_BINARY_DIR}/levysimConfigVersion.cmake DESTINATION ${LEVYSIM_CMAKE_DIR})

# The Debian package (cd build && cpack -G DEB): levysim_<version>_amd64.deb, installed
# under /usr; the shared-library dependencies come from dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME levysim)
set(CPACK_PACKAGE_VENDOR "levysim developers")
set(CPACK_PACKAGE_CONTACT "levysim developers <levysim@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "memoryless Levy-walk search simulator: exact searcher, Bullet quadrotor, off-screen renders")
set(CPACK_PACKAGE_DESCRIPTION
  "levysim simulates memoryless robot search for sparse clustered rewards: an exact\n\
idealized searcher on straight segments, a Bullet quadrotor with a cascaded controller\n\
flying the Levy legs, wind and drift, off-screen OSMesa renders, headless sweeps\n\
(threads, SQLite, MPI) and regression gates. Includes the static libraries, headers and\n\
CMake package (find_package(levysim)).")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# dpkg-shlibdeps sees the binary and the render module; the font is data, not a library.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fonts-dejavu-core")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
  "libeigen3-dev, libfmt-dev, nlohmann-json3-dev, libyaml-cpp-dev, libspdlog-dev, libsqlite3-dev, libbullet-dev, libosmesa6-dev, libcairo2-dev, libavcodec-dev, libavformat-dev, libswscale-dev, libpng-dev, libfreetype-dev, openmpi-bin")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://example.invalid/levysim")
include(CPack)
