# libFuzzer targets (issue 6), a standalone project so that its clang and
# sanitizer flags never touch the main build:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja && cmake --build build-fuzz
# scripts/fuzz builds and runs every target for a bounded time.
cmake_minimum_required(VERSION 3.22)
project(strata_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CC=clang CXX=clang++")
endif()

get_filename_component(STRATA_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG QUIET)

set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The core library, instrumented (every src/*.cpp: the renderer in
# src/preview/ is not part of the BSDF and stays out).
file(GLOB STRATA_SOURCES CONFIGURE_DEPENDS ${STRATA_ROOT}/src/*.cpp)
add_library(strata_core_fuzz STATIC ${STRATA_SOURCES})
target_include_directories(strata_core_fuzz PUBLIC ${STRATA_ROOT}/include)
target_compile_options(strata_core_fuzz PUBLIC ${FUZZ_FLAGS})
target_link_libraries(strata_core_fuzz PUBLIC nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)
if(PNG_FOUND)
  target_link_libraries(strata_core_fuzz PUBLIC PNG::PNG)
endif()

foreach(target material_fuzzer eval_fuzzer)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
  target_include_directories(${target} PRIVATE ${STRATA_ROOT}/tests)
  target_link_libraries(${target} PRIVATE strata_core_fuzz)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
