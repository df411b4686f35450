cmake_minimum_required(VERSION 3.22)
project(illum VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(ILLUM_BUILD_TESTS "Build the tests" ON)
option(ILLUM_BUILD_BENCHMARKS "Build the benchmarks" ON)
set(ILLUM_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")

if(ILLUM_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(ILLUM_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Release optimization: -O3, CMake's own Release level (the flag is
# appended after CMAKE_CXX_FLAGS_RELEASE; GCC and Clang obey the last -O).
# Measured, builds of the same tree at -O2 and -O3, two interleaved rounds
# at load 8-11 on 2 cores, process CPU (tests/bench): raytrace_bench
# BM_RaytraceRender 6.47 -> 7.05 and 8.44 -> 9.14 M rays per CPU second
# (+8 % in both rounds); raster_bench Phong 144/156 -> 139/161 ms, Gouraud
# 110/106 -> 101/99 ms, Flat 113/105 -> 135/92 ms (within the noise);
# session_bench EditPhong, EditRaytrace/4 within the noise. -O3 wins where
# the difference is above the noise and loses nowhere, so it is the default.
set(ILLUM_RELEASE_OPTIMIZATION "-O3" CACHE STRING "Optimization flag of Release builds (-O2 or -O3)")
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(${ILLUM_RELEASE_OPTIMIZATION})
endif()
add_compile_options(-Wall -Wextra)

find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO config lists /usr/include/opencv4 even when OpenCV is not
# installed; drop include directories that do not exist.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing "")
foreach(_dir ${_oiio_includes})
  if(EXISTS "${_dir}")
    list(APPEND _oiio_existing "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The version: project(VERSION) above is the only place it is written. It
# reaches illum.h (and so libillum.so's illum_get_version) through the
# generated illum/illum_config.h, the CLI's --version through
# ILLUM_VERSION_STRING, and the add-on's bl_info and blender_manifest.toml
# through blender_addon/stage.cmake (VERSION).
set(ILLUM_GENERATED_INCLUDE ${PROJECT_BINARY_DIR}/include)
configure_file(plugin/include/illum/illum_config.h.in ${ILLUM_GENERATED_INCLUDE}/illum/illum_config.h @ONLY)

add_subdirectory(core)
add_subdirectory(povray_compare)
add_subdirectory(plugin)
target_include_directories(illum PUBLIC ${ILLUM_GENERATED_INCLUDE})
add_subdirectory(blender_addon)

if(ILLUM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
