/* One robot imported once, one scene, four planner threads (issue 12): the KUKA KR 16-2 of
 * examples_c/data/urdf_cell.toml (a URDF import: its hulls and self-collision pairs are built
 * once) and the cell's obstacles are shared by four threads, each with its own planner, that
 * plan the file's task while also reading the shared handles (FK, distances, limits, names,
 * a failing FK whose message lands in the shared robot) and querying shared shapes
 * (mgp_shape_distance and _many on the same handles, a failing query whose message lands in
 * the shared first shape; answers bit for bit as on the main thread). Every thread's path must equal the
 * one a single thread plans beforehand, value for value. Then four planners made on the
 * main thread plan on four threads while the main thread frees the robot and the scene:
 * each planner holds them, so the paths are unchanged and nothing is used after it is
 * freed (the last planner frees them; ASan and valgrind check). Also built with
 * -fsanitize=thread by run.sh (the C side is instrumented; see README).
 * Prints one line per check and "N passed, N failed"; exits nonzero on any failure.
 * Usage: test_shared REPO_ROOT */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mgp.h"

#define THREADS 4
#define MAX_VALUES (6 * 4096)

#include "expect.h"

static const mgp_robot *robot = NULL;
static const mgp_scene *scene = NULL;
static mgp_planner_config config;
static mgp_ptp_task task;

typedef struct {
    double path[MAX_VALUES];
    size_t len;
    mgp_status status;
    int reads_ok;
} job;

static job reference, jobs[THREADS];

/* Shapes registered once on the main thread and queried by every thread. */
#define PAIRS 3
static mgp_shape_handle *shapes[PAIRS + 1];
static mgp_shape_pair pairs[PAIRS];
static mgp_distance_result expected[PAIRS];

static int same_result(const mgp_distance_result *a, const mgp_distance_result *b) {
    return memcmp(&a->distance, &b->distance, sizeof a->distance) == 0 &&
           a->colliding == b->colliding && a->point_a.x == b->point_a.x &&
           a->point_b.z == b->point_b.z;
}

/* The shared shapes' distances, one pair at a time and in one batch, and a failing query. */
static int shape_reads(void) {
    const mgp_pose nan_pose = {{NAN, 0, 0}, {1, 0, 0, 0}};
    mgp_distance_result d, many[PAIRS];
    size_t done = 0;
    int ok = 1, i;
    for (i = 0; i < PAIRS; i++) {
        ok &= mgp_shape_distance(pairs[i].a, &pairs[i].pose_a, pairs[i].b, &pairs[i].pose_b,
                                 &d) == MGP_STATUS_OK &&
              same_result(&d, &expected[i]);
    }
    ok &= mgp_shape_distance_many(pairs, PAIRS, many, PAIRS, &done) == MGP_STATUS_OK &&
          done == PAIRS;
    for (i = 0; i < PAIRS; i++) ok &= same_result(&many[i], &expected[i]);
    ok &= mgp_shape_distance(shapes[0], &nan_pose, shapes[1], &pairs[0].pose_b, &d) ==
          MGP_STATUS_ERR_NON_FINITE;
    return ok;
}

/* Plans the task with a planner of this thread's own over the shared robot and scene. */
static void plan(job *j) {
    mgp_planner *p = NULL;
    j->status = mgp_planner_new(robot, scene, &config, &p);
    if (j->status != MGP_STATUS_OK) return;
    j->status = mgp_plan(p, task.starts, task.starts_len, task.goals, task.goals_len, j->path,
                         MAX_VALUES, &j->len);
    mgp_planner_free(p);
}

/* Reads of the shared handles while the other threads plan. */
static int reads(void) {
    const double nan_q[6] = {NAN, 0, 0, 0, 0, 0};
    mgp_pose tcp;
    mgp_distance_result d;
    mgp_joint_limits limits[6];
    size_t dof = 0, n = 0;
    char name[64], msg[256];
    int ok = 1, k;
    for (k = 0; k < 20; k++) {
        ok &= mgp_robot_dof(robot, &dof) == MGP_STATUS_OK && dof == 6;
        ok &= mgp_robot_fk(robot, task.starts, 6, &tcp) == MGP_STATUS_OK;
        ok &= mgp_scene_distance(scene, robot, task.starts, 6, &d) == MGP_STATUS_OK;
        ok &= mgp_robot_joint_limits(robot, limits, 6, &n) == MGP_STATUS_OK && n == 6;
        ok &= mgp_robot_name(robot, name, sizeof name, NULL) == MGP_STATUS_OK;
        ok &= mgp_scene_obstacle_count(scene, &n) == MGP_STATUS_OK;
        ok &= mgp_robot_fk(robot, nan_q, 6, &tcp) == MGP_STATUS_ERR_NON_FINITE;
        ok &= mgp_last_error_message(robot, msg, sizeof msg, NULL) == MGP_STATUS_OK;
        ok &= shape_reads();
    }
    return ok;
}

/* Phase 2: plans twice with a planner made before (its robot and scene may be freed
 * meanwhile by the main thread). */
typedef struct {
    mgp_planner *planner;
    job *out;
} held_job;

static void *run_held(void *arg) {
    held_job *h = (held_job *)arg;
    int k;
    for (k = 0; k < 2; k++) {
        h->out->status = mgp_plan(h->planner, task.starts, task.starts_len, task.goals,
                                  task.goals_len, h->out->path, MAX_VALUES, &h->out->len);
    }
    return NULL;
}

static void *run(void *arg) {
    job *j = (job *)arg;
    j->reads_ok = reads();
    plan(j);
    j->reads_ok &= reads();
    return NULL;
}

int main(int argc, char **argv) {
    char path[4096];
    mgp_scene_file *file = NULL;
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    pthread_t threads[THREADS];
    int i, started = 1, same = 1, reads_ok = 1;
    if (argc < 2) {
        fprintf(stderr, "usage: test_shared REPO_ROOT\n");
        return 2;
    }
    snprintf(path, sizeof path, "%s/examples_c/data/urdf_cell.toml", argv[1]);
    if (mgp_scene_file_load(path, &file) != MGP_STATUS_OK ||
        mgp_scene_file_robot(file, &r) != MGP_STATUS_OK ||
        mgp_scene_file_scene(file, &s) != MGP_STATUS_OK ||
        mgp_scene_file_planner_config(file, &config) != MGP_STATUS_OK ||
        mgp_scene_file_task(file, 0, &task) != MGP_STATUS_OK) {
        EXPECT("load the URDF cell", 0);
        return 1;
    }
    robot = r;
    scene = s;
    {
        const mgp_vec3 hull[4] = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
        const mgp_shape descs[PAIRS + 1] = {
            {MGP_SHAPE_BOX, 0, 0, {0.05, 0.03, 0.02}, NULL, 0},
            {MGP_SHAPE_CAPSULE, 0.03, 0.1, {0, 0, 0}, NULL, 0},
            {MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, hull, 4},
            {MGP_SHAPE_SPHERE, 0.04, 0, {0, 0, 0}, NULL, 0},
        };
        int made = 1;
        for (i = 0; i <= PAIRS; i++) made &= mgp_shape_new(&descs[i], &shapes[i]) == MGP_STATUS_OK;
        for (i = 0; i < PAIRS; i++) {
            const mgp_pose at = {{0.3 + 0.1 * i, 0.05, -0.02}, {0.8, 0.6, 0, 0}};
            pairs[i].a = shapes[i];
            pairs[i].pose_a = (mgp_pose){{0, 0, 0}, {1, 0, 0, 0}};
            pairs[i].b = shapes[i + 1];
            pairs[i].pose_b = at;
            made &= mgp_shape_distance(pairs[i].a, &pairs[i].pose_a, pairs[i].b,
                                       &pairs[i].pose_b, &expected[i]) == MGP_STATUS_OK;
        }
        if (!made) {
            EXPECT("register the shared shapes", 0);
            return 1;
        }
    }
    plan(&reference);
    EXPECT("one thread plans the task", reference.status == MGP_STATUS_OK && reference.len >= 12);
    for (i = 0; i < THREADS; i++) {
        if (pthread_create(&threads[i], NULL, run, &jobs[i]) != 0) started = 0;
    }
    for (i = 0; i < THREADS; i++) {
        if (started) pthread_join(threads[i], NULL);
    }
    EXPECT("four threads started", started);
    for (i = 0; i < THREADS; i++) {
        same &= jobs[i].status == MGP_STATUS_OK && jobs[i].len == reference.len &&
                memcmp(jobs[i].path, reference.path, reference.len * sizeof(double)) == 0;
        reads_ok &= jobs[i].reads_ok;
    }
    EXPECT("four planners on one robot and one scene find the single-thread path", same);
    EXPECT("concurrent reads of the shared handles answer as alone", reads_ok);

    {
        mgp_planner *held[THREADS] = {NULL};
        held_job hj[THREADS];
        int made = 1;
        size_t dof = 0;
        for (i = 0; i < THREADS; i++) {
            made &= mgp_planner_new(robot, scene, &config, &held[i]) == MGP_STATUS_OK;
            memset(&jobs[i], 0, sizeof jobs[i]);
            hj[i].planner = held[i];
            hj[i].out = &jobs[i];
        }
        EXPECT("four more planners on the robot", made);
        started = 1;
        for (i = 0; i < THREADS; i++) {
            if (pthread_create(&threads[i], NULL, run_held, &hj[i]) != 0) started = 0;
        }
        /* Freed while the threads plan: the planners hold the robot and the scene. */
        mgp_scene_free(s);
        mgp_robot_free(r);
        for (i = 0; i < THREADS; i++) {
            if (started) pthread_join(threads[i], NULL);
        }
        same = started;
        for (i = 0; i < THREADS; i++) {
            same &= jobs[i].status == MGP_STATUS_OK && jobs[i].len == reference.len &&
                    memcmp(jobs[i].path, reference.path, reference.len * sizeof(double)) == 0;
        }
        EXPECT("robot and scene freed during the plans: the same paths", same);
        EXPECT("the freed robot's handle is invalid",
               mgp_robot_dof(robot, &dof) == MGP_STATUS_ERR_INVALID_HANDLE);
        for (i = 0; i < THREADS; i++) mgp_planner_free(held[i]); /* the last frees both */
    }
    for (i = 0; i <= PAIRS; i++) mgp_shape_free(shapes[i]);
    mgp_scene_file_free(file);
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
