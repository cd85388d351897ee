// Regression tests; filled in by the hardening work (issue 6).
#include <gtest/gtest.h>
