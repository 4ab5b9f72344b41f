/* Timing a planned path for a controller: scenes/sort.toml (a KUKA KR 16-2 over a fence
 * between a conveyor and bins) is loaded, its first task planned, and the path timed with
 * exact stops at its corners under the KR 16-2 data sheet's joint speeds, the cell's
 * accelerations and jerks, in caller memory (mgp_trajectory_mem_size / _init). The trajectory
 * is then streamed at the 4 ms controller period (mgp_trajectory_next, one call per cycle)
 * and every sample checked here, independently: the limits, continuity (finite differences),
 * the ends at rest, and agreement with sampling by index. A single-joint move checks the
 * duration against the trapezoid computed by hand.
 * Usage: trajectory REPO_DIR
 *
 * Lines starting with "~" depend on the planner's path and are not compared by run.sh. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mgp.h"

#define DOF 6
static const double DEG = 3.14159265358979323846 / 180.0;

static mgp_scene_file *file = NULL;
static mgp_robot *robot = NULL;
static mgp_scene *scene = NULL;
static mgp_planner *planner = NULL;
static double path[DOF * 4096];

static void cleanup(void) {
    mgp_planner_free(planner);
    mgp_scene_free(scene);
    mgp_robot_free(robot);
    mgp_scene_file_free(file);
}

static void check(mgp_status s, const void *handle, const char *what) {
    if (s != MGP_STATUS_OK) {
        char m[512];
        mgp_last_error_message(handle, m, sizeof m, NULL);
        fprintf(stderr, "%s failed: %s (%s)\n", what, mgp_status_str(s), m);
        cleanup();
        exit(1);
    }
}

/* Caller memory for a trajectory of `points` configurations (malloc'd here for brevity; a
 * static block works the same). */
static void *block(size_t points, size_t *len) {
    size_t align = 0;
    void *mem;
    check(mgp_trajectory_mem_size(points, len, &align), NULL, "mem_size");
    if (align > 16) {
        fprintf(stderr, "unexpected alignment %zu\n", align);
        exit(1);
    }
    mem = malloc(*len);
    if (mem == NULL) exit(1);
    return mem;
}

int main(int argc, char **argv) {
    /* KR 16-2 data sheet speeds (deg/s) and the cell's accelerations and jerks (deg/s^2,
     * deg/s^3), as in scenes/sort.toml's [trajectory] table. */
    const double vmax_deg[DOF] = {156, 156, 156, 330, 330, 615};
    const double amax_deg[DOF] = {300, 300, 300, 600, 600, 1000};
    const double jmax_deg[DOF] = {3000, 3000, 3000, 6000, 6000, 10000};
    const double period = 0.004;
    char file_path[4096];
    mgp_planner_config pconfig;
    mgp_trajectory_config config = mgp_trajectory_config_default();
    mgp_ptp_task task;
    mgp_trajectory *traj = NULL;
    mgp_trajectory_point s, prev, by_index;
    size_t needed = 0, n, len, j;
    uint64_t count = 0, k = 0;
    double duration = 0, worst_v = 0, worst_a = 0, worst_j = 0;
    int in_limits = 1, continuous = 1, same = 1, first_ok = 1, last_ok = 1;
    bool more = true;
    void *mem;

    if (argc != 2) {
        fprintf(stderr, "usage: %s REPO_DIR\n", argv[0]);
        return 2;
    }
    snprintf(file_path, sizeof file_path, "%s/scenes/sort.toml", argv[1]);
    check(mgp_scene_file_load(file_path, &file), NULL, "mgp_scene_file_load");
    check(mgp_scene_file_robot(file, &robot), file, "robot");
    check(mgp_scene_file_scene(file, &scene), file, "scene");
    check(mgp_scene_file_planner_config(file, &pconfig), file, "planner config");
    check(mgp_planner_new(robot, scene, &pconfig, &planner), NULL, "mgp_planner_new");
    check(mgp_scene_file_task(file, 0, &task), file, "task");
    check(mgp_plan(planner, task.starts, task.starts_len, task.goals, task.goals_len, path,
                   sizeof path / sizeof path[0], &needed),
          planner, "mgp_plan");
    n = needed / DOF;
    printf("task '%s' planned\n", task.name);
    printf("~ %zu configurations\n", n);

    /* max_vel left zero: the built-in robot's data-sheet speeds. */
    for (j = 0; j < DOF; j++) {
        config.max_acc[j] = amax_deg[j] * DEG;
        config.max_jerk[j] = jmax_deg[j] * DEG;
    }
    config.period_s = period;
    mem = block(n, &len);
    check(mgp_trajectory_init(mem, len, robot, &config, path, needed, &traj), NULL, "init");
    check(mgp_trajectory_info(traj, &duration, &count), traj, "info");
    printf("~ duration %.4f s, %llu samples at 4 ms\n", duration, (unsigned long long)count);
    printf("samples cover the duration: %s\n",
           (double)(count - 1) * period >= duration && (double)(count - 2) * period < duration
               ? "yes"
               : "no");

    /* The controller loop: one sample per cycle. */
    for (;;) {
        check(mgp_trajectory_next(traj, &s, &more), traj, "next");
        if (!more) break;
        check(mgp_trajectory_sample(traj, k, &by_index), traj, "sample");
        if (memcmp(&s, &by_index, sizeof s) != 0) same = 0;
        for (j = 0; j < DOF; j++) {
            double vr = fabs(s.v[j]) / (vmax_deg[j] * DEG);
            double ar = fabs(s.a[j]) / (amax_deg[j] * DEG);
            if (vr > worst_v) worst_v = vr;
            if (ar > worst_a) worst_a = ar;
            if (k > 0) {
                double fv = fabs(s.q[j] - prev.q[j]) / period / (vmax_deg[j] * DEG);
                double fj = fabs(s.a[j] - prev.a[j]) / period / (jmax_deg[j] * DEG);
                if (fv > 1 + 1e-9) continuous = 0;
                if (fj > worst_j) worst_j = fj;
            }
        }
        if (k == 0) {
            for (j = 0; j < DOF; j++) {
                if (s.q[j] != task.starts[j] || s.v[j] != 0) first_ok = 0;
            }
        }
        prev = s;
        k++;
    }
    for (j = 0; j < DOF; j++) {
        if (fabs(prev.q[j] - path[(n - 1) * DOF + j]) > 1e-12 || prev.v[j] != 0 ||
            prev.a[j] != 0)
            last_ok = 0;
    }
    if (worst_v > 1 + 1e-9 || worst_a > 1 + 1e-9 || worst_j > 1 + 1e-9) in_limits = 0;
    printf("streamed %s samples\n", k == count ? "all" : "NOT all");
    printf("stream equals sampling by index: %s\n", same ? "yes" : "no");
    printf("starts at rest at the start: %s, ends at rest at the goal: %s\n",
           first_ok ? "yes" : "no", last_ok ? "yes" : "no");
    printf("velocity, acceleration and jerk within the limits: %s\n", in_limits ? "yes" : "NO");
    printf("positions continuous: %s\n", continuous ? "yes" : "no");
    printf("~ largest fractions of the limits: v %.4f, a %.4f, j %.4f\n", worst_v, worst_a,
           worst_j);
    mgp_trajectory_deinit(traj);
    free(mem);

    /* Joint 1 alone by 90 deg, no jerk limit: 0.52 s to 156 deg/s at 300 deg/s^2 (40.56 deg),
     * 8.88 deg at full speed (0.0569 s), 0.52 s to rest: T = 90/156 + 156/300 s. */
    {
        double two[2 * DOF];
        double expected = 90.0 / 156.0 + 156.0 / 300.0;
        memcpy(two, task.starts, sizeof(double) * DOF);
        memcpy(two + DOF, task.starts, sizeof(double) * DOF);
        two[DOF] -= 90 * DEG;
        config.flags = MGP_TRAJECTORY_NO_JERK;
        mem = block(2, &len);
        check(mgp_trajectory_init(mem, len, robot, &config, two, 2 * DOF, &traj), NULL, "init");
        check(mgp_trajectory_info(traj, &duration, NULL), traj, "info");
        printf("single joint, 90 deg: %.6f s, by hand %.6f s\n", duration, expected);
        printf("status of a NaN time: %s\n",
               mgp_status_str(mgp_trajectory_sample_at(traj, NAN, &s)));
        mgp_trajectory_deinit(traj);
        free(mem);
    }
    cleanup();
    return 0;
}
