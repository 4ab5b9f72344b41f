# A MotionPlanRequest as MoveIt's own message YAML (hand-written for the tests): tolerances and
# weights given, two goals (MoveIt: reach either one), the first leaving the wrist joints free.
workspace_parameters:
  header:
    seq: 0
    stamp:
      secs: 0
      nsecs: 0
    frame_id: "world"
  min_corner: {x: -1.0, y: -1.0, z: -1.0}
  max_corner: {x: 1.0, y: 1.0, z: 1.0}
start_state:
  joint_state:
    header:
      seq: 0
      stamp: {secs: 0, nsecs: 0}
      frame_id: "world"
    name: [wrist_3_joint, wrist_2_joint, wrist_1_joint, elbow_joint, shoulder_lift_joint, shoulder_pan_joint]
    position: [0.0, 0.5, -1.0, 1.0, -1.0, 0.5]
    velocity: []
    effort: []
  multi_dof_joint_state:
    joint_names: []
  attached_collision_objects: []
  is_diff: False
goal_constraints:
  -
    name: "first"
    joint_constraints:
      -
        joint_name: "shoulder_pan_joint"
        position: -0.5
        tolerance_above: 0.0001
        tolerance_below: 0.0001
        weight: 1.0
      -
        joint_name: "shoulder_lift_joint"
        position: -1.0
        tolerance_above: 0.0001
        tolerance_below: 0.0001
        weight: 1.0
      -
        joint_name: "elbow_joint"
        position: 1.0
        tolerance_above: 0.0001
        tolerance_below: 0.0001
        weight: 1.0
    position_constraints: []
    orientation_constraints: []
    visibility_constraints: []
  -
    name: "second"
    joint_constraints:
      - {joint_name: "shoulder_pan_joint", position: 2.5, tolerance_above: 0.01, tolerance_below: 0.02, weight: 0.5}
      - {joint_name: "shoulder_lift_joint", position: -1.5, tolerance_above: 0.0, tolerance_below: 0.0, weight: 1.0}
      - {joint_name: "elbow_joint", position: 1.5, tolerance_above: 0.0, tolerance_below: 0.0, weight: 1.0}
      - {joint_name: "wrist_1_joint", position: -1.0, tolerance_above: 0.0, tolerance_below: 0.0, weight: 1.0}
      - {joint_name: "wrist_2_joint", position: 0.5, tolerance_above: 0.0, tolerance_below: 0.0, weight: 1.0}
      - {joint_name: "wrist_3_joint", position: 0.0, tolerance_above: 0.0, tolerance_below: 0.0, weight: 1.0}
path_constraints:
  name: ''
  joint_constraints: []
  position_constraints: []
  orientation_constraints: []
  visibility_constraints: []
trajectory_constraints:
  constraints: []
reference_trajectories: []
pipeline_id: ''
planner_id: "RRTConnect"
group_name: "manipulator"
num_planning_attempts: 10
allowed_planning_time: 5.0
max_velocity_scaling_factor: 1.0
max_acceleration_scaling_factor: 1.0
cartesian_speed_end_effector_link: ''
max_cartesian_speed: 0.0
