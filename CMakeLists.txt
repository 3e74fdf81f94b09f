cmake_minimum_required(VERSION 3.22)
project(strata VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(STRATA_BUILD_TESTS "Build the test suite" ON)
option(STRATA_BUILD_BENCH "Build the benchmarks" ON)
option(STRATA_SANITIZE "Sanitizers to build with: address,undefined or thread (empty: none)" "")

find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)

if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=${STRATA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${STRATA_SANITIZE})
endif()

# The library: core math, interfaces, media, stacks, estimators and material IO.
file(GLOB STRATA_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(strata_core STATIC ${STRATA_SOURCES})
target_include_directories(strata_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(strata_core PUBLIC nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)
# Nothing reads errno: without it sqrt compiles to one instruction.
target_compile_options(strata_core PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno)

# The command-line tool: one file per command under tools/.
file(GLOB STRATA_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
add_executable(strata ${STRATA_TOOL_SOURCES})
target_link_libraries(strata PRIVATE strata_core CLI11::CLI11)
target_compile_options(strata PRIVATE -Wall -Wextra)

# Preview renderer (issue 5): path tracer, environments, image files, lobe
# images. Textures (src/texture.cpp, in the core) read PNG through libpng.
find_package(PNG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
target_link_libraries(strata_core PUBLIC PNG::PNG)
file(GLOB STRATA_PREVIEW_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/preview/*.cpp)
add_library(strata_preview STATIC ${STRATA_PREVIEW_SOURCES})
target_link_libraries(strata_preview PUBLIC strata_core OpenEXR::OpenEXR)
target_compile_options(strata_preview PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(strata PRIVATE strata_preview)
target_compile_definitions(strata PRIVATE STRATA_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")

if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  file(GLOB STRATA_RENDER_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/render/*_test.cpp)
  foreach(file ${STRATA_RENDER_TESTS})
    get_filename_component(name ${file} NAME_WE)
    target_link_libraries(${name} PRIVATE strata_preview)
  endforeach()
endif()
if(STRATA_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
