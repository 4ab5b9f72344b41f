/* A built-in robot (KUKA KR 16-2): forward kinematics, every inverse kinematics solution,
 * obstacles of every shape kind, and the distances between the robot and them. */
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

static void print_pose(const char *label, const mgp_pose *p) {
    printf("%s position (%.6f, %.6f, %.6f) orientation (%.6f, %.6f, %.6f, %.6f)\n", label,
           p->position.x, p->position.y, p->position.z, p->orientation.w, p->orientation.x,
           p->orientation.y, p->orientation.z);
}

static void print_distance(const char *label, const mgp_distance_result *d) {
    if (d->colliding) {
        printf("%s: colliding (body %u, obstacle %u)\n", label, d->body, d->other);
    } else {
        printf("%s: %.6f m (body %u, obstacle %u), points (%.6f, %.6f, %.6f) (%.6f, %.6f, %.6f)\n",
               label, d->distance, d->body, d->other, d->point_a.x, d->point_a.y, d->point_a.z,
               d->point_b.x, d->point_b.y, d->point_b.z);
    }
}

int main(void) {
    size_t i, j;
    if (mgp_abi_version() != MGP_ABI_VERSION) {
        fprintf(stderr, "ABI mismatch\n");
        return 1;
    }
    printf("built-in robots:");
    for (i = 0; i < mgp_builtin_robot_count(); i++) {
        printf(" %s", mgp_builtin_robot_name(i));
    }
    printf("\n");

    mgp_robot *robot = NULL;
    CHECK(mgp_robot_new_builtin("kuka_kr16_2", &robot));
    char name[64];
    size_t dof = 0, bodies = 0;
    CHECK(mgp_robot_name(robot, name, sizeof name, NULL));
    CHECK(mgp_robot_dof(robot, &dof));
    CHECK(mgp_robot_body_count(robot, &bodies));
    printf("robot %s: %zu joints, %zu bodies\n", name, dof, bodies);

    mgp_joint_limits limits[8];
    size_t n_limits = 0;
    CHECK(mgp_robot_joint_limits(robot, limits, 8, &n_limits));
    for (i = 0; i < n_limits; i++) {
        printf("  joint %zu: [%.6f, %.6f]\n", i + 1, limits[i].min, limits[i].max);
    }

    /* Forward kinematics. */
    const double q[6] = {0.1, -0.9, 1.2, 0.3, 0.8, -0.5};
    mgp_pose tcp;
    CHECK(mgp_robot_fk(robot, q, 6, &tcp));
    print_pose("fk tcp", &tcp);

    /* Inverse kinematics: ask for the size first, then fetch every solution. */
    size_t needed = 0;
    mgp_status s = mgp_robot_ik(robot, &tcp, NULL, 0, 0, NULL, 0, &needed);
    printf("ik size query: %s, %zu values\n", mgp_status_str(s), needed);
    double *solutions = malloc(needed * sizeof(double));
    if (solutions == NULL) return 1;
    CHECK(mgp_robot_ik(robot, &tcp, NULL, 0, 0, solutions, needed, &needed));
    printf("ik: %zu solutions\n", needed / dof);
    for (i = 0; i < needed / dof; i++) {
        mgp_pose check;
        CHECK(mgp_robot_fk(robot, &solutions[i * dof], dof, &check));
        double err = fabs(check.position.x - tcp.position.x) +
                     fabs(check.position.y - tcp.position.y) +
                     fabs(check.position.z - tcp.position.z);
        printf("  %2zu:", i);
        for (j = 0; j < dof; j++) printf(" %9.6f", solutions[i * dof + j]);
        printf("  fk error %s\n", err < 1e-9 ? "< 1e-9" : "LARGE");
    }
    free(solutions);

    /* Nearest-turn solutions around the current configuration. */
    double near[8 * 6];
    CHECK(mgp_robot_ik(robot, &tcp, q, 6, MGP_IK_NEAREST_TURN, near, 8 * 6, &needed));
    printf("ik nearest turn: %zu solutions\n", needed / dof);

    /* Obstacles of every kind. */
    mgp_scene *scene = NULL;
    CHECK(mgp_scene_new(&scene));
    const mgp_vec3 tetra[4] = {{0, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0}, {0, 0, 0.2}};
    mgp_shape shapes[5] = {
        {MGP_SHAPE_SPHERE, 0.15, 0, {0, 0, 0}, NULL, 0},
        {MGP_SHAPE_BOX, 0, 0, {0.3, 0.3, 0.05}, NULL, 0},
        {MGP_SHAPE_CAPSULE, 0.05, 0.4, {0, 0, 0}, NULL, 0},
        {MGP_SHAPE_CYLINDER, 0.1, 0.5, {0, 0, 0}, NULL, 0},
        {MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, tetra, 4},
    };
    const mgp_pose poses[5] = {
        {{1.2, 0.4, 1.0}, {1, 0, 0, 0}},
        {{1.0, -0.8, 0.3}, {1, 0, 0, 0}},
        {{-1.0, 0.0, 1.2}, {0.7071067811865476, 0.7071067811865476, 0, 0}},
        {{0.0, 1.3, 0.5}, {1, 0, 0, 0}},
        {{0.5, 0.5, 2.2}, {1, 0, 0, 0}},
    };
    uint32_t ids[5];
    for (i = 0; i < 5; i++) {
        CHECK(mgp_scene_add_obstacle(scene, &shapes[i], &poses[i], &ids[i]));
        printf("obstacle %u: kind %u\n", ids[i], shapes[i].kind);
    }

    mgp_distance_result d;
    CHECK(mgp_scene_distance(scene, robot, q, 6, &d));
    print_distance("robot-scene", &d);

    mgp_distance_result per_body[10];
    CHECK(mgp_scene_body_distances(scene, robot, q, 6, per_body, 10, &needed));
    for (i = 0; i < needed; i++) {
        char label[32];
        snprintf(label, sizeof label, "  body %zu", i);
        if (isinf(per_body[i].distance)) {
            printf("%s: no geometry\n", label);
        } else {
            print_distance(label, &per_body[i]);
        }
    }

    CHECK(mgp_robot_self_distance(robot, q, 6, &d));
    printf("self distance: %.6f m (bodies %u-%u)\n", d.distance, d.body, d.other);

    /* Two shapes directly: unit spheres 3 m apart are 1 m apart. */
    mgp_shape ball = {MGP_SHAPE_SPHERE, 1.0, 0, {0, 0, 0}, NULL, 0};
    mgp_pose at0 = {{0, 0, 0}, {1, 0, 0, 0}}, at3 = {{3, 0, 0}, {1, 0, 0, 0}};
    CHECK(mgp_distance_shapes(&ball, &at0, &ball, &at3, &d));
    printf("sphere-sphere: %.6f m\n", d.distance);

    mgp_scene_free(scene);
    mgp_robot_free(robot);
    return 0;
}
