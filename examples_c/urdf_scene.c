/* A scene file with a robot imported from URDF (examples_c/data/urdf_cell.toml: the KUKA
 * KR 16-2 of robots/kuka_kr16_2 at a table with a box): the file is loaded into robot and
 * scene handles and the planner settings, its task is planned, the box is moved into the
 * path's way (onto its midpoint's tool point), the task is planned again, and for both plans the
 * distances are reported: the arm to the obstacles at the start, and the smallest robot–
 * obstacle clearance along each path (every move sampled every 0.02 rad and checked with the
 * distance query, independently of the planner).
 * Usage: urdf_scene REPO_DIR | SCENE.toml */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mgp.h"

static mgp_scene_file *file = NULL;
static mgp_robot *robot = NULL;
static mgp_scene *scene = NULL;
static mgp_planner *planner = NULL;
static double path[6 * 4096];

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

/* Plans the task and reports the path and its clearance. */
static void plan_and_report(const char *label, const mgp_ptp_task *t, size_t dof) {
    size_t needed = 0, i, n;
    mgp_plan_stats st;
    mgp_distance_result d;
    double clearance = 1e9;
    int colliding = 0;
    check(mgp_plan(planner, t->starts, t->starts_len, t->goals, t->goals_len, path,
                   sizeof path / sizeof path[0], &needed),
          planner, "mgp_plan");
    check(mgp_planner_stats(planner, &st), planner, "stats");
    n = needed / dof;
    /* Every move sampled every 0.02 rad (joint space), independently of the planner. */
    for (i = 0; i + 1 < n; i++) {
        const double *a = path + i * dof, *b = path + (i + 1) * dof;
        double q[6], len = 0;
        size_t j, k, m;
        for (j = 0; j < dof; j++) {
            len += (b[j] - a[j]) * (b[j] - a[j]);
        }
        m = (size_t)(sqrt(len) / 0.02) + 1;
        for (k = 0; k <= m; k++) {
            for (j = 0; j < dof; j++) {
                q[j] = a[j] + (b[j] - a[j]) * (double)k / (double)m;
            }
            check(mgp_scene_distance(scene, robot, q, dof, &d), scene, "distance");
            colliding |= d.colliding != 0;
            if (d.distance < clearance) {
                clearance = d.distance;
            }
        }
    }
    printf("%s: found\n", label);
    printf("~ %s: a grid search: %s\n", label, st.expanded > 0 ? "yes" : "no (direct)");
    printf("~ %s: %zu configurations, %.3f rad, %llu expanded\n", label, n, st.path_length,
           (unsigned long long)st.expanded);
    printf("%s: every sampled configuration collision-free: %s\n", label,
           colliding ? "NO" : "yes");
    printf("~ %s: smallest clearance %.3f m\n", label, clearance);
}

int main(int argc, char **argv) {
    char file_path[4096];
    mgp_scene_file_contents info;
    mgp_planner_config config;
    mgp_ptp_task task;
    mgp_distance_result d;
    mgp_pose tcp;
    uint32_t ids[8];
    size_t n = 0, i, dof;
    double mid[6];
    if (argc != 2) {
        fprintf(stderr, "usage: %s REPO_DIR | SCENE.toml\n", argv[0]);
        return 2;
    }
    if (strlen(argv[1]) > 5 && strcmp(argv[1] + strlen(argv[1]) - 5, ".toml") == 0) {
        snprintf(file_path, sizeof file_path, "%s", argv[1]);
    } else {
        snprintf(file_path, sizeof file_path, "%s/examples_c/data/urdf_cell.toml", argv[1]);
    }
    check(mgp_scene_file_load(file_path, &file), NULL, "mgp_scene_file_load");
    check(mgp_scene_file_info(file, &info), file, "info");
    dof = info.dof;
    printf("scene %s: %zu joints, %zu obstacles, %zu task(s)\n", info.name, dof, info.obstacles,
           info.tasks);
    check(mgp_scene_file_robot(file, &robot), file, "robot");
    check(mgp_scene_file_scene(file, &scene), file, "scene");
    check(mgp_scene_obstacle_ids(scene, ids, 8, &n), scene, "ids");
    printf("obstacle ids:");
    for (i = 0; i < n; i++) {
        printf(" %u", ids[i]);
    }
    printf("\n");
    check(mgp_scene_file_planner_config(file, &config), file, "planner config");
    printf("planner: max_step %.3f m, mode %u, %zu MiB\n", config.max_step, config.mode,
           config.memory_bytes >> 20);
    check(mgp_planner_new(robot, scene, &config, &planner), NULL, "mgp_planner_new");
    check(mgp_scene_file_task(file, 0, &task), file, "task");
    printf("task %s\n", task.name);
    check(mgp_robot_fk(robot, task.starts, dof, &tcp), robot, "fk");
    printf("ik of the start's tool pose: %s\n",
           mgp_status_str(mgp_robot_ik(robot, &tcp, NULL, 0, 0, NULL, 0, NULL)));

    /* The box (the third obstacle) to the arm at the start. */
    check(mgp_scene_distance(scene, robot, task.starts, dof, &d), scene, "distance");
    printf("before the move: arm to obstacles at the start %.3f m (obstacle %u)\n", d.distance,
           d.other);
    plan_and_report("first plan", &task, dof);

    /* Move the box onto the tool point half-way between start and goal. */
    for (i = 0; i < dof; i++) {
        mid[i] = 0.5 * (task.starts[i] + task.goals[i]);
    }
    check(mgp_robot_fk(robot, mid, dof, &tcp), robot, "fk");
    tcp.orientation.w = 1;
    tcp.orientation.x = tcp.orientation.y = tcp.orientation.z = 0;
    check(mgp_scene_move_obstacle(scene, ids[2], &tcp), scene, "move");
    printf("box moved to (%.3f, %.3f, %.3f)\n", tcp.position.x, tcp.position.y, tcp.position.z);
    check(mgp_scene_distance(scene, robot, mid, dof, &d), scene, "distance");
    printf("the straight move's midpoint now collides: %s\n", d.colliding ? "yes" : "NO");
    check(mgp_scene_distance(scene, robot, task.starts, dof, &d), scene, "distance");
    printf("~ after the move: arm to obstacles at the start %.3f m (obstacle %u)\n", d.distance,
           d.other);
    plan_and_report("second plan", &task, dof);

    cleanup();
    return 0;
}
