# The OpenGL reference suite: our rasterizer with the OpenGL model against
# Mesa's fixed-function pipeline (OSMesa, Debian libosmesa6-dev).
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
endif()
if(NOT OSMESA_FOUND)
  message(STATUS "OSMesa not found: the OpenGL reference tests are not built (install libosmesa6-dev)")
  return()
endif()

add_library(illum_gl_reference STATIC gl_reference.cpp)
target_include_directories(illum_gl_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(illum_gl_reference PUBLIC illum_geometry illum_image PRIVATE PkgConfig::OSMESA)

add_executable(opengl_reference_test opengl_reference_test.cpp)
target_link_libraries(opengl_reference_test PRIVATE illum_gl_reference illum::core GTest::gtest_main)
target_compile_definitions(opengl_reference_test PRIVATE ILLUM_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(opengl_reference_test DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS opengl)
