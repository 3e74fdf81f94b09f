# Every tests/*_test.cpp (and tests/*/ *_test.cpp) is its own GoogleTest
# executable, so one file's failure to build never hides another's results.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(strata_test_support INTERFACE)
target_include_directories(strata_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# Tests use TBB and fmt themselves; the library links them privately.
target_link_libraries(strata_test_support INTERFACE TBB::tbb fmt::fmt)
target_compile_definitions(strata_test_support INTERFACE
  STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STRATA_BINARY="$<TARGET_FILE:strata>")

file(GLOB_RECURSE STRATA_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB_RECURSE STRATA_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
if(STRATA_TEST_SUPPORT_SOURCES)
  add_library(strata_test_support_lib STATIC ${STRATA_TEST_SUPPORT_SOURCES})
  target_link_libraries(strata_test_support_lib PUBLIC strata_core strata_test_support GTest::gtest)
  set(STRATA_SUPPORT_LIB strata_test_support_lib)
endif()
foreach(file ${STRATA_TEST_FILES})
  get_filename_component(name ${file} NAME_WE)
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE strata_core strata_test_support ${STRATA_SUPPORT_LIB} GTest::gtest GTest::gtest_main)
  # A test file's own code needs no -O3: the heavy work is the library's,
  # built at the build type's level. In a Release build -O1 cut the test
  # files' compile time from 753 to 523 s, and ctest's from 1079 to 997 s
  # (noise: the loops it runs are the library's), every test passing either
  # way (2-core VM, 2026-12-21).
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  # Under the sanitizers the instrumented library stays at -O1, and the
  # test files, which mostly set up and assert, build at -O0: that halves
  # their compile time (22.6 against 11.8 s for material_authoring_test).
  if(STRATA_SANITIZE)
    target_compile_options(${name} PRIVATE -O0)
  endif()
  # Tests that run the CLI need it built first; the others do not wait for
  # it (the TSan stage builds one test, not the tool and the renderer).
  file(READ ${file} test_source)
  if(test_source MATCHES "STRATA_BINARY|cli_capture|run_cli")
    add_dependencies(${name} strata)
  endif()
  # Label each test with its folder (core, bdpt, ..., crosscheck): ctest -L crosscheck / -LE crosscheck.
  get_filename_component(dir ${file} DIRECTORY)
  get_filename_component(label ${dir} NAME)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS ${label})
  # The render tests use the preview renderer.
  if(label STREQUAL "render")
    target_link_libraries(${name} PRIVATE strata_preview)
  endif()
endforeach()

add_subdirectory(packaging)

# The Python module's tests (pytest from Debian), against the module in
# build/python and the CLI in build/.
if(STRATA_PYTHON_BUILT)
  add_test(NAME python.pytest
           COMMAND ${STRATA_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;STRATA_BINARY=$<TARGET_FILE:strata>;STRATA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
