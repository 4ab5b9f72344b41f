//! The robot as its URDF collision geometry in FCL (triangle meshes and primitives, per link),
//! placed by forward kinematics, against a scene's obstacles: the reference checker of the grasp
//! benchmark (`grasp-bench`), OMPL's validity checker there and the dense re-check of every
//! path.
//!
//! What MoveIt checks, as MoveIt checks it: every collision element of every link is one FCL
//! object (STL meshes as FCL's OBBRSS hierarchy, [`FclObject::mesh`]; boxes, cylinders and
//! spheres as FCL primitives) at the link's pose. Every link, the base included, is checked
//! against every obstacle; a pair of links is checked unless the two are adjacent in the URDF
//! tree, the SRDF disables it, or they are rigidly fixed to each other (the same mgp body:
//! their distance never changes, which MoveIt's setup assistant marks `Adjacent` or `Always`).
//! Collisions are decided with FCL's boolean `collide` (a mesh overlap gives a distance of about
//! 0, never a negative one); clearances with FCL's distance.

use crate::fcl::FclObject;
use mgp_core::discretization::Reach;
use mgp_core::kinematics::urdf_origin;
use mgp_core::math::{Iso3, Point3, Real, Vec3};
use mgp_core::moveit::Primitive;
use mgp_core::robot::Robot;
use mgp_core::urdf::ImportedRobot;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

unsafe extern "C" {
    // In cpp/ompl_shim.cpp: world-AABB overlap of two fcl_shim objects.
    fn mgp_fcl_aabb_overlap(a: *const core::ffi::c_void, b: *const core::ffi::c_void) -> i32;
}

fn aabbs_overlap(a: &FclObject, b: &FclObject) -> bool {
    // SAFETY: both pointers are live FCL collision objects owned by `a` and `b`.
    unsafe { mgp_fcl_aabb_overlap(a.as_ptr(), b.as_ptr()) != 0 }
}

/// A triangle mesh with indexed triangles (the URDF importer's reader keeps only vertices).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Distinct vertices.
    pub vertices: Vec<Point3>,
    /// Triangles as vertex indices.
    pub tris: Vec<[u32; 3]>,
}

/// Reads a binary or ASCII STL file, every coordinate scaled by `scale`.
pub fn read_stl(path: &Path, scale: [Real; 3]) -> Result<TriMesh, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut corners: Vec<[f32; 3]> = Vec::new();
    let binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len())
    };
    if binary {
        for t in bytes[84..].chunks_exact(50) {
            for v in 0..3 {
                let o = 12 + 12 * v;
                let f = |k: usize| {
                    f32::from_le_bytes([
                        t[o + 4 * k],
                        t[o + 4 * k + 1],
                        t[o + 4 * k + 2],
                        t[o + 4 * k + 3],
                    ])
                };
                corners.push([f(0), f(1), f(2)]);
            }
        }
    } else {
        let text =
            std::str::from_utf8(&bytes).map_err(|_| format!("{}: not an STL", path.display()))?;
        for line in text.lines() {
            let mut w = line.split_whitespace();
            if w.next() == Some("vertex") {
                let c: Vec<f32> = w.filter_map(|x| x.parse().ok()).collect();
                if c.len() != 3 {
                    return Err(format!("{}: bad vertex line", path.display()));
                }
                corners.push([c[0], c[1], c[2]]);
            }
        }
    }
    if corners.is_empty() || !corners.len().is_multiple_of(3) {
        return Err(format!("{}: no triangles", path.display()));
    }
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut mesh = TriMesh::default();
    for t in corners.chunks_exact(3) {
        let mut tri = [0u32; 3];
        for (k, c) in t.iter().enumerate() {
            let key = c.map(f32::to_bits);
            tri[k] = *index.entry(key).or_insert_with(|| {
                mesh.vertices.push(Point3::new(
                    c[0] as Real * scale[0],
                    c[1] as Real * scale[1],
                    c[2] as Real * scale[2],
                ));
                (mesh.vertices.len() - 1) as u32
            });
        }
        if tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2] {
            mesh.tris.push(tri);
        }
    }
    Ok(mesh)
}

/// The sides of the prism that holds a cylinder obstacle.
pub const CYLINDER_SIDES: usize = 128;

/// A closed prism of [`CYLINDER_SIDES`] sides around the cylinder of radius `r` and half
/// length `h` along z: its edges touch the circle, so it contains the cylinder and departs from
/// it by at most `r·(1/cos(π/n) − 1)` (0.012 mm at r = 4 cm).
pub fn cylinder_mesh(r: Real, h: Real) -> TriMesh {
    let n = CYLINDER_SIDES;
    let step = 2.0 * std::f64::consts::PI / n as Real;
    let rc = r / (0.5 * step).cos();
    let mut vertices = Vec::with_capacity(2 * n + 2);
    for z in [-h, h] {
        for k in 0..n {
            let a = step * k as Real;
            vertices.push(Point3::new(rc * a.cos(), rc * a.sin(), z));
        }
    }
    vertices.push(Point3::new(0.0, 0.0, -h));
    vertices.push(Point3::new(0.0, 0.0, h));
    let (bot, top) = ((2 * n) as u32, (2 * n + 1) as u32);
    let mut tris = Vec::with_capacity(4 * n);
    for k in 0..n as u32 {
        let k1 = (k + 1) % n as u32;
        let (a, b, c, d) = (k, k1, k + n as u32, k1 + n as u32);
        tris.push([a, b, d]);
        tris.push([a, d, c]);
        tris.push([bot, b, a]);
        tris.push([top, c, d]);
    }
    TriMesh { vertices, tris }
}

/// The FCL object of a MoveIt primitive (a cone as its containing pyramid's hull).
pub fn primitive_object(p: &Primitive) -> FclObject {
    match *p {
        Primitive::Box { size } => FclObject::cuboid([0.5 * size.x, 0.5 * size.y, 0.5 * size.z]),
        Primitive::Sphere { radius } => FclObject::sphere(radius),
        Primitive::Cylinder { height, radius } => FclObject::cylinder(0.5 * height, radius),
        Primitive::Cone { .. } => {
            let h = crate::hull::convex_hull(&p.cone_vertices()).expect("cone hull");
            FclObject::convex(&h.vertices, &h.tris)
        }
    }
}

/// One collision element of a link.
struct Element {
    link: usize,
    body: usize,
    /// Its pose in its body's chain frame.
    offset: Iso3,
    obj: FclObject,
    /// A ball around it (centre in the element's frame): distance lower bounds.
    ball: (Point3, Real),
    /// The ball's centre at the last placement (world).
    center: Point3,
    /// One point of the element (its frame): a mesh vertex, a primitive's centre.
    probe: Point3,
    /// The probe at the last placement (world).
    probe_world: Point3,
}

/// The 8 corners and 12 outward triangles of the box `[-h, h]`.
pub fn box_mesh(h: Vec3) -> TriMesh {
    let mut vertices = Vec::new();
    for i in 0..8u32 {
        let s = |b: u32, x: Real| if i >> b & 1 == 1 { x } else { -x };
        vertices.push(Point3::new(s(0, h.x), s(1, h.y), s(2, h.z)));
    }
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut tris = Vec::new();
    for q in quads {
        tris.push([q[0], q[1], q[2]]);
        tris.push([q[0], q[2], q[3]]);
    }
    TriMesh { vertices, tris }
}

/// A ball around a point set: the centre of its bounding box, the farthest point's distance.
fn ball_of(points: &[Point3]) -> (Point3, Real) {
    let mut lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
    let mut hi = -lo;
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let c = nalgebra::center(&lo, &hi);
    let r = points.iter().map(|p| (p - c).norm()).fold(0.0, Real::max);
    (c, r)
}

/// A ball around a primitive (its centre at the origin).
fn primitive_radius(p: &Primitive) -> Real {
    match *p {
        Primitive::Box { size } => 0.5 * size.norm(),
        Primitive::Sphere { radius } => radius,
        Primitive::Cylinder { height, radius } | Primitive::Cone { height, radius } => {
            (radius * radius + 0.25 * height * height).sqrt()
        }
    }
}

/// The URDF robot's collision elements, which link pairs are checked, and the FK robot.
pub struct MeshRobot {
    /// The robot (chain and mgp geometry) that places the links; its reach bounds sample paths.
    pub robot: Robot<'static>,
    /// The URDF links with collision geometry.
    pub links: Vec<String>,
    /// Checked self-collision pairs (indices into [`MeshRobot::links`]).
    pub pairs: Vec<(usize, usize)>,
    elements: Vec<Element>,
    /// Collision elements per link (indices into the element list).
    by_link: Vec<Vec<usize>>,
    /// Triangles of every mesh element (statistics).
    pub triangles: usize,
}

impl core::fmt::Debug for MeshRobot {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("MeshRobot")
            .field("links", &self.links)
            .field("pairs", &self.pairs.len())
            .field("elements", &self.elements.len())
            .finish()
    }
}

fn attr3(s: Option<&str>, default: [Real; 3]) -> Result<[Real; 3], String> {
    let Some(s) = s else { return Ok(default) };
    let v: Vec<Real> = s
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    if v.len() != 3 {
        return Err(format!("bad triple '{s}'"));
    }
    Ok([v[0], v[1], v[2]])
}

fn origin_of(n: roxmltree::Node<'_, '_>) -> Result<Iso3, String> {
    match n.children().find(|c| c.has_tag_name("origin")) {
        None => Ok(Iso3::identity()),
        Some(o) => Ok(urdf_origin(
            attr3(o.attribute("xyz"), [0.0; 3])?,
            attr3(o.attribute("rpy"), [0.0; 3])?,
        )),
    }
}

/// Resolves a URDF mesh file name as the importer does (`package://NAME/rest` as
/// `root/rest` or `root/NAME/rest`, `file://` absolute, else relative to the URDF).
fn resolve_mesh(name: &str, urdf_dir: &Path, root: &Path) -> PathBuf {
    if let Some(rest) = name.strip_prefix("package://") {
        let (pkg, tail) = rest.split_once('/').unwrap_or((rest, ""));
        let a = root.join(tail);
        if a.exists() {
            return a;
        }
        return root.join(pkg).join(tail);
    }
    if let Some(abs) = name.strip_prefix("file://") {
        return PathBuf::from(abs);
    }
    urdf_dir.join(name)
}

impl MeshRobot {
    /// Reads the collision elements of `urdf` (meshes under `package_root`, the URDF's folder by
    /// default) for the imported robot `imported` (its links' bodies and poses), and the SRDF's
    /// disabled pairs.
    pub fn new(
        imported: &ImportedRobot,
        urdf: &Path,
        srdf: Option<&Path>,
        package_root: Option<&Path>,
    ) -> Result<MeshRobot, String> {
        let robot = imported.robot().map_err(|e| e.to_string())?;
        let text = std::fs::read_to_string(urdf).map_err(|e| format!("{}: {e}", urdf.display()))?;
        let doc = roxmltree::Document::parse(&text).map_err(|e| e.to_string())?;
        let dir = urdf.parent().unwrap_or(Path::new("."));
        let root = package_root.unwrap_or(dir);
        let mut links: Vec<String> = Vec::new();
        let mut elements = Vec::new();
        let mut by_link: Vec<Vec<usize>> = Vec::new();
        let mut triangles = 0;
        let mut cache: HashMap<(PathBuf, [u64; 3]), TriMesh> = HashMap::new();
        for l in doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("link"))
        {
            let name = l.attribute("name").unwrap_or("").to_string();
            let cols: Vec<_> = l
                .children()
                .filter(|c| c.has_tag_name("collision"))
                .collect();
            if cols.is_empty() {
                continue;
            }
            let (body, link_pose) = imported
                .link_pose(&name)
                .ok_or_else(|| format!("link {name} is not in the imported robot"))?;
            let li = links.len();
            links.push(name.clone());
            by_link.push(Vec::new());
            for c in cols {
                let origin = origin_of(c)?;
                let g = c
                    .children()
                    .find(|x| x.has_tag_name("geometry"))
                    .and_then(|g| g.children().find(|x| x.is_element()))
                    .ok_or_else(|| format!("link {name}: collision without geometry"))?;
                let num = |a: &str| -> Result<Real, String> {
                    g.attribute(a)
                        .and_then(|v| v.trim().parse().ok())
                        .ok_or_else(|| format!("link {name}: {} without {a}", g.tag_name().name()))
                };
                let (obj, ball, probe) = match g.tag_name().name() {
                    "mesh" => {
                        let file = resolve_mesh(g.attribute("filename").unwrap_or(""), dir, root);
                        let scale = attr3(g.attribute("scale"), [1.0; 3])?;
                        let key = (file.clone(), scale.map(f64::to_bits));
                        if !cache.contains_key(&key) {
                            cache.insert(key.clone(), read_stl(&file, scale)?);
                        }
                        let m = &cache[&key];
                        triangles += m.tris.len();
                        (
                            FclObject::mesh(&m.vertices, &m.tris),
                            ball_of(&m.vertices),
                            m.vertices[0],
                        )
                    }
                    "box" => {
                        let s = attr3(g.attribute("size"), [0.0; 3])?;
                        let r = 0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
                        (
                            FclObject::cuboid([0.5 * s[0], 0.5 * s[1], 0.5 * s[2]]),
                            (Point3::origin(), r),
                            Point3::origin(),
                        )
                    }
                    "cylinder" => {
                        let (h, r) = (0.5 * num("length")?, num("radius")?);
                        (
                            FclObject::cylinder(h, r),
                            (Point3::origin(), (h * h + r * r).sqrt()),
                            Point3::origin(),
                        )
                    }
                    "sphere" => {
                        let r = num("radius")?;
                        (
                            FclObject::sphere(r),
                            (Point3::origin(), r),
                            Point3::origin(),
                        )
                    }
                    other => return Err(format!("link {name}: unsupported geometry {other}")),
                };
                by_link[li].push(elements.len());
                elements.push(Element {
                    link: li,
                    body,
                    offset: link_pose * origin,
                    obj,
                    ball,
                    center: ball.0,
                    probe,
                    probe_world: probe,
                });
            }
        }
        // Adjacent links (parent and child of one joint, links without geometry in between
        // skipped, as MoveIt's setup assistant sees them) and the SRDF's disabled pairs.
        let mut parent: HashMap<String, String> = HashMap::new();
        for j in doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("joint"))
        {
            let get = |t: &str| {
                j.children()
                    .find(|c| c.has_tag_name(t))
                    .and_then(|c| c.attribute("link"))
                    .map(str::to_string)
            };
            if let (Some(p), Some(c)) = (get("parent"), get("child")) {
                parent.insert(c, p);
            }
        }
        let mut skip: Vec<(String, String)> = Vec::new();
        for l in &links {
            let mut p = parent.get(l);
            while let Some(x) = p {
                if links.contains(x) {
                    skip.push((l.clone(), x.clone()));
                    break;
                }
                p = parent.get(x);
            }
        }
        if let Some(s) = srdf {
            let t = std::fs::read_to_string(s).map_err(|e| format!("{}: {e}", s.display()))?;
            let d = roxmltree::Document::parse(&t).map_err(|e| e.to_string())?;
            for n in d
                .root_element()
                .children()
                .filter(|n| n.has_tag_name("disable_collisions"))
            {
                if let (Some(a), Some(b)) = (n.attribute("link1"), n.attribute("link2")) {
                    skip.push((a.to_string(), b.to_string()));
                }
            }
        }
        let body_of = |l: usize| elements[by_link[l][0]].body;
        let mut pairs = Vec::new();
        for a in 0..links.len() {
            for b in (a + 1)..links.len() {
                let skipped = skip.iter().any(|(x, y)| {
                    (x == &links[a] && y == &links[b]) || (x == &links[b] && y == &links[a])
                });
                if !skipped && body_of(a) != body_of(b) {
                    pairs.push((a, b));
                }
            }
        }
        Ok(MeshRobot {
            robot,
            links,
            pairs,
            elements,
            by_link,
            triangles,
        })
    }

    /// The index of a link in [`MeshRobot::links`].
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l == name)
    }
}

/// What FCL found colliding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshContact {
    /// Link `link` (index into [`MeshRobot::links`]) touches obstacle `obstacle`.
    Obstacle {
        /// The link.
        link: usize,
        /// The obstacle's index.
        obstacle: usize,
    },
    /// Two links touch.
    SelfPair {
        /// The first link.
        a: usize,
        /// The second link.
        b: usize,
    },
}

/// The nearest link–obstacle pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// FCL's distance (m); about 0 when touching.
    pub distance: Real,
    /// The link.
    pub link: usize,
    /// The obstacle.
    pub obstacle: usize,
}

/// An obstacle held as a triangle mesh: its world pose and size.
#[derive(Debug, Clone, Copy)]
enum Solid {
    /// Half extents.
    Box(Iso3, Vec3),
    /// Radius and half length along z.
    Cylinder(Iso3, Real, Real),
}

/// The mesh robot among FCL obstacles.
pub struct MeshWorld {
    /// The robot.
    pub robot: MeshRobot,
    obstacles: Vec<FclObject>,
    /// A ball around each obstacle (world centre, radius).
    balls: Vec<(Point3, Real)>,
    /// Obstacles held as triangle meshes (boxes, cylinders), for the test of a link inside
    /// one, which triangle intersection cannot see.
    solids: Vec<Option<Solid>>,
    poses: Vec<Iso3>,
    placed: Option<Vec<Real>>,
    /// Configurations checked so far.
    pub configurations: u64,
}

impl core::fmt::Debug for MeshWorld {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("MeshWorld")
            .field("robot", &self.robot)
            .field("obstacles", &self.obstacles.len())
            .finish()
    }
}

impl MeshWorld {
    /// The world of `robot` among `obstacles` (primitives with their world poses).
    pub fn new(robot: MeshRobot, obstacles: &[(Primitive, Iso3)]) -> MeshWorld {
        let n = robot.robot.chain().dof();
        let mut w = MeshWorld {
            robot,
            obstacles: Vec::new(),
            balls: Vec::new(),
            solids: Vec::new(),
            poses: vec![Iso3::identity(); n + 2],
            placed: None,
            configurations: 0,
        };
        w.set_obstacles(obstacles);
        w
    }

    /// Replaces the obstacles (the robot's meshes are kept: loading them is the slow part).
    ///
    /// Boxes and cylinders are held as triangle meshes (a cylinder as its containing prism,
    /// [`cylinder_mesh`]): FCL fits a bounding volume around a primitive at every
    /// mesh–primitive query, which was most of a validity check's time, never around a mesh.
    /// [`MeshWorld::set_primitive_obstacles`] keeps FCL's primitives instead.
    pub fn set_obstacles(&mut self, obstacles: &[(Primitive, Iso3)]) {
        self.set_obstacles_as(obstacles, true);
    }

    /// Replaces the obstacles, each as FCL's own primitive (exact, slower): the reference that
    /// the mesh-held obstacles of [`MeshWorld::set_obstacles`] are tested against.
    pub fn set_primitive_obstacles(&mut self, obstacles: &[(Primitive, Iso3)]) {
        self.set_obstacles_as(obstacles, false);
    }

    fn set_obstacles_as(&mut self, obstacles: &[(Primitive, Iso3)], meshes: bool) {
        self.obstacles = obstacles
            .iter()
            .map(|(p, pose)| {
                let mut o = match *p {
                    _ if !meshes => primitive_object(p),
                    Primitive::Box { size } => {
                        let m = box_mesh(size * 0.5);
                        FclObject::mesh(&m.vertices, &m.tris)
                    }
                    Primitive::Cylinder { height, radius } => {
                        let m = cylinder_mesh(radius, 0.5 * height);
                        FclObject::mesh(&m.vertices, &m.tris)
                    }
                    _ => primitive_object(p),
                };
                o.set_pose(pose);
                o
            })
            .collect();
        self.solids = obstacles
            .iter()
            .map(|(p, pose)| match *p {
                _ if !meshes => None,
                Primitive::Box { size } => Some(Solid::Box(*pose, size * 0.5)),
                Primitive::Cylinder { height, radius } => {
                    Some(Solid::Cylinder(*pose, radius, 0.5 * height))
                }
                _ => None,
            })
            .collect();
        self.balls = obstacles
            .iter()
            .map(|(p, pose)| (Point3::from(pose.translation.vector), primitive_radius(p)))
            .collect();
    }

    /// Whether obstacle `i` and element `e` touch: FCL's collision test, and for a box also
    /// whether the element lies inside it (a closed link mesh that does not cross the box's
    /// faces is wholly inside or wholly outside; the obstacles are too large to lie inside a
    /// link).
    fn touches(&self, e: &Element, i: usize) -> bool {
        let o = &self.obstacles[i];
        if !aabbs_overlap(&e.obj, o) {
            return false;
        }
        if e.obj.collide(o) {
            return true;
        }
        match &self.solids[i] {
            Some(Solid::Box(pose, h)) => {
                let p = pose.inverse_transform_point(&e.probe_world);
                p.x.abs() <= h.x && p.y.abs() <= h.y && p.z.abs() <= h.z
            }
            Some(Solid::Cylinder(pose, r, h)) => {
                let p = pose.inverse_transform_point(&e.probe_world);
                p.z.abs() <= *h
                    && p.x.hypot(p.y) <= *r / (std::f64::consts::PI / CYLINDER_SIDES as Real).cos()
            }
            None => false,
        }
    }

    /// The number of obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Places every collision element for `q`; `false` when FK fails (wrong length, NaN).
    pub fn place(&mut self, q: &[Real]) -> bool {
        if self.placed.as_deref() == Some(q) {
            return true;
        }
        if q.iter().any(|v| !v.is_finite())
            || self.robot.robot.body_poses(q, &mut self.poses).is_err()
        {
            self.placed = None;
            return false;
        }
        for e in &mut self.robot.elements {
            let pose = self.poses[e.body] * e.offset;
            e.obj.set_pose(&pose);
            e.center = pose * e.ball.0;
            e.probe_world = pose * e.probe;
        }
        self.placed = Some(q.to_vec());
        true
    }

    /// The pose of link `l`'s first collision element at the last placed configuration.
    pub fn element_pose(&self, l: usize) -> Iso3 {
        let e = &self.robot.elements[self.robot.by_link[l][0]];
        self.poses[e.body] * e.offset
    }

    /// The first contact FCL finds at `q` (links against obstacles, then link pairs); a
    /// configuration that cannot be placed is reported as a self contact of link 0 with itself.
    pub fn contact(&mut self, q: &[Real]) -> Option<MeshContact> {
        self.configurations += 1;
        if !self.place(q) {
            return Some(MeshContact::SelfPair { a: 0, b: 0 });
        }
        for e in &self.robot.elements {
            for i in 0..self.obstacles.len() {
                if self.touches(e, i) {
                    return Some(MeshContact::Obstacle {
                        link: e.link,
                        obstacle: i,
                    });
                }
            }
        }
        for &(a, b) in &self.robot.pairs {
            for &ea in &self.robot.by_link[a] {
                for &eb in &self.robot.by_link[b] {
                    let (x, y) = (&self.robot.elements[ea].obj, &self.robot.elements[eb].obj);
                    if aabbs_overlap(x, y) && x.collide(y) {
                        return Some(MeshContact::SelfPair { a, b });
                    }
                }
            }
        }
        None
    }

    /// True when FCL finds any collision at `q`.
    pub fn colliding(&mut self, q: &[Real]) -> bool {
        self.contact(q).is_some()
    }

    /// The nearest link–obstacle pair at `q` among the pairs `filter(link, obstacle)` accepts
    /// (FCL distance on every such pair); `None` when no pair is accepted or `q` cannot be placed.
    pub fn nearest(
        &mut self,
        q: &[Real],
        filter: impl Fn(usize, usize) -> bool,
    ) -> Option<Nearest> {
        if !self.place(q) {
            return None;
        }
        // Pairs by the lower bound of their balls; FCL's distance until no bound can beat it.
        let mut cand: Vec<(Real, usize, usize)> = Vec::new();
        for (k, e) in self.robot.elements.iter().enumerate() {
            for (i, (c, r)) in self.balls.iter().enumerate() {
                if filter(e.link, i) {
                    cand.push(((e.center - c).norm() - e.ball.1 - r, k, i));
                }
            }
        }
        cand.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best: Option<Nearest> = None;
        for (lb, k, i) in cand {
            if best.is_some_and(|b| lb >= b.distance) {
                break;
            }
            let e = &self.robot.elements[k];
            let d = e.obj.distance(&self.obstacles[i]).distance;
            if best.is_none_or(|b| d < b.distance) {
                best = Some(Nearest {
                    distance: d,
                    link: e.link,
                    obstacle: i,
                });
            }
        }
        best
    }

    /// The smallest FCL distance between two checked links at `q` (`INFINITY` without pairs).
    pub fn self_clearance(&mut self, q: &[Real]) -> Real {
        if !self.place(q) {
            return 0.0;
        }
        let mut best = Real::INFINITY;
        for &(a, b) in &self.robot.pairs {
            for &ea in &self.robot.by_link[a] {
                for &eb in &self.robot.by_link[b] {
                    let d = self.robot.elements[ea]
                        .obj
                        .distance(&self.robot.elements[eb].obj)
                        .distance;
                    best = best.min(d);
                }
            }
        }
        best
    }
}

/// The first colliding sample of a dense re-check.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshCollision {
    /// The move (index of its first configuration).
    pub segment: usize,
    /// Where on the move, `0..=1`.
    pub t: Real,
    /// What collides.
    pub contact: MeshContact,
}

/// The result of [`recheck_mesh_path`].
#[derive(Debug, Clone, PartialEq)]
pub struct MeshRecheck {
    /// Configurations checked.
    pub samples: u64,
    /// The first collision, `None` when the path is free.
    pub collision: Option<MeshCollision>,
}

impl MeshRecheck {
    /// True when no sample collides.
    pub fn is_free(&self) -> bool {
        self.collision.is_none()
    }
}

/// Densely re-checks `path` (straight joint-space moves) on the meshes: each move is cut into
/// sub-steps on which no point of the robot moves more than `step` (m), by mgp's motion bound
/// of the robot's geometry ([`Reach::segment_motion_bound`]: its convex parts contain the
/// meshes, so the bound holds for every mesh point). Stops at the first collision.
pub fn recheck_mesh_path<Q: AsRef<[Real]>>(
    world: &mut MeshWorld,
    reach: &Reach,
    path: &[Q],
    step: Real,
) -> MeshRecheck {
    let n = world.robot.robot.chain().dof();
    let mut out = MeshRecheck {
        samples: 0,
        collision: None,
    };
    let mut q = vec![0.0; n];
    for (si, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0].as_ref(), w[1].as_ref());
        let delta: Vec<Real> = (0..n).map(|j| b[j] - a[j]).collect();
        let bound = (0..n)
            .map(|k| {
                reach
                    .segment_motion_bound(k, &delta)
                    .unwrap_or(Real::INFINITY)
            })
            .fold(0.0, Real::max);
        let steps = (bound / step).ceil().clamp(1.0, 1e8) as usize;
        for i in usize::from(si > 0)..=steps {
            let t = i as Real / steps as Real;
            for j in 0..n {
                q[j] = a[j] + t * delta[j];
            }
            out.samples += 1;
            if let Some(contact) = world.contact(&q) {
                out.collision = Some(MeshCollision {
                    segment: si,
                    t,
                    contact,
                });
                return out;
            }
        }
    }
    if path.len() == 1 {
        out.samples += 1;
        if let Some(contact) = world.contact(path[0].as_ref()) {
            out.collision = Some(MeshCollision {
                segment: 0,
                t: 0.0,
                contact,
            });
        }
    }
    out
}
