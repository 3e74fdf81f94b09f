# The same consumer with strata as a subdirectory of its own project: only the
# library is built (no tests, tools or benchmarks, no forced build type, no
# GoogleTest, CLI11 or OpenEXR needed).
#   cmake -S examples/consumer-subdir -B build-subdir && cmake --build build-subdir
cmake_minimum_required(VERSION 3.22)
project(strata_subdir_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. strata)
add_executable(consumer ${CMAKE_CURRENT_SOURCE_DIR}/../consumer/main.cpp)
target_link_libraries(consumer PRIVATE strata::strata)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
