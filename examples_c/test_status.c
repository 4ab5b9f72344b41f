/* The C test suite of the ABI's status paths: NULL arguments, wrong DOF, NaN, out-of-limit
 * values, too-small buffers (with the size needed), bad shapes, freed and invalid handles,
 * poisoned handles, URDF errors and the status strings. Prints one line per check and
 * "N passed, N failed"; exits nonzero on any failure.
 * Usage: test_status REPO_ROOT (for the robots/ and examples_c/data/ files). */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "mgp.h"

static int passed = 0, failed = 0;

#define EXPECT(name, cond)                                            \
    do {                                                              \
        if (cond) {                                                   \
            passed++;                                                 \
            printf("ok   %s\n", name);                                \
        } else {                                                      \
            failed++;                                                 \
            printf("FAIL %s (%s:%d: %s)\n", name, __FILE__, __LINE__, #cond); \
        }                                                             \
    } while (0)

#define EXPECT_STATUS(name, call, status) EXPECT(name, (call) == (status))

static const mgp_pose IDENTITY = {{0, 0, 0}, {1, 0, 0, 0}};

static void test_status_strings(void) {
    uint32_t v;
    int all_known = 1;
    EXPECT("status_str(OK) is \"ok\"", strcmp(mgp_status_str(MGP_STATUS_OK), "ok") == 0);
    for (v = 1; v <= 17; v++) {
        if (strcmp(mgp_status_str(v), "unknown status") == 0) all_known = 0;
    }
    for (v = 32; v <= 38; v++) {
        if (strcmp(mgp_status_str(v), "unknown status") == 0) all_known = 0;
    }
    EXPECT("status_str of every defined value is specific", all_known);
    EXPECT("status_str(18) is unknown", strcmp(mgp_status_str(18), "unknown status") == 0);
    EXPECT("status_str(31) is unknown", strcmp(mgp_status_str(31), "unknown status") == 0);
    EXPECT("status_str(UINT32_MAX) is unknown",
           strcmp(mgp_status_str(UINT32_MAX), "unknown status") == 0);
    EXPECT("status values are stable",
           MGP_STATUS_OK == 0 && MGP_STATUS_ERR_BUFFER_TOO_SMALL == 6 &&
               MGP_STATUS_ERR_PANIC == 10 && MGP_STATUS_NO_PATH == 32 &&
               MGP_STATUS_OUT_OF_MEMORY == 34 && MGP_STATUS_CANCELLED == 35);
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
    printf("%d passed, %d failed\n", passed, failed);
    return failed != 0;
}
