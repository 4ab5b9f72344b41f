//! Bindings to Coal 3 (the FCL successor used by Pinocchio) through `cpp/coal_shim.cpp`, the
//! optional peer of `distance-bench`, and a module of that binary only (so nothing else links
//! `libcoal.so`). Compiled only when `build.rs` found Coal (`cfg(mgp_coal)`).
//!
//! Coal's fastest way to query one pair again and again is one reused `coal::ComputeDistance`
//! functor per pair, signed distance off; [`CoalPair`] is exactly that, at fixed poses, with one
//! of Coal's GJK variants and initial guesses ([`Setting`]).

use core::ffi::c_void;

use mgp_core::math::{Iso3, Point3};

use mgp_tests::fcl::pose_arrays;
use mgp_tests::pairs::Solid;

unsafe extern "C" {
    fn mgp_coal_sphere(r: f64) -> *mut c_void;
    fn mgp_coal_box(x: f64, y: f64, z: f64) -> *mut c_void;
    fn mgp_coal_capsule(r: f64, lz: f64) -> *mut c_void;
    fn mgp_coal_cylinder(r: f64, lz: f64) -> *mut c_void;
    fn mgp_coal_convex(
        xyz: *const f64,
        n_vertices: usize,
        tris: *const u32,
        n_tris: usize,
    ) -> *mut c_void;
    fn mgp_coal_geom_free(g: *mut c_void);
    fn mgp_coal_pair_new(
        a: *const c_void,
        ra: *const f64,
        ta: *const f64,
        b: *const c_void,
        rb: *const f64,
        tb: *const f64,
        variant: i32,
        guess: i32,
    ) -> *mut c_void;
    fn mgp_coal_pair_distance(pair: *mut c_void, pa: *mut f64, pb: *mut f64) -> f64;
    fn mgp_coal_pair_forget(pair: *mut c_void);
    fn mgp_coal_pair_free(pair: *mut c_void);
}

/// One of Coal's query settings: GJK variant × initial guess.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Setting {
    /// 0 vanilla GJK, 1 Polyak acceleration, 2 Nesterov acceleration.
    pub variant: i32,
    /// 0 default guess, 1 cached guess (the previous query of the pair), 2 bounding-volume guess.
    pub guess: i32,
}

impl Setting {
    /// All nine settings.
    pub const ALL: [Setting; 9] = {
        let mut s = [Setting {
            variant: 0,
            guess: 0,
        }; 9];
        let mut i = 0;
        while i < 9 {
            s[i] = Setting {
                variant: (i / 3) as i32,
                guess: (i % 3) as i32,
            };
            i += 1;
        }
        s
    };

    /// True when a query depends on the pair's previous one (the cached guess).
    pub fn warm(self) -> bool {
        self.guess == 1
    }

    /// A short name for reports.
    pub fn name(self) -> String {
        let v = ["gjk", "polyak", "nesterov"][self.variant as usize % 3];
        let g = ["default", "cached", "bv"][self.guess as usize % 3];
        format!("{v}/{g}")
    }
}

/// A Coal collision geometry (shared by the pairs built from it). Freed on drop.
#[derive(Debug)]
pub struct CoalGeom {
    ptr: *mut c_void,
}

impl CoalGeom {
    /// The geometry of `s`, as FCL gets it (a polyhedron by its hull vertices and triangles).
    pub fn new(s: &Solid) -> Self {
        // SAFETY: plain value arguments, or buffers of exactly 3·n doubles and 3·t indices that
        // Coal copies; the shim returns an owned object or NULL.
        let ptr = unsafe {
            match s {
                Solid::Sphere(r) => mgp_coal_sphere(*r),
                Solid::Cuboid(h) => mgp_coal_box(2.0 * h.x, 2.0 * h.y, 2.0 * h.z),
                Solid::Capsule(hl, r) => mgp_coal_capsule(*r, 2.0 * hl),
                Solid::Cylinder(hl, r) => mgp_coal_cylinder(*r, 2.0 * hl),
                Solid::Convex(c) => {
                    let xyz: Vec<f64> = c
                        .hull
                        .vertices
                        .iter()
                        .flat_map(|p| [p.x, p.y, p.z])
                        .collect();
                    let idx: Vec<u32> = c.hull.tris.iter().flatten().copied().collect();
                    mgp_coal_convex(
                        xyz.as_ptr(),
                        c.hull.vertices.len(),
                        idx.as_ptr(),
                        c.hull.tris.len(),
                    )
                }
            }
        };
        assert!(!ptr.is_null(), "Coal failed to create a geometry");
        CoalGeom { ptr }
    }
}

impl Drop for CoalGeom {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from the shim and is freed exactly once.
        unsafe { mgp_coal_geom_free(self.ptr) }
    }
}

/// A posed pair with its own reused `ComputeDistance` functor. Freed on drop.
#[derive(Debug)]
pub struct CoalPair {
    ptr: *mut c_void,
}

/// Coal's answer: its distance (≤ 0 when colliding; NaN when it threw) and nearest points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoalDistance {
    /// `min_distance`.
    pub distance: f64,
    /// Nearest point on the first shape (world frame).
    pub point_a: Point3,
    /// Nearest point on the second shape (world frame).
    pub point_b: Point3,
}

impl CoalPair {
    /// The pair `a` at `pose_a`, `b` at `pose_b`, queried with `setting`.
    pub fn new(a: &CoalGeom, pose_a: &Iso3, b: &CoalGeom, pose_b: &Iso3, setting: Setting) -> Self {
        let (ra, ta) = pose_arrays(pose_a);
        let (rb, tb) = pose_arrays(pose_b);
        // SAFETY: live geometries (the pair keeps its own references), arrays of 9 and 3.
        let ptr = unsafe {
            mgp_coal_pair_new(
                a.ptr,
                ra.as_ptr(),
                ta.as_ptr(),
                b.ptr,
                rb.as_ptr(),
                tb.as_ptr(),
                setting.variant,
                setting.guess,
            )
        };
        assert!(!ptr.is_null(), "Coal failed to create a pair");
        CoalPair { ptr }
    }

    /// Coal's distance (and, with a cached-guess setting, keeps the guess for the next query).
    #[inline]
    pub fn distance(&mut self) -> CoalDistance {
        let mut pa = [0.0; 3];
        let mut pb = [0.0; 3];
        // SAFETY: a live pair; out-pointers valid for 3 doubles each.
        let d = unsafe { mgp_coal_pair_distance(self.ptr, pa.as_mut_ptr(), pb.as_mut_ptr()) };
        CoalDistance {
            distance: d,
            point_a: Point3::new(pa[0], pa[1], pa[2]),
            point_b: Point3::new(pb[0], pb[1], pb[2]),
        }
    }

    /// Forgets the cached guess: the next query starts as a first one.
    #[inline]
    pub fn forget(&mut self) {
        // SAFETY: a live pair.
        unsafe { mgp_coal_pair_forget(self.ptr) }
    }
}

impl Drop for CoalPair {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from the shim and is freed exactly once.
        unsafe { mgp_coal_pair_free(self.ptr) }
    }
}
