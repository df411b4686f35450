# The Blender add-on. `illum_blender_addon_zip` stages the add-on as
#   <build>/blender_addon/scripts/addons/illum/   (lib/libillum.so, bin/illum inside)
# which the Blender tests enable, and packs it as
#   <build>/illum_blender_addon.zip
# which Preferences > Add-ons > Install (Blender 3.4+) or Install from Disk
# (4.2+ extensions, blender_manifest.toml) takes as it is.
file(GLOB_RECURSE illum_addon_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.py ${CMAKE_CURRENT_SOURCE_DIR}/blender_manifest.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/README.md)
list(FILTER illum_addon_sources EXCLUDE REGEX "__pycache__")

set(ILLUM_ADDON_SCRIPTS ${CMAKE_CURRENT_BINARY_DIR}/scripts CACHE INTERNAL "")
set(ILLUM_ADDON_ZIP ${PROJECT_BINARY_DIR}/illum_blender_addon.zip CACHE INTERNAL "")
set(stage ${ILLUM_ADDON_SCRIPTS}/addons/illum)

add_custom_command(
  OUTPUT ${ILLUM_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR} -DSTAGE=${stage} -DVERSION=${PROJECT_VERSION}
          -DLIBRARY=$<TARGET_FILE:illum> -DCLI=$<TARGET_FILE:illum_cli>
          -DIMAGE_MODULE=$<TARGET_FILE:illum_image_oiio>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/stage.cmake
  COMMAND ${CMAKE_COMMAND} -E rm -f ${ILLUM_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E chdir ${ILLUM_ADDON_SCRIPTS}/addons
          ${CMAKE_COMMAND} -E tar cf ${ILLUM_ADDON_ZIP} --format=zip illum
  DEPENDS ${illum_addon_sources} ${CMAKE_CURRENT_SOURCE_DIR}/stage.cmake ${PROJECT_SOURCE_DIR}/CMakeLists.txt
          illum illum_cli illum_image_oiio
  COMMENT "Packing the Blender add-on into illum_blender_addon.zip"
  VERBATIM)
add_custom_target(illum_blender_addon_zip ALL DEPENDS ${ILLUM_ADDON_ZIP})
