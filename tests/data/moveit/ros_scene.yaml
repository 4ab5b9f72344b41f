# A PlanningScene as MoveIt's own message YAML (`rostopic echo /move_group/monitored_planning_scene`
# style, hand-written for the tests): numeric primitive types, {x, y, z} maps, headers with seq
# and stamp, `enabled` rows in the ACM, numeric operations applied in order.
name: "cell"
robot_state:
  joint_state:
    header:
      seq: 0
      stamp:
        secs: 0
        nsecs: 0
      frame_id: "world"
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
    position: [0.0, -1.2, 0.6, 0.0, 0.0, 0.0]
    velocity: []
    effort: []
  multi_dof_joint_state:
    header:
      seq: 0
      stamp:
        secs: 0
        nsecs: 0
      frame_id: "world"
    joint_names: []
    transforms: []
    twist: []
    wrench: []
  attached_collision_objects: []
  is_diff: False
robot_model_name: "ur5_robotiq85"
fixed_frame_transforms:
  -
    header:
      seq: 0
      stamp:
        secs: 0
        nsecs: 0
      frame_id: "table"
    child_frame_id: "tray"
    transform:
      translation:
        x: 0.1
        y: -0.2
        z: 0.05
      rotation:
        x: 0.0
        y: 0.0
        z: 0.0
        w: 1.0
  -
    header:
      seq: 0
      stamp:
        secs: 0
        nsecs: 0
      frame_id: "world"
    child_frame_id: "table"
    transform:
      translation:
        x: 0.7
        y: 0.0
        z: 0.75
      rotation:
        x: 0.0
        y: 0.0
        z: 1.0
        w: 0.0
allowed_collision_matrix:
  entry_names: [base_link, shoulder_link, table_top]
  entry_values:
    -
      enabled: [False, True, True]
    -
      enabled: [True, False, False]
    -
      enabled: [True, False, False]
  default_entry_names: []
  default_entry_values: []
link_padding: []
link_scale: []
object_colors: []
world:
  collision_objects:
    -
      header:
        seq: 0
        stamp:
          secs: 0
          nsecs: 0
        frame_id: "table"
      pose:
        position:
          x: 0.0
          y: 0.0
          z: 0.0
        orientation:
          x: 0.0
          y: 0.0
          z: 0.0
          w: 0.0
      id: "table_top"
      type:
        key: ''
        db: ''
      primitives:
        -
          type: 1
          dimensions: [1.0, 0.6, 0.05]
      primitive_poses:
        -
          position:
            x: 0.0
            y: 0.0
            z: -0.025
          orientation:
            x: 0.0
            y: 0.0
            z: 0.0
            w: 1.0
      meshes: []
      mesh_poses: []
      planes: []
      plane_poses: []
      subframe_names: []
      subframe_poses: []
      operation: 0
    -
      header:
        frame_id: "tray"
      id: "funnel"
      primitives:
        -
          type: 4
          dimensions: [0.2, 0.05]
      primitive_poses:
        -
          position: {x: 0.0, y: 0.0, z: 0.1}
          orientation: {x: 1.0, y: 0.0, z: 0.0, w: 0.0}
      operation: 0
    -
      header:
        frame_id: "tray"
      id: "funnel"
      primitives:
        -
          type: 2
          dimensions: [0.03]
      primitive_poses:
        -
          position: {x: 0.0, y: 0.0, z: 0.25}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 2
    -
      header:
        frame_id: "world"
      id: "scratch"
      primitives:
        -
          type: 2
          dimensions: [0.5]
      primitive_poses:
        -
          position: {x: 0.3, y: 0.0, z: 1.2}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      operation: 0
    -
      id: "scratch"
      operation: 1
  octomap:
    header:
      seq: 0
      stamp:
        secs: 0
        nsecs: 0
      frame_id: "world"
    origin:
      position: {x: 0.0, y: 0.0, z: 0.0}
      orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
    octomap:
      header:
        seq: 0
        stamp:
          secs: 0
          nsecs: 0
        frame_id: "world"
      binary: False
      id: ''
      resolution: 0.0
      data: []
is_diff: False
