# A program that uses an installed levysim: one trial of a shipped world, its summary.
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=<levysim prefix>
#   cmake --build build-example && build-example/levysim_example
cmake_minimum_required(VERSION 3.25)
project(levysim_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# core (the search) and io (world files) are all this program needs: no Bullet, no GL.
find_package(levysim 0.6 REQUIRED COMPONENTS core io)
add_executable(levysim_example main.cpp)
target_link_libraries(levysim_example PRIVATE levysim::io levysim::core)
target_compile_options(levysim_example PRIVATE -Wall -Wextra -Wpedantic)
# Where the installed package keeps its worlds, for the default world below.
target_compile_definitions(levysim_example PRIVATE LEVYSIM_EXAMPLE_DATA="${levysim_DATA_DIR}")
