# A MotionPlanRequest as robowflex / MotionBenchMaker write it (hand-written for the tests):
# tolerances and weights left out (exact goal), joints in any order, a gripper joint that the
# arm's chain does not have.
start_state:
  joint_state:
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint, robotiq_85_left_knuckle_joint]
    position: [0.1, -1.2, 1.1, -1.5, -1.57, 0.3, 0]
    header:
      frame_id: base_link
workspace_parameters:
  header:
    frame_id: ""
  min_corner: [-1, -1, -1]
  max_corner: [1, 1, 1]
allowed_planning_time: 60
max_velocity_scaling_factor: 0
max_acceleration_scaling_factor: 0
goal_constraints:
  - joint_constraints:
      - joint_name: elbow_joint
        position: 0.9
      - joint_name: shoulder_pan_joint
        position: -1.2
      - joint_name: shoulder_lift_joint
        position: -0.8
      - position: -1.9
        joint_name: wrist_1_joint
      - joint_name: wrist_2_joint
        position: -1.57
      - joint_name: wrist_3_joint
        position: 0.25
planner_id: RRTConnectkConfigDefault
group_name: manipulator
num_planning_attempts: 1
