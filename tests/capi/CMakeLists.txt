# The C ABI (libillum.so through illum.h only), the header as C99, the
# exported symbol list, and the `illum` command line. Label: capi.

# C++ tests of the ABI: link the shared library only, as the add-on does.
add_executable(capi_abi_test capi_abi_test.cpp)
target_link_libraries(capi_abi_test PRIVATE illum GTest::gtest_main Threads::Threads)
gtest_discover_tests(capi_abi_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS capi)

# illum.h must be valid C99; the program also runs a tiny render through it.
add_executable(capi_header_c99 header_c99_test.c)
target_link_libraries(capi_header_c99 PRIVATE illum)
set_target_properties(capi_header_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(capi_header_c99 PRIVATE -std=c99 -Wall -Werror -pedantic)
add_test(NAME capi.header_c99 COMMAND capi_header_c99)
set_tests_properties(capi.header_c99 PROPERTIES LABELS capi)

# Only illum_* symbols leave libillum.so.
add_test(NAME capi.exported_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIBRARY=$<TARGET_FILE:illum>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
set_tests_properties(capi.exported_symbols PROPERTIES LABELS capi)

# The illum binary with good and bad input.
add_executable(capi_cli_test cli_test.cpp)
target_link_libraries(capi_cli_test PRIVATE GTest::gtest_main)
target_compile_definitions(capi_cli_test PRIVATE ILLUM_CLI="$<TARGET_FILE:illum_cli>")
target_include_directories(capi_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(capi_cli_test illum_cli)
gtest_discover_tests(capi_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS capi)

# Render passes through the ABI and the CLI's multi-layer EXR (read back
# with OpenEXR's reader).
add_executable(capi_passes_test passes_test.cpp)
# OpenEXR through the image backends target (its find_package is in core/image).
target_link_libraries(capi_passes_test PRIVATE illum GTest::gtest_main illum_image_backends)
target_compile_definitions(capi_passes_test PRIVATE ILLUM_CLI="$<TARGET_FILE:illum_cli>"
                           ILLUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(capi_passes_test illum_cli)
gtest_discover_tests(capi_passes_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS capi)

# Instances through the ABI (issue 15).
add_executable(capi_instances_test instances_test.cpp)
target_link_libraries(capi_instances_test PRIVATE illum GTest::gtest_main)
gtest_discover_tests(capi_instances_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS capi)
