find_package(GTest REQUIRED)
include(GoogleTest)

# Suites that need a tool from outside the build (Blender, Xvfb, OSMesa,
# POV-Ray, Chromium) report a missing one with illum_missing_tool(). Under CI
# (CI=true) that is a configure error naming the tool: a suite that is not
# registered cannot fail, so it must not be able to pass by not running.
# Elsewhere it is a warning, listing what will not run, at the end of the
# configure step.
set(ILLUM_CI OFF)
if("$ENV{CI}" STREQUAL "true" OR "$ENV{CI}" STREQUAL "1")
  set(ILLUM_CI ON)
endif()
set_property(GLOBAL PROPERTY ILLUM_MISSING_TOOLS "")
function(illum_missing_tool tool suite)
  set_property(GLOBAL APPEND PROPERTY ILLUM_MISSING_TOOLS "${tool} (not found on PATH): ${suite} will not run")
endfunction()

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
# The image tests read files back with OpenImageIO itself, a reader that is
# not the code under test (core/image links only OpenEXR and libpng).
target_link_libraries(image_io_test PRIVATE OpenImageIO::OpenImageIO)

# Rules the compiler does not check (tools/check_sources.py): core's include
# graph follows the concept libraries of core/CMakeLists.txt (no cycle,
# nothing includes a concept above it); no raw
# GTEST_SKIP in the tests, no function in core/ over 80 lines. The functions
# listed are being rewritten under other issues (radiosity's builder and
# solve, the ray tracer's recursion) and leave the list as they are split.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(illum_long_functions_in_progress
)
foreach(check layers skips functions)
  add_test(NAME source.${check}
    COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_sources.py ${PROJECT_SOURCE_DIR} --only ${check}
            --allow ${illum_long_functions_in_progress})
  set_tests_properties(source.${check} PROPERTIES LABELS source)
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

get_property(missing_tools GLOBAL PROPERTY ILLUM_MISSING_TOOLS)
if(missing_tools)
  list(JOIN missing_tools "\n  " missing_text)
  if(ILLUM_CI)
    message(FATAL_ERROR "CI=true but tools the tests need are missing (install them with .ci/install_deps.sh):\n  "
                        "${missing_text}")
  endif()
  message(WARNING "TESTS THAT WILL NOT RUN (their tools are missing; .ci/install_deps.sh installs them):\n  "
                  "${missing_text}")
endif()
