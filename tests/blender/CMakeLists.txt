# Headless Blender tests of the add-on (label "blender"). Each test_*.py runs
# inside `blender -b --factory-startup --python-exit-code 1 --python ...` and
# enables the add-on from the build's staging folder (the layout the zip
# unpacks to), so `ninja illum_blender_addon_zip` (part of `all`) must have run.
# test_viewport.py needs a window: it runs under xvfb-run, in a window sized
# so that the 3D viewport's region is about 1280x720.
# Looked up on PATH only (a PATH without Blender means no Blender, as for a user).
find_program(BLENDER_EXECUTABLE blender PATHS ENV PATH NO_DEFAULT_PATH)
if(NOT BLENDER_EXECUTABLE)
  illum_missing_tool(blender "the Blender add-on tests (label blender)")
  return()
endif()
if(NOT TARGET illum_blender_addon_zip)
  return()
endif()

set(illum_blender_env
  "ILLUM_ADDON_SCRIPTS=${ILLUM_ADDON_SCRIPTS}"
  "ILLUM_LIBRARY=$<TARGET_FILE:illum>"
  "ILLUM_CLI=$<TARGET_FILE:illum_cli>"
  "ILLUM_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out"
  "PYTHONDONTWRITEBYTECODE=1"
  "ILLUM_GENERATED_INCLUDE=${ILLUM_GENERATED_INCLUDE}"
  "CI=$ENV{CI}")

foreach(name capi export render cancel subprocess bake viewport_updates border animation principled area_light area_light_scene area_light_scene_textured texture radiosity_report radiosity_settings passes instances compare_pass)
  add_test(NAME blender_${name}
    COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
            --python ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(blender_${name} PROPERTIES
    ENVIRONMENT "${illum_blender_env}" LABELS blender TIMEOUT 600)
endforeach()

# Installing the zip the way Preferences > Add-ons > Install does, into a
# scratch user scripts folder, and rendering with what the zip ships.
add_test(NAME blender_install
  COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
          --python ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py)
set_tests_properties(blender_install PROPERTIES
  ENVIRONMENT "ILLUM_ADDON_ZIP=${ILLUM_ADDON_ZIP};BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/install_scripts;ILLUM_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out;PYTHONDONTWRITEBYTECODE=1;CI=$ENV{CI}"
  LABELS blender TIMEOUT 600)

find_program(XVFB_RUN xvfb-run PATHS ENV PATH NO_DEFAULT_PATH)
if(NOT XVFB_RUN)
  illum_missing_tool(xvfb-run "the Rendered-viewport test blender_viewport")
else()
  add_test(NAME blender_viewport
    COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x900x24"
            ${BLENDER_EXECUTABLE} --factory-startup --window-geometry 0 0 1559 861 --python-exit-code 1
            --python ${CMAKE_CURRENT_SOURCE_DIR}/test_viewport.py)
  set_tests_properties(blender_viewport PROPERTIES
    ENVIRONMENT "${illum_blender_env}" LABELS "blender;viewport" TIMEOUT 600)
endif()
