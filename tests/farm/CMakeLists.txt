# Farm rendering: tiles (`illum render --tile`, `illum merge`) and the SLURM
# job scripts in farm/. Label `farm`; the CLI test also carries `cli`.
find_program(ILLUM_IDIFF idiff)
find_program(ILLUM_OIIOTOOL oiiotool)
if(NOT ILLUM_IDIFF OR NOT ILLUM_OIIOTOOL)
  illum_missing_tool(idiff/oiiotool "farm.tiles_merge and farm.slurm")
  return()
endif()
add_test(NAME farm.tiles_merge
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tile_merge_test.py $<TARGET_FILE:illum_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(farm.tiles_merge PROPERTIES LABELS "farm;cli" TIMEOUT 900)

# A one-node SLURM cluster started and stopped by the test itself. Outside CI
# a missing slurm-wlm/munge is reported loudly and the test is skipped (77);
# under CI=true it fails.
add_test(NAME farm.slurm
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.py $<TARGET_FILE:illum_cli> ${PROJECT_SOURCE_DIR})
# With Blender and the staged add-on it also renders two frames of a .blend
# through `illum-farm blender`.
set_tests_properties(farm.slurm PROPERTIES LABELS farm TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL ON
  ENVIRONMENT "ILLUM_ADDON_SCRIPTS=${ILLUM_ADDON_SCRIPTS};CI=$ENV{CI}")
