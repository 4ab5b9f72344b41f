//! Bindings to FCL 0.7 through the C shim in `cpp/fcl_shim.cpp`.
//!
//! FCL is the field's reference C++ collision library. Its distance query is run with the libccd
//! GJK solver at `distance_tolerance = 1e-9` with nearest points; FCL 0.7 is known to overestimate
//! some distances even so (FCL issues #508, #589, #366), which is why every disagreement is settled
//! by [`crate::exact`].

use core::ffi::c_void;

use mgp_core::math::{Iso3, Point3};

unsafe extern "C" {
    fn mgp_fcl_sphere(r: f64) -> *mut c_void;
    fn mgp_fcl_box(x: f64, y: f64, z: f64) -> *mut c_void;
    fn mgp_fcl_capsule(r: f64, lz: f64) -> *mut c_void;
    fn mgp_fcl_cylinder(r: f64, lz: f64) -> *mut c_void;
    fn mgp_fcl_convex(
        xyz: *const f64,
        n_vertices: usize,
        tris: *const u32,
        n_tris: usize,
    ) -> *mut c_void;
    fn mgp_fcl_mesh(
        xyz: *const f64,
        n_vertices: usize,
        tris: *const u32,
        n_tris: usize,
    ) -> *mut c_void;
    fn mgp_fcl_set_pose(obj: *mut c_void, r: *const f64, t: *const f64);
    fn mgp_fcl_distance(
        a: *const c_void,
        b: *const c_void,
        dist: *mut f64,
        pa: *mut f64,
        pb: *mut f64,
    ) -> i32;
    fn mgp_fcl_collide(a: *const c_void, b: *const c_void) -> i32;
    fn mgp_fcl_free(obj: *mut c_void);
}

/// An FCL collision object (geometry plus pose). Freed on drop.
#[derive(Debug)]
pub struct FclObject {
    ptr: *mut c_void,
}

// SAFETY: an FCL collision object is a plain heap object with no thread affinity; queries only
// read it, and `set_pose` takes `&mut self`.
unsafe impl Send for FclObject {}
// SAFETY: see above: shared references only ever run read-only FCL queries.
unsafe impl Sync for FclObject {}

/// FCL's answer to a distance query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FclDistance {
    /// FCL's `min_distance`: ≤ 0 when FCL found the shapes colliding.
    pub distance: f64,
    /// Nearest point on the first object (world frame).
    pub point_a: Point3,
    /// Nearest point on the second object (world frame).
    pub point_b: Point3,
}

impl FclDistance {
    /// True when FCL reports a collision (libccd returns -1 for colliding shapes).
    pub fn is_colliding(&self) -> bool {
        self.distance <= 0.0
    }
}

/// Vertices and triangles as the shim reads them (xyz triples, index triples).
fn flatten(vertices: &[Point3], tris: &[[u32; 3]]) -> (Vec<f64>, Vec<u32>) {
    let n = vertices.len() as u32;
    assert!(
        tris.iter().flatten().all(|&i| i < n),
        "face index out of range"
    );
    let xyz = vertices.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let idx = tris.iter().flatten().copied().collect();
    (xyz, idx)
}

fn wrap(ptr: *mut c_void) -> FclObject {
    assert!(!ptr.is_null(), "FCL failed to create an object");
    FclObject { ptr }
}

impl FclObject {
    /// A sphere of radius `r`.
    pub fn sphere(r: f64) -> Self {
        // SAFETY: plain value arguments; the shim returns an owned object or NULL.
        wrap(unsafe { mgp_fcl_sphere(r) })
    }
    /// A box with half extents `h` (FCL itself takes full side lengths).
    pub fn cuboid(h: [f64; 3]) -> Self {
        // SAFETY: as above.
        wrap(unsafe { mgp_fcl_box(2.0 * h[0], 2.0 * h[1], 2.0 * h[2]) })
    }
    /// A capsule along z with core half-length `half_length` and radius `r`.
    pub fn capsule(half_length: f64, r: f64) -> Self {
        // SAFETY: as above.
        wrap(unsafe { mgp_fcl_capsule(r, 2.0 * half_length) })
    }
    /// A cylinder along z with half-length `half_length` and radius `r`.
    pub fn cylinder(half_length: f64, r: f64) -> Self {
        // SAFETY: as above.
        wrap(unsafe { mgp_fcl_cylinder(r, 2.0 * half_length) })
    }
    /// A convex polytope from its hull vertices and outward (counter-clockwise) triangles.
    pub fn convex(vertices: &[Point3], tris: &[[u32; 3]]) -> Self {
        let (xyz, idx) = flatten(vertices, tris);
        // SAFETY: the buffers hold exactly 3·n and 3·tris.len() elements; FCL copies them.
        wrap(unsafe { mgp_fcl_convex(xyz.as_ptr(), vertices.len(), idx.as_ptr(), tris.len()) })
    }

    /// A triangle mesh (any shape, open or closed) as FCL's OBBRSS hierarchy: the reference
    /// geometry of a URDF collision mesh. Distances between two meshes, or a mesh and a
    /// primitive, are FCL's triangle distances; an overlap gives about 0 (FCL returns a tiny
    /// positive value, never a negative one), so decide collisions with [`FclObject::collide`].
    pub fn mesh(vertices: &[Point3], tris: &[[u32; 3]]) -> Self {
        let (xyz, idx) = flatten(vertices, tris);
        // SAFETY: the buffers hold exactly 3·n and 3·tris.len() elements; FCL copies them.
        wrap(unsafe { mgp_fcl_mesh(xyz.as_ptr(), vertices.len(), idx.as_ptr(), tris.len()) })
    }

    /// Places the object in the world.
    pub fn set_pose(&mut self, pose: &Iso3) {
        let (r, t) = pose_arrays(pose);
        // SAFETY: `self.ptr` is a live object; the arrays have 9 and 3 elements.
        unsafe { mgp_fcl_set_pose(self.ptr, r.as_ptr(), t.as_ptr()) }
    }

    /// FCL's distance to `other` (libccd, tolerance 1e-9, nearest points).
    #[inline]
    pub fn distance(&self, other: &FclObject) -> FclDistance {
        let mut d = 0.0;
        let mut pa = [0.0; 3];
        let mut pb = [0.0; 3];
        // SAFETY: both objects are live; the out-pointers are valid for 1, 3 and 3 doubles.
        let rc = unsafe {
            mgp_fcl_distance(
                self.ptr,
                other.ptr,
                &mut d,
                pa.as_mut_ptr(),
                pb.as_mut_ptr(),
            )
        };
        assert_eq!(rc, 0, "FCL threw in distance()");
        FclDistance {
            distance: d,
            point_a: Point3::new(pa[0], pa[1], pa[2]),
            point_b: Point3::new(pb[0], pb[1], pb[2]),
        }
    }

    /// The shim's object (an `fcl::CollisionObjectd*`), for the queries of other shims.
    pub fn as_ptr(&self) -> *const c_void {
        self.ptr
    }

    /// FCL's boolean collision test against `other` (libccd).
    pub fn collide(&self, other: &FclObject) -> bool {
        // SAFETY: both objects are live.
        let rc = unsafe { mgp_fcl_collide(self.ptr, other.ptr) };
        assert!(rc >= 0, "FCL threw in collide()");
        rc == 1
    }
}

impl Drop for FclObject {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from the shim and is freed exactly once.
        unsafe { mgp_fcl_free(self.ptr) }
    }
}

/// The pose as FCL's shim takes it: a row-major rotation matrix and a translation.
pub fn pose_arrays(pose: &Iso3) -> ([f64; 9], [f64; 3]) {
    let m = pose.rotation.to_rotation_matrix();
    let m = m.matrix();
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = m[(i, j)];
        }
    }
    let t = pose.translation.vector;
    (r, [t.x, t.y, t.z])
}
