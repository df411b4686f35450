# POV-Ray comparison tests: the SDL exporter checked against POV-Ray and the
# formulas, and `illum compare` on every reference scene in tests/scenes
# against the thresholds in tests/scenes/thresholds.json.
if(NOT TARGET illum_povray)
  return()
endif()

file(GLOB povray_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${povray_tests})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE illum_povray illum::core GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ILLUM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS povray)
endforeach()
