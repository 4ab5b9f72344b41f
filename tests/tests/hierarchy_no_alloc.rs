//! The hierarchy never touches the heap: building a class from caller storage, moving the robot
//! and every kind of query, observed by a counting global allocator, make no allocation.

use mgp_core::geometry::hierarchy::{
    Class, HierarchyStats, Node, class_distance, group_distance, group_pairs_distance, nodes_needed,
};
use mgp_tests::alloc_count::{CountingAllocator, allocations};
use mgp_tests::cell::{POSES, SEGMENTS, SELF_PAIRS, cell_obstacles, robot_parts, segment_frames};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn building_moving_and_querying_do_not_allocate() {
    // Set-up may allocate: the shapes' vertex storage and the caller's node storage.
    let mut robot_objects = robot_parts();
    let mut cell_objects = cell_obstacles();
    let mut robot_nodes = vec![Node::EMPTY; nodes_needed(robot_objects.len())];
    let mut cell_nodes = vec![Node::EMPTY; nodes_needed(cell_objects.len())];

    let before = allocations();
    let mut robot = Class::new(&mut robot_objects, &mut robot_nodes).unwrap();
    let cell = Class::new(&mut cell_objects, &mut cell_nodes).unwrap();
    let mut stats = HierarchyStats::default();
    let mut checksum = 0.0;
    for q in &POSES {
        robot.set_group_poses(&segment_frames(q)).unwrap();
        for g in 0..SEGMENTS as u32 {
            for threshold in [0.05, f64::INFINITY] {
                checksum += group_distance(&robot, g, &cell, threshold, &mut stats)
                    .unwrap()
                    .distance();
            }
        }
        checksum += group_pairs_distance(&robot, &SELF_PAIRS, 0.1, &mut stats)
            .unwrap()
            .distance();
        checksum += class_distance(&robot, &cell, 0.1, &mut stats)
            .unwrap()
            .distance();
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "hierarchy allocated {} times",
        after - before
    );
    assert!(checksum.is_finite() && stats.pair_tests > 0);
}
