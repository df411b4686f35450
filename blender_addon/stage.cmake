# Copies the add-on's files (Python, manifest, README, docs) into STAGE, with
# the built library as lib/libillum.so, the CLI as bin/illum and the
# OpenImageIO module beside the library as lib/libillum_image_oiio.so (where
# both look for it: core/image/oiio_module.h).
# The version (CMake's project version, -DVERSION=major.minor.patch) is
# written into the staged __init__.py's bl_info and blender_manifest.toml,
# whose source copies hold a placeholder.
# cmake -DSOURCE=... -DSTAGE=... -DVERSION=... -DLIBRARY=... -DCLI=... -P stage.cmake
file(REMOVE_RECURSE ${STAGE})
file(GLOB_RECURSE files RELATIVE ${SOURCE} ${SOURCE}/*.py ${SOURCE}/blender_manifest.toml
     ${SOURCE}/README.md ${SOURCE}/docs/*.png)
foreach(f ${files})
  if(f MATCHES "__pycache__")
    continue()
  endif()
  get_filename_component(dir ${f} DIRECTORY)
  file(COPY ${SOURCE}/${f} DESTINATION ${STAGE}/${dir})
endforeach()
if(NOT VERSION MATCHES "^([0-9]+)\\.([0-9]+)\\.([0-9]+)$")
  message(FATAL_ERROR "stage.cmake: VERSION must be major.minor.patch, got '${VERSION}'")
endif()
set(version_tuple "(${CMAKE_MATCH_1}, ${CMAKE_MATCH_2}, ${CMAKE_MATCH_3})")
function(stamp_version file pattern replacement)
  file(READ ${STAGE}/${file} text)
  string(REGEX REPLACE "${pattern}" "${replacement}" stamped "${text}")
  if(stamped STREQUAL text)
    message(FATAL_ERROR "stage.cmake: no version placeholder in ${file}")
  endif()
  file(WRITE ${STAGE}/${file} "${stamped}")
endfunction()
stamp_version(__init__.py "\"version\": \\(0, 0, 0\\),[^\n]*" "\"version\": ${version_tuple},")
stamp_version(blender_manifest.toml "\nversion = \"0\\.0\\.0\"[^\n]*" "\nversion = \"${VERSION}\"")

file(MAKE_DIRECTORY ${STAGE}/lib ${STAGE}/bin)
# Under its plain name: the add-on loads lib/libillum.so (no SONAME symlinks in a zip).
file(COPY_FILE ${LIBRARY} ${STAGE}/lib/libillum.so)
file(COPY_FILE ${CLI} ${STAGE}/bin/illum)
file(COPY_FILE ${IMAGE_MODULE} ${STAGE}/lib/libillum_image_oiio.so)
file(CHMOD ${STAGE}/bin/illum PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
     WORLD_READ WORLD_EXECUTE)
