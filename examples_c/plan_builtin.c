/* Point-to-point planning in a built-in cell: the PUMA 260 (the paper's robot) at a table
 * with a wall, a column and a lamp (the cell of scenes/default.toml, without the gripper).
 * Plans from the left tray to the right tray, prints the path and checks it independently
 * (ends, joint limits, the clearance of every configuration and of points between them),
 * then moves the wall, plans again, and plans to the nearer of two goals.
 *
 * Lines starting with "~" depend on the search's internals (the path itself, counters) and are
 * not compared with the expected output by run.sh; every other line is. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "mgp.h"

#define CHECK(call)                                                            \
    do {                                                                       \
        mgp_status s_ = (call);                                                \
        if (s_ != MGP_STATUS_OK) {                                             \
            char m_[512];                                                      \
            mgp_last_error_message(NULL, m_, sizeof m_, NULL);                 \
            fprintf(stderr, "%s:%d: %s failed: %s (%s)\n", __FILE__, __LINE__, \
                    #call, mgp_status_str(s_), m_);                            \
            exit(1);                                                           \
        }                                                                      \
    } while (0)

#define DOF 6
static const double DEG = 3.14159265358979323846 / 180.0;

static void to_rad(const double deg[DOF], double rad[DOF]) {
    int j;
    for (j = 0; j < DOF; j++) rad[j] = deg[j] * DEG;
}

static int same(const double *a, const double *b) {
    int j;
    for (j = 0; j < DOF; j++) {
        if (fabs(a[j] - b[j]) > 1e-12) return 0;
    }
    return 1;
}

/* Checks a path without the planner: its ends, the joint limits, and the robot-scene
 * clearance at every configuration and at 9 points between consecutive ones (a sampled check:
 * the planner's own guarantee is continuous). */
static void verify(mgp_robot *robot, mgp_scene *scene, const double *path, size_t n,
                   const double *start, const double *goal) {
    mgp_joint_limits lim[DOF];
    size_t i, k, in_limits = 1;
    int j;
    double min_clearance = INFINITY;
    CHECK(mgp_robot_joint_limits(robot, lim, DOF, NULL));
    for (i = 0; i < n; i++) {
        for (j = 0; j < DOF; j++) {
            double v = path[i * DOF + j];
            if (v < lim[j].min || v > lim[j].max) in_limits = 0;
        }
        for (k = 0; k < (i + 1 < n ? 10u : 1u); k++) {
            double q[DOF];
            mgp_distance_result d;
            for (j = 0; j < DOF; j++) {
                double a = path[i * DOF + j];
                double b = i + 1 < n ? path[(i + 1) * DOF + j] : a;
                q[j] = a + (b - a) * (double)k / 10.0;
            }
            CHECK(mgp_scene_distance(scene, robot, q, DOF, &d));
            if (d.colliding) min_clearance = 0;
            if (d.distance < min_clearance) min_clearance = d.distance;
        }
    }
    printf("  starts at the start: %s, ends at the goal: %s, within the limits: %s\n",
           same(path, start) ? "yes" : "no", same(&path[(n - 1) * DOF], goal) ? "yes" : "no",
           in_limits ? "yes" : "no");
    printf("  collision-free at every sample: %s\n", min_clearance > 0 ? "yes" : "NO");
    printf("~ smallest sampled clearance %.4f m\n", min_clearance);
}

static void print_path(const double *path, size_t n) {
    size_t i;
    int j;
    printf("~ path (deg):\n");
    for (i = 0; i < n; i++) {
        printf("~ %4zu:", i);
        for (j = 0; j < DOF; j++) printf(" %8.3f", path[i * DOF + j] / DEG);
        printf("\n");
    }
}

static void print_stats(mgp_planner *planner) {
    mgp_plan_stats st;
    CHECK(mgp_planner_stats(planner, &st));
    printf("~ %llu expanded, %llu generated, %llu distance computations (%llu skipped), "
           "%zu of %zu block bytes, %zu configurations, length %.4f rad\n",
           (unsigned long long)st.expanded, (unsigned long long)st.generated,
           (unsigned long long)st.distance_computed, (unsigned long long)st.distance_skipped,
           st.bytes_used, st.bytes_capacity, st.path_len, st.path_length);
}

/* Plans start -> goals, fetching the path at its size; returns the path (free it) and its
 * configuration count. */
static double *plan(mgp_planner *planner, const double *start, const double *goals,
                    size_t goal_count, size_t *count) {
    size_t needed = 0;
    double *path;
    mgp_status s = mgp_plan(planner, start, DOF, goals, goal_count * DOF, NULL, 0, &needed);
    if (s != MGP_STATUS_ERR_BUFFER_TOO_SMALL) {
        printf("plan: %s\n", mgp_status_str(s));
        exit(1);
    }
    path = malloc(needed * sizeof(double));
    if (path == NULL) exit(1);
    CHECK(mgp_planner_path(planner, path, needed, &needed));
    *count = needed / DOF;
    return path;
}

int main(void) {
    mgp_robot *robot = NULL;
    mgp_scene *scene = NULL;
    mgp_planner *planner = NULL;
    uint32_t table, wall, column, lamp;
    const mgp_shape table_box = {MGP_SHAPE_BOX, 0, 0, {0.2, 0.5, 0.05}, NULL, 0};
    const mgp_shape wall_box = {MGP_SHAPE_BOX, 0, 0, {0.08, 0.015, 0.1}, NULL, 0};
    const mgp_shape column_cyl = {MGP_SHAPE_CYLINDER, 0.04, 0.3, {0, 0, 0}, NULL, 0};
    const mgp_shape lamp_ball = {MGP_SHAPE_SPHERE, 0.05, 0, {0, 0, 0}, NULL, 0};
    const mgp_pose table_at = {{0.35, 0.0, 0.05}, {1, 0, 0, 0}};
    const mgp_pose wall_at = {{0.3, 0.05, 0.2}, {1, 0, 0, 0}};
    const mgp_pose wall_moved = {{0.3, -0.05, 0.2}, {1, 0, 0, 0}};
    const mgp_pose column_at = {{-0.25, -0.3, 0.3}, {1, 0, 0, 0}};
    const mgp_pose lamp_at = {{0.15, -0.1, 0.8}, {1, 0, 0, 0}};
    const double left_deg[DOF] = {60, 17.2, -137.5, 0, 17.2, 0};
    const double right_deg[DOF] = {-60, 17.2, -137.5, 0, 17.2, 0};
    const double home_deg[DOF] = {0, 60, -120, 0, 30, 0};
    double left[DOF], right[DOF], home[DOF], goals[2 * DOF];
    mgp_planner_config config = mgp_planner_config_default();
    mgp_plan_stats st;
    double *path;
    size_t n;
    int j;

    CHECK(mgp_robot_new_builtin("puma260", &robot));
    CHECK(mgp_scene_new(&scene));
    CHECK(mgp_scene_add_obstacle(scene, &table_box, &table_at, &table));
    CHECK(mgp_scene_add_obstacle(scene, &wall_box, &wall_at, &wall));
    CHECK(mgp_scene_add_obstacle(scene, &column_cyl, &column_at, &column));
    CHECK(mgp_scene_add_obstacle(scene, &lamp_ball, &lamp_at, &lamp));
    printf("cell: puma260, obstacles table %u, wall %u, column %u, lamp %u\n", table, wall,
           column, lamp);
    to_rad(left_deg, left);
    to_rad(right_deg, right);
    to_rad(home_deg, home);

    config.max_step = 0.01; /* Δx_max = 1 cm */
    config.mode = MGP_SEARCH_BIDIRECTIONAL_ONE_LIST;
    config.memory_bytes = 8u << 20;
    CHECK(mgp_planner_new(robot, scene, &config, &planner));

    printf("task 1: left tray -> right tray, over the wall\n");
    path = plan(planner, left, right, 1, &n);
    print_path(path, n);
    print_stats(planner);
    verify(robot, scene, path, n, left, right);
    CHECK(mgp_planner_stats(planner, &st));
    printf("  from start %u to goal %u, joint steps (deg):", st.start_index, st.goal_index);
    for (j = 0; j < DOF; j++) printf(" %.4f", st.joint_steps[j] / DEG);
    printf("\n");
    free(path);

    printf("task 2: the same after the wall moved 10 cm\n");
    CHECK(mgp_scene_move_obstacle(scene, wall, &wall_moved));
    path = plan(planner, left, right, 1, &n);
    print_stats(planner);
    verify(robot, scene, path, n, left, right);
    free(path);

    printf("task 3: right tray -> the nearer of home and the left tray\n");
    for (j = 0; j < DOF; j++) {
        goals[j] = left[j];
        goals[DOF + j] = home[j];
    }
    path = plan(planner, right, goals, 2, &n);
    CHECK(mgp_planner_stats(planner, &st));
    print_stats(planner);
    printf("  reached goal %u (%s)\n", st.goal_index, st.goal_index == 1 ? "home" : "left tray");
    verify(robot, scene, path, n, right, &goals[st.goal_index * DOF]);
    free(path);

    mgp_planner_free(planner);
    mgp_scene_free(scene);
    mgp_robot_free(robot);
    return 0;
}
