//! The C ABI of mgp (`libmgp.a`, `libmgp.so`, header `include/mgp.h`).
//!
//! The conventions are stated in the header's preamble (`ffi/cbindgen.toml`); in short: every
//! symbol is prefixed `mgp_` / `MGP_`; every fallible function returns an `mgp_status`; out
//! parameters come last and are written only on success (the exception: `*needed`, which also
//! reports the size a too-small buffer needed); every buffer is followed by its length; inputs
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
//! files into robot and scene handles, tasks and multi-goal problems).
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
/// unit quaternion (norm within 1e-6 of 1; it is renormalized); outputs have `w >= 0`. The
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
    pub(crate) fn to_iso(self, what: &str) -> Res<Iso3> {
        let t = self.position.to_vec(what)?;
        let q = self.orientation;
        let c = [q.w, q.x, q.y, q.z];
        if !c.iter().all(|v| v.is_finite()) {
            return Err(Error::new(
                S::ErrNonFinite,
                format_args!("{what} is not finite"),
            ));
        }
        let n = libm::sqrt(c.iter().map(|v| v * v).sum::<Real>());
        if (n - 1.0).abs() > UNIT_TOLERANCE {
            return Err(Error::new(
                S::ErrInvalidArgument,
                format_args!("{what}: the orientation is not a unit quaternion (norm {n})"),
            ));
        }
        let rot = Rot3::new_normalize(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
        Ok(Iso3::from_parts(t.into(), rot))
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
