/* Proves that a planner made by mgp_planner_init never allocates: linked with
 *   -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,
 *   --wrap=aligned_alloc,--wrap=memalign,--wrap=free
 * every allocation libmgp.a makes goes through the wrappers below. After init they refuse
 * (return NULL, which makes Rust abort: a failure either way) and count; the test then plans
 * (found, no path, cancelled, out-of-limit and NaN goals, too-small buffers), moves obstacles,
 * reads paths, statistics and error messages, and deinits, and checks that nothing asked for
 * memory. A multi-goal problem made by mgp_mtp_init likewise: it runs (progress callback,
 * run limits, continuing), reports, reads its sequence, poses, goal configurations and full
 * path, refuses to run after the scene changed and deinits without asking for memory. Before
 * init, the wrappers must see the library's allocations (robot and scene creation), or the
 * test would prove nothing.
 * Prints one line per check and "N passed, N failed". */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "mgp.h"

void *__real_malloc(size_t size);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t size);
int __real_posix_memalign(void **out, size_t align, size_t size);
void *__real_aligned_alloc(size_t align, size_t size);
void *__real_memalign(size_t align, size_t size);
void __real_free(void *p);
void *__wrap_malloc(size_t size);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t size);
int __wrap_posix_memalign(void **out, size_t align, size_t size);
void *__wrap_aligned_alloc(size_t align, size_t size);
void *__wrap_memalign(size_t align, size_t size);
void __wrap_free(void *p);

static int refuse = 0;
static unsigned long allocations = 0, refused = 0, frees = 0;

void *__wrap_malloc(size_t size) {
    allocations++;
    if (refuse) {
        refused++;
        return NULL;
    }
    return __real_malloc(size);
}
void *__wrap_calloc(size_t n, size_t size) {
    allocations++;
    if (refuse) {
        refused++;
        return NULL;
    }
    return __real_calloc(n, size);
}
void *__wrap_realloc(void *p, size_t size) {
    allocations++;
    if (refuse) {
        refused++;
        return NULL;
    }
    return __real_realloc(p, size);
}
int __wrap_posix_memalign(void **out, size_t align, size_t size) {
    allocations++;
    if (refuse) {
        refused++;
        return 12; /* ENOMEM */
    }
    return __real_posix_memalign(out, align, size);
}
void *__wrap_aligned_alloc(size_t align, size_t size) {
    allocations++;
    if (refuse) {
        refused++;
        return NULL;
    }
    return __real_aligned_alloc(align, size);
}
void *__wrap_memalign(size_t align, size_t size) {
    allocations++;
    if (refuse) {
        refused++;
        return NULL;
    }
    return __real_memalign(align, size);
}
void __wrap_free(void *p) {
    if (p != NULL) frees++;
    __real_free(p);
}

static int passed = 0, failed = 0;
/* Results are printed after the refusing phase (printf may allocate its buffer). */
#define MAX_RESULTS 64
static const char *names[MAX_RESULTS];
static int results[MAX_RESULTS];
static int n_results = 0;

static void expect(const char *name, int ok) {
    if (n_results < MAX_RESULTS) {
        names[n_results] = name;
        results[n_results] = ok;
        n_results++;
    }
}

#define DOF 6

static int cancel_now(void *userdata) {
    unsigned *calls = (unsigned *)userdata;
    (*calls)++;
    return *calls >= 2;
}

static union {
    uint64_t words[(3u << 20) / 8];
    double d;
} memory;

static union {
    uint64_t words[(4u << 20) / 8];
    long double ld;
} mtp_memory;

static int count_runs(const mgp_mtp_progress *p, void *userdata) {
    unsigned *runs = (unsigned *)userdata;
    *runs = p->runs;
    return 0;
}

int main(void) {
    mgp_robot *robot = NULL;
    mgp_scene *scene = NULL;
    mgp_planner *planner = NULL, *cancelling = NULL;
    mgp_mtp *mtp = NULL;
    mgp_mtp_config mconfig = mgp_mtp_config_default();
    mgp_mtp_goal goals[2];
    mgp_mtp_problem problem;
    mgp_mtp_state mst;
    mgp_mtp_stop stops[4];
    mgp_mtp_pose_report reports[2];
    mgp_mtp_run_options run = {0, 0, 1, NULL, NULL};
    unsigned mtp_runs = 0;
    mgp_planner_config config = mgp_planner_config_default();
    static union {
        uint64_t words[(1u << 20) / 8];
        double d;
    } memory2;
    const mgp_shape wall = {MGP_SHAPE_BOX, 0, 0, {0.12, 0.04, 0.2}, NULL, 0};
    const mgp_vec3 tetra[4] = {{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0, 0, 0.05}};
    const mgp_shape hull = {MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, tetra, 4};
    const mgp_pose wall_at = {{0.42, 0.0, 0.1}, {1, 0, 0, 0}};
    const mgp_pose wall_moved = {{0.42, 0.05, 0.1}, {1, 0, 0, 0}};
    const mgp_pose hull_at = {{-0.4, 0.3, 0.6}, {1, 0, 0, 0}};
    const mgp_shape ball = {MGP_SHAPE_SPHERE, 0.03, 0, {0, 0, 0}, NULL, 0};
    const mgp_pose ball_at = {{3.0, 3.0, 3.0}, {1, 0, 0, 0}};
    /* The PUMA 260 example of the Rust documentation: around a box in front of the arm. */
    const double start[DOF] = {-1.0, 0.3, -2.4, 0.0, 0.3, 0.0};
    const double goal[DOF] = {-0.7, 0.3, -2.4, 0.0, 0.5, 0.0};
    const double far_goal[DOF] = {1.0, 0.3, -2.4, 0.0, 0.5, 0.0};
    double bad[DOF];
    static double path[4096 * DOF];
    char msg[256];
    size_t size = 0, align = 0, needed = 0, needed_small = 0, before = 0;
    unsigned long allocations_before_init, frees_at_refuse, calls = 0;
    uint32_t wall_id = 0, hull_id = 0, ball_id = 0;
    mgp_plan_stats st;
    mgp_status s;
    int i;

    /* Setup may allocate: the wrappers must see it. */
    allocations = 0;
    if (mgp_robot_new_builtin("puma260", &robot) != MGP_STATUS_OK ||
        mgp_scene_new(&scene) != MGP_STATUS_OK ||
        mgp_scene_add_obstacle(scene, &wall, &wall_at, &wall_id) != MGP_STATUS_OK ||
        mgp_scene_add_obstacle(scene, &hull, &hull_at, &hull_id) != MGP_STATUS_OK ||
        mgp_scene_add_obstacle(scene, &ball, &ball_at, &ball_id) != MGP_STATUS_OK) {
        printf("setup failed\n");
        return 1;
    }
    allocations_before_init = allocations;
    config.memory_bytes = 2u << 20;
    config.max_obstacles = 4;
    config.max_path_len = 4096;
    if (mgp_planner_mem_size(&config, &size, &align) != MGP_STATUS_OK || size > sizeof memory ||
        mgp_planner_init(&memory, sizeof memory, robot, scene, &config, &planner) !=
            MGP_STATUS_OK) {
        printf("init failed\n");
        return 1;
    }
    config.memory_bytes = 512u << 10;
    config.cancel = cancel_now;
    config.cancel_userdata = &calls;
    if (mgp_planner_init(&memory2, sizeof memory2, robot, scene, &config, &cancelling) !=
        MGP_STATUS_OK) {
        printf("init (cancelling) failed\n");
        return 1;
    }
    memset(goals, 0, sizeof goals);
    goals[0].kind = goals[1].kind = MGP_GOAL_CONFIGURATIONS;
    goals[0].pose.orientation.w = goals[1].pose.orientation.w = 1;
    goals[0].configurations = goal;
    goals[0].configurations_len = DOF;
    goals[1].configurations = far_goal;
    goals[1].configurations_len = DOF;
    problem.task = MGP_MTP_SEQUENCE;
    problem.start = start;
    problem.start_len = DOF;
    problem.goals = goals;
    problem.goals_len = 2;
    problem.final_goal = NULL;
    mconfig.planner.memory_bytes = 1u << 20;
    mconfig.planner.max_obstacles = 4;
    mconfig.planner.max_path_len = 1024;
    mconfig.max_configurations = 2;
    if (mgp_mtp_mem_size(&mconfig, &problem, &size, &align) != MGP_STATUS_OK ||
        size > sizeof mtp_memory || align > sizeof(long double) ||
        mgp_mtp_init(&mtp_memory, sizeof mtp_memory, robot, scene, &mconfig, &problem, &mtp) !=
            MGP_STATUS_OK) {
        printf("mtp init failed\n");
        return 1;
    }
    /* stdout's buffer is allocated by the first printf: do it now. */
    printf("~ setup made %lu allocations (the wrappers see the library's)\n",
           allocations_before_init);
    fflush(stdout);

    /* ---- From here on every allocation is refused and counted. ---- */
    allocations = 0;
    frees_at_refuse = frees;
    refuse = 1;

    /* Multi-goal in caller memory: one run, then to the end with a progress callback. */
    expect("mtp: one run, no sequence yet", mgp_mtp_run(mtp, &run) == MGP_STATUS_NO_SEQUENCE);
    run.max_runs = 0;
    run.progress = count_runs;
    run.userdata = &mtp_runs;
    expect("mtp: run to the end", mgp_mtp_run(mtp, &run) == MGP_STATUS_OK);
    expect("mtp: report", mgp_mtp_report(mtp, &mst) == MGP_STATUS_OK && mst.valid &&
                              mst.runs == mtp_runs && mst.sequence_len == 3 &&
                              mst.stop == MGP_MTP_STOP_ALL_PLANNED);
    expect("mtp: sequence", mgp_mtp_sequence(mtp, stops, 4, &needed) == MGP_STATUS_OK &&
                                needed == 3 && stops[0].target == MGP_TARGET_START);
    expect("mtp: sequence into a too-small buffer",
           mgp_mtp_sequence(mtp, stops, 1, &needed) == MGP_STATUS_ERR_BUFFER_TOO_SMALL &&
               needed == 3);
    expect("mtp: pose status", mgp_mtp_pose_status(mtp, reports, 2, &needed) == MGP_STATUS_OK &&
                                   reports[0].status == MGP_POSE_IN_SEQUENCE &&
                                   reports[1].status == MGP_POSE_IN_SEQUENCE);
    expect("mtp: goal configurations",
           mgp_mtp_goal_configurations(mtp, 1, path, DOF, &needed) == MGP_STATUS_OK &&
               needed == DOF && memcmp(path, far_goal, sizeof far_goal) == 0);
    expect("mtp: full path", mgp_mtp_full_path(mtp, path, sizeof path / sizeof path[0], &needed) ==
                                     MGP_STATUS_OK &&
                                 needed == mst.full_path_len * DOF &&
                                 memcmp(path, start, sizeof start) == 0);

    s = mgp_plan(planner, start, DOF, goal, DOF, path, sizeof path / sizeof path[0], &needed);
    expect("plan finds a path", s == MGP_STATUS_OK && needed >= 2 * DOF);
    expect("the path starts at the start",
           needed >= DOF && memcmp(path, start, sizeof start) == 0);
    expect("the path ends at the goal",
           needed >= DOF && memcmp(&path[needed - DOF], goal, sizeof goal) == 0);
    expect("stats", mgp_planner_stats(planner, &st) == MGP_STATUS_OK &&
                        st.status == MGP_STATUS_OK && st.path_len * DOF == needed);
    /* Around the far side of the box: the straight move collides, the grid search runs. */
    s = mgp_plan(planner, start, DOF, far_goal, DOF, path, sizeof path / sizeof path[0], &needed);
    expect("plan around the box (a grid search)",
           s == MGP_STATUS_OK && mgp_planner_stats(planner, &st) == MGP_STATUS_OK &&
               st.expanded > 0 && st.distance_computed > 0 &&
               memcmp(&path[needed - DOF], far_goal, sizeof far_goal) == 0);
    before = needed;
    expect("path into a too-small buffer reports the size",
           mgp_planner_path(planner, path, DOF, &needed_small) ==
                   MGP_STATUS_ERR_BUFFER_TOO_SMALL &&
               needed_small == before);
    expect("plan with a too-small buffer keeps the path",
           mgp_plan(planner, start, DOF, goal, DOF, path, DOF, &needed) ==
                   MGP_STATUS_ERR_BUFFER_TOO_SMALL &&
               mgp_planner_path(planner, path, sizeof path / sizeof path[0], &needed) ==
                   MGP_STATUS_OK);

    expect("move an obstacle", mgp_scene_move_obstacle(scene, wall_id, &wall_moved) ==
                                   MGP_STATUS_OK);
    s = mgp_plan(planner, start, DOF, goal, DOF, path, sizeof path / sizeof path[0], &needed);
    expect("plan after the move", s == MGP_STATUS_OK);
    expect("mtp: refuses to run after the scene changed",
           mgp_mtp_run(mtp, &run) == MGP_STATUS_ERR_SCENE_CHANGED &&
               mgp_last_error_message(mtp, msg, sizeof msg, NULL) == MGP_STATUS_OK);

    memcpy(bad, goal, sizeof bad);
    bad[1] = NAN;
    expect("NaN goal", mgp_plan(planner, start, DOF, bad, DOF, path, 0, &needed) ==
                           MGP_STATUS_ERR_NON_FINITE);
    expect("error message of the NaN goal",
           mgp_last_error_message(planner, msg, sizeof msg, NULL) == MGP_STATUS_OK &&
               strstr(msg, "goal 0") != NULL);
    memcpy(bad, goal, sizeof bad);
    bad[0] = 100.0;
    expect("out-of-limit goal", mgp_plan(planner, start, DOF, bad, DOF, path, 0, &needed) ==
                                    MGP_STATUS_ERR_OUT_OF_LIMITS);
    expect("wrong dof", mgp_plan(planner, start, DOF - 1, goal, DOF, path, 0, &needed) ==
                            MGP_STATUS_ERR_DOF_MISMATCH);
    expect("stats after a failure", mgp_planner_stats(planner, &st) == MGP_STATUS_OK &&
                                        st.status == MGP_STATUS_ERR_DOF_MISMATCH);

    /* A ball moved onto the goal's tool point. */
    {
        mgp_pose tcp;
        expect("fk", mgp_robot_fk(robot, goal, DOF, &tcp) == MGP_STATUS_OK);
        tcp.orientation = (mgp_quat){1, 0, 0, 0};
        expect("move the ball onto the goal",
               mgp_scene_move_obstacle(scene, ball_id, &tcp) == MGP_STATUS_OK);
    }
    s = mgp_plan(planner, start, DOF, goal, DOF, path, 0, &needed);
    expect("goal in collision", s == MGP_STATUS_GOAL_IN_COLLISION);
    expect("no path is kept", mgp_planner_path(planner, path, 0, &needed) == MGP_STATUS_OK &&
                                  needed == 0);
    mgp_scene_move_obstacle(scene, ball_id, &ball_at);

    /* Around the far side: long enough for the callback to be asked. */
    s = mgp_plan(cancelling, start, DOF, far_goal, DOF, path, 0, &needed);
    expect("cancel callback stops the search", s == MGP_STATUS_CANCELLED && calls == 2);
    expect("status string", strcmp(mgp_status_str(s), "cancelled") == 0);

    mgp_planner_deinit(cancelling);
    mgp_planner_deinit(planner);
    mgp_mtp_deinit(mtp);

    refuse = 0;
    /* ---- Allocation allowed again. ---- */

    for (i = 0; i < n_results; i++) {
        if (results[i]) {
            passed++;
            printf("ok   %s\n", names[i]);
        } else {
            failed++;
            printf("FAIL %s\n", names[i]);
        }
    }
    if (allocations == 0) {
        passed++;
        printf("ok   no allocation after init\n");
    } else {
        failed++;
        printf("FAIL %lu allocations after init (%lu refused)\n", allocations, refused);
    }
    printf("~ frees after init: %lu\n", frees - frees_at_refuse);
    if (allocations_before_init > 0) {
        passed++;
        printf("ok   the wrappers see the library's allocations\n");
    } else {
        failed++;
        printf("FAIL the wrappers saw no allocation during setup\n");
    }

    mgp_scene_free(scene);
    mgp_robot_free(robot);
    printf("%d passed, %d failed\n", passed, failed);
    return failed != 0;
}
