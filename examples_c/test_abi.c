/* Regression tests of the C ABI's contract as an outside integrator reads it (issue 12): the
 * header's constants compile, stale handles stay invalid after their address is reused (on
 * this thread and from another one), a scene file whose task start collides loads and plans
 * to START_IN_COLLISION, a heap planner takes max_path_len 0, a zero-size obstacle on the
 * vertical through the TCP has a distance at every offset, the statistics before any plan,
 * a second init on a block in use, error messages cleared by later successes, NULL configs as
 * the defaults, the panic test aids writing nothing to stderr, and shapes registered once and
 * queried by handle.
 * Prints one line per check and "N passed, N failed"; exits nonzero on any failure.
 * Usage: test_abi */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mgp.h"

#include "expect.h"

/* Item 3: the constants are literals a C compiler can use in constant expressions. */
typedef char max_terminals_is_a_constant[MGP_MAX_TERMINALS == 64 ? 1 : -1];
typedef char max_dof_is_a_constant[MGP_MAX_DOF == 8 ? 1 : -1];
static double terminal_buffer[(MGP_MAX_TERMINALS + 1) * 6];

#define PDOF 6
/* The PUMA 260 example around a wall in front of the arm (as test_status.c). */
static const double P_START[PDOF] = {-1.0, 0.3, -2.4, 0.0, 0.3, 0.0};
static const double P_GOAL[PDOF] = {-0.7, 0.3, -2.4, 0.0, 0.5, 0.0};
static const mgp_pose IDENTITY = {{0, 0, 0}, {1, 0, 0, 0}};

static int puma_cell(mgp_robot **r, mgp_scene **s) {
    const mgp_shape wall = {MGP_SHAPE_BOX, 0, 0, {0.12, 0.04, 0.2}, NULL, 0};
    const mgp_pose wall_at = {{0.42, 0.0, 0.1}, {1, 0, 0, 0}};
    uint32_t id = 0;
    return mgp_robot_new_builtin("puma260", r) == MGP_STATUS_OK && mgp_scene_new(s) == MGP_STATUS_OK &&
           mgp_scene_add_obstacle(*s, &wall, &wall_at, &id) == MGP_STATUS_OK;
}

static void test_max_terminals(void) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    mgp_planner *p = NULL;
    size_t i, needed = 0;
    if (!puma_cell(&r, &s) || mgp_planner_new(r, s, NULL, &p) != MGP_STATUS_OK) {
        EXPECT("max terminals: setup", 0);
        return;
    }
    for (i = 0; i < MGP_MAX_TERMINALS + 1; i++) memcpy(&terminal_buffer[i * 6], P_START, sizeof P_START);
    EXPECT_STATUS("MGP_MAX_TERMINALS starts are accepted",
                  mgp_plan(p, terminal_buffer, MGP_MAX_TERMINALS * 6, P_GOAL, 6, NULL, 0, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT_STATUS("MGP_MAX_TERMINALS + 1 starts are not",
                  mgp_plan(p, terminal_buffer, (MGP_MAX_TERMINALS + 1) * 6, P_GOAL, 6, NULL, 0,
                           &needed),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    mgp_planner_free(p);
    mgp_scene_free(s);
    mgp_robot_free(r);
}

/* Item 4: a handle freed once is invalid forever, whatever is created after it. */
static void *free_robot(void *arg) {
    mgp_robot_free((mgp_robot *)arg);
    return NULL;
}

static void test_stale_handles(void) {
    mgp_robot *old = NULL, *live = NULL, *other = NULL;
    mgp_scene *s1 = NULL, *s2 = NULL;
    size_t dof = 0;
    int k, distinct = 1;
    pthread_t t;
    EXPECT_STATUS("robot", mgp_robot_new_builtin("ur5", &old), MGP_STATUS_OK);
    mgp_robot_free(old);
    /* Create until one lands where the freed one was (malloc reuses it at once, usually). */
    for (k = 0; k < 8; k++) {
        mgp_robot *r = NULL;
        if (mgp_robot_new_builtin("ur5", &r) != MGP_STATUS_OK) break;
        if (live != NULL) mgp_robot_free(live);
        live = r;
        distinct &= (r != old);
    }
    EXPECT("a new handle never equals a freed one", distinct);
    EXPECT_STATUS("the freed handle is invalid", mgp_robot_dof(old, &dof),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    mgp_robot_free(old); /* a stale second free */
    EXPECT_STATUS("a stale free leaves the new handle alive", mgp_robot_dof(live, &dof),
                  MGP_STATUS_OK);
    EXPECT("... and intact", dof == 6);

    /* From another thread: a stale free there must not release this thread's live handle. */
    EXPECT_STATUS("robot", mgp_robot_new_builtin("puma560", &other), MGP_STATUS_OK);
    mgp_robot_free(other);
    mgp_robot_free(live);
    live = NULL;
    EXPECT_STATUS("robot at a reused place", mgp_robot_new_builtin("puma560", &live), MGP_STATUS_OK);
    EXPECT("thread started", pthread_create(&t, NULL, free_robot, other) == 0 &&
                                 pthread_join(t, NULL) == 0);
    EXPECT_STATUS("a stale free on another thread leaves this thread's handle alive",
                  mgp_robot_dof(live, &dof), MGP_STATUS_OK);
    mgp_robot_free(live);

    /* A freed handle of another type at a reused place. */
    EXPECT_STATUS("scene", mgp_scene_new(&s1), MGP_STATUS_OK);
    mgp_scene_free(s1);
    EXPECT_STATUS("scene", mgp_scene_new(&s2), MGP_STATUS_OK);
    mgp_scene_free(s1);
    EXPECT_STATUS("a stale scene free leaves the new scene alive",
                  mgp_scene_obstacle_count(s2, &dof), MGP_STATUS_OK);
    mgp_scene_free(s2);
}

/* Item 5: a task whose start collides loads; planning it says START_IN_COLLISION. */
static void test_colliding_task(void) {
    static const char text[] =
        "name = \"colliding start\"\n"
        "units = \"deg\"\n"
        "[robot]\nbuiltin = \"puma260\"\n"
        "[discretization]\nkind = \"optimal\"\ndx_max = 0.02\n"
        "[[obstacles]]\nname = \"block\"\nshape = \"box\"\nhalf_extents = [1, 1, 1]\n"
        "pose = { xyz = [0, 0, 0] }\n"
        "[[tasks]]\nname = \"inside\"\nstart = [0, 0, 0, 0, 0, 0]\ngoal = [10, 0, 0, 0, 0, 0]\n";
    mgp_scene_file *f = NULL;
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    mgp_planner *p = NULL;
    mgp_planner_config c;
    mgp_ptp_task task;
    size_t needed = 0;
    EXPECT_STATUS("a scene file whose task start collides loads",
                  mgp_scene_file_load_str(text, sizeof text - 1, NULL, &f), MGP_STATUS_OK);
    if (f == NULL) return;
    EXPECT_STATUS("its task", mgp_scene_file_task(f, 0, &task), MGP_STATUS_OK);
    EXPECT("robot, scene, config, planner",
           mgp_scene_file_robot(f, &r) == MGP_STATUS_OK && mgp_scene_file_scene(f, &s) == MGP_STATUS_OK &&
               mgp_scene_file_planner_config(f, &c) == MGP_STATUS_OK &&
               mgp_planner_new(r, s, &c, &p) == MGP_STATUS_OK);
    EXPECT_STATUS("planning it returns START_IN_COLLISION",
                  mgp_plan(p, task.starts, task.starts_len, task.goals, task.goals_len, NULL, 0,
                           &needed),
                  MGP_STATUS_START_IN_COLLISION);
    mgp_planner_free(p);
    mgp_scene_free(s);
    mgp_robot_free(r);
    mgp_scene_file_free(f);
}

/* Item 6: heap planners grow; the fixed-memory capacities are not theirs to check. */
static void test_heap_capacities(void) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    mgp_planner *p = NULL;
    mgp_planner_config c = mgp_planner_config_default();
    size_t needed = 0, size = 0, align = 0;
    static double path[6 * 4096];
    if (!puma_cell(&r, &s)) {
        EXPECT("heap capacities: setup", 0);
        return;
    }
    c.max_path_len = 0;
    c.max_obstacles = 0;
    EXPECT_STATUS("heap planner with max_path_len = max_obstacles = 0",
                  mgp_planner_new(r, s, &c, &p), MGP_STATUS_OK);
    EXPECT_STATUS("... plans", mgp_plan(p, P_START, 6, P_GOAL, 6, path, 6 * 4096, &needed),
                  MGP_STATUS_OK);
    EXPECT("... a path", needed >= 12);
    EXPECT_STATUS("fixed memory still needs max_path_len >= 1",
                  mgp_planner_mem_size(&c, &size, &align), MGP_STATUS_ERR_INVALID_CONFIG);
    mgp_planner_free(p);
    mgp_scene_free(s);
    mgp_robot_free(r);
}

/* Item 7: a zero-size obstacle on the vertical through the TCP, 1 to 60 mm above and below it:
 * every distance is certified (a point is a valid shape). */
static void test_zero_size_obstacle(void) {
    static const char *const robots[] = {"puma260", "puma560", "kuka_kr16_2", "abb_irb2400", "ur5"};
    const mgp_shape point = {MGP_SHAPE_SPHERE, 0, 0, {0, 0, 0}, NULL, 0};
    const mgp_shape flat = {MGP_SHAPE_BOX, 0, 0, {0, 0, 0}, NULL, 0};
    const mgp_pose tool = {{0, 0, 0.1}, {1, 0, 0, 0}};
    const double q[6] = {0.1, -0.4, 0.3, 0.0, 0.6, 0.0};
    size_t i;
    int k, sign, kind, all = 1, lowest_ok = 1;
    for (i = 0; i < sizeof robots / sizeof robots[0]; i++) {
        mgp_robot *r = NULL;
        mgp_scene *s = NULL;
        mgp_pose tcp, at;
        uint32_t id = 0;
        if (mgp_robot_new_builtin(robots[i], &r) != MGP_STATUS_OK ||
            mgp_robot_set_tcp(r, &tool) != MGP_STATUS_OK || mgp_scene_new(&s) != MGP_STATUS_OK ||
            mgp_robot_fk(r, q, 6, &tcp) != MGP_STATUS_OK) {
            all = 0;
            break;
        }
        for (kind = 0; kind < 2; kind++) {
            at = IDENTITY;
            at.position = tcp.position;
            if (mgp_scene_add_obstacle(s, kind == 0 ? &point : &flat, &at, &id) != MGP_STATUS_OK) all = 0;
            for (sign = -1; sign <= 1; sign += 2) {
                for (k = 1; k <= 60; k++) {
                    mgp_distance_result d;
                    mgp_status st;
                    at.position.z = tcp.position.z + sign * 0.001 * k;
                    mgp_scene_move_obstacle(s, id, &at);
                    st = mgp_scene_distance(s, r, q, 6, &d);
                    if (st != MGP_STATUS_OK) {
                        if (all) printf("  %s: status %d at %+d mm\n", robots[i], (int)st, sign * k);
                        all = 0;
                    } else if (!(d.distance >= 0 && d.distance < 1.0)) {
                        lowest_ok = 0;
                    }
                }
            }
            mgp_scene_remove_obstacle(s, id);
        }
        mgp_scene_free(s);
        mgp_robot_free(r);
    }
    EXPECT("zero-size obstacles on the TCP vertical: a distance at all 120 offsets", all);
    EXPECT("... and a plausible one", lowest_ok);
}

/* Item 8. */
static void test_small_points(void) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    mgp_planner *p = NULL, *q = NULL;
    mgp_plan_stats st;
    mgp_planner_config c = mgp_planner_config_default();
    size_t size = 0, align = 0, size_default = 0, needed = 0;
    const double nan_q[6] = {NAN, 0, 0, 0, 0, 0};
    mgp_pose tcp;
    char msg[256];
    void *mem;
    if (!puma_cell(&r, &s)) {
        EXPECT("small points: setup", 0);
        return;
    }
    /* The statistics before any plan say so. */
    EXPECT_STATUS("planner", mgp_planner_new(r, s, NULL, &p), MGP_STATUS_OK);
    EXPECT_STATUS("stats before any plan", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("... status is MGP_NOT_PLANNED", st.status == MGP_NOT_PLANNED);
    EXPECT("... and no counts", st.expanded == 0 && st.path_len == 0 &&
                                    st.start_index == MGP_NO_INDEX);

    /* NULL config = the defaults. */
    EXPECT_STATUS("mem_size(NULL config)", mgp_planner_mem_size(NULL, &size, &align), MGP_STATUS_OK);
    EXPECT_STATUS("mem_size(defaults)", mgp_planner_mem_size(&c, &size_default, &align),
                  MGP_STATUS_OK);
    EXPECT("... the same size", size == size_default && size > 0);
    c.memory_bytes = 1u << 20;
    EXPECT_STATUS("mem_size(1 MiB)", mgp_planner_mem_size(&c, &size, &align), MGP_STATUS_OK);
    mem = NULL;
    if (posix_memalign(&mem, align, size) != 0) mem = NULL;
    EXPECT_STATUS("init", mgp_planner_init(mem, size, r, s, &c, &q), MGP_STATUS_OK);
    {
        mgp_planner *again = NULL;
        EXPECT_STATUS("a second init on a block in use is refused",
                      mgp_planner_init(mem, size, r, s, &c, &again), MGP_STATUS_ERR_INVALID_ARGUMENT);
        EXPECT("... and writes no handle", again == NULL);
    }
    EXPECT_STATUS("the first planner still plans", mgp_plan(q, P_START, 6, P_GOAL, 6, NULL, 0, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    mgp_planner_deinit(q);
    q = NULL;
    EXPECT_STATUS("init(NULL config) takes the defaults (16 MiB: too big for this block)",
                  mgp_planner_init(mem, size, r, s, NULL, &q), MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT_STATUS("init again after deinit", mgp_planner_init(mem, size, r, s, &c, &q),
                  MGP_STATUS_OK);
    mgp_planner_deinit(q);
    free(mem);

    /* Error messages describe the last call: a success clears them. */
    EXPECT_STATUS("fk(NaN)", mgp_robot_fk(r, nan_q, 6, &tcp), MGP_STATUS_ERR_NON_FINITE);
    mgp_last_error_message(r, msg, sizeof msg, NULL);
    EXPECT("the robot's message says so", strstr(msg, "finite") != NULL);
    EXPECT_STATUS("fk(ok)", mgp_robot_fk(r, P_START, 6, &tcp), MGP_STATUS_OK);
    mgp_last_error_message(r, msg, sizeof msg, &needed);
    EXPECT("a later success clears it", msg[0] == '\0' && needed == 1);
    {
        mgp_robot *x = NULL;
        EXPECT_STATUS("new_builtin(unknown)", mgp_robot_new_builtin("r2d2", &x), MGP_STATUS_ERR_NOT_FOUND);
        mgp_last_error_message(NULL, msg, sizeof msg, NULL);
        EXPECT("the thread's message says so", strstr(msg, "r2d2") != NULL);
        EXPECT_STATUS("new_builtin(ok)", mgp_robot_new_builtin("ur5", &x), MGP_STATUS_OK);
        mgp_last_error_message(NULL, msg, sizeof msg, NULL);
        EXPECT("a later success without a handle clears it", msg[0] == '\0');
        mgp_robot_free(x);
    }

    /* The panic test aids write nothing to the host's stderr. */
    {
        FILE *tmp = tmpfile();
        int saved = dup(2);
        long written = -1;
        mgp_robot *victim = NULL;
        fflush(stderr);
        if (tmp != NULL && saved >= 0 && mgp_robot_new_builtin("ur5", &victim) == MGP_STATUS_OK) {
            dup2(fileno(tmp), 2);
            EXPECT_STATUS("robot_test_panic", mgp_robot_test_panic(victim), MGP_STATUS_ERR_PANIC);
            EXPECT_STATUS("planner_test_panic", mgp_planner_test_panic(p), MGP_STATUS_ERR_PANIC);
            fflush(stderr);
            dup2(saved, 2);
            fseek(tmp, 0, SEEK_END);
            written = ftell(tmp);
        }
        EXPECT("the panic aids wrote nothing to stderr", written == 0);
        mgp_last_error_message(victim, msg, sizeof msg, NULL);
        EXPECT("... the message is in the handle", strstr(msg, "mgp_robot_test_panic") != NULL);
        mgp_robot_free(victim);
        if (saved >= 0) close(saved);
        if (tmp != NULL) fclose(tmp);
    }
    mgp_planner_free(p);
    mgp_scene_free(s);
    mgp_robot_free(r);
}

/* Field by field (the struct's tail padding is not part of the answer). */
static int same_result(const mgp_distance_result *a, const mgp_distance_result *b) {
    return memcmp(&a->distance, &b->distance, sizeof a->distance) == 0 &&
           memcmp(&a->point_a, &b->point_a, sizeof a->point_a) == 0 &&
           memcmp(&a->point_b, &b->point_b, sizeof a->point_b) == 0 && a->colliding == b->colliding &&
           a->body == b->body && a->other == b->other;
}

/* Shapes registered once: the same answers as mgp_distance_shapes, statuses, stale handles. */
static void test_shape_handles(void) {
    static const mgp_vec3 wedge[6] = {{0, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0},
                                      {0, 0, 0.1}, {0.2, 0, 0.1}, {0, 0.2, 0.1}};
    const mgp_shape shapes[5] = {{MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0},
                                 {MGP_SHAPE_BOX, 0, 0, {0.1, 0.2, 0.05}, NULL, 0},
                                 {MGP_SHAPE_CAPSULE, 0.05, 0.2, {0, 0, 0}, NULL, 0},
                                 {MGP_SHAPE_CYLINDER, 0.08, 0.1, {0, 0, 0}, NULL, 0},
                                 {MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, wedge, 6}};
    const mgp_shape bad = {MGP_SHAPE_BOX, 0, 0, {-1, 0, 0}, NULL, 0};
    const mgp_shape no_vertices = {MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, NULL, 3};
    mgp_shape_handle *h[5] = {NULL, NULL, NULL, NULL, NULL}, *x = NULL;
    const mgp_pose nan_pose = {{NAN, 0, 0}, {1, 0, 0, 0}};
    mgp_distance_result by_copy, by_handle;
    int i, j, k, same = 1, created = 1;
    char msg[256];
    for (i = 0; i < 5; i++) created &= mgp_shape_new(&shapes[i], &h[i]) == MGP_STATUS_OK;
    EXPECT("shape_new for every kind", created);
    for (i = 0; i < 5; i++) {
        for (j = 0; j < 5; j++) {
            for (k = 0; k < 4; k++) {
                const mgp_pose pa = {{0.01 * k, 0, 0}, {1, 0, 0, 0}};
                const mgp_pose pb = {{0.3 - 0.1 * k, 0.05 * k, 0.02}, {0.8, 0.6, 0, 0}};
                same &= mgp_distance_shapes(&shapes[i], &pa, &shapes[j], &pb, &by_copy) ==
                            MGP_STATUS_OK &&
                        mgp_shape_distance(h[i], &pa, h[j], &pb, &by_handle) == MGP_STATUS_OK &&
                        same_result(&by_copy, &by_handle);
            }
        }
    }
    EXPECT("shape_distance = distance_shapes on 100 pairs, bit for bit", same);
    {
        /* The batched call: the same 100 pairs in one call, then a stale handle in pair 57. */
        mgp_shape_pair pairs[100];
        mgp_distance_result many[100], one;
        size_t done = 0, n = 0;
        mgp_shape_handle *gone = NULL;
        for (i = 0; i < 5; i++) {
            for (j = 0; j < 5; j++) {
                for (k = 0; k < 4; k++, n++) {
                    const mgp_pose pa = {{0.01 * k, 0, 0}, {1, 0, 0, 0}};
                    const mgp_pose pb = {{0.3 - 0.1 * k, 0.05 * k, 0.02}, {0.8, 0.6, 0, 0}};
                    pairs[n].a = h[i];
                    pairs[n].pose_a = pa;
                    pairs[n].b = h[j];
                    pairs[n].pose_b = pb;
                }
            }
        }
        EXPECT_STATUS("shape_distance_many(100 pairs)",
                      mgp_shape_distance_many(pairs, 100, many, 100, &done), MGP_STATUS_OK);
        same = done == 100;
        for (n = 0; n < 100; n++) {
            same &= mgp_shape_distance(pairs[n].a, &pairs[n].pose_a, pairs[n].b, &pairs[n].pose_b,
                                       &one) == MGP_STATUS_OK &&
                    same_result(&one, &many[n]);
        }
        EXPECT("shape_distance_many = shape_distance, bit for bit", same);
        mgp_shape_new(&shapes[0], &gone);
        mgp_shape_free(gone);
        pairs[57].b = gone;
        EXPECT_STATUS("shape_distance_many(a freed shape in pair 57)",
                      mgp_shape_distance_many(pairs, 100, many, 100, &done),
                      MGP_STATUS_ERR_INVALID_HANDLE);
        mgp_last_error_message(NULL, msg, sizeof msg, NULL);
        EXPECT("... done = 57, the message names the pair",
               done == 57 && strstr(msg, "pair 57") != NULL);
        EXPECT_STATUS("shape_distance_many(out too small)",
                      mgp_shape_distance_many(pairs, 100, many, 99, &done),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT_STATUS("shape_distance_many(no pairs)", mgp_shape_distance_many(NULL, 0, NULL, 0, &done),
                      MGP_STATUS_OK);
        EXPECT("... done = 0", done == 0);
    }
    EXPECT_STATUS("shape_new(NULL shape)", mgp_shape_new(NULL, &x), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("shape_new(NULL out)", mgp_shape_new(&shapes[0], NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("shape_new(negative size)", mgp_shape_new(&bad, &x), MGP_STATUS_ERR_INVALID_SHAPE);
    EXPECT_STATUS("shape_new(NULL vertices)", mgp_shape_new(&no_vertices, &x),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT("out untouched", x == NULL);
    EXPECT_STATUS("shape_distance(NULL a)", mgp_shape_distance(NULL, &IDENTITY, h[0], &IDENTITY, &by_handle),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("shape_distance(NULL out)", mgp_shape_distance(h[0], &IDENTITY, h[1], &IDENTITY, NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("shape_distance(NaN pose)", mgp_shape_distance(h[0], &nan_pose, h[1], &IDENTITY, &by_handle),
                  MGP_STATUS_ERR_NON_FINITE);
    mgp_last_error_message(h[0], msg, sizeof msg, NULL);
    EXPECT("the message goes to the first shape", strstr(msg, "pose_a") != NULL);
    EXPECT_STATUS("shape_distance(a shape with itself)",
                  mgp_shape_distance(h[4], &IDENTITY, h[4], &IDENTITY, &by_handle), MGP_STATUS_OK);
    EXPECT("... collides", by_handle.colliding == 1);
    EXPECT_STATUS("shape_distance(a robot as a shape)",
                  mgp_shape_distance((const mgp_shape_handle *)h[0], &IDENTITY,
                                     (const mgp_shape_handle *)(void *)&passed, &IDENTITY, &by_handle),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    for (i = 0; i < 5; i++) mgp_shape_free(h[i]);
    mgp_shape_free(h[0]); /* a second free is ignored */
    mgp_shape_free(NULL);
    EXPECT_STATUS("freed shape", mgp_shape_distance(h[0], &IDENTITY, h[1], &IDENTITY, &by_handle),
                  MGP_STATUS_ERR_INVALID_HANDLE);
}

/* Prepared poses: the same answers as mgp_pose ones, bad poses refused once at preparation,
 * and a pose not written by mgp_pose_prepare (zeroed, changed) or a stale handle refused. */
static void test_prepared_poses(void) {
    const mgp_shape ball = {MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0};
    const mgp_shape rod = {MGP_SHAPE_CAPSULE, 0.05, 0.2, {0, 0, 0}, NULL, 0};
    const mgp_pose nan_pose = {{NAN, 0, 0}, {1, 0, 0, 0}};
    const mgp_pose skew_pose = {{0, 0, 0}, {2, 0, 0, 0}};
    const mgp_pose far = {{0.5, 0.1, 0.02}, {0.8, 0.6, 0, 0}};
    mgp_shape_handle *a = NULL, *b = NULL, *gone = NULL;
    mgp_prepared_pose pid, pfar, zero, changed, untouched;
    mgp_prepared_pair pairs[3];
    mgp_distance_result by_pose, prepared, many[3];
    size_t done = 0;
    int i;
    memset(&zero, 0, sizeof zero);
    mgp_shape_new(&ball, &a);
    mgp_shape_new(&rod, &b);
    EXPECT_STATUS("pose_prepare", mgp_pose_prepare(&IDENTITY, &pid), MGP_STATUS_OK);
    EXPECT_STATUS("pose_prepare(far)", mgp_pose_prepare(&far, &pfar), MGP_STATUS_OK);
    untouched = zero;
    EXPECT_STATUS("pose_prepare(NaN pose)", mgp_pose_prepare(&nan_pose, &untouched),
                  MGP_STATUS_ERR_NON_FINITE);
    EXPECT_STATUS("pose_prepare(unnormalized quaternion)", mgp_pose_prepare(&skew_pose, &untouched),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT_STATUS("pose_prepare(NULL pose)", mgp_pose_prepare(NULL, &untouched),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("pose_prepare(NULL out)", mgp_pose_prepare(&far, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT("... out untouched", memcmp(&untouched, &zero, sizeof zero) == 0);
    EXPECT("prepared = mgp_pose, bit for bit",
           mgp_shape_distance(a, &IDENTITY, b, &far, &by_pose) == MGP_STATUS_OK &&
               mgp_shape_distance_prepared(a, &pid, b, &pfar, &prepared) == MGP_STATUS_OK &&
               same_result(&by_pose, &prepared));
    EXPECT_STATUS("shape_distance_prepared(zeroed pose)",
                  mgp_shape_distance_prepared(a, &zero, b, &pfar, &prepared),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    changed = pfar;
    ((unsigned char *)&changed)[3] ^= 1;
    EXPECT_STATUS("shape_distance_prepared(changed pose)",
                  mgp_shape_distance_prepared(a, &pid, b, &changed, &prepared),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT_STATUS("shape_distance_prepared(NULL pose)",
                  mgp_shape_distance_prepared(a, NULL, b, &pfar, &prepared), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("shape_distance_prepared(NULL a)",
                  mgp_shape_distance_prepared(NULL, &pid, b, &pfar, &prepared),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("shape_distance_prepared(NULL out)",
                  mgp_shape_distance_prepared(a, &pid, b, &pfar, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    mgp_shape_new(&ball, &gone);
    mgp_shape_free(gone);
    EXPECT_STATUS("shape_distance_prepared(stale handle)",
                  mgp_shape_distance_prepared(a, &pid, gone, &pfar, &prepared),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    for (i = 0; i < 3; i++) {
        pairs[i].a = a;
        pairs[i].pose_a = pid;
        pairs[i].b = b;
        pairs[i].pose_b = pfar;
    }
    EXPECT("shape_distance_prepared_many = shape_distance_prepared",
           mgp_shape_distance_prepared_many(pairs, 3, many, 3, &done) == MGP_STATUS_OK && done == 3 &&
               same_result(&many[2], &prepared));
    pairs[1].pose_b = zero;
    EXPECT_STATUS("shape_distance_prepared_many(zeroed pose in pair 1)",
                  mgp_shape_distance_prepared_many(pairs, 3, many, 3, &done),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT("... done = 1", done == 1);
    pairs[1].pose_b = pfar;
    pairs[2].a = gone;
    EXPECT_STATUS("shape_distance_prepared_many(stale handle in pair 2)",
                  mgp_shape_distance_prepared_many(pairs, 3, many, 3, &done),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT("... done = 2", done == 2);
    mgp_shape_free(a);
    mgp_shape_free(b);
}

int main(void) {
    test_max_terminals();
    test_stale_handles();
    test_colliding_task();
    test_heap_capacities();
    test_zero_size_obstacle();
    test_small_points();
    test_shape_handles();
    test_prepared_poses();
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
