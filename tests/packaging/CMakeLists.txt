# Every public header compiles alone, under C++17 (what pbrt-v4 and Mitsuba 3
# use) and C++20, with -Wall -Wextra -Werror: one generated translation unit
# per header and standard, built with the rest of the tests, so a header that
# misses an include or uses a newer feature fails the build.
file(GLOB_RECURSE STRATA_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/strata/*.h)
foreach(std 17 20)
  set(units "")
  foreach(header ${STRATA_PUBLIC_HEADERS})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/include ${header})
    string(MAKE_C_IDENTIFIER "${rel}" id)
    set(unit ${CMAKE_CURRENT_BINARY_DIR}/cxx${std}/${id}.cpp)
    file(CONFIGURE OUTPUT ${unit} CONTENT "#include \"${rel}\"\n")
    list(APPEND units ${unit})
  endforeach()
  add_library(strata_headers_cxx${std} OBJECT ${units})
  set_target_properties(strata_headers_cxx${std} PROPERTIES CXX_STANDARD ${std} CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF)
  target_include_directories(strata_headers_cxx${std} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(strata_headers_cxx${std} PRIVATE nlohmann_json::nlohmann_json)
  target_compile_options(strata_headers_cxx${std} PRIVATE -Wall -Wextra -Werror)
endforeach()
