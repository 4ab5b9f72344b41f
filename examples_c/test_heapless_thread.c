/* A thread that has no heap from its first instruction can still get errors from mgp: this
 * program replaces malloc, calloc, realloc, posix_memalign, aligned_alloc, memalign and free for
 * the whole process (libc's own internal calls included, unlike -Wl,--wrap), forwarding to
 * glibc's __libc_* functions, except on threads that set `no_heap`: there every allocation
 * fails and is counted. Each case runs in a forked child (a glibc "out of memory" abort kills
 * only the child) on a fresh pthread that sets `no_heap` first, then makes its first mgp calls
 * that fail without a valid handle (mgp_plan(NULL, ...), mgp_robot_dof on a bogus handle) and
 * reads the thread's last error message; the child exits 0 only if every call returned the
 * documented status, the message is right and nothing was allocated on that thread.
 * Linked plain only (ASan and valgrind bring their own allocator).
 * Prints one line per check and "N passed, N failed"; exits nonzero on any failure. */
#define _GNU_SOURCE
#include <errno.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mgp.h"

void *__libc_malloc(size_t size);
void *__libc_calloc(size_t n, size_t size);
void *__libc_realloc(void *p, size_t size);
void *__libc_memalign(size_t align, size_t size);
void __libc_free(void *p);

static __thread int no_heap = 0;
static __thread unsigned long refused = 0;

void *malloc(size_t size) {
    if (no_heap) {
        refused++;
        return NULL;
    }
    return __libc_malloc(size);
}
void *calloc(size_t n, size_t size) {
    if (no_heap) {
        refused++;
        return NULL;
    }
    return __libc_calloc(n, size);
}
void *realloc(void *p, size_t size) {
    if (no_heap) {
        refused++;
        return NULL;
    }
    return __libc_realloc(p, size);
}
void *memalign(size_t align, size_t size) {
    if (no_heap) {
        refused++;
        return NULL;
    }
    return __libc_memalign(align, size);
}
void *aligned_alloc(size_t align, size_t size) { return memalign(align, size); }
int posix_memalign(void **out, size_t align, size_t size) {
    void *p = memalign(align, size);
    if (p == NULL) return ENOMEM;
    *out = p;
    return 0;
}
void free(void *p) { __libc_free(p); }

/* 0 when the thread's calls all behaved; else the number of the first check that failed. */
static void *heapless(void *arg) {
    int which = *(int *)arg;
    char msg[256];
    size_t needed = 0, dof = 0;
    intptr_t bad = 0;
    no_heap = 1;
    if (which == 0) {
        /* The very first mgp call on this thread reads the (empty) thread error. */
        if (mgp_last_error_message(NULL, msg, sizeof msg, &needed) != MGP_STATUS_OK) bad = 1;
        else if (msg[0] != '\0' || needed != 1) bad = 2;
    } else {
        /* The very first mgp call on this thread fails without a valid handle. */
        if (mgp_plan(NULL, NULL, 0, NULL, 0, NULL, 0, NULL) != MGP_STATUS_ERR_NULL_ARGUMENT)
            bad = 3;
        else if (mgp_last_error_message(NULL, msg, sizeof msg, NULL) != MGP_STATUS_OK) bad = 4;
        else if (strstr(msg, "planner") == NULL) bad = 5;
        else if (mgp_robot_dof((mgp_robot *)msg, &dof) != MGP_STATUS_ERR_INVALID_HANDLE) bad = 6;
        else if (mgp_last_error_message(NULL, msg, sizeof msg, NULL) != MGP_STATUS_OK) bad = 7;
        else if (strstr(msg, "robot") == NULL) bad = 8;
    }
    if (bad == 0 && refused != 0) bad = 9;
    no_heap = 0;
    return (void *)bad;
}

static int passed = 0, failed = 0;

static void check(const char *name, int which) {
    pid_t pid;
    int w = 0;
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        pthread_t t;
        void *bad = NULL;
        if (pthread_create(&t, NULL, heapless, &which) != 0) _exit(100);
        if (pthread_join(t, &bad) != 0) _exit(101);
        _exit((int)(intptr_t)bad);
    }
    if (pid > 0 && waitpid(pid, &w, 0) == pid && WIFEXITED(w) && WEXITSTATUS(w) == 0) {
        passed++;
        printf("ok   %s\n", name);
    } else {
        failed++;
        if (pid > 0 && WIFSIGNALED(w))
            printf("FAIL %s: the child was killed by signal %d\n", name, WTERMSIG(w));
        else
            printf("FAIL %s: the child failed check %d\n", name, WIFEXITED(w) ? WEXITSTATUS(w) : -1);
    }
}

int main(void) {
    check("heap-less thread: first call reads the thread error", 0);
    check("heap-less thread: first calls fail without a handle, messages kept", 1);
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
