/* A planner in a static buffer, as on an industrial PC that gives the planner a fixed block of
 * memory: mgp_planner_mem_size tells the size, mgp_planner_init places the planner (handle,
 * obstacle storage, robot collision class, path storage, search block) in the buffer, and
 * planning never calls malloc (examples_c/test_no_malloc.c proves it). The robot and scene are
 * created before, as heap handles; the path goes into a caller array.
 *
 * Lines starting with "~" depend on the search's internals or on struct sizes and are not
 * compared with the expected output by run.sh. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "mgp.h"

#define DOF 6
#define MAX_PATH 512

/* 4 MiB, aligned for any of the planner's types (C99 has no _Alignas: a union does it). */
static union {
    uint64_t words[(4u << 20) / 8];
    double d;
    void *p;
} memory;

static double path[MAX_PATH * DOF];

typedef struct {
    unsigned calls;
} progress;

/* The cancel callback: asked about every 64 expansions; a controller would check its stop
 * signal or deadline here. This one only counts. */
static int keep_going(void *userdata) {
    ((progress *)userdata)->calls++;
    return 0;
}

static int fail(const char *what, mgp_status s, const void *handle) {
    char msg[256];
    mgp_last_error_message(handle, msg, sizeof msg, NULL);
    printf("%s: %s (%s)\n", what, mgp_status_str(s), msg);
    return 1;
}

int main(void) {
    mgp_robot *robot = NULL;
    mgp_scene *scene = NULL;
    mgp_planner *planner = NULL;
    mgp_planner_config config = mgp_planner_config_default();
    mgp_plan_stats st;
    progress prog = {0};
    const mgp_shape pillar = {MGP_SHAPE_BOX, 0, 0, {0.1, 0.1, 0.45}, NULL, 0};
    const mgp_shape floor_plate = {MGP_SHAPE_BOX, 0, 0, {2.0, 2.0, 0.02}, NULL, 0};
    const mgp_pose pillar_at = {{1.35, 0.0, 0.45}, {1, 0, 0, 0}};
    const mgp_pose floor_at = {{0.0, 0.0, -0.03}, {1, 0, 0, 0}};
    const double start[DOF] = {0.8, -0.9, 1.2, 0.0, 0.8, 0.0};
    const double goal[DOF] = {-0.8, -0.9, 1.2, 0.0, 0.8, 0.0};
    size_t size = 0, align = 0, needed = 0, n, i;
    uint32_t id;
    mgp_status s;
    int j;

    if ((s = mgp_robot_new_builtin("kuka_kr16_2", &robot)) != MGP_STATUS_OK ||
        (s = mgp_scene_new(&scene)) != MGP_STATUS_OK ||
        (s = mgp_scene_add_obstacle(scene, &pillar, &pillar_at, &id)) != MGP_STATUS_OK ||
        (s = mgp_scene_add_obstacle(scene, &floor_plate, &floor_at, &id)) != MGP_STATUS_OK) {
        return fail("setup", s, NULL);
    }

    config.max_step = 0.02;
    config.mode = MGP_SEARCH_BIDIRECTIONAL_TWO_LISTS;
    config.flags = MGP_PLANNER_SHORTCUT;
    config.memory_bytes = 2u << 20;
    config.max_obstacles = 8;
    config.max_path_len = MAX_PATH;
    config.cancel = keep_going;
    config.cancel_userdata = &prog;
    if ((s = mgp_planner_mem_size(&config, &size, &align)) != MGP_STATUS_OK) {
        return fail("mem_size", s, NULL);
    }
    printf("~ the planner needs %zu bytes aligned to %zu; the buffer has %zu\n", size, align,
           sizeof memory);
    printf("fits the static buffer: %s\n",
           size <= sizeof memory && align <= sizeof(uint64_t) ? "yes" : "no");
    if ((s = mgp_planner_init(&memory, sizeof memory, robot, scene, &config, &planner)) !=
        MGP_STATUS_OK) {
        return fail("init", s, NULL);
    }
    {
        /* The planner lives in the buffer (the handle is a token): a second init is refused. */
        mgp_planner *again = NULL;
        printf("the buffer is in use: a second init is refused: %s\n",
               mgp_planner_init(&memory, sizeof memory, robot, scene, &config, &again) ==
                           MGP_STATUS_ERR_INVALID_ARGUMENT &&
                       again == NULL
                   ? "yes"
                   : "no");
    }

    s = mgp_plan(planner, start, DOF, goal, DOF, path, MAX_PATH * DOF, &needed);
    if (s != MGP_STATUS_OK) return fail("plan", s, planner);
    n = needed / DOF;
    mgp_planner_stats(planner, &st);
    for (j = 0, i = 0; j < DOF; j++) {
        i += path[j] != start[j] || path[(n - 1) * DOF + j] != goal[j];
    }
    printf("found a path around the pillar: %s; %s at the start and goal\n",
           mgp_status_str(st.status), n >= 2 && i == 0 ? "ends" : "does NOT end");
    printf("~ %zu configurations after shortcuts (%zu on the grid), length %.4f rad\n", n,
           st.grid_path_len, st.path_length);
    printf("~ %llu expanded, %llu distance computations, %zu of %zu block bytes used, "
           "cancel callback asked %u times\n",
           (unsigned long long)st.expanded, (unsigned long long)st.distance_computed,
           st.bytes_used, st.bytes_capacity, prog.calls);
    for (i = 0; i < n; i++) {
        printf("~ %3zu:", i);
        for (j = 0; j < DOF; j++) printf(" %9.5f", path[i * DOF + j]);
        printf("\n");
    }

    /* A goal beyond the joint limits is refused before the search starts. */
    {
        double far[DOF] = {0.0, -0.9, 1.2, 0.0, 0.8, 0.0};
        char msg[256];
        far[1] = 2.0; /* joint 2 ends at 0.61 rad */
        s = mgp_plan(planner, start, DOF, far, DOF, path, MAX_PATH * DOF, &needed);
        mgp_last_error_message(planner, msg, sizeof msg, NULL);
        printf("out-of-limit goal: %s (%s)\n", mgp_status_str(s), msg);
    }

    mgp_planner_deinit(planner);
    mgp_scene_free(scene);
    mgp_robot_free(robot);
    return 0;
}
