#pragma once
// The one way a C++ test may decline to run. Under CI (CI=true) it fails
// instead: a test that skips there would pass by not running. A raw
// GTEST_SKIP elsewhere in tests/ is refused by tools/check_sources.py.
#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace illum::test {

inline bool under_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && (std::strcmp(ci, "true") == 0 || std::strcmp(ci, "1") == 0);
}

}  // namespace illum::test

// Use like GTEST_SKIP: ILLUM_SKIP_OR_FAIL() << "no script(1) to fake a terminal";
#define ILLUM_SKIP_OR_FAIL()              \
  if (!::illum::test::under_ci()) {       \
    GTEST_SKIP();                         \
  } else                                  \
    FAIL() << "CI=true, so this test may not skip: "
