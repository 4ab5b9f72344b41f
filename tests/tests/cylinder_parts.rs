//! A URDF `<cylinder>` collision element (an electrode, a pin) builds a planning scene: its
//! capsule holds the cylinder's cover, which the hierarchy's containment check tests (the
//! grasp benchmark's weld gun failed with `NotContained` when the check tested the cylinder's
//! box corners instead).

use mgp_core::geometry::hierarchy::{Class, Node, Object, nodes_needed};
use mgp_core::geometry::{Cuboid, Shape};
use mgp_core::math::{Iso3, Vec3};
use mgp_core::scene::{RobotParts, Scene};
use mgp_core::urdf::{ImportOptions, import_urdf_str};
use std::path::Path;

const URDF: &str = r#"<robot name="gun">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0 0 0.25"/><geometry><box size="0.05 0.05 0.5"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="0.01 0 0.0125" rpy="0.3 0.2 0.1"/><geometry><cylinder radius="0.008" length="0.025"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.05"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2"/></joint>
</robot>"#;

#[test]
fn urdf_cylinder_part_builds_a_scene() {
    let r = import_urdf_str(
        URDF,
        Path::new("gun.urdf"),
        &std::env::temp_dir(),
        &ImportOptions::default(),
    )
    .unwrap();
    let robot = r.robot().unwrap();
    let mut parts = RobotParts::new(&robot).unwrap();
    let mut objs = [Object::new(Shape::Cuboid(
        Cuboid::new(Vec3::new(0.05, 0.05, 0.05)).unwrap(),
    ))
    .at(Iso3::translation(0.3, 0.0, 0.55))];
    let mut nodes = [Node::EMPTY; nodes_needed(1)];
    let cell = Class::new(&mut objs, &mut nodes).unwrap();
    let mut scene = Scene::new(&robot, &mut parts, &cell).unwrap();
    scene.set_configuration(&[0.0, 0.0]).unwrap();
}
