/* The C test suite of the ABI's status paths: NULL arguments, wrong DOF, NaN, out-of-limit
 * values, too-small buffers (with the size needed), bad shapes, freed and invalid handles,
 * poisoned handles, URDF errors and the status strings; for the planner also bad configs, no
 * path, start/goal in collision, budget, out of memory (tiny block), cancel, fixed-memory
 * capacities, and the robot or scene freed or poisoned under a planner; for multi-goal
 * problems NULL arguments, wrong DOF, NaN poses and configurations, an empty goal set,
 * unreachable and colliding goals reported per goal, too-small buffers, run limits and the
 * progress callback, a changed or freed scene, caller memory, poisoning; scene-file errors.
 * Prints one line per check and
 * "N passed, N failed"; exits nonzero on any failure.
 * Usage: test_status REPO_ROOT (for the robots/ and examples_c/data/ files). */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mgp.h"

#include "expect.h"

static const mgp_pose IDENTITY = {{0, 0, 0}, {1, 0, 0, 0}};

static void test_status_strings(void) {
    uint32_t v;
    int all_known = 1;
    EXPECT("status_str(OK) is \"ok\"", strcmp(mgp_status_str(MGP_STATUS_OK), "ok") == 0);
    for (v = 1; v <= 18; v++) {
        if (strcmp(mgp_status_str(v), "unknown status") == 0) all_known = 0;
    }
    for (v = 32; v <= 41; v++) {
        if (strcmp(mgp_status_str(v), "unknown status") == 0) all_known = 0;
    }
    EXPECT("status_str of every defined value is specific", all_known);
    EXPECT("status_str(19) is unknown", strcmp(mgp_status_str(19), "unknown status") == 0);
    EXPECT("status_str(42) is unknown", strcmp(mgp_status_str(42), "unknown status") == 0);
    EXPECT("status_str(31) is unknown", strcmp(mgp_status_str(31), "unknown status") == 0);
    EXPECT("status_str(UINT32_MAX) is unknown",
           strcmp(mgp_status_str(UINT32_MAX), "unknown status") == 0);
    EXPECT("status values are stable",
           MGP_STATUS_OK == 0 && MGP_STATUS_ERR_BUFFER_TOO_SMALL == 6 &&
               MGP_STATUS_ERR_PANIC == 10 && MGP_STATUS_NO_PATH == 32 &&
               MGP_STATUS_OUT_OF_MEMORY == 34 && MGP_STATUS_CANCELLED == 35 &&
               MGP_STATUS_ERR_SCENE_FILE == 18 && MGP_STATUS_NO_GOALS == 39 &&
               MGP_STATUS_NO_SEQUENCE == 40 && MGP_STATUS_ERR_SCENE_CHANGED == 41);
    EXPECT("abi version matches", mgp_abi_version() == MGP_ABI_VERSION);
    EXPECT("builtin name out of range is NULL", mgp_builtin_robot_name(99) == NULL);
}

static void test_constructors(void) {
    mgp_robot *r = (mgp_robot *)&passed; /* sentinel: must stay untouched on failure */
    char msg[256];
    EXPECT_STATUS("new_builtin(NULL name)", mgp_robot_new_builtin(NULL, &r),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("new_builtin(NULL out)", mgp_robot_new_builtin("puma260", NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("new_builtin(unknown name)", mgp_robot_new_builtin("r2d2", &r),
                  MGP_STATUS_ERR_NOT_FOUND);
    EXPECT("out-param untouched on failure", r == (mgp_robot *)&passed);
    EXPECT_STATUS("thread error message", mgp_last_error_message(NULL, msg, sizeof msg, NULL),
                  MGP_STATUS_OK);
    EXPECT("thread error names the robot", strstr(msg, "r2d2") != NULL);
    EXPECT_STATUS("new_builtin(non-UTF-8)", mgp_robot_new_builtin("\xff\xfe", &r),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT_STATUS("scene_new(NULL)", mgp_scene_new(NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("new_urdf(NULL path)", mgp_robot_new_urdf(NULL, NULL, &r),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("new_urdf(missing file)", mgp_robot_new_urdf("/nonexistent.urdf", NULL, &r),
                  MGP_STATUS_ERR_IO);
    mgp_robot_free(NULL);
    mgp_scene_free(NULL);
    EXPECT("free(NULL) is a no-op", 1);
}

static void test_urdf(const char *root) {
    char path[1024];
    mgp_robot *r = NULL;
    snprintf(path, sizeof path, "%s/examples_c/data/bad.urdf", root);
    EXPECT_STATUS("new_urdf(floating joint)", mgp_robot_new_urdf(path, NULL, &r),
                  MGP_STATUS_ERR_URDF);
    snprintf(path, sizeof path, "%s/robots/abb_irb2400/irb2400.orig.urdf", root);
    EXPECT_STATUS("new_urdf(missing mesh)", mgp_robot_new_urdf(path, NULL, &r),
                  MGP_STATUS_ERR_IO);
    snprintf(path, sizeof path, "%s/robots/kuka_kr16_2/kr16_2.urdf", root);
    EXPECT_STATUS("new_urdf(kr16_2)", mgp_robot_new_urdf(path, NULL, &r), MGP_STATUS_OK);
    if (r != NULL) {
        mgp_pose t = {{1.0, 0.0, 1.0}, {1, 0, 0, 0}};
        EXPECT_STATUS("ik on a URDF robot", mgp_robot_ik(r, &t, NULL, 0, 0, NULL, 0, NULL),
                      MGP_STATUS_ERR_NO_IK_SOLVER);
    }
    mgp_robot_free(r);
}

static void test_kinematics(mgp_robot *r) {
    const double q[6] = {0.1, -0.9, 1.2, 0.3, 0.8, -0.5};
    double bad[6];
    mgp_pose tcp, sentinel;
    size_t needed = 0, i;
    char name[4];
    memset(&sentinel, 0x5a, sizeof sentinel);
    tcp = sentinel;

    EXPECT_STATUS("fk(NULL robot)", mgp_robot_fk(NULL, q, 6, &tcp), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("fk(NULL q)", mgp_robot_fk(r, NULL, 6, &tcp), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("fk(NULL out)", mgp_robot_fk(r, q, 6, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("fk(5 values)", mgp_robot_fk(r, q, 5, &tcp), MGP_STATUS_ERR_DOF_MISMATCH);
    EXPECT_STATUS("fk(0 values)", mgp_robot_fk(r, NULL, 0, &tcp), MGP_STATUS_ERR_DOF_MISMATCH);
    EXPECT_STATUS("fk(SIZE_MAX values)", mgp_robot_fk(r, q, SIZE_MAX, &tcp),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    memcpy(bad, q, sizeof bad);
    bad[2] = NAN;
    EXPECT_STATUS("fk(NaN)", mgp_robot_fk(r, bad, 6, &tcp), MGP_STATUS_ERR_NON_FINITE);
    bad[2] = INFINITY;
    EXPECT_STATUS("fk(inf)", mgp_robot_fk(r, bad, 6, &tcp), MGP_STATUS_ERR_NON_FINITE);
    memcpy(bad, q, sizeof bad);
    bad[1] = 3.0; /* joint 2 of the KR 16-2 ends at 0.61 rad */
    EXPECT_STATUS("fk(out of limits)", mgp_robot_fk(r, bad, 6, &tcp),
                  MGP_STATUS_ERR_OUT_OF_LIMITS);
    EXPECT("fk out-param untouched on failure", memcmp(&tcp, &sentinel, sizeof tcp) == 0);
    {
        char msg[256];
        EXPECT_STATUS("robot error message", mgp_last_error_message(r, msg, sizeof msg, NULL),
                      MGP_STATUS_OK);
        EXPECT("robot error names the joint", strstr(msg, "joint 2") != NULL);
        EXPECT_STATUS("error message, small buffer",
                      mgp_last_error_message(r, msg, 4, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("error message needed size", needed == strlen(msg) + 1);
        EXPECT_STATUS("error message, NULL buffer",
                      mgp_last_error_message(r, NULL, 8, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    }
    {
        /* A misaligned joint array is refused, not read. */
        double storage[8];
        const double *misaligned = (const double *)(const void *)((const char *)storage + 1);
        EXPECT_STATUS("fk(misaligned q)", mgp_robot_fk(r, misaligned, 6, &tcp),
                      MGP_STATUS_ERR_INVALID_ARGUMENT);
    }
    EXPECT_STATUS("fk ok", mgp_robot_fk(r, q, 6, &tcp), MGP_STATUS_OK);

    /* IK */
    {
        double sol[6 * 32];
        double few[5] = {7, 7, 7, 7, 7};
        mgp_pose nan_pose = tcp, skew = tcp;
        nan_pose.position.y = NAN;
        skew.orientation.w *= 1.1;
        EXPECT_STATUS("ik(NULL target)", mgp_robot_ik(r, NULL, NULL, 0, 0, sol, 192, &needed),
                      MGP_STATUS_ERR_NULL_ARGUMENT);
        EXPECT_STATUS("ik(NaN target)", mgp_robot_ik(r, &nan_pose, NULL, 0, 0, sol, 192, &needed),
                      MGP_STATUS_ERR_NON_FINITE);
        EXPECT_STATUS("ik(non-unit quaternion)",
                      mgp_robot_ik(r, &skew, NULL, 0, 0, sol, 192, &needed),
                      MGP_STATUS_ERR_INVALID_ARGUMENT);
        EXPECT_STATUS("ik(unknown flags)", mgp_robot_ik(r, &tcp, NULL, 0, 0x80, sol, 192, &needed),
                      MGP_STATUS_ERR_INVALID_ARGUMENT);
        EXPECT_STATUS("ik(reference of 5)", mgp_robot_ik(r, &tcp, q, 5, 0, sol, 192, &needed),
                      MGP_STATUS_ERR_DOF_MISMATCH);
        memcpy(bad, q, sizeof bad);
        bad[0] = NAN;
        EXPECT_STATUS("ik(NaN reference)", mgp_robot_ik(r, &tcp, bad, 6, 0, sol, 192, &needed),
                      MGP_STATUS_ERR_NON_FINITE);
        needed = 0;
        EXPECT_STATUS("ik(buffer of 5)", mgp_robot_ik(r, &tcp, NULL, 0, 0, few, 5, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("ik reports 16 solutions needed", needed == 16 * 6);
        EXPECT("ik buffer untouched", few[0] == 7 && few[4] == 7);
        EXPECT_STATUS("ik(exact buffer)", mgp_robot_ik(r, &tcp, NULL, 0, 0, sol, needed, &needed),
                      MGP_STATUS_OK);
        {
            int found_q = 0;
            for (i = 0; i < needed / 6; i++) {
                size_t j;
                int same = 1;
                for (j = 0; j < 6; j++) same &= fabs(sol[i * 6 + j] - q[j]) < 1e-9;
                found_q |= same;
            }
            EXPECT("ik solutions contain q", found_q);
        }
        {
            mgp_pose far = {{10.0, 0, 0}, {1, 0, 0, 0}};
            EXPECT_STATUS("ik(unreachable)", mgp_robot_ik(r, &far, NULL, 0, 0, NULL, 0, &needed),
                          MGP_STATUS_OK);
            EXPECT("ik unreachable has 0 solutions", needed == 0);
        }
    }

    /* Buffers with their needed size. */
    {
        mgp_joint_limits lim[3];
        mgp_pose poses[2];
        EXPECT_STATUS("joint_limits(3)", mgp_robot_joint_limits(r, lim, 3, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("joint_limits needs 6", needed == 6);
        EXPECT_STATUS("body_poses(2)", mgp_robot_body_poses(r, q, 6, poses, 2, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("body_poses needs 8", needed == 8);
        EXPECT_STATUS("name(4 bytes)", mgp_robot_name(r, name, sizeof name, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("name needs 12 bytes", needed == strlen("kuka_kr16_2") + 1);
        EXPECT_STATUS("dof(NULL out)", mgp_robot_dof(r, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    }
    {
        mgp_pose p = {{0, 0, NAN}, {1, 0, 0, 0}};
        mgp_pose q0 = {{0, 0, 0}, {0, 0, 0, 0}};
        EXPECT_STATUS("set_base(NaN)", mgp_robot_set_base(r, &p), MGP_STATUS_ERR_NON_FINITE);
        EXPECT_STATUS("set_tcp(zero quaternion)", mgp_robot_set_tcp(r, &q0),
                      MGP_STATUS_ERR_INVALID_ARGUMENT);
        EXPECT_STATUS("set_tcp(NULL)", mgp_robot_set_tcp(r, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    }
}

static void test_scene(mgp_robot *r) {
    mgp_scene *s = NULL;
    uint32_t id = 12345, box = 0;
    size_t needed = 0;
    const double q[6] = {0.1, -0.9, 1.2, 0.3, 0.8, -0.5};
    mgp_shape sphere = {MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0};
    mgp_shape shape;
    mgp_pose far = {{3, 0, 0}, {1, 0, 0, 0}};
    EXPECT_STATUS("scene_new", mgp_scene_new(&s), MGP_STATUS_OK);

    EXPECT_STATUS("add(NULL scene)", mgp_scene_add_obstacle(NULL, &sphere, &IDENTITY, &id),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("add(NULL shape)", mgp_scene_add_obstacle(s, NULL, &IDENTITY, &id),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("add(NULL pose)", mgp_scene_add_obstacle(s, &sphere, NULL, &id),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("add(NULL id)", mgp_scene_add_obstacle(s, &sphere, &IDENTITY, NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    shape = sphere;
    shape.kind = 0;
    EXPECT_STATUS("add(kind 0)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape.kind = 99;
    EXPECT_STATUS("add(kind 99)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape = sphere;
    shape.radius = -1;
    EXPECT_STATUS("add(negative radius)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape.radius = NAN;
    EXPECT_STATUS("add(NaN radius)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_NON_FINITE);
    shape = (mgp_shape){MGP_SHAPE_BOX, 0, 0, {0.1, -0.1, 0.1}, NULL, 0};
    EXPECT_STATUS("add(negative box)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape = (mgp_shape){MGP_SHAPE_CAPSULE, 0.1, -0.5, {0, 0, 0}, NULL, 0};
    EXPECT_STATUS("add(negative capsule)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape = (mgp_shape){MGP_SHAPE_CYLINDER, -0.1, 0.5, {0, 0, 0}, NULL, 0};
    EXPECT_STATUS("add(negative cylinder)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape = (mgp_shape){MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, NULL, 0};
    EXPECT_STATUS("add(convex, 0 vertices)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_INVALID_SHAPE);
    shape.vertex_count = 3;
    EXPECT_STATUS("add(convex, NULL vertices)", mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    {
        mgp_vec3 v[3] = {{0, 0, 0}, {1, NAN, 0}, {0, 1, 0}};
        shape.vertices = v;
        EXPECT_STATUS("add(convex, NaN vertex)",
                      mgp_scene_add_obstacle(s, &shape, &IDENTITY, &id), MGP_STATUS_ERR_NON_FINITE);
    }
    {
        mgp_pose skew = {{0, 0, 0}, {2, 0, 0, 0}};
        EXPECT_STATUS("add(non-unit quaternion)", mgp_scene_add_obstacle(s, &sphere, &skew, &id),
                      MGP_STATUS_ERR_INVALID_ARGUMENT);
    }
    EXPECT("id untouched on failure", id == 12345);
    {
        /* Vertices are copied: changing the caller's array after the call changes nothing. */
        mgp_vec3 v[4] = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
        mgp_distance_result d1, d2;
        mgp_scene *t = NULL;
        uint32_t tid = 0;
        shape = (mgp_shape){MGP_SHAPE_CONVEX, 0, 0, {0, 0, 0}, v, 4};
        EXPECT_STATUS("scene_new", mgp_scene_new(&t), MGP_STATUS_OK);
        EXPECT_STATUS("add(convex)", mgp_scene_add_obstacle(t, &shape, &far, &tid), MGP_STATUS_OK);
        EXPECT_STATUS("distance to convex", mgp_scene_distance(t, r, q, 6, &d1), MGP_STATUS_OK);
        v[1].x = -3.0; /* would reach into the robot if it were retained */
        EXPECT_STATUS("distance again", mgp_scene_distance(t, r, q, 6, &d2), MGP_STATUS_OK);
        EXPECT("inputs are copied, not retained", d1.distance == d2.distance && !d2.colliding);
        mgp_scene_free(t);
    }

    EXPECT_STATUS("add(sphere)", mgp_scene_add_obstacle(s, &sphere, &far, &id), MGP_STATUS_OK);
    EXPECT("first id is 1", id == 1);
    shape = (mgp_shape){MGP_SHAPE_BOX, 0, 0, {0.1, 0.1, 0.1}, NULL, 0};
    EXPECT_STATUS("add(box)", mgp_scene_add_obstacle(s, &shape, &far, &box), MGP_STATUS_OK);
    EXPECT("second id is 2", box == 2);
    EXPECT_STATUS("move(unknown id)", mgp_scene_move_obstacle(s, 77, &far),
                  MGP_STATUS_ERR_NOT_FOUND);
    EXPECT_STATUS("move(NaN pose)",
                  mgp_scene_move_obstacle(s, box, &(mgp_pose){{NAN, 0, 0}, {1, 0, 0, 0}}),
                  MGP_STATUS_ERR_NON_FINITE);
    EXPECT_STATUS("remove(unknown id)", mgp_scene_remove_obstacle(s, 77),
                  MGP_STATUS_ERR_NOT_FOUND);
    {
        uint32_t ids[1];
        EXPECT_STATUS("obstacle_ids(1)", mgp_scene_obstacle_ids(s, ids, 1, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("obstacle_ids needs 2", needed == 2);
        EXPECT_STATUS("obstacle_ids(NULL, 5)", mgp_scene_obstacle_ids(s, NULL, 5, &needed),
                      MGP_STATUS_ERR_NULL_ARGUMENT);
    }
    EXPECT_STATUS("remove(sphere)", mgp_scene_remove_obstacle(s, id), MGP_STATUS_OK);
    EXPECT_STATUS("remove(sphere again)", mgp_scene_remove_obstacle(s, id),
                  MGP_STATUS_ERR_NOT_FOUND);
    {
        mgp_pose p;
        EXPECT_STATUS("obstacle_pose(removed)", mgp_scene_obstacle_pose(s, id, &p),
                      MGP_STATUS_ERR_NOT_FOUND);
        EXPECT_STATUS("obstacle_pose(box)", mgp_scene_obstacle_pose(s, box, &p), MGP_STATUS_OK);
        EXPECT("obstacle_pose is the pose given", p.position.x == 3.0 && p.orientation.w == 1.0);
    }

    /* Distances. */
    {
        mgp_distance_result d, few[2];
        double bad[6];
        memcpy(bad, q, sizeof bad);
        EXPECT_STATUS("scene_distance(NULL robot)", mgp_scene_distance(s, NULL, q, 6, &d),
                      MGP_STATUS_ERR_NULL_ARGUMENT);
        EXPECT_STATUS("scene_distance(NULL scene)", mgp_scene_distance(NULL, r, q, 6, &d),
                      MGP_STATUS_ERR_NULL_ARGUMENT);
        EXPECT_STATUS("scene_distance(7 values)", mgp_scene_distance(s, r, q, 7, &d),
                      MGP_STATUS_ERR_DOF_MISMATCH);
        bad[4] = NAN;
        EXPECT_STATUS("scene_distance(NaN)", mgp_scene_distance(s, r, bad, 6, &d),
                      MGP_STATUS_ERR_NON_FINITE);
        bad[4] = 10.0;
        EXPECT_STATUS("scene_distance(out of limits)", mgp_scene_distance(s, r, bad, 6, &d),
                      MGP_STATUS_ERR_OUT_OF_LIMITS);
        EXPECT_STATUS("scene_distance(NULL out)", mgp_scene_distance(s, r, q, 6, NULL),
                      MGP_STATUS_ERR_NULL_ARGUMENT);
        EXPECT_STATUS("body_distances(2)", mgp_scene_body_distances(s, r, q, 6, few, 2, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("body_distances needs 8", needed == 8);
        EXPECT_STATUS("self_distance(out of limits)", mgp_robot_self_distance(r, bad, 6, &d),
                      MGP_STATUS_ERR_OUT_OF_LIMITS);
        EXPECT_STATUS("scene_distance ok", mgp_scene_distance(s, r, q, 6, &d), MGP_STATUS_OK);
        EXPECT("distance is positive", d.distance > 0 && d.other == box);
        EXPECT_STATUS("distance_shapes(NULL)",
                      mgp_distance_shapes(NULL, &IDENTITY, &sphere, &far, &d),
                      MGP_STATUS_ERR_NULL_ARGUMENT);
        {
            /* A sphere 1 m from a box face: 1 - 0.1 - 0.1 = 0.8. */
            mgp_pose at = {{1, 0, 0}, {1, 0, 0, 0}};
            EXPECT_STATUS("distance_shapes ok", mgp_distance_shapes(&sphere, &IDENTITY, &shape,
                                                                    &at, &d),
                          MGP_STATUS_OK);
            EXPECT("sphere-box distance is 0.8", fabs(d.distance - 0.8) < 1e-12);
        }
    }
    {
        /* An empty scene has nothing to compare. */
        mgp_distance_result d;
        EXPECT_STATUS("remove(box)", mgp_scene_remove_obstacle(s, box), MGP_STATUS_OK);
        EXPECT_STATUS("empty scene distance", mgp_scene_distance(s, r, q, 6, &d), MGP_STATUS_OK);
        EXPECT("empty scene distance is infinite", isinf(d.distance) && d.other == MGP_NO_ID);
    }
    mgp_scene_free(s);
}

static void test_handles(void) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    const double q[6] = {0, 0, 0, 0, 0, 0};
    mgp_pose tcp;
    size_t dof = 0;
    int not_a_handle = 0;
    char msg[256];

    EXPECT_STATUS("new puma560", mgp_robot_new_builtin("puma560", &r), MGP_STATUS_OK);
    EXPECT_STATUS("scene_new", mgp_scene_new(&s), MGP_STATUS_OK);
    EXPECT_STATUS("scene passed as robot", mgp_robot_dof((mgp_robot *)(void *)s, &dof),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT_STATUS("robot passed as scene", mgp_scene_obstacle_count((mgp_scene *)(void *)r, &dof),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT_STATUS("stack address as robot",
                  mgp_robot_dof((mgp_robot *)(void *)&not_a_handle, &dof),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT_STATUS("stack address for error message",
                  mgp_last_error_message(&not_a_handle, msg, sizeof msg, NULL),
                  MGP_STATUS_ERR_INVALID_HANDLE);

    /* Poisoning: an internal panic returns a status and poisons the handle. */
    EXPECT_STATUS("panic is caught", mgp_robot_test_panic(r), MGP_STATUS_ERR_PANIC);
    EXPECT_STATUS("poisoned handle", mgp_robot_fk(r, q, 6, &tcp), MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("poisoned handle in a two-handle call", mgp_scene_distance(s, r, q, 6, NULL),
                  MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("poisoned handle still has its message",
                  mgp_last_error_message(r, msg, sizeof msg, NULL), MGP_STATUS_OK);
    EXPECT("panic message", strstr(msg, "panic") != NULL);

    /* Freed handles. */
    mgp_robot_free(r);
    EXPECT_STATUS("freed robot", mgp_robot_dof(r, &dof), MGP_STATUS_ERR_INVALID_HANDLE);
    mgp_robot_free(r); /* detected and ignored */
    EXPECT("double free is ignored", 1);
    mgp_scene_free(s);
    EXPECT_STATUS("freed scene", mgp_scene_obstacle_count(s, &dof), MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT_STATUS("freed handle error message", mgp_last_error_message(NULL, msg, sizeof msg, NULL),
                  MGP_STATUS_OK);
    EXPECT("freed handle message", strstr(msg, "not a live handle") != NULL);
}

/* The PUMA 560 from its DH table and OPW parameters (robot-params.toml, as in the built-in
 * model), then description errors. */
static void test_desc(void) {
    const double deg = 3.14159265358979323846 / 180.0;
    const double a[6] = {0, 0.4318, 0.0203, 0, 0, 0};
    const double alpha[6] = {90, 0, -90, 90, -90, 0};
    const double d[6] = {0.67183, 0, 0.15005, 0.4318, 0, 0};
    const double lim[6] = {160, 110, 135, 266, 100, 266};
    mgp_dh_joint joints[9];
    mgp_opw_params opw = {0, 0.0203, -0.15005, 0.67183, 0.4318, 0.4318, 0,
                          {0, -90 * deg, 90 * deg, 0, 0, 0}, {1, -1, -1, 1, -1, 1}};
    mgp_robot_desc desc;
    mgp_robot *custom = NULL, *builtin = NULL;
    size_t i, needed = 0;
    for (i = 0; i < 6; i++) {
        joints[i] = (mgp_dh_joint){MGP_JOINT_REVOLUTE, a[i], alpha[i] * deg, d[i], 0, 1,
                                   -lim[i] * deg, lim[i] * deg};
    }
    EXPECT_STATUS("desc_init(NULL)", mgp_robot_desc_init(NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("desc_init", mgp_robot_desc_init(&desc), MGP_STATUS_OK);
    desc.name = "my puma";
    desc.joints = joints;
    desc.joint_count = 6;
    desc.opw = &opw;
    EXPECT_STATUS("new_desc(NULL desc)", mgp_robot_new_desc(NULL, &custom),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("new_desc(puma560)", mgp_robot_new_desc(&desc, &custom), MGP_STATUS_OK);
    EXPECT_STATUS("new puma560", mgp_robot_new_builtin("puma560", &builtin), MGP_STATUS_OK);
    {
        const double q[6] = {0.3, -0.7, 1.1, -2.1, 0.9, 2.6};
        mgp_pose pc, pb;
        double sol[6 * 64];
        char name[16];
        EXPECT_STATUS("desc fk", mgp_robot_fk(custom, q, 6, &pc), MGP_STATUS_OK);
        EXPECT_STATUS("builtin fk", mgp_robot_fk(builtin, q, 6, &pb), MGP_STATUS_OK);
        EXPECT("desc fk equals the built-in model",
               fabs(pc.position.x - pb.position.x) + fabs(pc.position.y - pb.position.y) +
                       fabs(pc.position.z - pb.position.z) < 1e-12);
        EXPECT_STATUS("desc ik", mgp_robot_ik(custom, &pc, NULL, 0, 0, sol, 6 * 64, &needed),
                      MGP_STATUS_OK);
        EXPECT("desc ik has solutions", needed >= 6 && needed % 6 == 0);
        EXPECT_STATUS("desc name", mgp_robot_name(custom, name, sizeof name, NULL), MGP_STATUS_OK);
        EXPECT("desc name copied", strcmp(name, "my puma") == 0);
    }
    mgp_robot_free(custom);
    mgp_robot_free(builtin);
    custom = NULL;

    /* A one-joint arm with a ball on its link: distances in closed form. */
    {
        mgp_dh_joint one = {MGP_JOINT_REVOLUTE, 0.5, 0, 0, 0, 1, -3, 3};
        mgp_link_part ball = {1, {MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0}, {{0, 0, 0}, {1, 0, 0, 0}}};
        mgp_shape obstacle = {MGP_SHAPE_SPHERE, 0.2, 0, {0, 0, 0}, NULL, 0};
        mgp_pose at = {{0, 2, 0}, {1, 0, 0, 0}};
        mgp_scene *s = NULL;
        mgp_distance_result dist;
        uint32_t id = 0;
        double q0 = 0.0, q90 = 1.5707963267948966;
        mgp_robot_desc_init(&desc);
        desc.joints = &one;
        desc.joint_count = 1;
        desc.parts = &ball;
        desc.part_count = 1;
        EXPECT_STATUS("new_desc(one joint)", mgp_robot_new_desc(&desc, &custom), MGP_STATUS_OK);
        EXPECT_STATUS("scene_new", mgp_scene_new(&s), MGP_STATUS_OK);
        EXPECT_STATUS("add", mgp_scene_add_obstacle(s, &obstacle, &at, &id), MGP_STATUS_OK);
        EXPECT_STATUS("distance at 0", mgp_scene_distance(s, custom, &q0, 1, &dist),
                      MGP_STATUS_OK);
        EXPECT("distance at 0 is sqrt(4.25) - 0.3",
               fabs(dist.distance - (sqrt(4.25) - 0.3)) < 1e-12 && dist.body == 1);
        EXPECT_STATUS("distance at 90", mgp_scene_distance(s, custom, &q90, 1, &dist),
                      MGP_STATUS_OK);
        EXPECT("distance at 90 deg is 1.2", fabs(dist.distance - 1.2) < 1e-12);
        EXPECT_STATUS("ik without opw", mgp_robot_ik(custom, &at, NULL, 0, 0, NULL, 0, NULL),
                      MGP_STATUS_ERR_NO_IK_SOLVER);
        mgp_scene_free(s);
        mgp_robot_free(custom);
        custom = NULL;
    }

    mgp_robot_desc_init(&desc);
    desc.joints = joints;
    desc.joint_count = 6;
    desc.convention = 7;
    EXPECT_STATUS("new_desc(unknown convention)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    desc.convention = MGP_DH_MODIFIED;
    desc.joint_count = 0;
    EXPECT_STATUS("new_desc(no joints)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    desc.joints = NULL;
    desc.joint_count = 6;
    EXPECT_STATUS("new_desc(NULL joints)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    desc.joints = joints;
    for (i = 6; i < 9; i++) joints[i] = joints[0];
    desc.joint_count = 9;
    EXPECT_STATUS("new_desc(9 joints)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    desc.joint_count = 6;
    joints[2].kind = 0;
    EXPECT_STATUS("new_desc(joint kind 0)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    joints[2].kind = MGP_JOINT_REVOLUTE;
    joints[2].sign = 0.5;
    EXPECT_STATUS("new_desc(sign 0.5)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    joints[2].sign = 1;
    joints[2].min = 1;
    joints[2].max = -1;
    EXPECT_STATUS("new_desc(min > max)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    joints[2].min = -1;
    joints[2].max = 1;
    joints[3].a = NAN;
    EXPECT_STATUS("new_desc(NaN length)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_NON_FINITE);
    joints[3].a = 0;
    {
        mgp_link_part part = {7, {MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0}, {{0, 0, 0}, {1, 0, 0, 0}}};
        desc.parts = &part;
        desc.part_count = 1;
        EXPECT_STATUS("new_desc(part body 7 of 8)", mgp_robot_new_desc(&desc, &custom),
                      MGP_STATUS_OK);
        mgp_robot_free(custom);
        custom = NULL;
        part.body = 8;
        EXPECT_STATUS("new_desc(part body 8 of 8)", mgp_robot_new_desc(&desc, &custom),
                      MGP_STATUS_ERR_INVALID_ARGUMENT);
        part.body = 2;
        part.shape.radius = -0.1;
        EXPECT_STATUS("new_desc(bad part shape)", mgp_robot_new_desc(&desc, &custom),
                      MGP_STATUS_ERR_INVALID_SHAPE);
        desc.parts = NULL;
        desc.part_count = 0;
    }
    desc.convention = MGP_DH_STANDARD;
    desc.opw = &opw;
    opw.c2 = 0.5; /* another robot than the chain */
    EXPECT_STATUS("new_desc(mismatched opw)", mgp_robot_new_desc(&desc, &custom),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT("out untouched by failed new_desc", custom == NULL);
}

/* Separate handles are independent: threads with their own robot and scene compute the same
 * distances as one thread does, at the same time. */
#define THREADS 4
typedef struct {
    double q1;
    double distance;
    int ok;
} job;

static double distance_at(double q1) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    mgp_shape ball = {MGP_SHAPE_SPHERE, 0.2, 0, {0, 0, 0}, NULL, 0};
    mgp_pose at = {{1.0, 0.3, 1.0}, {1, 0, 0, 0}};
    double q[6] = {0, -0.9, 1.2, 0.3, 0.8, -0.5};
    mgp_distance_result d;
    uint32_t id;
    double out = -1;
    int k;
    q[0] = q1;
    if (mgp_robot_new_builtin("kuka_kr16_2", &r) == MGP_STATUS_OK &&
        mgp_scene_new(&s) == MGP_STATUS_OK &&
        mgp_scene_add_obstacle(s, &ball, &at, &id) == MGP_STATUS_OK) {
        for (k = 0; k < 50; k++) {
            if (mgp_scene_distance(s, r, q, 6, &d) != MGP_STATUS_OK) break;
            if (k > 0 && d.distance != out) break;
            out = d.distance;
        }
        if (k < 50) out = -1;
    }
    mgp_scene_free(s);
    mgp_robot_free(r);
    return out;
}

static void *run_job(void *arg) {
    job *j = (job *)arg;
    j->distance = distance_at(j->q1);
    return NULL;
}

static void test_threads(void) {
    job jobs[THREADS];
    pthread_t threads[THREADS];
    int i, started = 1, same = 1;
    for (i = 0; i < THREADS; i++) {
        jobs[i].q1 = 0.1 * i;
        jobs[i].distance = -2;
    }
    for (i = 0; i < THREADS; i++) {
        if (pthread_create(&threads[i], NULL, run_job, &jobs[i]) != 0) started = 0;
    }
    for (i = 0; i < THREADS; i++) {
        if (started) pthread_join(threads[i], NULL);
    }
    EXPECT("threads started", started);
    for (i = 0; i < THREADS; i++) {
        same &= jobs[i].distance > 0 && jobs[i].distance == distance_at(jobs[i].q1);
    }
    EXPECT("threads with separate handles agree with one thread", same);
}

/* ---------------------------------------------------------------------------------------- */
/* The planner. */

#define PDOF 6
/* The PUMA 260 example of the Rust documentation: around a box in front of the arm. */
static const double P_START[PDOF] = {-1.0, 0.3, -2.4, 0.0, 0.3, 0.0};
static const double P_GOAL[PDOF] = {-0.7, 0.3, -2.4, 0.0, 0.5, 0.0};
/* Around the far side of the box: the straight move collides, so the grid search runs. */
static const double P_FAR[PDOF] = {1.0, 0.3, -2.4, 0.0, 0.5, 0.0};

static unsigned cancel_calls = 0;
static int cancel_at_once(void *userdata) {
    cancel_calls++;
    return userdata == &cancel_calls ? 1 : 0;
}

static int same_q(const double *a, const double *b, size_t n) {
    size_t j;
    for (j = 0; j < n; j++) {
        if (a[j] != b[j]) return 0;
    }
    return 1;
}

static void test_planner_config(mgp_robot *r, mgp_scene *s) {
    mgp_planner_config c = mgp_planner_config_default();
    mgp_planner *p = (mgp_planner *)&passed; /* sentinel */
    const double steps6[6] = {0.02, 0.02, 0.02, 0.05, 0.05, 0.05};
    const double steps5[5] = {0.02, 0.02, 0.02, 0.05, 0.05};
    double bad_steps[6];
    size_t size = 0, align = 0;
    char msg[256];

    EXPECT("config defaults", c.max_step == 0.01 && c.weight == 0.99 &&
                                  c.mode == MGP_SEARCH_FORWARD && c.flags == 0 &&
                                  c.joint_steps == NULL && c.max_expansions == 0 &&
                                  c.cancel == NULL && c.memory_bytes > 0);
    EXPECT_STATUS("planner_new(NULL robot)", mgp_planner_new(NULL, s, &c, &p),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("planner_new(NULL scene)", mgp_planner_new(r, NULL, &c, &p),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    {
        mgp_planner *d = NULL;
        EXPECT_STATUS("planner_new(NULL config) takes the defaults", mgp_planner_new(r, s, NULL, &d),
                      MGP_STATUS_OK);
        mgp_planner_free(d);
    }
    EXPECT_STATUS("planner_new(NULL out)", mgp_planner_new(r, s, &c, NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("planner_new(scene as robot)",
                  mgp_planner_new((mgp_robot *)(void *)s, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    c.weight = NAN;
    EXPECT_STATUS("config weight NaN", mgp_planner_new(r, s, &c, &p), MGP_STATUS_ERR_NON_FINITE);
    c.weight = 1.5;
    EXPECT_STATUS("config weight 1.5", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    EXPECT_STATUS("config error message", mgp_last_error_message(NULL, msg, sizeof msg, NULL),
                  MGP_STATUS_OK);
    EXPECT("config error names the weight", strstr(msg, "weight") != NULL);
    c = mgp_planner_config_default();
    c.mode = 0;
    EXPECT_STATUS("config mode 0", mgp_planner_new(r, s, &c, &p), MGP_STATUS_ERR_INVALID_CONFIG);
    c.mode = 99;
    EXPECT_STATUS("config mode 99", mgp_planner_new(r, s, &c, &p), MGP_STATUS_ERR_INVALID_CONFIG);
    c = mgp_planner_config_default();
    c.flags = 0x100;
    EXPECT_STATUS("config unknown flags", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    c = mgp_planner_config_default();
    c.max_step = 0;
    EXPECT_STATUS("config max_step 0", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    c.max_step = -0.01;
    EXPECT_STATUS("config max_step < 0", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    c.max_step = INFINITY;
    EXPECT_STATUS("config max_step inf", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_NON_FINITE);
    c.max_step = 1e-7; /* more than 65535 steps per joint */
    EXPECT_STATUS("config grid too fine", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    c = mgp_planner_config_default();
    c.joint_steps = steps5;
    c.joint_steps_len = 5;
    EXPECT_STATUS("config 5 joint steps", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    c.joint_steps = NULL;
    c.joint_steps_len = 6;
    EXPECT_STATUS("config NULL joint steps", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    memcpy(bad_steps, steps6, sizeof bad_steps);
    bad_steps[3] = 0;
    c.joint_steps = bad_steps;
    EXPECT_STATUS("config joint step 0", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    bad_steps[3] = NAN;
    EXPECT_STATUS("config joint step NaN", mgp_planner_new(r, s, &c, &p),
                  MGP_STATUS_ERR_NON_FINITE);
    EXPECT("planner out untouched on failure", p == (mgp_planner *)&passed);

    c = mgp_planner_config_default();
    EXPECT_STATUS("mem_size(NULL config) takes the defaults",
                  mgp_planner_mem_size(NULL, &size, &align), MGP_STATUS_OK);
    EXPECT_STATUS("mem_size(NULL size)", mgp_planner_mem_size(&c, NULL, &align),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mem_size ok", mgp_planner_mem_size(&c, &size, &align), MGP_STATUS_OK);
    EXPECT("mem_size covers the block", size > c.memory_bytes && align >= 8 &&
                                            (align & (align - 1)) == 0);
    c.max_path_len = 0;
    EXPECT_STATUS("mem_size(max_path_len 0)", mgp_planner_mem_size(&c, &size, &align),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    c = mgp_planner_config_default();
    c.memory_bytes = SIZE_MAX;
    EXPECT_STATUS("mem_size overflow", mgp_planner_mem_size(&c, &size, &align),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    c = mgp_planner_config_default();
    c.joint_steps = steps6;
    c.joint_steps_len = 6;
    EXPECT_STATUS("planner_new(joint steps)", mgp_planner_new(r, s, &c, &p), MGP_STATUS_OK);
    if (p != (mgp_planner *)&passed) {
        mgp_plan_stats st;
        double path[6 * 4096];
        size_t needed = 0;
        EXPECT_STATUS("plan with joint steps",
                      mgp_plan(p, P_START, 6, P_GOAL, 6, path, 6 * 4096, &needed),
                      MGP_STATUS_OK);
        EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
        EXPECT("stats report the joint steps", same_q(st.joint_steps, steps6, 6) && st.dof == 6);
        mgp_planner_free(p);
    }
}

static void test_planner_plan(mgp_robot *r, mgp_scene *s) {
    mgp_planner_config c = mgp_planner_config_default();
    mgp_planner *p = NULL;
    static double path[6 * 4096];
    double few[6] = {7, 7, 7, 7, 7, 7}, bad[6], two[12], many[6 * 65];
    size_t needed = 0, n = 0, i;
    mgp_plan_stats st;
    char msg[256];
    c.memory_bytes = 4u << 20;
    EXPECT_STATUS("planner_new", mgp_planner_new(r, s, &c, &p), MGP_STATUS_OK);
    if (p == NULL) return;

    EXPECT_STATUS("plan(NULL planner)", mgp_plan(NULL, P_START, 6, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("plan(robot as planner)",
                  mgp_plan((mgp_planner *)(void *)r, P_START, 6, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT_STATUS("plan(NULL starts)", mgp_plan(p, NULL, 6, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("plan(NULL goals)", mgp_plan(p, P_START, 6, NULL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("plan(no starts)", mgp_plan(p, NULL, 0, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    EXPECT_STATUS("plan(start of 5)", mgp_plan(p, P_START, 5, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    EXPECT_STATUS("plan(goals of 7)", mgp_plan(p, P_START, 6, two, 7, path, 0, &needed),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    for (i = 0; i < 65; i++) memcpy(&many[6 * i], P_GOAL, sizeof P_GOAL);
    EXPECT_STATUS("plan(65 goals)", mgp_plan(p, P_START, 6, many, 6 * 65, path, 0, &needed),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    memcpy(bad, P_START, sizeof bad);
    bad[3] = NAN;
    EXPECT_STATUS("plan(NaN start)", mgp_plan(p, bad, 6, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_NON_FINITE);
    memcpy(bad, P_GOAL, sizeof bad);
    bad[0] = -INFINITY;
    EXPECT_STATUS("plan(inf goal)", mgp_plan(p, P_START, 6, bad, 6, path, 0, &needed),
                  MGP_STATUS_ERR_NON_FINITE);
    memcpy(bad, P_GOAL, sizeof bad);
    bad[2] = 4.0;
    EXPECT_STATUS("plan(out-of-limit goal)", mgp_plan(p, P_START, 6, bad, 6, path, 0, &needed),
                  MGP_STATUS_ERR_OUT_OF_LIMITS);
    EXPECT_STATUS("out-of-limit message", mgp_last_error_message(p, msg, sizeof msg, NULL),
                  MGP_STATUS_OK);
    EXPECT("out-of-limit message names goal and joint",
           strstr(msg, "goal 0") != NULL && strstr(msg, "joint 3") != NULL);
    EXPECT_STATUS("stats after an error", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("stats carry the error status",
           st.status == MGP_STATUS_ERR_OUT_OF_LIMITS && st.path_len == 0 &&
               st.start_index == MGP_NO_INDEX);
    EXPECT_STATUS("stats(NULL)", mgp_planner_stats(p, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("path before any success", mgp_planner_path(p, path, 0, &needed),
                  MGP_STATUS_OK);
    EXPECT("no path before any success", needed == 0);

    EXPECT_STATUS("plan(NULL path, 12)", mgp_plan(p, P_START, 6, P_GOAL, 6, NULL, 12, &needed),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    /* Too small a buffer: the size is reported, the buffer untouched, the path kept. */
    needed = 0;
    EXPECT_STATUS("plan(buffer of 6)", mgp_plan(p, P_START, 6, P_FAR, 6, few, 6, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT("plan reports the size needed", needed > 6 && needed % 6 == 0);
    EXPECT("plan buffer untouched", few[0] == 7 && few[5] == 7);
    EXPECT_STATUS("planner_path(exact)", mgp_planner_path(p, path, needed, &n), MGP_STATUS_OK);
    EXPECT("planner_path size", n == needed);
    EXPECT_STATUS("planner_path(too small)", mgp_planner_path(p, few, 6, &n),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT("path ends are the start and the goal",
           same_q(path, P_START, 6) && same_q(&path[needed - 6], P_FAR, 6));
    EXPECT_STATUS("stats after a success", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("stats of a found path",
           st.status == MGP_STATUS_ERR_BUFFER_TOO_SMALL && st.path_len * 6 == needed &&
               st.start_index == 0 && st.goal_index == 0 && st.expanded > 0 &&
               st.generated >= st.expanded && st.distance_computed > 0 &&
               st.bytes_used > 0 && st.bytes_used <= st.bytes_capacity &&
               st.nodes_used <= st.node_capacity && st.reached_by == MGP_REACHED_FORWARD &&
               st.path_length > 0);

    /* Every move between consecutive configurations stays collision-free: sampled check. */
    {
        size_t k, colliding = 0;
        for (i = 0; i + 1 < needed / 6; i++) {
            for (k = 0; k < 4; k++) {
                double q[6];
                size_t j;
                mgp_distance_result d;
                for (j = 0; j < 6; j++) {
                    q[j] = path[6 * i + j] + (path[6 * i + 6 + j] - path[6 * i + j]) * k / 4.0;
                }
                if (mgp_scene_distance(s, r, q, 6, &d) != MGP_STATUS_OK || d.colliding) {
                    colliding++;
                }
            }
        }
        EXPECT("path is collision-free at every sample", colliding == 0);
    }

    /* Several starts and goals: the path begins at one of the starts and ends at a goal. */
    memcpy(two, P_START, sizeof P_START);
    memcpy(&two[6], P_START, sizeof P_START);
    two[6] = -1.1;
    EXPECT_STATUS("plan(two starts)", mgp_plan(p, two, 12, P_GOAL, 6, path, 6 * 4096, &needed),
                  MGP_STATUS_OK);
    EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("path starts at the start it names",
           st.start_index < 2 && same_q(path, &two[6 * st.start_index], 6));
    mgp_planner_free(p);

    /* Every search mode, and shortcuts. */
    {
        const uint32_t modes[4] = {MGP_SEARCH_FORWARD, MGP_SEARCH_BACKWARD,
                                   MGP_SEARCH_BIDIRECTIONAL_ONE_LIST,
                                   MGP_SEARCH_BIDIRECTIONAL_TWO_LISTS};
        int ok = 1;
        size_t grid_len = 0;
        double shortcut_length = 0;
        for (i = 0; i < 4; i++) {
            c = mgp_planner_config_default();
            c.memory_bytes = 4u << 20;
            c.mode = modes[i];
            p = NULL;
            if (mgp_planner_new(r, s, &c, &p) != MGP_STATUS_OK ||
                mgp_plan(p, P_START, 6, P_FAR, 6, path, 6 * 4096, &needed) != MGP_STATUS_OK ||
                !same_q(path, P_START, 6) || !same_q(&path[needed - 6], P_FAR, 6)) {
                ok = 0;
            }
            mgp_planner_free(p);
        }
        EXPECT("every search mode finds the path", ok);
        c = mgp_planner_config_default();
        c.memory_bytes = 4u << 20;
        c.flags = MGP_PLANNER_SHORTCUT;
        p = NULL;
        EXPECT_STATUS("planner_new(shortcut)", mgp_planner_new(r, s, &c, &p), MGP_STATUS_OK);
        EXPECT_STATUS("plan(shortcut)", mgp_plan(p, P_START, 6, P_FAR, 6, path, 6 * 4096, &needed),
                      MGP_STATUS_OK);
        EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
        grid_len = st.grid_path_len;
        EXPECT("shortcut path is not longer and keeps its ends",
               st.path_len <= grid_len && st.path_len >= 2 && same_q(path, P_START, 6) &&
                   same_q(&path[needed - 6], P_FAR, 6));
        shortcut_length = st.path_length;
        mgp_planner_free(p);
        c.flags = MGP_PLANNER_SHORTCUT | MGP_PLANNER_TIGHTEN;
        p = NULL;
        EXPECT_STATUS("planner_new(shortcut, tighten)", mgp_planner_new(r, s, &c, &p),
                      MGP_STATUS_OK);
        EXPECT_STATUS("plan(shortcut, tighten)",
                      mgp_plan(p, P_START, 6, P_FAR, 6, path, 6 * 4096, &needed), MGP_STATUS_OK);
        EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
        EXPECT("tightened path is not longer than the shortcut one and keeps its ends",
               st.path_length <= shortcut_length && same_q(path, P_START, 6) &&
                   same_q(&path[needed - 6], P_FAR, 6));
        mgp_planner_free(p);
        c.flags = MGP_PLANNER_TIGHTEN << 1;
        p = NULL;
        EXPECT_STATUS("planner_new(unknown flag)", mgp_planner_new(r, s, &c, &p),
                      MGP_STATUS_ERR_INVALID_CONFIG);
        EXPECT("no planner on failure", p == NULL);
    }
}

/* A one-joint arm (a ball at 0.5 m) with a ball obstacle on the circle at q = 0: from q = -1 to
 * q = +1 every path crosses q = 0 (the joint does not wrap), so there is none. */
static void test_planner_outcomes(mgp_robot *puma, mgp_scene *puma_scene) {
    mgp_dh_joint one = {MGP_JOINT_REVOLUTE, 0.5, 0, 0, 0, 1, -3, 3};
    mgp_link_part ball = {1, {MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0},
                          {{0, 0, 0}, {1, 0, 0, 0}}};
    mgp_shape blocker = {MGP_SHAPE_SPHERE, 0.1, 0, {0, 0, 0}, NULL, 0};
    mgp_pose on_circle = {{0.5, 0, 0}, {1, 0, 0, 0}};
    mgp_robot_desc desc;
    mgp_robot *arm = NULL;
    mgp_scene *s = NULL;
    mgp_planner *p = NULL;
    mgp_planner_config c = mgp_planner_config_default();
    mgp_plan_stats st;
    static double path[4096 * 6];
    size_t needed = 99, i;
    uint32_t id = 0;
    double q_neg = -1.0, q_pos = 1.0, q_far = -2.0, q_zero = 0.0;
    mgp_robot_desc_init(&desc);
    desc.joints = &one;
    desc.joint_count = 1;
    desc.parts = &ball;
    desc.part_count = 1;
    EXPECT_STATUS("one-joint arm", mgp_robot_new_desc(&desc, &arm), MGP_STATUS_OK);
    EXPECT_STATUS("scene", mgp_scene_new(&s), MGP_STATUS_OK);
    EXPECT_STATUS("blocker", mgp_scene_add_obstacle(s, &blocker, &on_circle, &id), MGP_STATUS_OK);
    EXPECT_STATUS("planner for the arm", mgp_planner_new(arm, s, &c, &p), MGP_STATUS_OK);
    if (p == NULL) return;
    EXPECT_STATUS("no path across the blocker", mgp_plan(p, &q_neg, 1, &q_pos, 1, path, 4096,
                                                        &needed),
                  MGP_STATUS_NO_PATH);
    EXPECT("no path: needed is 0", needed == 0);
    EXPECT_STATUS("stats of no path", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("no path: the start side was searched",
           st.status == MGP_STATUS_NO_PATH && st.expanded > 0 && st.path_len == 0 &&
               st.goal_index == MGP_NO_INDEX);
    EXPECT_STATUS("start in collision", mgp_plan(p, &q_zero, 1, &q_pos, 1, path, 4096, &needed),
                  MGP_STATUS_START_IN_COLLISION);
    EXPECT_STATUS("goal in collision", mgp_plan(p, &q_neg, 1, &q_zero, 1, path, 4096, &needed),
                  MGP_STATUS_GOAL_IN_COLLISION);
    {
        /* The message names what touches: the arm's link (body 1) and the blocker (0). */
        char msg[512];
        EXPECT_STATUS("goal collision message", mgp_last_error_message(p, msg, sizeof msg, NULL),
                      MGP_STATUS_OK);
        EXPECT("goal collision names the bodies", strstr(msg, "link 1 touches obstacle 0") != NULL);
    }
    EXPECT_STATUS("path on the free side", mgp_plan(p, &q_neg, 1, &q_far, 1, path, 4096, &needed),
                  MGP_STATUS_OK);
    {
        /* The ends join the nearest grid nodes (within one step); the grid part is monotone. */
        int monotone = needed >= 2 && path[0] == -1.0 && path[needed - 1] == -2.0;
        EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
        for (i = 0; i < needed; i++) {
            monotone &= path[i] >= -2.0 - st.joint_steps[0] && path[i] <= -1.0 + st.joint_steps[0];
        }
        for (i = 1; i + 2 < needed; i++) monotone &= path[i + 1] < path[i];
        EXPECT("one-joint path runs from -1 to -2 without detours", monotone);
    }
    /* The blocker moved away (between plans): now the path across exists. */
    EXPECT_STATUS("move the blocker", mgp_scene_move_obstacle(s, id, &(mgp_pose){{0, 0, 3}, {1, 0, 0, 0}}),
                  MGP_STATUS_OK);
    EXPECT_STATUS("path after the move", mgp_plan(p, &q_neg, 1, &q_pos, 1, path, 4096, &needed),
                  MGP_STATUS_OK);
    EXPECT("path after the move crosses q = 0", needed >= 2 && path[needed - 1] == 1.0);
    mgp_planner_free(p);

    /* The scene and the robot freed before the planner: the planner holds both, so it plans
     * as before; their handles are invalid at once. */
    p = NULL;
    EXPECT_STATUS("planner again", mgp_planner_new(arm, s, &c, &p), MGP_STATUS_OK);
    {
        size_t needed_before = 0;
        mgp_status before = mgp_plan(p, &q_neg, 1, &q_far, 1, path, 4096, &needed_before);
        mgp_scene_free(s);
        mgp_robot_free(arm);
        EXPECT_STATUS("plan with a freed scene and robot",
                      mgp_plan(p, &q_neg, 1, &q_far, 1, path, 4096, &needed), before);
        EXPECT("the same path", needed == needed_before);
        EXPECT_STATUS("the freed scene's handle", mgp_scene_move_obstacle(s, id, &(mgp_pose){{0, 0, 3}, {1, 0, 0, 0}}),
                      MGP_STATUS_ERR_INVALID_HANDLE);
        size_t dof = 0;
        EXPECT_STATUS("the freed robot's handle", mgp_robot_dof(arm, &dof), MGP_STATUS_ERR_INVALID_HANDLE);
    }
    mgp_planner_free(p); /* frees the robot and the scene (valgrind and ASan check) */

    /* Budget, memory and cancel on the PUMA task. */
    c = mgp_planner_config_default();
    c.max_expansions = 1;
    p = NULL;
    EXPECT_STATUS("planner(max_expansions 1)", mgp_planner_new(puma, puma_scene, &c, &p),
                  MGP_STATUS_OK);
    EXPECT_STATUS("budget exhausted",
                  mgp_plan(p, P_START, 6, P_FAR, 6, path, 4096 * 6, &needed),
                  MGP_STATUS_BUDGET_EXHAUSTED);
    EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("budget: one expansion", st.expanded <= 1 && st.status == MGP_STATUS_BUDGET_EXHAUSTED);
    mgp_planner_free(p);

    c = mgp_planner_config_default();
    c.memory_bytes = 2048; /* a tiny block */
    p = NULL;
    EXPECT_STATUS("planner(2 KiB block)", mgp_planner_new(puma, puma_scene, &c, &p),
                  MGP_STATUS_OK);
    EXPECT_STATUS("out of memory", mgp_plan(p, P_START, 6, P_FAR, 6, path, 4096 * 6, &needed),
                  MGP_STATUS_OUT_OF_MEMORY);
    EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("out of memory: the block is full",
           st.status == MGP_STATUS_OUT_OF_MEMORY && st.bytes_capacity <= 2048 &&
               st.nodes_used == st.node_capacity);
    mgp_planner_free(p);
    c.memory_bytes = 0;
    p = NULL;
    EXPECT_STATUS("planner(empty block)", mgp_planner_new(puma, puma_scene, &c, &p),
                  MGP_STATUS_OK);
    EXPECT_STATUS("out of memory (empty block)",
                  mgp_plan(p, P_START, 6, P_FAR, 6, path, 4096 * 6, &needed),
                  MGP_STATUS_OUT_OF_MEMORY);
    mgp_planner_free(p);

    c = mgp_planner_config_default();
    c.cancel = cancel_at_once;
    c.cancel_userdata = &cancel_calls;
    p = NULL;
    cancel_calls = 0;
    EXPECT_STATUS("planner(cancel)", mgp_planner_new(puma, puma_scene, &c, &p), MGP_STATUS_OK);
    {
        double far_goal[6];
        memcpy(far_goal, P_GOAL, sizeof far_goal);
        far_goal[0] = 1.0; /* around the far side: many expansions */
        EXPECT_STATUS("cancelled", mgp_plan(p, P_START, 6, far_goal, 6, path, 4096 * 6, &needed),
                      MGP_STATUS_CANCELLED);
        EXPECT("the callback was asked once with its userdata", cancel_calls == 1);
        EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
        EXPECT("cancelled: stats", st.status == MGP_STATUS_CANCELLED && st.path_len == 0 &&
                                       st.expanded <= 64);
    }
    mgp_planner_free(p);
}

static void test_planner_memory(mgp_robot *r, mgp_scene *s) {
    static union {
        uint64_t words[(5u << 20) / 8];
        double d;
    } mem;
    mgp_planner_config c = mgp_planner_config_default();
    mgp_planner *p = NULL;
    size_t size = 0, align = 0, needed = 0;
    static double path[6 * 4096];
    mgp_plan_stats st;
    uint32_t id = 0;
    c.memory_bytes = 4u << 20;
    c.max_obstacles = 2;
    c.max_path_len = 4096;
    EXPECT_STATUS("mem_size", mgp_planner_mem_size(&c, &size, &align), MGP_STATUS_OK);
    EXPECT("fits the test buffer", size <= sizeof mem && align <= 8);
    EXPECT_STATUS("init(NULL mem)", mgp_planner_init(NULL, size, r, s, &c, &p),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("init(misaligned)",
                  mgp_planner_init((char *)&mem + 1, sizeof mem - 1, r, s, &c, &p),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT_STATUS("init(one byte short)", mgp_planner_init(&mem, size - 1, r, s, &c, &p),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT_STATUS("init(NULL robot)", mgp_planner_init(&mem, size, NULL, s, &c, &p),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT("init out untouched", p == NULL);
    EXPECT_STATUS("init(exact size)", mgp_planner_init(&mem, size, r, s, &c, &p), MGP_STATUS_OK);
    EXPECT_STATUS("plan in caller memory",
                  mgp_plan(p, P_START, 6, P_FAR, 6, path, 6 * 4096, &needed), MGP_STATUS_OK);
    EXPECT("fixed-memory path ends", same_q(path, P_START, 6) && same_q(&path[needed - 6], P_FAR, 6));
    {
        /* The same search on the heap gives the same path. */
        mgp_planner *h = NULL;
        static double heap_path[6 * 4096];
        size_t heap_needed = 0;
        EXPECT_STATUS("heap planner", mgp_planner_new(r, s, &c, &h), MGP_STATUS_OK);
        EXPECT_STATUS("heap plan",
                      mgp_plan(h, P_START, 6, P_FAR, 6, heap_path, 6 * 4096, &heap_needed),
                      MGP_STATUS_OK);
        EXPECT("fixed and heap planners agree",
               heap_needed == needed && memcmp(heap_path, path, needed * sizeof(double)) == 0);
        mgp_planner_free(h);
    }
    /* Capacities: more obstacles than max_obstacles, a path longer than max_path_len. */
    {
        mgp_shape far_ball = {MGP_SHAPE_SPHERE, 0.01, 0, {0, 0, 0}, NULL, 0};
        mgp_pose far = {{5, 5, 5}, {1, 0, 0, 0}};
        uint32_t id2 = 0;
        EXPECT_STATUS("add a second obstacle", mgp_scene_add_obstacle(s, &far_ball, &far, &id),
                      MGP_STATUS_OK);
        EXPECT_STATUS("plan(2 obstacles, room for 2)",
                      mgp_plan(p, P_START, 6, P_GOAL, 6, path, 6 * 4096, &needed),
                      MGP_STATUS_OK);
        EXPECT_STATUS("add a third obstacle", mgp_scene_add_obstacle(s, &far_ball, &far, &id2),
                      MGP_STATUS_OK);
        EXPECT_STATUS("plan(3 obstacles, room for 2)",
                      mgp_plan(p, P_START, 6, P_GOAL, 6, path, 6 * 4096, &needed),
                      MGP_STATUS_ERR_CAPACITY);
        EXPECT_STATUS("remove them", mgp_scene_remove_obstacle(s, id), MGP_STATUS_OK);
        EXPECT_STATUS("remove them", mgp_scene_remove_obstacle(s, id2), MGP_STATUS_OK);
    }
    mgp_planner_deinit(p);
    EXPECT_STATUS("deinit'ed planner", mgp_plan(p, P_START, 6, P_GOAL, 6, path, 0, &needed),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    mgp_planner_deinit(p); /* detected and ignored */
    mgp_planner_deinit(NULL);
    c.max_path_len = 1; /* every path has at least 2 configurations */
    p = NULL;
    EXPECT_STATUS("mem_size(1 path entry)", mgp_planner_mem_size(&c, &size, &align),
                  MGP_STATUS_OK);
    EXPECT_STATUS("init(1 path entry)", mgp_planner_init(&mem, size, r, s, &c, &p),
                  MGP_STATUS_OK);
    EXPECT_STATUS("plan(path longer than max_path_len)",
                  mgp_plan(p, P_START, 6, P_FAR, 6, path, 6 * 4096, &needed),
                  MGP_STATUS_ERR_CAPACITY);
    EXPECT_STATUS("stats", mgp_planner_stats(p, &st), MGP_STATUS_OK);
    EXPECT("capacity: the search's counters and the size needed",
           st.status == MGP_STATUS_ERR_CAPACITY && st.expanded > 0 && st.grid_path_len >= 2 &&
               st.path_len == 0);
    mgp_planner_free(p); /* free releases init'ed planners too */
    EXPECT_STATUS("freed init'ed planner", mgp_planner_stats(p, &st),
                  MGP_STATUS_ERR_INVALID_HANDLE);
}

static void test_planner_handles(void) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    mgp_planner *p = NULL, *q = NULL;
    mgp_planner_config c = mgp_planner_config_default();
    mgp_plan_stats st;
    double path[6];
    size_t needed = 0;
    char msg[256];
    c.memory_bytes = 1u << 20;
    EXPECT_STATUS("puma260", mgp_robot_new_builtin("puma260", &r), MGP_STATUS_OK);
    EXPECT_STATUS("scene", mgp_scene_new(&s), MGP_STATUS_OK);
    EXPECT_STATUS("planner", mgp_planner_new(r, s, &c, &p), MGP_STATUS_OK);
    EXPECT_STATUS("second planner", mgp_planner_new(r, s, &c, &q), MGP_STATUS_OK);
    EXPECT_STATUS("planner passed as scene", mgp_scene_obstacle_count((mgp_scene *)(void *)p, &needed),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    EXPECT_STATUS("planner panic is caught", mgp_planner_test_panic(p), MGP_STATUS_ERR_PANIC);
    EXPECT_STATUS("poisoned planner", mgp_plan(p, P_START, 6, P_GOAL, 6, path, 6, &needed),
                  MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("poisoned planner stats", mgp_planner_stats(p, &st), MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("poisoned planner message", mgp_last_error_message(p, msg, sizeof msg, NULL),
                  MGP_STATUS_OK);
    EXPECT("poisoned planner message says panic", strstr(msg, "panic") != NULL);
    EXPECT_STATUS("other planner unaffected", mgp_plan(q, P_START, 6, P_GOAL, 6, NULL, 0, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT_STATUS("poison the robot", mgp_robot_test_panic(r), MGP_STATUS_ERR_PANIC);
    EXPECT_STATUS("plan with a poisoned robot", mgp_plan(q, P_START, 6, P_GOAL, 6, NULL, 0, &needed),
                  MGP_STATUS_ERR_POISONED);
    mgp_planner_free(p);
    mgp_planner_free(p); /* detected and ignored */
    mgp_planner_free(NULL);
    EXPECT_STATUS("freed planner", mgp_planner_stats(p, &st), MGP_STATUS_ERR_INVALID_HANDLE);
    mgp_planner_free(q);
    mgp_scene_free(s);
    mgp_robot_free(r);
}

static void test_planner(void) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    const mgp_shape wall = {MGP_SHAPE_BOX, 0, 0, {0.12, 0.04, 0.2}, NULL, 0};
    const mgp_pose wall_at = {{0.42, 0.0, 0.1}, {1, 0, 0, 0}};
    uint32_t id = 0;
    if (mgp_robot_new_builtin("puma260", &r) != MGP_STATUS_OK || mgp_scene_new(&s) != MGP_STATUS_OK ||
        mgp_scene_add_obstacle(s, &wall, &wall_at, &id) != MGP_STATUS_OK) {
        EXPECT("planner setup", 0);
        return;
    }
    test_planner_config(r, s);
    test_planner_plan(r, s);
    test_planner_outcomes(r, s);
    test_planner_memory(r, s);
    mgp_scene_free(s);
    mgp_robot_free(r);
    test_planner_handles();
}

/* ---------------------------------------------------------------------------------------- */
/* Multi-goal planning (mgp_mtp_*) and scene files (mgp_scene_file_*). */

static int stop_at_once(const mgp_mtp_progress *p, void *userdata) {
    unsigned *calls = (unsigned *)userdata;
    (*calls)++;
    return p->runs >= 1;
}

/* A goal of one configuration. */
static mgp_mtp_goal config_goal(const double *q, size_t len) {
    mgp_mtp_goal g;
    memset(&g, 0, sizeof g);
    g.kind = MGP_GOAL_CONFIGURATIONS;
    g.pose = IDENTITY;
    g.configurations = q;
    g.configurations_len = len;
    return g;
}

static mgp_mtp_goal pose_goal(mgp_pose p) {
    mgp_mtp_goal g;
    memset(&g, 0, sizeof g);
    g.kind = MGP_GOAL_POSE;
    g.pose = p;
    return g;
}

static mgp_mtp_problem problem_of(const double *start, size_t start_len, const mgp_mtp_goal *goals,
                                  size_t n) {
    mgp_mtp_problem p;
    p.task = MGP_MTP_SEQUENCE;
    p.start = start;
    p.start_len = start_len;
    p.goals = goals;
    p.goals_len = n;
    p.final_goal = NULL;
    return p;
}

static void test_mtp_create(mgp_robot *r, mgp_scene *s, const mgp_mtp_config *c) {
    mgp_mtp *m = (mgp_mtp *)&passed; /* sentinel: untouched on failure */
    mgp_mtp_goal goals[2];
    mgp_mtp_problem pr;
    mgp_mtp_config bad_c;
    double nan_q[PDOF], out_q[PDOF];
    mgp_pose nan_pose = IDENTITY, skew = IDENTITY;
    char msg[256];
    goals[0] = config_goal(P_GOAL, PDOF);
    goals[1] = config_goal(P_FAR, PDOF);
    pr = problem_of(P_START, PDOF, goals, 2);

    EXPECT_STATUS("mtp_new(NULL robot)", mgp_mtp_new(NULL, s, c, &pr, &m),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_new(NULL scene)", mgp_mtp_new(r, NULL, c, &pr, &m),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_new(NULL config)", mgp_mtp_new(r, s, NULL, &pr, &m),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_new(NULL problem)", mgp_mtp_new(r, s, c, NULL, &m),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_new(NULL out)", mgp_mtp_new(r, s, c, &pr, NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_new(scene as robot)",
                  mgp_mtp_new((mgp_robot *)(void *)s, s, c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    pr.goals = NULL;
    EXPECT_STATUS("mtp_new(NULL goals, 2)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    pr.goals_len = 0;
    EXPECT_STATUS("mtp_new(empty goal set)", mgp_mtp_new(r, s, c, &pr, &m), MGP_STATUS_NO_GOALS);
    pr = problem_of(P_START, 5, goals, 2);
    EXPECT_STATUS("mtp_new(start of 5 values)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    goals[1] = config_goal(P_FAR, 5);
    pr = problem_of(P_START, PDOF, goals, 2);
    EXPECT_STATUS("mtp_new(goal of 5 values)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_DOF_MISMATCH);
    EXPECT_STATUS("goal DOF message", mgp_last_error_message(NULL, msg, sizeof msg, NULL),
                  MGP_STATUS_OK);
    EXPECT("goal DOF message names the goal", strstr(msg, "goal") != NULL);
    memcpy(nan_q, P_FAR, sizeof nan_q);
    nan_q[2] = NAN;
    goals[1] = config_goal(nan_q, PDOF);
    EXPECT_STATUS("mtp_new(NaN configuration)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_NON_FINITE);
    nan_pose.position.y = NAN;
    goals[1] = pose_goal(nan_pose);
    EXPECT_STATUS("mtp_new(NaN pose)", mgp_mtp_new(r, s, c, &pr, &m), MGP_STATUS_ERR_NON_FINITE);
    skew.orientation.w = 0.5;
    goals[1] = pose_goal(skew);
    EXPECT_STATUS("mtp_new(non-unit quaternion)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    goals[1] = config_goal(P_FAR, PDOF);
    goals[1].kind = 7;
    EXPECT_STATUS("mtp_new(unknown goal kind)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    goals[1] = config_goal(P_FAR, PDOF);
    pr = problem_of(nan_q, PDOF, goals, 2);
    EXPECT_STATUS("mtp_new(NaN start)", mgp_mtp_new(r, s, c, &pr, &m), MGP_STATUS_ERR_NON_FINITE);
    memcpy(out_q, P_START, sizeof out_q);
    out_q[1] = 10.0;
    pr = problem_of(out_q, PDOF, goals, 2);
    EXPECT_STATUS("mtp_new(start outside the limits)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_OUT_OF_LIMITS);
    pr = problem_of(P_START, PDOF, goals, 2);
    pr.task = 9;
    EXPECT_STATUS("mtp_new(unknown task)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    pr.task = MGP_MTP_TOUR;
    pr.final_goal = &goals[0];
    EXPECT_STATUS("mtp_new(tour with a final goal)", mgp_mtp_new(r, s, c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    pr = problem_of(P_START, PDOF, goals, 2);
    bad_c = *c;
    bad_c.strategy = 9;
    EXPECT_STATUS("mtp_new(unknown strategy)", mgp_mtp_new(r, s, &bad_c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    bad_c = *c;
    bad_c.max_configurations = 0;
    EXPECT_STATUS("mtp_new(max_configurations 0)", mgp_mtp_new(r, s, &bad_c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    bad_c = *c;
    bad_c.flags = 0x80;
    EXPECT_STATUS("mtp_new(unknown flags)", mgp_mtp_new(r, s, &bad_c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    bad_c = *c;
    bad_c.planner.weight = 2.0;
    EXPECT_STATUS("mtp_new(planner weight 2)", mgp_mtp_new(r, s, &bad_c, &pr, &m),
                  MGP_STATUS_ERR_INVALID_CONFIG);
    EXPECT("mtp out-param untouched on failure", m == (mgp_mtp *)&passed);
    mgp_mtp_free(NULL);
    mgp_mtp_deinit(NULL);
    EXPECT("mtp_free(NULL) is a no-op", 1);
}

static void test_mtp_run(mgp_robot *r, mgp_scene *s, const mgp_mtp_config *c) {
    mgp_mtp *m = NULL;
    mgp_mtp_goal goals[4];
    mgp_mtp_problem pr;
    mgp_mtp_pose_report rep[8];
    mgp_mtp_stop stops[8];
    mgp_mtp_state st;
    mgp_mtp_run_options o = {0, 0, 0, NULL, NULL};
    static double full[6 * 4096];
    double collide_q[PDOF];
    const mgp_pose far_away = {{5.0, 0.0, 0.3}, {1, 0, 0, 0}};
    mgp_distance_result d;
    size_t needed = 99, i;
    unsigned calls = 0;
    int in_seq = 0;
    char msg[256];

    /* A configuration inside the wall: the first colliding one on the straight move from
     * P_START to P_FAR (found by the distance query, independently of the planner). */
    for (i = 0; i <= 100; i++) {
        size_t j;
        for (j = 0; j < PDOF; j++) {
            collide_q[j] = P_START[j] + (P_FAR[j] - P_START[j]) * (double)i / 100.0;
        }
        if (mgp_scene_distance(s, r, collide_q, PDOF, &d) == MGP_STATUS_OK && d.colliding) break;
    }
    EXPECT("a colliding configuration between P_START and P_FAR", i <= 100 && d.colliding);
    goals[0] = config_goal(P_GOAL, PDOF);
    goals[1] = pose_goal(far_away);
    goals[2] = config_goal(collide_q, PDOF);
    goals[3] = config_goal(P_FAR, PDOF);
    pr = problem_of(P_START, PDOF, goals, 4);
    EXPECT_STATUS("mtp_new (4 goals, 2 unusable)", mgp_mtp_new(r, s, c, &pr, &m), MGP_STATUS_OK);
    if (m == NULL) return;
    EXPECT_STATUS("pose_status(1 entry)", mgp_mtp_pose_status(m, rep, 1, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT("pose_status reports the size needed", needed == 4);
    EXPECT_STATUS("pose_status(NULL, 4)", mgp_mtp_pose_status(m, NULL, 4, &needed),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("pose_status", mgp_mtp_pose_status(m, rep, 8, &needed), MGP_STATUS_OK);
    EXPECT("far pose reported unreachable", rep[1].status == MGP_POSE_UNREACHABLE &&
                                                rep[1].solutions == 0 && rep[1].kept == 0 &&
                                                rep[1].first_node == MGP_NO_INDEX);
    EXPECT("colliding configuration reported", rep[2].status == MGP_POSE_NO_FREE_CONFIGURATION &&
                                                   rep[2].colliding == 1);
    EXPECT("usable goals pending before a run",
           rep[0].status == MGP_POSE_PENDING && rep[3].status == MGP_POSE_PENDING &&
               rep[0].kept == 1 && rep[0].first_node == 1 && rep[3].first_node == 2);
    {
        double kept[2 * PDOF];
        EXPECT_STATUS("goal_configurations(NULL, 0)",
                      mgp_mtp_goal_configurations(m, 0, NULL, 0, &needed),
                      MGP_STATUS_ERR_BUFFER_TOO_SMALL);
        EXPECT("goal_configurations reports the values needed", needed == PDOF);
        EXPECT_STATUS("goal_configurations(goal 0)",
                      mgp_mtp_goal_configurations(m, 0, kept, 2 * PDOF, &needed), MGP_STATUS_OK);
        EXPECT("goal 0 keeps its configuration", needed == PDOF && same_q(kept, P_GOAL, PDOF));
        EXPECT_STATUS("goal_configurations(unreachable goal)",
                      mgp_mtp_goal_configurations(m, 1, kept, 2 * PDOF, &needed), MGP_STATUS_OK);
        EXPECT("the unreachable goal keeps none", needed == 0);
        EXPECT_STATUS("goal_configurations(past the goals)",
                      mgp_mtp_goal_configurations(m, 4, kept, 2 * PDOF, &needed),
                      MGP_STATUS_ERR_NOT_FOUND);
    }
    EXPECT_STATUS("sequence before a run", mgp_mtp_sequence(m, stops, 8, &needed),
                  MGP_STATUS_NO_SEQUENCE);
    EXPECT("no sequence: needed 0", needed == 0);
    EXPECT_STATUS("full path before a run", mgp_mtp_full_path(m, full, 6, &needed),
                  MGP_STATUS_NO_SEQUENCE);
    EXPECT_STATUS("report(NULL)", mgp_mtp_report(m, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("report", mgp_mtp_report(m, &st), MGP_STATUS_OK);
    EXPECT("report before a run", st.stop == MGP_MTP_STOP_NONE && st.runs == 0 && !st.valid &&
                                      st.nodes == 3 && st.runs_max == 3 && st.poses == 4 &&
                                      st.first_valid_runs == MGP_NO_INDEX && st.dof == PDOF);

    EXPECT_STATUS("run(NULL mtp)", mgp_mtp_run(NULL, &o), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("run(NULL options)", mgp_mtp_run(m, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("run(robot as mtp)", mgp_mtp_run((mgp_mtp *)(void *)r, &o),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    o.strategy = 12;
    EXPECT_STATUS("run(unknown strategy)", mgp_mtp_run(m, &o), MGP_STATUS_ERR_INVALID_CONFIG);
    o.strategy = 0;
    o.flags = 0x10;
    EXPECT_STATUS("run(unknown flags)", mgp_mtp_run(m, &o), MGP_STATUS_ERR_INVALID_CONFIG);
    o.flags = 0;
    o.max_runs = 1;
    {
        mgp_status rs = mgp_mtp_run(m, &o);
        if (rs != MGP_STATUS_NO_SEQUENCE) {
            mgp_last_error_message(m, msg, sizeof msg, NULL);
            printf("  run(1 run): %s (%s)\n", mgp_status_str(rs), msg);
        }
        EXPECT("run(1 run): no sequence yet", rs == MGP_STATUS_NO_SEQUENCE);
    }
    EXPECT_STATUS("report after 1 run", mgp_mtp_report(m, &st), MGP_STATUS_OK);
    EXPECT("stopped by max_runs", st.stop == MGP_MTP_STOP_MAX_RUNS && st.runs == 1 && !st.valid);
    o.max_runs = 0;
    o.flags = MGP_MTP_STOP_AT_FIRST_VALID;
    o.strategy = MGP_STRATEGY_P1;
    EXPECT_STATUS("run to the first valid sequence (P1)", mgp_mtp_run(m, &o), MGP_STATUS_OK);
    EXPECT_STATUS("report after the first valid", mgp_mtp_report(m, &st), MGP_STATUS_OK);
    EXPECT("stopped at the first valid sequence",
           st.stop == MGP_MTP_STOP_FIRST_VALID && st.valid && st.sequence_len == 3 &&
               st.first_valid_runs == st.runs && st.best_length > 0);
    o.flags = 0;
    o.strategy = 0;
    o.progress = stop_at_once;
    o.userdata = &calls;
    EXPECT_STATUS("run with a stopping callback", mgp_mtp_run(m, &o), MGP_STATUS_OK);
    EXPECT_STATUS("report after the callback", mgp_mtp_report(m, &st), MGP_STATUS_OK);
    EXPECT("the callback stopped it after one call (userdata passed)",
           calls == 1 && st.stop == MGP_MTP_STOP_CALLBACK);
    o.progress = NULL;
    o.userdata = NULL;
    EXPECT_STATUS("run to the end", mgp_mtp_run(m, &o), MGP_STATUS_OK);
    EXPECT_STATUS("report at the end", mgp_mtp_report(m, &st), MGP_STATUS_OK);
    EXPECT("every pair planned", st.stop == MGP_MTP_STOP_ALL_PLANNED && st.runs <= st.runs_max);
    EXPECT_STATUS("pose_status after runs", mgp_mtp_pose_status(m, rep, 8, &needed),
                  MGP_STATUS_OK);
    EXPECT("usable goals in the sequence, the others still reported",
           rep[0].status == MGP_POSE_IN_SEQUENCE && rep[3].status == MGP_POSE_IN_SEQUENCE &&
               rep[1].status == MGP_POSE_UNREACHABLE &&
               rep[2].status == MGP_POSE_NO_FREE_CONFIGURATION);
    EXPECT_STATUS("sequence(NULL, 0)", mgp_mtp_sequence(m, NULL, 0, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT("sequence reports the stops needed", needed == 3);
    EXPECT_STATUS("sequence", mgp_mtp_sequence(m, stops, 8, &needed), MGP_STATUS_OK);
    for (i = 0; i < needed; i++) {
        in_seq += stops[i].target == MGP_TARGET_POSE && (stops[i].pose == 0 || stops[i].pose == 3);
    }
    EXPECT("sequence: start, then goals 0 and 3",
           stops[0].target == MGP_TARGET_START && same_q(stops[0].configuration, P_START, PDOF) &&
               in_seq == 2 && stops[2].leg_length == 0.0);
    EXPECT_STATUS("full_path(NULL, 0)", mgp_mtp_full_path(m, NULL, 0, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT("full path reports the values needed", needed >= 3 * PDOF && needed % PDOF == 0);
    EXPECT_STATUS("full_path(one too few)", mgp_mtp_full_path(m, full, needed - 1, &needed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT_STATUS("full_path", mgp_mtp_full_path(m, full, 6 * 4096, &needed), MGP_STATUS_OK);
    EXPECT("full path starts at the start and passes the stops",
           same_q(full, P_START, PDOF) && stops[1].path_index < needed / PDOF &&
               same_q(full + stops[1].path_index * PDOF, stops[1].configuration, PDOF) &&
               same_q(full + (needed / PDOF - 1) * PDOF, stops[2].configuration, PDOF));

    /* The robot or the scene changed: the stored paths are stale. */
    {
        mgp_scene *s2 = NULL;
        mgp_mtp *m2 = NULL;
        uint32_t id = 0;
        const mgp_shape ball = {MGP_SHAPE_SPHERE, 0.05, 0, {0, 0, 0}, NULL, 0};
        mgp_pose at = {{0.0, -0.6, 0.1}, {1, 0, 0, 0}};
        mgp_scene_new(&s2);
        mgp_scene_add_obstacle(s2, &ball, &at, &id);
        EXPECT_STATUS("mtp_new on a second scene", mgp_mtp_new(r, s2, c, &pr, &m2), MGP_STATUS_OK);
        at.position.x = 0.01;
        mgp_scene_move_obstacle(s2, id, &at);
        EXPECT_STATUS("run after the scene changed", mgp_mtp_run(m2, &o),
                      MGP_STATUS_ERR_SCENE_CHANGED);
        mgp_scene_free(s2);
        /* The problem holds the scene: still the changed scene, not a freed one. */
        EXPECT_STATUS("run after the scene was freed", mgp_mtp_run(m2, &o),
                      MGP_STATUS_ERR_SCENE_CHANGED);
        EXPECT_STATUS("report still works", mgp_mtp_report(m2, &st), MGP_STATUS_OK);
        mgp_mtp_free(m2);
    }

    EXPECT_STATUS("mtp_test_panic", mgp_mtp_test_panic(m), MGP_STATUS_ERR_PANIC);
    EXPECT_STATUS("run on a poisoned problem", mgp_mtp_run(m, &o), MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("report on a poisoned problem", mgp_mtp_report(m, &st),
                  MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("sequence on a poisoned problem", mgp_mtp_sequence(m, stops, 8, &needed),
                  MGP_STATUS_ERR_POISONED);
    EXPECT_STATUS("message of a poisoned problem",
                  mgp_last_error_message(m, msg, sizeof msg, NULL), MGP_STATUS_OK);
    EXPECT("poisoned message names the panic", strstr(msg, "panic") != NULL);
    mgp_mtp_free(m);
    EXPECT_STATUS("run after free", mgp_mtp_run(m, &o), MGP_STATUS_ERR_INVALID_HANDLE);
    mgp_mtp_free(m); /* a second free is detected and ignored */

    /* No usable goal: created (the reports say why), but nothing to run. */
    goals[0] = pose_goal(far_away);
    goals[1] = config_goal(collide_q, PDOF);
    pr = problem_of(P_START, PDOF, goals, 2);
    EXPECT_STATUS("mtp_new (no usable goal)", mgp_mtp_new(r, s, c, &pr, &m), MGP_STATUS_OK);
    EXPECT_STATUS("run without usable goals", mgp_mtp_run(m, &o), MGP_STATUS_NO_GOALS);
    EXPECT_STATUS("sequence without usable goals", mgp_mtp_sequence(m, stops, 8, &needed),
                  MGP_STATUS_NO_GOALS);
    EXPECT_STATUS("pose_status without usable goals", mgp_mtp_pose_status(m, rep, 8, &needed),
                  MGP_STATUS_OK);
    EXPECT("both reported", needed == 2 && rep[0].status == MGP_POSE_UNREACHABLE &&
                                rep[1].status == MGP_POSE_NO_FREE_CONFIGURATION);
    mgp_mtp_free(m);
}

static void test_mtp_memory(mgp_robot *r, mgp_scene *s, const mgp_mtp_config *c) {
    mgp_mtp *heap = NULL, *fixed = NULL;
    mgp_mtp_goal goals[2];
    mgp_mtp_problem pr;
    mgp_mtp_state a, b;
    mgp_mtp_run_options o = {0, 0, 0, NULL, NULL};
    size_t size = 0, align = 0;
    unsigned char *raw, *mem;
    goals[0] = config_goal(P_GOAL, PDOF);
    goals[1] = config_goal(P_FAR, PDOF);
    pr = problem_of(P_START, PDOF, goals, 2);
    EXPECT_STATUS("mtp_mem_size(NULL config)", mgp_mtp_mem_size(NULL, &pr, &size, &align),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_mem_size(NULL size)", mgp_mtp_mem_size(c, &pr, NULL, &align),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_mem_size", mgp_mtp_mem_size(c, &pr, &size, &align), MGP_STATUS_OK);
    EXPECT("mtp_mem_size: a power-of-two alignment", align >= 8 && (align & (align - 1)) == 0);
    raw = malloc(size + 2 * align);
    if (raw == NULL) return;
    mem = raw + (align - (size_t)((uintptr_t)raw % align)) % align;
    EXPECT_STATUS("mtp_init(len one short)", mgp_mtp_init(mem, size - 1, r, s, c, &pr, &fixed),
                  MGP_STATUS_ERR_BUFFER_TOO_SMALL);
    EXPECT_STATUS("mtp_init(misaligned)", mgp_mtp_init(mem + 1, size, r, s, c, &pr, &fixed),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT_STATUS("mtp_init(NULL mem)", mgp_mtp_init(NULL, size, r, s, c, &pr, &fixed),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("mtp_init", mgp_mtp_init(mem, size, r, s, c, &pr, &fixed), MGP_STATUS_OK);
    EXPECT_STATUS("mtp_new (same problem)", mgp_mtp_new(r, s, c, &pr, &heap), MGP_STATUS_OK);
    EXPECT_STATUS("run in caller memory", mgp_mtp_run(fixed, &o), MGP_STATUS_OK);
    EXPECT_STATUS("run on the heap", mgp_mtp_run(heap, &o), MGP_STATUS_OK);
    mgp_mtp_report(fixed, &a);
    mgp_mtp_report(heap, &b);
    EXPECT("caller memory and heap give the same result",
           a.valid && b.valid && a.runs == b.runs && a.best_length == b.best_length &&
               a.full_path_len == b.full_path_len);
    mgp_mtp_deinit(fixed);
    mgp_mtp_free(heap);
    free(raw);
}

static void test_mtp_urdf(const char *root, mgp_scene *s) {
    char path[1024];
    mgp_robot *u = NULL;
    mgp_mtp *m = (mgp_mtp *)&passed;
    mgp_mtp_goal goals[1];
    mgp_mtp_problem pr;
    mgp_mtp_config c = mgp_mtp_config_default();
    const double home[6] = {0, -1.2, 1.0, 0, 0.5, 0};
    snprintf(path, sizeof path, "%s/robots/kuka_kr16_2/kr16_2.urdf", root);
    if (mgp_robot_new_urdf(path, NULL, &u) != MGP_STATUS_OK) {
        EXPECT("urdf robot for mtp", 0);
        return;
    }
    c.planner.max_step = 0.05;
    goals[0] = pose_goal(IDENTITY);
    pr = problem_of(home, 6, goals, 1);
    EXPECT_STATUS("mtp_new(pose goal, robot without IK)", mgp_mtp_new(u, s, &c, &pr, &m),
                  MGP_STATUS_ERR_NO_IK_SOLVER);
    mgp_robot_free(u);
}

static void test_scene_file(const char *root) {
    char path[1024], msg[512];
    mgp_scene_file *f = (mgp_scene_file *)&passed;
    mgp_scene_file_contents info;
    mgp_mtp_problem pr;
    mgp_ptp_task t;
    const char *bad = "name = \"x\"\n[robot]\nbuiltin = \"r2d2\"\n";
    EXPECT_STATUS("scene_file_load(NULL path)", mgp_scene_file_load(NULL, &f),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("scene_file_load(NULL out)", mgp_scene_file_load("x.toml", NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("scene_file_load(missing file)", mgp_scene_file_load("/nonexistent.toml", &f),
                  MGP_STATUS_ERR_IO);
    EXPECT_STATUS("scene_file_load_str(unknown robot)",
                  mgp_scene_file_load_str(bad, strlen(bad), "bad.toml", &f),
                  MGP_STATUS_ERR_SCENE_FILE);
    mgp_last_error_message(NULL, msg, sizeof msg, NULL);
    EXPECT("scene file message names file and line", strstr(msg, "bad.toml:3") != NULL);
    EXPECT_STATUS("scene_file_load_str(not TOML)", mgp_scene_file_load_str("[[[", 3, NULL, &f),
                  MGP_STATUS_ERR_SCENE_FILE);
    EXPECT_STATUS("scene_file_load_str(not UTF-8)", mgp_scene_file_load_str("\xff", 1, NULL, &f),
                  MGP_STATUS_ERR_INVALID_ARGUMENT);
    EXPECT("scene file out-param untouched on failure", f == (mgp_scene_file *)&passed);
    snprintf(path, sizeof path, "%s/scenes/simple.toml", root);
    EXPECT_STATUS("scene_file_load(simple.toml)", mgp_scene_file_load(path, &f), MGP_STATUS_OK);
    EXPECT_STATUS("scene_file_info", mgp_scene_file_info(f, &info), MGP_STATUS_OK);
    EXPECT("simple.toml: 6 joints, tasks, no multi-goal task",
           info.dof == 6 && info.tasks > 0 && info.multi_goal_tasks == 0);
    EXPECT_STATUS("scene_file_task(past the end)", mgp_scene_file_task(f, info.tasks, &t),
                  MGP_STATUS_ERR_NOT_FOUND);
    EXPECT_STATUS("scene_file_task(0)", mgp_scene_file_task(f, 0, &t), MGP_STATUS_OK);
    EXPECT("task 0 has a start and a goal", t.starts_len == 6 && t.goals_len % 6 == 0 &&
                                                t.goals_len > 0 && t.name != NULL);
    EXPECT_STATUS("scene_file_multi_goal(none)", mgp_scene_file_multi_goal(f, 0, &pr, NULL, NULL),
                  MGP_STATUS_ERR_NOT_FOUND);
    EXPECT_STATUS("scene_file_multi_goal(NULL problem)",
                  mgp_scene_file_multi_goal(f, 0, NULL, NULL, NULL), MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("scene_file_robot(NULL out)", mgp_scene_file_robot(f, NULL),
                  MGP_STATUS_ERR_NULL_ARGUMENT);
    EXPECT_STATUS("scene_file_info(robot as file)",
                  mgp_scene_file_info((mgp_scene_file *)(void *)&passed, &info),
                  MGP_STATUS_ERR_INVALID_HANDLE);
    mgp_scene_file_free(f);
    mgp_scene_file_free(f);
    mgp_scene_file_free(NULL);
    {
        /* A multi-goal task whose pose is out of reach: handed to C as a pose goal, reported
         * unreachable per pose, nothing to run. */
        const char *far =
            "name = \"far\"\nunits = \"deg\"\n[robot]\nbuiltin = \"puma260\"\n"
            "[[multi_goal]]\nname = \"far away\"\nstart = [-57.3, 17.2, -137.5, 0, 17.2, 0]\n"
            "poses = [{ name = \"too far\", xyz = [3, 0, 0], rpy = [0, 0, 0] }]\n";
        mgp_scene_file *g = NULL;
        mgp_robot *gr = NULL;
        mgp_scene *gs = NULL;
        mgp_mtp *gm = NULL;
        mgp_mtp_config gc;
        mgp_mtp_pose_report rep[2];
        mgp_mtp_run_options o = {0, 0, 0, NULL, NULL};
        const char *name = NULL;
        size_t needed = 0;
        EXPECT_STATUS("scene_file_load_str(multi-goal, pose out of reach)",
                      mgp_scene_file_load_str(far, strlen(far), NULL, &g), MGP_STATUS_OK);
        EXPECT_STATUS("scene_file_robot", mgp_scene_file_robot(g, &gr), MGP_STATUS_OK);
        EXPECT_STATUS("scene_file_scene", mgp_scene_file_scene(g, &gs), MGP_STATUS_OK);
        EXPECT_STATUS("scene_file_multi_goal", mgp_scene_file_multi_goal(g, 0, &pr, &gc, &name),
                      MGP_STATUS_OK);
        EXPECT("the task: its name, one pose goal, an open sequence",
               name != NULL && strcmp(name, "far away") == 0 && pr.goals_len == 1 &&
                   pr.goals[0].kind == MGP_GOAL_POSE && strcmp(pr.goals[0].name, "too far") == 0 &&
                   pr.task == MGP_MTP_SEQUENCE && pr.start_len == 6);
        EXPECT_STATUS("mtp_new from the file", mgp_mtp_new(gr, gs, &gc, &pr, &gm), MGP_STATUS_OK);
        EXPECT_STATUS("pose status from the file", mgp_mtp_pose_status(gm, rep, 2, &needed),
                      MGP_STATUS_OK);
        EXPECT("the file's pose is reported unreachable",
               needed == 1 && rep[0].status == MGP_POSE_UNREACHABLE);
        EXPECT_STATUS("run: no usable goal", mgp_mtp_run(gm, &o), MGP_STATUS_NO_GOALS);
        mgp_mtp_free(gm);
        mgp_scene_free(gs);
        mgp_robot_free(gr);
        mgp_scene_file_free(g);
    }
    EXPECT_STATUS("scene_file_info after free", mgp_scene_file_info(f, &info),
                  MGP_STATUS_ERR_INVALID_HANDLE);
}

static void test_mtp(const char *root) {
    mgp_robot *r = NULL;
    mgp_scene *s = NULL;
    const mgp_shape wall = {MGP_SHAPE_BOX, 0, 0, {0.12, 0.04, 0.2}, NULL, 0};
    const mgp_pose wall_at = {{0.42, 0.0, 0.1}, {1, 0, 0, 0}};
    mgp_mtp_config c = mgp_mtp_config_default();
    uint32_t id = 0;
    EXPECT("mtp config defaults", c.strategy == MGP_STRATEGY_P3 && c.seed == 1 &&
                                      c.max_configurations == 8 &&
                                      (c.planner.flags & MGP_PLANNER_SHORTCUT) != 0);
    c.planner.memory_bytes = 4u << 20;
    if (mgp_robot_new_builtin("puma260", &r) != MGP_STATUS_OK || mgp_scene_new(&s) != MGP_STATUS_OK ||
        mgp_scene_add_obstacle(s, &wall, &wall_at, &id) != MGP_STATUS_OK) {
        EXPECT("mtp setup", 0);
        return;
    }
    test_mtp_create(r, s, &c);
    test_mtp_run(r, s, &c);
    test_mtp_memory(r, s, &c);
    test_mtp_urdf(root, s);
    mgp_scene_free(s);
    mgp_robot_free(r);
    test_scene_file(root);
}

int main(int argc, char **argv) {
    mgp_robot *r = NULL;
    const char *root = argc > 1 ? argv[1] : ".";
    test_status_strings();
    test_constructors();
    test_urdf(root);
    if (mgp_robot_new_builtin("kuka_kr16_2", &r) != MGP_STATUS_OK) {
        printf("cannot create the robot\n");
        return 1;
    }
    test_kinematics(r);
    test_scene(r);
    mgp_robot_free(r);
    test_handles();
    test_desc();
    test_threads();
    test_planner();
    test_mtp(root);
    printf("%d passed, %d failed\n", passed, failed);
    return failed != 0;
}
