# libillum.so: the stable C ABI. Only the symbols marked ILLUM_API are exported.
file(GLOB plugin_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(illum SHARED ${plugin_sources})
target_include_directories(illum PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(illum PRIVATE illum::core)
set_target_properties(illum PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Hidden visibility and --exclude-libs keep internal symbols (ours and the
# static core libraries') out; the version script also keeps out the weak
# instantiations of standard-library templates, which default visibility
# would export. tests/capi checks the result with nm.
target_link_options(illum PRIVATE -Wl,--exclude-libs,ALL
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/illum.map)
set_property(TARGET illum APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/illum.map)

# The illum command-line tool: same core entry points as the C ABI.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(illum_cli ${cli_sources})
set_target_properties(illum_cli PROPERTIES OUTPUT_NAME illum)
target_link_libraries(illum_cli PRIVATE illum::core CLI11::CLI11)
target_compile_definitions(illum_cli PRIVATE ILLUM_VERSION_STRING="${PROJECT_VERSION}")
if(TARGET illum_povray)
  target_link_libraries(illum_cli PRIVATE illum_povray)
  target_compile_definitions(illum_cli PRIVATE ILLUM_HAVE_POVRAY_COMPARE=1)
endif()
add_subdirectory(examples)
