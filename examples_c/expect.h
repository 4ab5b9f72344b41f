/* The C test suite's checks: each EXPECT prints one "ok" or "FAIL" line and counts it; a test
 * program returns `failed != 0`. One translation unit per program, so the counters are static. */
#ifndef MGP_EXAMPLES_EXPECT_H
#define MGP_EXAMPLES_EXPECT_H

#include <stdio.h>

static int passed = 0, failed = 0;

#define EXPECT(name, cond)                                                        \
    do {                                                                          \
        if (cond) {                                                               \
            passed++;                                                             \
            printf("ok   %s\n", name);                                            \
        } else {                                                                  \
            failed++;                                                             \
            printf("FAIL %s (%s:%d: %s)\n", name, __FILE__, __LINE__, #cond);     \
        }                                                                         \
    } while (0)

#define EXPECT_STATUS(name, call, status) EXPECT(name, (call) == (status))

#endif
