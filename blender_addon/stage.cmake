# Copies the add-on's files (Python, manifest, README, docs) into STAGE, with
# the built library as lib/libillum.so and the CLI as bin/illum.
# cmake -DSOURCE=... -DSTAGE=... -DLIBRARY=... -DCLI=... -P stage.cmake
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
file(MAKE_DIRECTORY ${STAGE}/lib ${STAGE}/bin)
# Under its plain name: the add-on loads lib/libillum.so (no SONAME symlinks in a zip).
file(COPY_FILE ${LIBRARY} ${STAGE}/lib/libillum.so)
file(COPY_FILE ${CLI} ${STAGE}/bin/illum)
file(CHMOD ${STAGE}/bin/illum PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
     WORLD_READ WORLD_EXECUTE)
