# libFuzzer targets, built only with clang and -DILLUM_FUZZ=ON (see .ci/run).
# Each target is also registered as a ctest that replays its seed corpus and
# the regression inputs in tests/fuzz/regressions/, so crashes once found stay
# fixed in every build.
option(ILLUM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(ILLUM_FUZZ)
  # libFuzzer steers by the coverage of the code under test, so the libraries
  # the targets call are compiled with its coverage instrumentation too.
  foreach(lib illum_util illum_scene illum_image illum_geometry illum_shading illum_raster illum_raytrace
              illum_radiosity illum_render illum_povray illum)
    get_target_property(type ${lib} TYPE)
    if(TARGET ${lib} AND NOT type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
    endif()
  endforeach()
endif()
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  if(ILLUM_FUZZ)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    # Without libFuzzer, a small driver feeds each file given on the command line.
    add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  endif()
  target_link_libraries(${name} PRIVATE illum::core illum)
  if(name STREQUAL "pov_export_fuzz")
    target_link_libraries(${name} PRIVATE illum_povray)
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/plugin/include)
  string(REPLACE "_fuzz" "" corpus ${name})
  set(corpus_dir ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  file(GLOB seeds CONFIGURE_DEPENDS ${corpus_dir}/* ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${corpus}/*)
  if(seeds)
    # Given files (not folders), libFuzzer runs each once and exits, like
    # replay_main.cpp does; nothing is written into the source tree.
    add_test(NAME fuzz_replay_${corpus} COMMAND ${name} ${seeds})
    set_tests_properties(fuzz_replay_${corpus} PROPERTIES LABELS fuzz)
  endif()
endforeach()
