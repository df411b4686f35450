// Under AddressSanitizer, every test executable runs LeakSanitizer's check
// when its tests have finished, before exit() starts tearing the process
// down, instead of from LeakSanitizer's own atexit handler.
//
// Why: some libraries start threads of their own (log4cplus, which
// OpenImageIO's OpenVDB dependency loads when core/image's OpenImageIO
// module is dlopen'd, starts a thread pool from its static initializer).
// Their static destructors stop those threads while exit() runs, and
// LeakSanitizer's exit-time check stops the world and walks every thread's
// stack and TLS: a thread caught half-way out makes the checker itself crash
// ("Tracer caught signal 11 ... LeakSanitizer has encountered a fatal error",
// google/sanitizers#1353), failing a test that passed. At the end of the
// last test every thread is alive and idle, so the check is reliable there;
// it reports leaks exactly as the exit-time check would, and
// __lsan_do_leak_check makes the exit-time check a no-op.
#include <gtest/gtest.h>

#if defined(__SANITIZE_ADDRESS__)
#define ILLUM_LEAK_CHECK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ILLUM_LEAK_CHECK 1
#endif
#endif

#ifdef ILLUM_LEAK_CHECK
#include <sanitizer/lsan_interface.h>

namespace illum {
namespace {

class LeakCheckBeforeExit final : public ::testing::Environment {
 public:
  void TearDown() override { __lsan_do_leak_check(); }
};

const ::testing::Environment* const leak_check_before_exit =
    ::testing::AddGlobalTestEnvironment(new LeakCheckBeforeExit);

}  // namespace
}  // namespace illum
#endif
