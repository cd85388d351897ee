// DRAGONFIRE_TEST_SANITIZED is defined in a sanitizer build. Memory limits
// (ulimit -v, RLIMIT_DATA) and a sanitizer's shadow memory do not mix, and
// timing bounds do not hold at a sanitizer's speed: such tests skip there.
#pragma once

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DRAGONFIRE_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define DRAGONFIRE_TEST_SANITIZED 1
#endif
#endif
