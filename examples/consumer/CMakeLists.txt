# A consumer of the installed package:
#   cmake --install build --prefix /tmp/strata-prefix
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/tmp/strata-prefix
#   cmake --build build-consumer && build-consumer/consumer examples/materials/plastic.json out.ppm
cmake_minimum_required(VERSION 3.22)
project(strata_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)  # what pbrt-v4 and Mitsuba 3 use
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(strata 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE strata::strata)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
