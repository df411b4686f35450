# illum_povray: POV-Ray 3.7 as the reference renderer. Turns a Scene into SDL
# and an ini file, runs POV-Ray, compares its image with ours and writes a
# report; the CLI's `pov` and `compare` subcommands (povray_cli.h) sit on top.
file(GLOB povray_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(illum_povray STATIC ${povray_sources})
target_include_directories(illum_povray PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(illum_povray PUBLIC illum::core CLI11::CLI11
  PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(illum_povray PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
