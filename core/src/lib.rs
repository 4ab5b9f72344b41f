//! # mgp-core
//!
//! Path planning for industrial robot arms after Wurll & Henrich, *Point-to-Point and Multi-Goal
//! Path Planning for Industrial Robots*: weighted A* in an implicit, discretized C-space whose
//! collision test is a distance computation in the workspace.
//!
//! ## Design goals
//! - **No heap allocation.** The crate is `#![no_std]`; shapes, hierarchies and (later) search
//!   arenas live in storage the caller provides. The `alloc` feature only adds owned variants of
//!   that storage; nothing grows behind the caller's back.
//! - **Exact or conservative, never wrong.** A distance is exact to ~1e-10 relative, or the query
//!   says it could not decide ([`geometry::GeometryError::NoConvergence`]); a collision is never reported as free.
//! - **Deterministic.** All math goes through `libm`, and `min`/`max` through explicit forms
//!   ([`math::MinMax`]: the sign of a `±0` tie is specified), so results are bit-identical on
//!   every target (checked on a Cortex-M4 and a Cortex-M7 under QEMU by
//!   `examples_embedded/run.sh`).
//!
//! ## The data path
//! [`geometry`] holds the shapes ([`geometry::Shape`]), their bounding boxes
//! ([`geometry::bounding`]), the pairwise distance ([`geometry::distance()`]) and the paper's
//! hierarchical distance between collision classes ([`geometry::hierarchy`]).
//! [`kinematics`] holds the serial chains, their forward kinematics and the analytic inverse
//! kinematics with every solution ([`kinematics::Arm`]); [`models`] the built-in robots;
//! [`discretization`] the paper's C-space discretization (section 2.2) and the per-joint lengths
//! of its free test (section 2.4).
//! [`robot`] is a robot's workspace model: per-link capsules and convex hulls, the tool and the
//! self-collision pairs ([`robot::builtin`] for the built-in models); `urdf` (with `std`)
//! imports all of it from URDF and SRDF files.
//! [`scene`] puts robot and obstacles together, [`collision`] is the free test of a grid node,
//! [`search`] the point-to-point planner (weighted A*, arena memory, bidirectional, switching);
//! [`trajectory`] times its path for a controller (velocity, acceleration and jerk limits).
//!
//! ## Not supported (yet)
//! Penetration depth, non-convex shapes other than as unions of convex parts, continuous
//! collision detection.
#![no_std]
#![deny(unsafe_code)]
#![deny(missing_docs)]
#![warn(clippy::std_instead_of_core, clippy::std_instead_of_alloc)]

#[cfg(feature = "alloc")]
extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

pub mod collision;
pub mod discretization;
pub mod geometry;
pub mod kinematics;
pub mod math;
pub mod models;
#[cfg(feature = "std")]
pub mod moveit;
pub mod robot;
pub mod scene;
#[cfg(feature = "std")]
pub mod scene_file;
pub mod search;
pub mod sequence;
pub mod storage;
pub mod trajectory;
#[cfg(feature = "std")]
pub mod urdf;
