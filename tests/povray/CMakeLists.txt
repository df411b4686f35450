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

find_program(POVRAY_EXECUTABLE povray PATHS ENV PATH NO_DEFAULT_PATH)
if(NOT POVRAY_EXECUTABLE)
  illum_missing_tool(povray "the POV-Ray comparisons (label povray)")
endif()

# `illum compare` on every reference scene; it exits non-zero when the
# comparison exceeds the scene's limits in tests/scenes/thresholds.json.
if(TARGET illum_cli AND POVRAY_EXECUTABLE)
  set(scene_dir ${PROJECT_SOURCE_DIR}/tests/scenes)
  set(report_dir ${CMAKE_CURRENT_BINARY_DIR}/reports)
  file(GLOB reference_scenes CONFIGURE_DEPENDS ${scene_dir}/*.json)
  list(FILTER reference_scenes EXCLUDE REGEX "/thresholds\\.json$")
  foreach(scene ${reference_scenes})
    get_filename_component(stem ${scene} NAME_WE)
    add_test(NAME povray_compare.${stem}
      COMMAND illum_cli compare ${scene} -o ${report_dir}/${stem} --thresholds ${scene_dir}/thresholds.json)
    set_tests_properties(povray_compare.${stem} PROPERTIES LABELS "povray;compare" TIMEOUT 900)
  endforeach()

  # The thresholds bite: with a zero tolerance the same comparison must fail.
  add_test(NAME povray_compare.fails_beyond_thresholds
    COMMAND illum_cli compare ${scene_dir}/raster_phong_phong.json -o ${report_dir}/zero_tolerance
            --thresholds ${CMAKE_CURRENT_SOURCE_DIR}/zero_tolerance_thresholds.json)
  set_tests_properties(povray_compare.fails_beyond_thresholds PROPERTIES LABELS povray
    PASS_REGULAR_EXPRESSION "illum: error: raster_phong_phong differs from POV-Ray beyond its thresholds")

  # No POV-Ray: a clear message, before anything is rendered.
  add_test(NAME povray_compare.missing_povray_binary
    COMMAND illum_cli compare ${scene_dir}/raster_phong_phong.json -o ${report_dir}/no_povray
            --povray /nonexistent/povray)
  set_tests_properties(povray_compare.missing_povray_binary PROPERTIES LABELS povray
    PASS_REGULAR_EXPRESSION "illum: error: povray: \"/nonexistent/povray\" is not an executable file.*apt-get install povray")

  # `illum pov`: SDL and ini that POV-Ray renders as written.
  add_test(NAME povray_pov.export_renders_in_povray
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pov_export.sh $<TARGET_FILE:illum_cli> ${scene_dir}/raytrace_mirror.json
            ${report_dir}/pov_export)
  set_tests_properties(povray_pov.export_renders_in_povray PROPERTIES LABELS povray TIMEOUT 120)

  # A bad override is refused naming its flag, before anything is read: 0
  # is not "the scene's" (it was taken as that, silently).
  add_test(NAME povray_pov.bad_override_names_its_flag
    COMMAND illum_cli pov ${scene_dir}/raytrace_mirror.json -o ${report_dir}/bad_override/x.pov --width 0)
  set_tests_properties(povray_pov.bad_override_names_its_flag PROPERTIES LABELS povray
    PASS_REGULAR_EXPRESSION "illum: error: --width: Value 0 not in range 1 to 1048576")
  add_test(NAME povray_compare.bad_override_names_its_flag
    COMMAND illum_cli compare ${scene_dir}/raytrace_mirror.json -o ${report_dir}/bad_override --samples 0)
  set_tests_properties(povray_compare.bad_override_names_its_flag PROPERTIES LABELS povray
    PASS_REGULAR_EXPRESSION "illum: error: --samples: Value 0 not in range 1 to 65536")

  # Suite mode: reports for a folder of scenes and an index page.
  add_test(NAME povray_compare.suite_index
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/suite_index.sh $<TARGET_FILE:illum_cli> ${scene_dir} ${report_dir}/suite)
  set_tests_properties(povray_compare.suite_index PROPERTIES LABELS povray TIMEOUT 300)

  # The report as a person sees it: headless Chromium loads it, both images
  # and the metrics must be there.
  find_program(CHROMIUM_EXECUTABLE NAMES chromium chromium-browser google-chrome PATHS ENV PATH NO_DEFAULT_PATH)
  if(NOT CHROMIUM_EXECUTABLE)
    illum_missing_tool(chromium "the report-in-a-browser test povray_compare.report_in_chromium")
  else()
    add_test(NAME povray_compare.report_in_chromium
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_in_chromium.sh $<TARGET_FILE:illum_cli> ${CHROMIUM_EXECUTABLE}
              ${scene_dir}/raytrace_glass.json ${report_dir}/chromium)
    set_tests_properties(povray_compare.report_in_chromium PROPERTIES LABELS povray TIMEOUT 300)
  endif()
endif()

# Illum against POV-Ray on a large mesh, scene parsing included (not run by
# ctest): build povray_bench and run it. Built with the other benchmarks only.
if(ILLUM_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
endif()
if(ILLUM_BUILD_BENCHMARKS AND benchmark_FOUND)
  add_executable(povray_bench ${CMAKE_CURRENT_SOURCE_DIR}/povray_bench.cpp)
  target_link_libraries(povray_bench PRIVATE illum_povray illum::core benchmark::benchmark)
  target_include_directories(povray_bench PRIVATE ${PROJECT_SOURCE_DIR})
endif()
