# Hardening: bad input at every entry point (scene files, the C ABI, the
# command line), the memory cap, cancellation latency, concurrent sessions
# and determinism. Label: hardening. See tests/fuzz/README.md for what each
# sanitizer and fuzz stage of .ci/run runs.
find_package(Threads REQUIRED)

# Scene files, the memory cap, cancellation, concurrency and determinism,
# through the core library as the CLI and the C ABI use it.
add_executable(hardening_core_test core_hardening_test.cpp)
target_link_libraries(hardening_core_test PRIVATE illum::core GTest::gtest_main Threads::Threads)
target_include_directories(hardening_core_test PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(hardening_core_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS hardening)

# The C ABI through illum.h only, as the add-on uses it.
add_executable(hardening_capi_test capi_hardening_test.cpp)
target_link_libraries(hardening_capi_test PRIVATE illum GTest::gtest_main Threads::Threads)
gtest_discover_tests(hardening_capi_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS hardening)

# The `illum` binary's flags and files.
add_executable(hardening_cli_test cli_hardening_test.cpp)
target_link_libraries(hardening_cli_test PRIVATE GTest::gtest_main)
target_compile_definitions(hardening_cli_test PRIVATE ILLUM_CLI="$<TARGET_FILE:illum_cli>")
add_dependencies(hardening_cli_test illum_cli)
gtest_discover_tests(hardening_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS hardening)
