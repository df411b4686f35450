# The OpenGL reference suite: our rasterizer with the OpenGL model against
# Mesa's fixed-function pipeline (OSMesa, Debian libosmesa6-dev).
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
endif()
if(NOT OSMESA_FOUND)
  illum_missing_tool("OSMesa (pkg-config osmesa, Debian libosmesa6-dev)" "the OpenGL reference tests (label opengl)")
  return()
endif()

add_library(illum_gl_reference STATIC gl_reference.cpp)
target_include_directories(illum_gl_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(illum_gl_reference PUBLIC illum_geometry illum_image PRIVATE PkgConfig::OSMESA)

add_executable(opengl_reference_test opengl_reference_test.cpp)
target_link_libraries(opengl_reference_test PRIVATE illum_gl_reference illum::core GTest::gtest_main)
target_compile_definitions(opengl_reference_test PRIVATE
  ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ILLUM_BINARY_DIR="${PROJECT_BINARY_DIR}")
# Twice: against llvmpipe (Mesa's default, LLVM-compiled fixed-function
# shaders) and softpipe (the interpreted reference driver), two independent
# implementations of the same pipeline.
gtest_discover_tests(opengl_reference_test DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS opengl)
gtest_discover_tests(opengl_reference_test DISCOVERY_MODE PRE_TEST TEST_PREFIX "softpipe."
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS opengl ENVIRONMENT GALLIUM_DRIVER=softpipe)

# Renders a scene file with OpenGL's fixed-function pipeline, for looking at
# a difference by eye: gl_reference_render scene.json out.png [--flat]
add_executable(gl_reference_render gl_reference_main.cpp)
target_link_libraries(gl_reference_render PRIVATE illum_gl_reference illum_scene illum_image)
