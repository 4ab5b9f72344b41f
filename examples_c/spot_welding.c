/* SPOT WELDING (scenes/spot_welding.toml, the paper's Fig. 19b): a KUKA KR 16-2 with a welding
 * gun sets 16 spot welds on a car's side frame and returns home. The scene file is loaded
 * into robot and scene handles and its multi-goal task into a problem; the runs are reported
 * by a progress callback, which stops once a valid sequence exists and further runs have
 * improved it twice (or 60 runs after it). Then the order, the configurations, the legs, the
 * total and the full path are printed, and the full path is checked independently (its start
 * and end, every stop on it, every move sampled every 0.02 rad and found collision-free with
 * the obstacles and itself); last, the problem continues for 5 more runs (anytime).
 *
 * Usage: spot_welding REPO_DIR | SCENE.toml */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mgp.h"

/* The callback's rule: stop once the first valid sequence has been improved IMPROVEMENTS
 * times, or MORE_RUNS runs after it. */
#define IMPROVEMENTS 2
#define MORE_RUNS 60
/* A hard limit on this program's runs, whatever happens. */
#define MAX_RUNS 200
/* Joint-space spacing of the samples of the independent collision check (rad). */
#define SAMPLE_STEP 0.02
#define PI 3.14159265358979323846

static mgp_scene_file *file = NULL;
static mgp_robot *robot = NULL;
static mgp_scene *scene = NULL;
static mgp_mtp *mtp = NULL;

static void cleanup(void) {
    mgp_mtp_free(mtp);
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

typedef struct {
    uint32_t valid_at;  /* runs when the first valid sequence appeared (0: not yet) */
    uint32_t improvements;
    double first_length;
} watch;

/* Prints the runs that matter (the first valid sequence, improvements) and stops after
 * IMPROVEMENTS improvements of the first valid sequence or MORE_RUNS runs after it. */
static int on_progress(const mgp_mtp_progress *p, void *userdata) {
    watch *w = (watch *)userdata;
    if (p->valid && w->valid_at == 0) {
        w->valid_at = p->runs;
        w->first_length = p->best_length;
        printf("~ run %u of R_max = %llu: first valid sequence, %.3f rad\n", p->runs,
               (unsigned long long)p->runs_max, p->best_length);
    } else if (p->improved) {
        w->improvements++;
        printf("~ run %u: improved to %.6f rad\n", p->runs, p->best_length);
    }
    return w->valid_at != 0 &&
           (w->improvements >= IMPROVEMENTS || p->runs >= w->valid_at + MORE_RUNS);
}

static const char *pose_status_name(uint32_t s) {
    switch (s) {
    case MGP_POSE_PENDING: return "pending";
    case MGP_POSE_IN_SEQUENCE: return "in sequence";
    case MGP_POSE_UNREACHABLE: return "unreachable";
    case MGP_POSE_NO_FREE_CONFIGURATION: return "no collision-free configuration";
    case MGP_POSE_NOT_CONNECTED: return "not connected";
    default: return "?";
    }
}

static double dist(const double *a, const double *b, size_t n) {
    double s = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        s += (a[i] - b[i]) * (a[i] - b[i]);
    }
    return sqrt(s);
}

int main(int argc, char **argv) {
    char path[4096];
    size_t i, j;
    if (argc != 2) {
        fprintf(stderr, "usage: %s REPO_DIR | SCENE.toml\n", argv[0]);
        return 2;
    }
    if (strlen(argv[1]) > 5 && strcmp(argv[1] + strlen(argv[1]) - 5, ".toml") == 0) {
        snprintf(path, sizeof path, "%s", argv[1]);
    } else {
        snprintf(path, sizeof path, "%s/scenes/spot_welding.toml", argv[1]);
    }

    check(mgp_scene_file_load(path, &file), NULL, "mgp_scene_file_load");
    mgp_scene_file_contents info;
    check(mgp_scene_file_info(file, &info), file, "info");
    printf("scene %s: %zu joints, %zu obstacles, %zu multi-goal task(s)\n", info.name, info.dof,
           info.obstacles, info.multi_goal_tasks);
    check(mgp_scene_file_robot(file, &robot), file, "robot");
    check(mgp_scene_file_scene(file, &scene), file, "scene");

    mgp_mtp_problem problem;
    mgp_mtp_config config;
    const char *task_name = NULL;
    check(mgp_scene_file_multi_goal(file, 0, &problem, &config, &task_name), file, "multi goal");
    printf("task %s: %s, %zu poses, strategy P%u, final goal: %s\n", task_name,
           problem.task == MGP_MTP_TOUR ? "tour" : "open sequence", problem.goals_len,
           config.strategy - MGP_STRATEGY_P0, problem.final_goal ? "yes" : "no");
    check(mgp_mtp_new(robot, scene, &config, &problem, &mtp), NULL, "mgp_mtp_new");

    mgp_mtp_state report;
    check(mgp_mtp_report(mtp, &report), mtp, "report");
    printf("graph: N = %zu configurations, R_max = %llu\n", report.nodes,
           (unsigned long long)report.runs_max);
    mgp_mtp_pose_report poses[32];
    size_t n_poses = 0;
    check(mgp_mtp_pose_status(mtp, poses, 32, &n_poses), mtp, "pose status");
    for (i = 0; i < n_poses; i++) {
        const char *name = i < problem.goals_len ? problem.goals[i].name : "final";
        printf("  %-13s %u IK solutions, %u kept (%s)\n", name, poses[i].solutions,
               poses[i].kept, pose_status_name(poses[i].status));
    }

    watch w = {0, 0, 0.0};
    mgp_mtp_run_options run = {0, 0, 0, NULL, NULL};
    run.max_runs = MAX_RUNS;
    run.progress = on_progress;
    run.userdata = &w;
    check(mgp_mtp_run(mtp, &run), mtp, "mgp_mtp_run");
    check(mgp_mtp_report(mtp, &report), mtp, "report");
    printf("stopped by the %s: valid sequence %s\n",
           report.stop == MGP_MTP_STOP_CALLBACK ? "progress callback" : "run limit",
           report.valid ? "found" : "missing");
    printf("~ %u runs (%u found a path, %u failed, %u of those at the expansion limit), first "
           "valid after %u, %u improvement(s)\n",
           report.runs, report.found, report.failed, report.exhausted, report.first_valid_runs,
           w.improvements);
    printf("~ first sequence %.6f rad, best %.6f rad\n", w.first_length, report.best_length);
    printf("no longer than the first sequence: %s\n",
           report.best_length <= w.first_length + 1e-12 ? "yes" : "NO");

    mgp_mtp_stop stops[32];
    size_t n_stops = 0;
    check(mgp_mtp_sequence(mtp, stops, 32, &n_stops), mtp, "sequence");
    printf("sequence: %zu stops\n", n_stops);
    int visited[32] = {0};
    double legs = 0;
    for (i = 0; i < n_stops; i++) {
        const mgp_mtp_stop *s = &stops[i];
        const char *name = s->target == MGP_TARGET_START ? "start"
                           : s->target == MGP_TARGET_FINAL ? "final"
                                                           : problem.goals[s->pose].name;
        if (s->target == MGP_TARGET_POSE) {
            visited[s->pose]++;
        }
        legs += s->leg_length;
        printf("~ %2zu %-13s cfg %u  leg %.3f rad  q = [", i, name, s->configuration_index,
               s->leg_length);
        for (j = 0; j < info.dof; j++) {
            printf("%s%.1f", j ? ", " : "", s->configuration[j] * 180.0 / PI);
        }
        printf("]\n");
    }
    int once = 1;
    for (i = 0; i < problem.goals_len; i++) {
        once &= visited[i] == 1;
    }
    printf("every pose visited once: %s; starts at the start: %s; ends at the final: %s\n",
           once ? "yes" : "NO", stops[0].target == MGP_TARGET_START ? "yes" : "NO",
           stops[n_stops - 1].target == MGP_TARGET_FINAL ? "yes" : "NO");
    printf("~ total %.3f rad (sum of the legs %.3f rad)\n", report.best_length, legs);
    printf("total = sum of the legs: %s\n",
           fabs(report.best_length - legs) < 1e-9 ? "yes" : "NO");

    /* The full path: asked for its size first. */
    size_t needed = 0;
    mgp_status s = mgp_mtp_full_path(mtp, NULL, 0, &needed);
    printf("full path size query: %s\n", mgp_status_str(s));
    double *full = malloc(needed * sizeof *full);
    if (!full) {
        cleanup();
        return 1;
    }
    check(mgp_mtp_full_path(mtp, full, needed, &needed), mtp, "full path");
    size_t n_path = needed / info.dof;
    double length = 0, longest = 0;
    for (i = 1; i < n_path; i++) {
        double d = dist(full + (i - 1) * info.dof, full + i * info.dof, info.dof);
        length += d;
        if (d > longest) {
            longest = d;
        }
    }
    printf("~ full path: %zu configurations, %.3f rad\n", n_path, length);
    printf("full path length = total: %s\n",
           fabs(length - report.best_length) < 1e-6 ? "yes" : "NO");
    int at_stops = 1;
    for (i = 0; i < n_stops; i++) {
        at_stops &= stops[i].path_index < n_path &&
                    dist(full + stops[i].path_index * info.dof, stops[i].configuration,
                         info.dof) < 1e-12;
    }
    printf("every stop on the path: %s\n", at_stops ? "yes" : "NO");
    /* Independent of the planner's own verification: sample every move of the path and ask
     * for the robot–obstacle and the self-collision distance at each sample. */
    int free_all = 1;
    size_t samples = 0;
    double q[MGP_MAX_DOF], clearance = 1e9;
    mgp_distance_result d;
    for (i = 0; i + 1 < n_path || (i == 0 && n_path == 1); i++) {
        const double *a = full + i * info.dof, *b = full + (i + 1 < n_path ? i + 1 : i) * info.dof;
        size_t k, m = (size_t)ceil(dist(a, b, info.dof) / SAMPLE_STEP);
        if (m == 0) {
            m = 1;
        }
        for (k = 0; k <= m; k++) {
            double t = (double)k / (double)m;
            for (j = 0; j < info.dof; j++) {
                q[j] = a[j] + t * (b[j] - a[j]);
            }
            check(mgp_scene_distance(scene, robot, q, info.dof, &d), scene, "distance");
            free_all &= !d.colliding;
            if (!d.colliding && d.distance < clearance) {
                clearance = d.distance;
            }
            check(mgp_robot_self_distance(robot, q, info.dof, &d), robot, "self distance");
            free_all &= !d.colliding;
            samples++;
        }
    }
    printf("~ %zu samples along the path, smallest clearance %.4f m\n", samples, clearance);
    printf("every sampled configuration of the path collision-free: %s\n",
           free_all ? "yes" : "NO");
    free(full);

    /* Anytime: the problem continues where it stopped. */
    uint32_t before = report.runs;
    mgp_mtp_run_options more = {0, 0, 5, NULL, NULL};
    check(mgp_mtp_run(mtp, &more), mtp, "mgp_mtp_run again");
    check(mgp_mtp_report(mtp, &report), mtp, "report");
    printf("continued: %u more runs, stopped by the run limit: %s\n", report.runs - before,
           report.stop == MGP_MTP_STOP_MAX_RUNS ? "yes" : "NO");

    cleanup();
    return 0;
}
