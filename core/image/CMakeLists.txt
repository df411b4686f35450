# What core/image is built with (issue 17): OpenEXR and libpng for the two
# formats the CLI writes, and libillum_image_oiio.so, a module holding
# OpenImageIO for everything else, loaded with dlopen on first use
# (image_codec.h says why). The module is built beside libillum.so and the
# CLI, where oiio_module.cpp looks for it.
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)

add_library(illum_image_backends INTERFACE)
target_link_libraries(illum_image_backends INTERFACE OpenEXR::OpenEXR PNG::PNG ${CMAKE_DL_LIBS})

add_library(illum_image_oiio MODULE ${CMAKE_CURRENT_SOURCE_DIR}/oiio/oiio_codec.cpp
                                    ${CMAKE_CURRENT_SOURCE_DIR}/oiio/oiio_texture.cpp)
target_include_directories(illum_image_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(illum_image_oiio PRIVATE OpenImageIO::OpenImageIO glm::glm)
set_target_properties(illum_image_oiio PROPERTIES
  OUTPUT_NAME illum_image_oiio PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/plugin
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Tests and benchmarks elsewhere in the build tree find it here.
target_compile_definitions(illum_image PRIVATE
  ILLUM_IMAGE_MODULE_BUILD_PATH="${PROJECT_BINARY_DIR}/plugin/libillum_image_oiio.so")
# Anything linking core/image needs the module built to read images or write
# other formats.
add_dependencies(illum_image illum_image_oiio)
