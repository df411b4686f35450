find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: tests/unit/<concept>/<name>_test.cpp becomes one executable that
# links only illum_<concept> (and what it depends on); tests/unit/core/ links
# the whole of illum::core.
file(GLOB unit_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(dir ${unit_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(concept ${dir} NAME)
  if(concept STREQUAL "core")
    set(lib illum::core)
  else()
    set(lib illum_${concept})
  endif()
  file(GLOB tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main GTest::gmock)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE
      ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ILLUM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS unit)
  endforeach()
endforeach()

if(ILLUM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

file(GLOB extra_suites LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${extra_suites})
  get_filename_component(d ${f} DIRECTORY)
  get_filename_component(n ${d} NAME)
  if(NOT n STREQUAL "bench")
    add_subdirectory(${n})
  endif()
endforeach()
