# illum::core is assembled from one static library per concept, so that a test
# of one concept links (and rebuilds) only what that concept depends on.
function(illum_concept_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(sources)
    add_library(illum_${name} STATIC ${sources})
    target_include_directories(illum_${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(illum_${name} PUBLIC ${ARG_DEPS})
    set_target_properties(illum_${name} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  else()
    # A concept that is headers only so far.
    add_library(illum_${name} INTERFACE)
    target_include_directories(illum_${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(illum_${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

illum_concept_library(util DEPS glm::glm Threads::Threads)
illum_concept_library(scene DEPS illum_util nlohmann_json::nlohmann_json)
illum_concept_library(image DEPS illum_util illum_image_backends)
# OpenEXR, libpng and the OpenImageIO module (core/image/CMakeLists.txt).
add_subdirectory(image)
illum_concept_library(geometry DEPS illum_scene)
illum_concept_library(shading DEPS illum_geometry)
# Material textures through the OpenImageIO module's TextureSystem.
illum_concept_library(texture DEPS illum_geometry illum_image)
# Interfaces only: what the methods implement and core/render drives.
illum_concept_library(base DEPS illum_geometry illum_image)
illum_concept_library(raster DEPS illum_shading illum_texture illum_image illum_base)
# The image plane the ray-based methods share: one tile loop with its box
# filter, and the per-view sample buffers they keep (below both).
illum_concept_library(film DEPS illum_geometry illum_image)
illum_concept_library(raytrace DEPS illum_shading illum_texture illum_image illum_base illum_film embree)
# The ray tracer for its Embree scenes and camera rays; nothing of raster.
illum_concept_library(radiosity DEPS illum_raytrace illum_film)
illum_concept_library(render DEPS illum_raster illum_raytrace illum_radiosity illum_image)

add_library(illum_core INTERFACE)
target_link_libraries(illum_core INTERFACE illum_render)
add_library(illum::core ALIAS illum_core)
