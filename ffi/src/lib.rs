//! The C ABI of mgp (`libmgp.a`, `libmgp.so`, header `include/mgp.h`).
//!
//! The conventions are stated in the header's preamble (`ffi/cbindgen.toml`); in short: every
//! symbol is prefixed `mgp_` / `MGP_`; every fallible function returns an `mgp_status`; out
//! parameters come last and are written only on success (the exceptions: `*needed`, which also
//! reports the size a too-small buffer needed, and `mgp_shape_distance_many`'s results before
//! a failing pair, with `*done`); every buffer is followed by its length; inputs
//! are copied, never retained; handles are opaque tokens (never reissued) validated on every
//! call.
//!
//! # Safety
//! Every export is `unsafe` for one shared reason, stated once here and in the header: pointer
//! arguments must be NULL or valid for the documented number of elements, and a handle that a
//! call changes (passed non-`const`) must not be used by another thread during that call
//! (`const` handles may be read by many threads at once). Everything else (NULL, freed
//! handles, NaN, wrong lengths, misalignment) is checked and reported as a status.
//!
//! Modules: [`status`] (codes), [`guard`] (the one guard: handle registry, pointer checks,
//! panic boundary), [`robot`], [`scene`] (obstacles), [`kinematics`], [`distance`],
//! [`planner`] (point-to-point planning, on the heap or in caller memory), [`multi_goal`]
//! (multi-goal planning over `mgp_core::sequence::planner`, likewise), [`scene_file`] (scene
//! files into robot and scene handles, tasks and multi-goal problems), [`trajectory`] (paths
//! timed for a controller, in caller memory, sampled or streamed).
//!
//! Multi-goal planning has its own handle (`mgp_mtp`: one problem, its MTP graph, stored paths
//! and search block) rather than functions on `mgp_planner`, since its memory is sized by the
//! problem; its outcomes take status values 39–41 of the planner range (32–63).

// The per-function `# Safety` sections state only what differs from the crate-level contract.
#![allow(clippy::missing_safety_doc)]
// Errors carry their message in fixed storage (no allocation on error paths); they are
// returned once per call, so their size does not matter.
#![allow(clippy::result_large_err)]
// The exported types carry their C names.
#![allow(non_camel_case_types)]

pub mod distance;
pub mod guard;
pub mod kinematics;
pub mod multi_goal;
pub mod planner;
pub mod robot;
pub mod scene;
pub mod scene_file;
pub mod status;
pub mod trajectory;

pub use status::mgp_status;

use guard::{Error, Res};
use mgp_core::math::{Iso3, Point3, Real, Rot3, Vec3};
use status::mgp_status as S;

/// The ABI version of this header; bumped on every incompatible change.
pub const MGP_ABI_VERSION: u32 = 2;

/// The ABI version the linked library implements; compare it with `MGP_ABI_VERSION`.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_abi_version() -> u32 {
    MGP_ABI_VERSION
}

/// A 3D vector or point (metres).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct mgp_vec3 {
    /// x
    pub x: f64,
    /// y
    pub y: f64,
    /// z
    pub z: f64,
}

/// A unit quaternion `w + xi + yj + zk`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct mgp_quat {
    /// Real part.
    pub w: f64,
    /// i
    pub x: f64,
    /// j
    pub y: f64,
    /// k
    pub z: f64,
}

/// A rigid transform: rotate by `orientation`, then translate by `position`. Inputs must have a
/// unit quaternion (norm within 1e-6 of 1; it is renormalized unless already unit to rounding,
/// squared norm within 8 ulp of 1); outputs have `w >= 0`. The
/// identity is `{{0, 0, 0}, {1, 0, 0, 0}}`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct mgp_pose {
    /// Translation (metres).
    pub position: mgp_vec3,
    /// Rotation.
    pub orientation: mgp_quat,
}

/// The range of one joint (rad for revolute, m for prismatic joints).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct mgp_joint_limits {
    /// Lower limit.
    pub min: f64,
    /// Upper limit.
    pub max: f64,
}

/// How far a quaternion's norm may be from 1 (accepts float-printed and f32-converted inputs).
const UNIT_TOLERANCE: Real = 1e-6;
/// The squared norms within [`UNIT_TOLERANCE`] of 1 (the check without a square root).
const UNIT_LO: Real = (1.0 - UNIT_TOLERANCE) * (1.0 - UNIT_TOLERANCE);
/// See [`UNIT_LO`].
const UNIT_HI: Real = (1.0 + UNIT_TOLERANCE) * (1.0 + UNIT_TOLERANCE);
/// How far a squared norm may be from 1 for the quaternion to be used as given (8 ulp: what
/// normalizing in double precision and summing the squares leave; a rotation this far from
/// orthonormal moves a point 1 m away by about 1e-15 m).
const UNIT_AS_GIVEN: Real = 8.0 * Real::EPSILON;

impl mgp_vec3 {
    pub(crate) fn to_vec(self, what: &str) -> Res<Vec3> {
        let v = Vec3::new(self.x, self.y, self.z);
        if !mgp_core::math::is_finite_vec(&v) {
            return Err(Error::new(
                S::ErrNonFinite,
                format_args!("{what} is not finite"),
            ));
        }
        Ok(v)
    }
    pub(crate) fn from_point(p: &Point3) -> mgp_vec3 {
        mgp_vec3 {
            x: p.x,
            y: p.y,
            z: p.z,
        }
    }
}

impl mgp_pose {
    /// The transform, checked: finite, a unit quaternion within [`UNIT_TOLERANCE`] (one not
    /// already unit to rounding, [`UNIT_AS_GIVEN`], is renormalized as nalgebra's
    /// `new_normalize` does). The success path is a few multiplications and compares; the
    /// error path says which check failed.
    #[inline]
    pub(crate) fn to_iso(self, what: &str) -> Res<Iso3> {
        self.try_iso().ok_or_else(|| self.iso_error(what))
    }

    /// [`mgp_pose::to_iso`] without the message (`None` when it would fail), for fast paths.
    #[inline(always)]
    pub(crate) fn try_iso(self) -> Option<Iso3> {
        let (p, q) = (self.position, self.orientation);
        // Summed in nalgebra's order (`norm_squared` of `[i, j, k, w]`), for identical bits.
        let n2 = (q.x * q.x + q.z * q.z) + (q.y * q.y + q.w * q.w);
        // NaN fails every comparison and an infinite component makes the norm infinite, so
        // the range check on the norm also covers a non-finite quaternion.
        let finite = p.x.is_finite() && p.y.is_finite() && p.z.is_finite();
        if !(finite && (UNIT_LO..=UNIT_HI).contains(&n2)) {
            return None;
        }
        let q = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
        // A quaternion normalized in double precision (the common input) is used as given:
        // renormalizing it would only move its last bits. Others are divided by their norm.
        let rot = if (n2 - 1.0).abs() <= UNIT_AS_GIVEN {
            Rot3::new_unchecked(q)
        } else {
            Rot3::new_unchecked(q / libm::sqrt(n2))
        };
        Some(Iso3::from_parts(Vec3::new(p.x, p.y, p.z).into(), rot))
    }

    /// Why [`mgp_pose::to_iso`] refused this pose.
    #[cold]
    #[inline(never)]
    fn iso_error(self, what: &str) -> Error {
        if let Err(e) = self.position.to_vec(what) {
            return e;
        }
        let q = self.orientation;
        let c = [q.w, q.x, q.y, q.z];
        if !c.iter().all(|v| v.is_finite()) {
            return Error::new(S::ErrNonFinite, format_args!("{what} is not finite"));
        }
        let n = libm::sqrt(c.iter().map(|v| v * v).sum::<Real>());
        Error::new(
            S::ErrInvalidArgument,
            format_args!("{what}: the orientation is not a unit quaternion (norm {n})"),
        )
    }

    pub(crate) fn from_iso(iso: &Iso3) -> mgp_pose {
        let q = iso.rotation.quaternion();
        // One sign of the double cover, so printed results are stable.
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        let t = iso.translation.vector;
        mgp_pose {
            position: mgp_vec3 {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            orientation: mgp_quat {
                w: s * q.w,
                x: s * q.i,
                y: s * q.j,
                z: s * q.k,
            },
        }
    }
}
