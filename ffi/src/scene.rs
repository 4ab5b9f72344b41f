//! Scene handles: the obstacles of a cell (spheres, boxes, capsules, cylinders, convex hulls of
//! vertex arrays), each with a pose and an id; added, moved and removed.

use crate::guard::{self, Error, Handle, Header, Kind, Res};
use crate::status::mgp_status;
use crate::{mgp_pose, mgp_vec3};
use mgp_core::geometry::{
    Capsule, ConvexPolyhedron, Cuboid, Cylinder, GeometryError, Shape, Sphere,
};
use mgp_core::math::{Iso3, Point3};

/// `mgp_shape.kind`: a ball of `radius` around the local origin.
pub const MGP_SHAPE_SPHERE: u32 = 1;
/// `mgp_shape.kind`: a box with `half_extents` along the local axes, centred.
pub const MGP_SHAPE_BOX: u32 = 2;
/// `mgp_shape.kind`: all points within `radius` of the segment from `-half_length·z` to
/// `+half_length·z`.
pub const MGP_SHAPE_CAPSULE: u32 = 3;
/// `mgp_shape.kind`: a flat-capped cylinder of `radius` along local z, from `-half_length` to
/// `+half_length`.
pub const MGP_SHAPE_CYLINDER: u32 = 4;
/// `mgp_shape.kind`: the convex hull of `vertices[0..vertex_count]` (local frame).
pub const MGP_SHAPE_CONVEX: u32 = 5;

/// An obstacle id that no obstacle has (ids start at 1).
pub const MGP_NO_ID: u32 = 0xFFFF_FFFF;

/// A convex shape in its local frame. Only the fields of its `kind` are read (zero the rest);
/// dimensions are finite and >= 0. Vertices are copied when the shape is added.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct mgp_shape {
    /// One of `MGP_SHAPE_SPHERE`, `_BOX`, `_CAPSULE`, `_CYLINDER`, `_CONVEX`.
    pub kind: u32,
    /// Sphere, capsule and cylinder radius (m).
    pub radius: f64,
    /// Capsule and cylinder half length along local z (m).
    pub half_length: f64,
    /// Box half extents (m).
    pub half_extents: mgp_vec3,
    /// Convex hull vertices (local frame), `vertex_count` of them (at least 1).
    pub vertices: *const mgp_vec3,
    /// The number of `vertices`.
    pub vertex_count: usize,
}

pub(crate) fn geometry_error(e: GeometryError) -> Error {
    let status = match e {
        GeometryError::NonFinite => mgp_status::ErrNonFinite,
        GeometryError::NoConvergence => mgp_status::ErrNoConvergence,
        GeometryError::CapacityExceeded => mgp_status::ErrCapacity,
        GeometryError::InvalidIndex => mgp_status::ErrNotFound,
        _ => mgp_status::ErrInvalidShape,
    };
    Error::new(status, format_args!("{e}"))
}

impl mgp_shape {
    /// The shape as an owned core shape (vertices copied).
    ///
    /// # Safety
    /// For `MGP_SHAPE_CONVEX`, `vertices` must be NULL or valid for `vertex_count` values.
    pub(crate) unsafe fn to_shape(self) -> Res<Shape<'static>> {
        let g = geometry_error;
        Ok(match self.kind {
            MGP_SHAPE_SPHERE => Shape::Sphere(Sphere::new(self.radius).map_err(g)?),
            MGP_SHAPE_BOX => {
                let h = self.half_extents;
                let v = mgp_core::math::Vec3::new(h.x, h.y, h.z);
                Shape::Cuboid(Cuboid::new(v).map_err(g)?)
            }
            MGP_SHAPE_CAPSULE => {
                Shape::Capsule(Capsule::new(self.half_length, self.radius).map_err(g)?)
            }
            MGP_SHAPE_CYLINDER => {
                Shape::Cylinder(Cylinder::new(self.half_length, self.radius).map_err(g)?)
            }
            MGP_SHAPE_CONVEX => {
                if self.vertex_count == 0 {
                    return Err(Error::new(
                        mgp_status::ErrInvalidShape,
                        "a convex shape needs at least one vertex",
                    ));
                }
                // SAFETY: caller contract.
                let v = unsafe { guard::slice(self.vertices, self.vertex_count, "vertices")? };
                let points: Vec<Point3> = v.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect();
                Shape::Convex(ConvexPolyhedron::new(points).map_err(g)?)
            }
            k => {
                return Err(Error::new(
                    mgp_status::ErrInvalidShape,
                    format_args!("unknown shape kind {k}"),
                ));
            }
        })
    }
}

/// An opaque set of obstacles. Create with `mgp_scene_new`, free with `mgp_scene_free`.
pub struct mgp_scene {
    _private: [u8; 0],
}

pub(crate) struct Obstacle {
    pub id: u32,
    pub shape: Shape<'static>,
    pub pose: Iso3,
}

/// What an `mgp_scene *` points to.
pub(crate) struct SceneHandle {
    header: Header,
    /// In insertion order (so results are deterministic).
    pub obstacles: Vec<Obstacle>,
    next_id: u32,
}

impl Handle for SceneHandle {
    const KIND: Kind = Kind::Scene;
    fn header(&self) -> &Header {
        &self.header
    }
}

impl SceneHandle {
    /// A scene of `obstacles` (ids as given; new ids follow the largest).
    pub(crate) fn with_obstacles(obstacles: Vec<Obstacle>) -> SceneHandle {
        let next_id = obstacles.iter().map(|o| o.id).max().unwrap_or(0) + 1;
        SceneHandle {
            header: Header::default(),
            obstacles,
            next_id,
        }
    }

    fn index(&self, id: u32) -> Res<usize> {
        self.obstacles
            .iter()
            .position(|o| o.id == id)
            .ok_or_else(|| {
                Error::new(
                    mgp_status::ErrNotFound,
                    format_args!("no obstacle with id {id}"),
                )
            })
    }
}

/// Creates an empty scene.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_OUT_OF_MEMORY` (no room for another handle).
///
/// # Safety
/// `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_new(out: *mut *mut mgp_scene) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        let h = guard::register(SceneHandle {
            header: Header::default(),
            obstacles: Vec::new(),
            next_id: 1,
        })?;
        // SAFETY: caller contract.
        unsafe { guard::write(out, h.cast::<mgp_scene>(), "out") }
    })
}

/// Frees a scene: as `mgp_robot_free`, the handle is invalid from now on and the obstacles
/// live until the last planner or multi-goal problem built on the scene is freed. NULL is a
/// no-op; a pointer that is not a live scene handle is ignored.
///
/// # Safety
/// No other thread may be in a call given `scene` itself (planners and problems built on it
/// may be running).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_free(scene: *mut mgp_scene) {
    guard::release(scene.cast::<SceneHandle>())
}

pub(crate) fn with_scene_ref(
    scene: *const mgp_scene,
    f: impl FnOnce(&SceneHandle) -> Res,
) -> mgp_status {
    guard::with_ref(scene.cast::<SceneHandle>(), "scene", f)
}

pub(crate) fn with_scene(
    scene: *mut mgp_scene,
    f: impl FnOnce(&mut SceneHandle) -> Res,
) -> mgp_status {
    guard::with(scene.cast::<SceneHandle>(), "scene", f)
}

/// Adds an obstacle (the shape is copied) placed by `pose`; `*id` receives its id (ids start
/// at 1, increase, and are never reused within a scene).
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_INVALID_SHAPE` (unknown kind,
/// negative dimension, no vertices), `MGP_STATUS_ERR_NON_FINITE`,
/// `MGP_STATUS_ERR_INVALID_ARGUMENT` (not a unit quaternion), `MGP_STATUS_ERR_CAPACITY`.
///
/// # Safety
/// `shape` and `pose` NULL or valid for reading; a convex shape's `vertices` valid for
/// `vertex_count` values; `id` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_add_obstacle(
    scene: *mut mgp_scene,
    shape: *const mgp_shape,
    pose: *const mgp_pose,
    id: *mut u32,
) -> mgp_status {
    with_scene(scene, |s| {
        guard::check_out(id, "id")?;
        // SAFETY: caller contract (shape readable, its vertices valid).
        let shape = unsafe { guard::read(shape, "shape")?.to_shape()? };
        // SAFETY: caller contract.
        let pose = unsafe { guard::read(pose, "pose")? }.to_iso("pose")?;
        if s.next_id == MGP_NO_ID {
            return Err(Error::new(
                mgp_status::ErrCapacity,
                "obstacle ids are exhausted",
            ));
        }
        let new = s.next_id;
        s.obstacles.push(Obstacle {
            id: new,
            shape,
            pose,
        });
        s.next_id += 1;
        s.header().changed();
        // SAFETY: caller contract.
        unsafe { guard::write(id, new, "id") }
    })
}

/// Moves obstacle `id` to `pose`.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT`, `MGP_STATUS_ERR_NOT_FOUND`,
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_INVALID_ARGUMENT` (not a unit quaternion).
///
/// # Safety
/// `pose` NULL or valid for reading.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_move_obstacle(
    scene: *mut mgp_scene,
    id: u32,
    pose: *const mgp_pose,
) -> mgp_status {
    with_scene(scene, |s| {
        // SAFETY: caller contract.
        let pose = unsafe { guard::read(pose, "pose")? }.to_iso("pose")?;
        let i = s.index(id)?;
        s.obstacles[i].pose = pose;
        s.header().changed();
        Ok(())
    })
}

/// Removes obstacle `id`. Errors: `MGP_STATUS_ERR_NOT_FOUND`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_remove_obstacle(scene: *mut mgp_scene, id: u32) -> mgp_status {
    with_scene(scene, |s| {
        let i = s.index(id)?;
        s.obstacles.remove(i);
        s.header().changed();
        Ok(())
    })
}

/// The ids of the obstacles, in insertion order, into `ids` (`len` entries); `*needed` (if not
/// NULL) receives the obstacle count. `(NULL, 0)` asks for the count only (it returns
/// `MGP_STATUS_ERR_BUFFER_TOO_SMALL` unless the scene is empty).
///
/// # Safety
/// `ids` NULL or valid for `len` entries; `needed` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_obstacle_ids(
    scene: *const mgp_scene,
    ids: *mut u32,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    with_scene_ref(scene, |s| {
        let v: Vec<u32> = s.obstacles.iter().map(|o| o.id).collect();
        // SAFETY: caller contract.
        unsafe { guard::write_items(&v, ids, len, needed, "ids") }
    })
}

/// The number of obstacles.
///
/// # Safety
/// `count` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_obstacle_count(
    scene: *const mgp_scene,
    count: *mut usize,
) -> mgp_status {
    with_scene_ref(scene, |s| {
        // SAFETY: caller contract.
        unsafe { guard::write(count, s.obstacles.len(), "count") }
    })
}

/// The pose of obstacle `id`. Errors: `MGP_STATUS_ERR_NOT_FOUND`.
///
/// # Safety
/// `pose` NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_scene_obstacle_pose(
    scene: *const mgp_scene,
    id: u32,
    pose: *mut mgp_pose,
) -> mgp_status {
    with_scene_ref(scene, |s| {
        guard::check_out(pose, "pose")?;
        let i = s.index(id)?;
        let p = mgp_pose::from_iso(&s.obstacles[i].pose);
        // SAFETY: caller contract.
        unsafe { guard::write(pose, p, "pose") }
    })
}

/// Test hook, not part of the C ABI: the next obstacle id `scene` hands out is `id`, so a
/// test can exhaust the ids (`MGP_STATUS_ERR_CAPACITY` of `mgp_scene_add_obstacle`) without
/// adding 2^32 - 1 obstacles. Ids are never reused, so a long-running program that adds and
/// removes obstacles reaches the same state. Not a live scene: ignored.
///
/// # Safety
/// No other thread may be using `scene`.
#[doc(hidden)]
pub unsafe fn test_set_next_obstacle_id(scene: *mut mgp_scene, id: u32) {
    if let Ok(s) = guard::resolve(scene.cast::<SceneHandle>(), "scene") {
        s.next_id = id;
    }
}

// ------------------------------------------------------------------------------------------
// Shapes registered once, for distance queries by handle.

/// An opaque shape registered once with `mgp_shape_new` (its description, convex vertices
/// included, is copied then and never again) and queried by handle with `mgp_shape_distance`;
/// free it with `mgp_shape_free`. A shape is never changed after creation, so one shape may be
/// used by any number of threads at the same time.
pub struct mgp_shape_handle {
    _private: [u8; 0],
}

/// What an `mgp_shape_handle *` points to.
/// `repr(C)`, the shape first: the shape and the header's flags (the only fields a
/// successful query reads) are adjacent, the header's message last.
#[repr(C)]
pub(crate) struct ShapeHandle {
    pub shape: Shape<'static>,
    header: Header,
}

impl Handle for ShapeHandle {
    const KIND: Kind = Kind::Shape;
    fn header(&self) -> &Header {
        &self.header
    }
}

/// Registers the shape `shape` (copied, convex vertices included); `*out` receives the handle.
///
/// Errors: `MGP_STATUS_ERR_NULL_ARGUMENT` (`shape`, `out`, NULL vertices of a convex shape),
/// `MGP_STATUS_ERR_INVALID_SHAPE` (unknown kind, negative dimension, no vertices),
/// `MGP_STATUS_ERR_NON_FINITE`, `MGP_STATUS_ERR_INVALID_ARGUMENT` (misaligned pointers),
/// `MGP_STATUS_OUT_OF_MEMORY` (no room for another handle).
///
/// # Safety
/// `shape` NULL or valid for reading, a convex shape's `vertices` valid for `vertex_count`
/// values; `out` NULL or valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_shape_new(
    shape: *const mgp_shape,
    out: *mut *mut mgp_shape_handle,
) -> mgp_status {
    guard::call(|| {
        guard::check_out(out, "out")?;
        // SAFETY: caller contract.
        let shape = unsafe { guard::read(shape, "shape")?.to_shape()? };
        let h = guard::register(ShapeHandle {
            header: Header::default(),
            shape,
        })?;
        // SAFETY: checked above; caller contract.
        unsafe { guard::write(out, h.cast::<mgp_shape_handle>(), "out") }
    })
}

/// Frees a shape. NULL is a no-op; a value that is not a live shape handle is ignored.
///
/// # Safety
/// No other thread may be using `shape`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_shape_free(shape: *mut mgp_shape_handle) {
    guard::release(shape.cast::<ShapeHandle>())
}
