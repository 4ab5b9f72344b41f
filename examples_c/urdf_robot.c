/* A robot imported from URDF (robots/kuka_kr16_2): an obstacle moved towards the robot, the
 * distance reported at each step, then removed. Usage: urdf_robot PATH/TO/robot.urdf */
#include <stdio.h>
#include <stdlib.h>

#include "mgp.h"

static mgp_robot *robot = NULL;
static mgp_scene *scene = NULL;

static void check(mgp_status s, const void *handle, const char *what) {
    if (s != MGP_STATUS_OK) {
        char m[512];
        mgp_last_error_message(handle, m, sizeof m, NULL);
        fprintf(stderr, "%s failed: %s (%s)\n", what, mgp_status_str(s), m);
        mgp_scene_free(scene);
        mgp_robot_free(robot);
        exit(1);
    }
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s ROBOT.urdf\n", argv[0]);
        return 2;
    }
    check(mgp_robot_new_urdf(argv[1], NULL, &robot), NULL, "mgp_robot_new_urdf");
    char name[64];
    size_t dof = 0, bodies = 0, i;
    check(mgp_robot_name(robot, name, sizeof name, NULL), robot, "name");
    check(mgp_robot_dof(robot, &dof), robot, "dof");
    check(mgp_robot_body_count(robot, &bodies), robot, "body count");
    printf("urdf robot %s: %zu joints, %zu bodies\n", name, dof, bodies);

    /* URDF robots have no analytic IK: a status, not a crash. */
    const double q[6] = {0.0, -1.2, 1.0, 0.0, 0.5, 0.0};
    mgp_pose tcp;
    check(mgp_robot_fk(robot, q, dof, &tcp), robot, "fk");
    printf("fk tcp (%.6f, %.6f, %.6f)\n", tcp.position.x, tcp.position.y, tcp.position.z);
    mgp_status s = mgp_robot_ik(robot, &tcp, NULL, 0, 0, NULL, 0, NULL);
    printf("ik: %s\n", mgp_status_str(s));

    check(mgp_scene_new(&scene), NULL, "mgp_scene_new");
    const mgp_shape box = {MGP_SHAPE_BOX, 0, 0, {0.1, 0.1, 0.1}, NULL, 0};
    const mgp_shape floor_plate = {MGP_SHAPE_BOX, 0, 0, {2.0, 2.0, 0.01}, NULL, 0};
    mgp_pose pose = {{2.0, 0.0, 1.0}, {1, 0, 0, 0}};
    const mgp_pose floor_pose = {{0.0, 0.0, -0.02}, {1, 0, 0, 0}};
    uint32_t box_id = 0, floor_id = 0;
    check(mgp_scene_add_obstacle(scene, &box, &pose, &box_id), scene, "add box");
    check(mgp_scene_add_obstacle(scene, &floor_plate, &floor_pose, &floor_id), scene, "add floor");

    mgp_distance_result d;
    for (i = 0; i <= 8; i++) {
        pose.position.x = 2.0 - 0.15 * (double)i;
        check(mgp_scene_move_obstacle(scene, box_id, &pose), scene, "move");
        check(mgp_scene_distance(scene, robot, q, dof, &d), scene, "distance");
        if (d.colliding) {
            printf("box at x = %.2f: colliding (body %u, obstacle %u)\n", pose.position.x,
                   d.body, d.other);
        } else {
            printf("box at x = %.2f: %.6f m (body %u, obstacle %u)\n", pose.position.x,
                   d.distance, d.body, d.other);
        }
    }

    mgp_distance_result per_body[16];
    size_t n = 0;
    check(mgp_scene_body_distances(scene, robot, q, dof, per_body, 16, &n), scene, "per body");
    for (i = 0; i < n; i++) {
        if (per_body[i].colliding) {
            printf("  body %zu: colliding with %u\n", i, per_body[i].other);
        } else if (per_body[i].body == MGP_NO_ID) {
            printf("  body %zu: no geometry\n", i);
        } else {
            printf("  body %zu: %.6f m to %u\n", i, per_body[i].distance, per_body[i].other);
        }
    }

    check(mgp_scene_remove_obstacle(scene, box_id), scene, "remove");
    uint32_t ids[4];
    check(mgp_scene_obstacle_ids(scene, ids, 4, &n), scene, "ids");
    printf("after removing %u: %zu obstacle(s), first id %u\n", box_id, n, ids[0]);
    check(mgp_scene_distance(scene, robot, q, dof, &d), scene, "distance");
    printf("robot-floor: %.6f m (body %u)\n", d.distance, d.body);
    s = mgp_scene_move_obstacle(scene, box_id, &pose);
    printf("moving the removed box: %s\n", mgp_status_str(s));

    mgp_scene_free(scene);
    mgp_robot_free(robot);
    return 0;
}
