//! OMPL 1.5's RRTConnect with path simplification, through the C++ shim in `cpp/ompl_shim.cpp`:
//! the peer planner of `ptp-bench`.
//!
//! Configured as MoveIt configures it: a real-vector space with the robot's joint limits,
//! RRTConnect at its default range (0.2 × the space's maximum extent), discrete motion checks at
//! a validity-checking resolution that is a fraction of the maximum extent (MoveIt's
//! `longest_valid_segment_fraction`, 0.01 in [`OmplOptions::default`]), and
//! `PathSimplifier::simplify` with a time limit. Each run is seeded: the shim seeds the state
//! sampler, the planner's and the simplifier's random number generators from
//! [`OmplOptions::seed`].
//!
//! The validity checker is a Rust closure; the benchmark passes the FCL check of
//! [`crate::recheck::FclWorld`], so OMPL and the re-check see identical geometry.

use core::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};

type ValidFn = unsafe extern "C" fn(*mut c_void, *const f64, usize) -> i32;
type StateFn = unsafe extern "C" fn(*mut c_void, *const f64, usize);

#[repr(C)]
#[derive(Debug, Default, Clone, Copy)]
struct RawResult {
    solved: i32,
    solve_ms: f64,
    simplify_ms: f64,
    raw_states: usize,
    states: usize,
    raw_length: f64,
    length: f64,
}

unsafe extern "C" {
    fn mgp_ompl_rrtconnect(
        n: usize,
        lo: *const f64,
        hi: *const f64,
        start: *const f64,
        goal: *const f64,
        valid: ValidFn,
        valid_ud: *mut c_void,
        seed: u32,
        time_limit: f64,
        simplify_time: f64,
        range: f64,
        resolution: f64,
        emit: StateFn,
        emit_ud: *mut c_void,
        out: *mut RawResult,
    ) -> i32;
}

/// Settings of one RRTConnect run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OmplOptions {
    /// The seed of this run.
    pub seed: u32,
    /// RRTConnect's time limit (s).
    pub time_limit: f64,
    /// The simplifier's time limit (s); 0 skips simplification.
    pub simplify_time: f64,
    /// RRTConnect's range; 0 = OMPL's and MoveIt's default (0.2 × maximum extent).
    pub range: f64,
    /// Validity-checking resolution as a fraction of the maximum extent.
    pub resolution: f64,
}

impl Default for OmplOptions {
    fn default() -> Self {
        OmplOptions {
            seed: 1,
            time_limit: 10.0,
            simplify_time: 1.0,
            range: 0.0,
            resolution: 0.01,
        }
    }
}

/// What one run returned.
#[derive(Debug, Clone, PartialEq)]
pub struct OmplResult {
    /// An exact solution was found within the time limit.
    pub solved: bool,
    /// RRTConnect's thread CPU time (ms).
    pub solve_ms: f64,
    /// The simplifier's thread CPU time (ms).
    pub simplify_ms: f64,
    /// States before simplification.
    pub raw_states: usize,
    /// Joint-space length before simplification (rad, Euclidean per move).
    pub raw_length: f64,
    /// Joint-space length of [`OmplResult::path`].
    pub length: f64,
    /// Validity checks made (calls of the checker).
    pub validity_checks: u64,
    /// The simplified path (empty when not solved); moves are straight joint-space lines.
    pub path: Vec<Vec<f64>>,
}

impl OmplResult {
    /// Planning plus simplification (ms): what MoveIt's planning time includes.
    pub fn total_ms(&self) -> f64 {
        self.solve_ms + self.simplify_ms
    }
}

/// Why a run could not be made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OmplError {
    /// Limits, terminals or options were rejected (wrong lengths, empty ranges, bad times).
    BadInput,
    /// OMPL threw a C++ exception.
    Exception,
}

impl core::fmt::Display for OmplError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            OmplError::BadInput => f.write_str("OMPL shim: bad input"),
            OmplError::Exception => f.write_str("OMPL threw an exception"),
        }
    }
}

impl std::error::Error for OmplError {}

struct Checker<'f> {
    f: &'f mut dyn FnMut(&[f64]) -> bool,
    calls: u64,
    panicked: bool,
}

unsafe extern "C" fn valid_trampoline(ud: *mut c_void, q: *const f64, n: usize) -> i32 {
    // SAFETY: `ud` is the `Checker` that `rrt_connect` passed, alive for the whole call; `q`
    // points to `n` doubles (the state's values).
    let c = unsafe { &mut *(ud as *mut Checker<'_>) };
    let q = unsafe { std::slice::from_raw_parts(q, n) };
    c.calls += 1;
    if c.panicked {
        return 0;
    }
    // A panic must not unwind into C++: report the state invalid and remember it.
    match catch_unwind(AssertUnwindSafe(|| (c.f)(q))) {
        Ok(v) => i32::from(v),
        Err(_) => {
            c.panicked = true;
            0
        }
    }
}

unsafe extern "C" fn emit_trampoline(ud: *mut c_void, q: *const f64, n: usize) {
    // SAFETY: `ud` is the path vector of `rrt_connect`; `q` points to `n` doubles.
    let path = unsafe { &mut *(ud as *mut Vec<Vec<f64>>) };
    path.push(unsafe { std::slice::from_raw_parts(q, n) }.to_vec());
}

/// Plans from `start` to `goal` within the limits `lo..hi` with RRTConnect and simplifies the
/// path; `valid(q)` says whether a configuration is collision-free.
///
/// # Panics
/// When `valid` panicked (after OMPL has returned).
pub fn rrt_connect(
    lo: &[f64],
    hi: &[f64],
    start: &[f64],
    goal: &[f64],
    valid: &mut dyn FnMut(&[f64]) -> bool,
    opts: &OmplOptions,
) -> Result<OmplResult, OmplError> {
    let n = lo.len();
    if n == 0 || hi.len() != n || start.len() != n || goal.len() != n {
        return Err(OmplError::BadInput);
    }
    let mut checker = Checker {
        f: valid,
        calls: 0,
        panicked: false,
    };
    let mut path: Vec<Vec<f64>> = Vec::new();
    let mut raw = RawResult::default();
    // SAFETY: every buffer holds `n` doubles; the userdata pointers point to live locals that
    // outlive the call; the shim copies inputs and writes `raw` only.
    let rc = unsafe {
        mgp_ompl_rrtconnect(
            n,
            lo.as_ptr(),
            hi.as_ptr(),
            start.as_ptr(),
            goal.as_ptr(),
            valid_trampoline,
            &mut checker as *mut Checker<'_> as *mut c_void,
            opts.seed,
            opts.time_limit,
            opts.simplify_time,
            opts.range,
            opts.resolution,
            emit_trampoline,
            &mut path as *mut Vec<Vec<f64>> as *mut c_void,
            &mut raw,
        )
    };
    assert!(!checker.panicked, "the validity checker panicked");
    debug_assert!(rc != 0 || raw.solved != 1 || path.len() == raw.states);
    match rc {
        0 => Ok(OmplResult {
            solved: raw.solved == 1,
            solve_ms: raw.solve_ms,
            simplify_ms: raw.simplify_ms,
            raw_states: raw.raw_states,
            raw_length: raw.raw_length,
            length: raw.length,
            validity_checks: checker.calls,
            path,
        }),
        -1 => Err(OmplError::BadInput),
        _ => Err(OmplError::Exception),
    }
}
