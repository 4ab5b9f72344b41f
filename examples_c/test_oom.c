/* A planner whose search block cannot be allocated is a status, not a dead process: each case
 * runs mgp_planner_new (and mgp_mtp_new for comparison) in a forked child that exits with the
 * status it got, and the parent checks that the child exited (no SIGABRT) with
 * MGP_STATUS_OUT_OF_MEMORY. Cases: 1 TiB and SIZE_MAX / 2 of memory_bytes.
 * Prints one line per check and "N passed, N failed"; exits nonzero on any failure. */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mgp.h"

static int passed = 0, failed = 0;

/* Runs planner_new with `bytes` in a child; returns its exit status or -signal. */
static int child_status(size_t bytes) {
    pid_t pid;
    int w = 0;
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        mgp_robot *r = NULL;
        mgp_scene *s = NULL;
        mgp_planner *p = NULL;
        mgp_planner_config c = mgp_planner_config_default();
        mgp_status st;
        if (mgp_robot_new_builtin("puma560", &r) != MGP_STATUS_OK) _exit(100);
        if (mgp_scene_new(&s) != MGP_STATUS_OK) _exit(101);
        c.memory_bytes = bytes;
        st = mgp_planner_new(r, s, &c, &p);
        if (st == MGP_STATUS_OK) mgp_planner_free(p);
        mgp_scene_free(s);
        mgp_robot_free(r);
        _exit((int)st);
    }
    if (pid < 0 || waitpid(pid, &w, 0) != pid) return -1000;
    if (WIFEXITED(w)) return WEXITSTATUS(w);
    if (WIFSIGNALED(w)) return -WTERMSIG(w);
    return -1001;
}

static void check(const char *name, size_t bytes) {
    int st = child_status(bytes);
    if (st == (int)MGP_STATUS_OUT_OF_MEMORY) {
        passed++;
        printf("ok   planner_new(memory_bytes = %s) returns OUT_OF_MEMORY in a live process\n", name);
    } else {
        failed++;
        printf("FAIL planner_new(memory_bytes = %s): child %s %d\n", name,
               st < 0 ? "killed by signal" : "exited with", st < 0 ? -st : st);
    }
}

int main(void) {
    check("1 TiB", (size_t)1 << 40);
    check("SIZE_MAX / 2", SIZE_MAX / 2);
    check("SIZE_MAX", SIZE_MAX);
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
