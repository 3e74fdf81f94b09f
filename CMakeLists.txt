cmake_minimum_required(VERSION 3.22)
project(strata VERSION 0.1.0 LANGUAGES CXX)

# As the top-level project strata builds everything; inside another project
# (add_subdirectory, FetchContent) only the library, with the parent's
# settings: no forced build type, no tests, tools or benchmarks unless asked.
set(STRATA_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
if(STRATA_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
  endif()
endif()

option(STRATA_BUILD_PREVIEW "Build the preview renderer library (strata::preview; needs OpenEXR, Embree 3 and tinyobjloader)" ${STRATA_TOP_LEVEL})
option(STRATA_BUILD_CLI "Build the command-line tool (needs CLI11 and the preview renderer)" ${STRATA_TOP_LEVEL})
option(STRATA_BUILD_TESTS "Build the test suite (needs GoogleTest and the command-line tool)" ${STRATA_TOP_LEVEL})
option(STRATA_BUILD_BENCH "Build the benchmarks (when Google Benchmark is installed)" ${STRATA_TOP_LEVEL})
option(STRATA_BUILD_PYTHON "Build the Python module (needs pybind11 and python3-dev)" ${STRATA_TOP_LEVEL})
option(STRATA_INSTALL "Generate install rules and the CMake package" ${STRATA_TOP_LEVEL})
set(STRATA_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined or thread (empty: none)")
if(STRATA_BUILD_CLI AND NOT STRATA_BUILD_PREVIEW)
  message(FATAL_ERROR "STRATA_BUILD_CLI needs STRATA_BUILD_PREVIEW (strata render)")
endif()
if(STRATA_BUILD_TESTS AND NOT STRATA_BUILD_CLI)
  message(FATAL_ERROR "STRATA_BUILD_TESTS needs STRATA_BUILD_CLI (the CLI tests run build/strata)")
endif()

# Public headers: C++17 and C++20 (tests/packaging checks each alone); the
# sources are C++20.
set(STRATA_SOURCE_STANDARD 20)

find_package(nlohmann_json 3.10 REQUIRED)  # public: material_io.h names json
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)  # textures (src/texture.cpp) read PNG
find_package(pugixml REQUIRED)  # the Mitsuba import (src/mitsuba_import.cpp) reads XML

if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=${STRATA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${STRATA_SANITIZE})
endif()

include(GNUInstallDirs)

# The library: core math, interfaces, media, stacks, estimators and material
# IO. Exported as strata::strata. Only nlohmann-json appears in its headers;
# the rest is linked privately.
file(GLOB STRATA_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(strata_core STATIC ${STRATA_SOURCES})
add_library(strata::strata ALIAS strata_core)
set_target_properties(strata_core PROPERTIES EXPORT_NAME strata OUTPUT_NAME strata
                      CXX_STANDARD ${STRATA_SOURCE_STANDARD} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
                      POSITION_INDEPENDENT_CODE ON)
target_compile_features(strata_core PUBLIC cxx_std_17)
target_include_directories(strata_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_core PUBLIC nlohmann_json::nlohmann_json PRIVATE fmt::fmt TBB::tbb PNG::PNG pugixml::pugixml)
# Nothing reads errno: without it sqrt compiles to one instruction.
target_compile_options(strata_core PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno)
set(STRATA_EXPORTED strata_core)

# Preview renderer (issue 5): path tracer, environments, image files, lobe
# images. Exported as strata::preview.
if(STRATA_BUILD_PREVIEW)
  find_package(OpenEXR CONFIG REQUIRED)
  # Triangle meshes (src/preview/mesh.cpp): Embree intersects them,
  # tinyobjloader reads OBJ files.
  find_package(embree 3 CONFIG QUIET)
  if(NOT embree_FOUND)
    message(FATAL_ERROR "strata_preview needs Embree 3 for triangle meshes: install libembree-dev "
                        "(scripts/setup does), or set embree_DIR to its lib/cmake/embree-3.x folder")
  endif()
  find_package(tinyobjloader CONFIG QUIET)
  if(NOT tinyobjloader_FOUND)
    message(FATAL_ERROR "strata_preview needs tinyobjloader to read OBJ meshes: install libtinyobjloader-dev "
                        "(scripts/setup does), or set tinyobjloader_DIR")
  endif()
  find_package(Freetype REQUIRED)  # text on lobe pictures (src/preview/font.cpp)
  # The font compiled in as the default ($STRATA_FONT overrides it). Without
  # one the pictures use the built-in bitmap font, so it is not required.
  find_file(STRATA_DEFAULT_FONT NAMES DejaVuSans.ttf PATHS /usr/share/fonts /usr/local/share/fonts
            PATH_SUFFIXES truetype/dejavu dejavu TTF truetype NO_DEFAULT_PATH
            DOC "Default font file for text on generated images")
  if(NOT STRATA_DEFAULT_FONT)
    message(WARNING "DejaVuSans.ttf not found (Debian: fonts-dejavu-core): lobe pictures will use the built-in bitmap font unless STRATA_FONT names a font")
    set(STRATA_DEFAULT_FONT_PATH "")
  else()
    set(STRATA_DEFAULT_FONT_PATH ${STRATA_DEFAULT_FONT})
  endif()
  file(GLOB STRATA_PREVIEW_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/preview/*.cpp)
  add_library(strata_preview STATIC ${STRATA_PREVIEW_SOURCES})
  add_library(strata::preview ALIAS strata_preview)
  set_target_properties(strata_preview PROPERTIES EXPORT_NAME preview OUTPUT_NAME strata_preview
                        CXX_STANDARD ${STRATA_SOURCE_STANDARD} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
                        POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(strata_preview PUBLIC strata_core PRIVATE OpenEXR::OpenEXR fmt::fmt TBB::tbb PNG::PNG
                        embree tinyobjloader::tinyobjloader Freetype::Freetype)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/preview/font.cpp PROPERTIES
                              COMPILE_DEFINITIONS STRATA_DEFAULT_FONT="${STRATA_DEFAULT_FONT_PATH}")
  target_compile_options(strata_preview PRIVATE -Wall -Wextra -Wpedantic)
  list(APPEND STRATA_EXPORTED strata_preview)
endif()

# The command-line tool: one file per command under tools/.
if(STRATA_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB STRATA_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
  add_executable(strata ${STRATA_TOOL_SOURCES})
  set_target_properties(strata PROPERTIES CXX_STANDARD ${STRATA_SOURCE_STANDARD} CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF)
  target_link_libraries(strata PRIVATE strata_core strata_preview CLI11::CLI11 fmt::fmt TBB::tbb)
  target_compile_options(strata PRIVATE -Wall -Wextra)
  # CLI11 is header-only: every file that registers options compiles its
  # code again (about 40 s a file under the sanitizers). One unity
  # translation unit for the commands compiles it once.
  set_target_properties(strata PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  # `strata slice --plot` runs plot_slice.py from the source tree, or once
  # installed from <prefix>/share/strata.
  target_compile_definitions(strata PRIVATE STRATA_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
                             STRATA_INSTALLED_SCRIPTS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/strata")
endif()

if(STRATA_BUILD_PYTHON AND STRATA_BUILD_PREVIEW AND NOT STRATA_SANITIZE)
  add_subdirectory(python)
endif()
if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STRATA_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# Install rules and the CMake package (find_package(strata)), and strata.pc.
if(STRATA_INSTALL)
  include(CMakePackageConfigHelpers)
  set(STRATA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/strata)
  install(TARGETS ${STRATA_EXPORTED} EXPORT strataTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/strata DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN "preview" EXCLUDE)
  if(STRATA_BUILD_PREVIEW)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/strata/preview DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/strata)
  endif()
  if(STRATA_BUILD_CLI)
    install(TARGETS strata RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_slice.py DESTINATION ${CMAKE_INSTALL_DATADIR}/strata)
  endif()
  install(EXPORT strataTargets NAMESPACE strata:: DESTINATION ${STRATA_CMAKE_DIR})
  set(STRATA_HAS_PREVIEW ${STRATA_BUILD_PREVIEW})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/strataConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/strataConfig.cmake INSTALL_DESTINATION ${STRATA_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/strataConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/strataConfig.cmake ${PROJECT_BINARY_DIR}/strataConfigVersion.cmake
          DESTINATION ${STRATA_CMAKE_DIR})
  # Relocatable: the prefix is found from the .pc file's own place, so
  # `cmake --install --prefix` anywhere gives a working pkg-config file.
  file(RELATIVE_PATH STRATA_PC_TO_PREFIX /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/strata.pc.in ${PROJECT_BINARY_DIR}/strata.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/strata.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
