# Google Benchmark target: every bench/*.cpp is linked into build/strata-bench.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
file(GLOB STRATA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(strata-bench ${STRATA_BENCH_SOURCES})
target_link_libraries(strata-bench PRIVATE strata_core benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(strata-bench PRIVATE STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(strata-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
