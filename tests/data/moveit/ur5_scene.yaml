# A PlanningScene as robowflex / MotionBenchMaker write it (hand-written for the tests): flow lists
# for points and quaternions [x, y, z, w], primitive types by name, the object-level pose of
# MoveIt >= 1.1.6 (primitive poses relative to it), no header meaning frame "world".
name: shelf_and_cans
robot_state:
  joint_state:
    position: [0, -1.5707963267948966, 0, -1.5707963267948966, 0, 0, 0]
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint, robotiq_85_left_knuckle_joint]
    header:
      frame_id: base_link
robot_model_name: ur5_robotiq85
allowed_collision_matrix:
  entry_values:
    - [false, true, false, true, false]
    - [true, false, true, false, false]
    - [false, true, false, false, false]
    - [true, false, false, false, true]
    - [false, false, false, true, false]
  entry_names: [base_link, shoulder_link, upper_arm_link, forearm_link, Can1]
  default_entry_names: [floor_plate]
  default_entry_values: [true]
fixed_frame_transforms:
  - header:
      frame_id: offset_link
    child_frame_id: offset_link
    transform:
      translation: [0, 0, 0]
      rotation: [0, 0, 0, 1]
  - header:
      frame_id: shelf
    child_frame_id: shelf_top_frame
    transform:
      translation: [0, 0, 0.3]
      rotation: [0, 0, 0, 1]
  - header:
      frame_id: base_link
    child_frame_id: shelf
    transform:
      translation: [0.8, 0, -0.2]
      rotation: [0, 0, 0.7071067811865476, 0.7071067811865476]
world:
  collision_objects:
    - header:
        frame_id: base_link
      id: Can1
      pose:
        position: [0, 0, 0]
        orientation: [0, 0, 0, 1]
      primitives:
        - type: cylinder
          dimensions: [0.14, 0.03]
      primitive_poses:
        - position: [0.6, 0.1, 0.08]
          orientation: [0, 0, 0, 1]
    - header:
        frame_id: shelf
      id: shelf_bottom
      pose:
        position: [0, 0, 0.02]
        orientation: [0.35355339059327373, 0.35355339059327373, 0, 0.8660254037844386]
      primitives:
        - type: box
          dimensions: [1.2, 0.4, 0.04]
      primitive_poses:
        - position: [0.1, 0, 0]
          orientation: [0, 0, 0, 1]
    - header:
        frame_id: shelf_top_frame
      id: shelf_top
      primitives:
        - type: box
          dimensions: [1.2, 0.4, 0.04]
        - type: sphere
          dimensions: [0.05]
      primitive_poses:
        - position: [0, 0, 0]
          orientation: [0, 0, 0, 1]
        - orientation: [0, 0, 2, 2]
          position: [0.5, 0, 0.05]
    - id: floor_plate
      primitives:
        - type: box
          dimensions: [2, 2, 0.02]
      primitive_poses:
        - position: [0, 0, -0.01]
          orientation: [0, 0, 0, 1]
