//! The time-optimal rest-to-rest profile of a scalar `s: 0 → d` under `|ṡ| ≤ v`, `|s̈| ≤ a`,
//! `|s⃛| ≤ j`: a 7-phase S-curve (jerk `+j, 0, −j, 0, −j, 0, +j`), a trapezoid when `j = ∞`.
//!
//! Along a straight joint-space move `q(s) = q₀ + s·Δq` every joint's velocity, acceleration
//! and jerk are `Δq_i` times the path parameter's, so the joint limits become the scalar limits
//! `v = min_i v_i/|Δq_i|` (and likewise `a`, `j`) and this profile is the time-optimal timing of
//! the move between rest states: TOPP-RA's exact answer on that path for `j = ∞`, and the
//! third-order one otherwise.
//!
//! Phase durations, symmetric acceleration and deceleration (peak velocity `v_p`):
//! - `v_p·j ≥ a²` (the acceleration limit is reached): jerk phases `a/j`, constant-acceleration
//!   phase `v_p/a − a/j`; distance while accelerating `v_p·(v_p/a + a/j)/2`.
//! - otherwise: jerk phases `√(v_p/j)`, no constant-acceleration phase; distance `v_p·√(v_p/j)`.
//!
//! `v_p = v` with a cruise phase when twice that distance fits in `d`; otherwise `v_p` solves
//! `v_p²/a + v_p·a/j = d` (`v_p = a/2·(√((a/j)² + 4d/a) − a/j)`) or, when that `v_p` does not
//! reach `a`, `v_p = ∛(d²·j/4)`.

use crate::math::Real;

/// The state of the scalar at one time: position, velocity, acceleration, jerk.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Position.
    pub s: Real,
    /// Velocity.
    pub v: Real,
    /// Acceleration.
    pub a: Real,
    /// Jerk (piecewise constant; the value of the phase the time falls in).
    pub j: Real,
}

/// A rest-to-rest profile: seven phases of constant jerk, with the state at each phase start.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Profile {
    /// Phase start times, `t[7]` the duration.
    t: [Real; 8],
    /// State at each phase start (`j` is the phase's jerk); `k[7]` the end state.
    k: [State; 8],
}

impl Profile {
    /// The empty profile (zero duration, at rest at 0).
    pub const ZERO: Profile = Profile {
        t: [0.0; 8],
        k: [State {
            s: 0.0,
            v: 0.0,
            a: 0.0,
            j: 0.0,
        }; 8],
    };

    /// The profile of `s: 0 → d` from rest to rest, `d > 0`, `v, a > 0` finite, `j > 0`
    /// (`+∞` for no jerk limit). Inputs are not checked here (see
    /// [`super::Trajectory::exact_stop`]).
    pub fn rest_to_rest(d: Real, v: Real, a: Real, j: Real) -> Profile {
        let a_over_j = if j.is_finite() { a / j } else { 0.0 };
        // Acceleration phase reaching velocity vp: (jerk phase, constant phase, peak acc).
        let accel = |vp: Real| -> (Real, Real, Real) {
            if vp * j >= a * a {
                (a_over_j, vp / a - a_over_j, a)
            } else {
                let tj = libm::sqrt(vp / j);
                (tj, 0.0, j * tj)
            }
        };
        let dist = |vp: Real, tj: Real, ta: Real| vp * (2.0 * tj + ta) * 0.5;
        let (tj, ta, ap) = accel(v);
        let (tj, ta, ap, tc) = if 2.0 * dist(v, tj, ta) <= d {
            (tj, ta, ap, (d - 2.0 * dist(v, tj, ta)) / v)
        } else {
            let vp = 0.5 * a * (libm::sqrt(a_over_j * a_over_j + 4.0 * d / a) - a_over_j);
            let vp = if vp * j >= a * a {
                vp
            } else {
                libm::cbrt(d * d * j * 0.25)
            };
            let (tj, ta, ap) = accel(vp);
            (tj, ta, ap, 0.0)
        };
        // Zero-length jerk phases get jerk 0, so that ∞·0 never appears.
        let jj = if tj > 0.0 { j } else { 0.0 };
        let dur = [tj, ta, tj, tc, tj, ta, tj];
        let jerk = [jj, 0.0, -jj, 0.0, -jj, 0.0, jj];
        // Acceleration at each phase start: given, so that j = ∞ (a step) needs no jerk phase.
        let acc = [0.0, ap, ap, 0.0, 0.0, -ap, -ap];
        let mut p = Profile::default();
        let mut s = 0.0;
        let mut vel = 0.0;
        let mut time = 0.0;
        for i in 0..7 {
            p.t[i] = time;
            p.k[i] = State {
                s,
                v: vel,
                a: acc[i],
                j: jerk[i],
            };
            let e = p.k[i].advance(dur[i]);
            s = e.s;
            vel = e.v;
            time += dur[i];
        }
        p.t[7] = time;
        // The end is the rest state at d, exactly.
        p.k[7] = State {
            s: d,
            v: 0.0,
            a: 0.0,
            j: 0.0,
        };
        p
    }

    /// The duration.
    pub fn duration(&self) -> Real {
        self.t[7]
    }

    /// The phase durations.
    pub fn phases(&self) -> [Real; 7] {
        let mut d = [0.0; 7];
        for (i, x) in d.iter_mut().enumerate() {
            *x = self.t[i + 1] - self.t[i];
        }
        d
    }

    /// The state at time `tau`, clamped into `[0, duration]`.
    pub fn at(&self, tau: Real) -> State {
        if tau.is_nan() || tau <= 0.0 {
            return self.k[0];
        }
        if tau >= self.t[7] {
            return self.k[7];
        }
        let mut i = 6;
        while i > 0 && self.t[i] > tau {
            i -= 1;
        }
        self.k[i].advance(tau - self.t[i])
    }
}

impl State {
    /// The state `dt` later under the constant jerk `self.j`.
    fn advance(&self, dt: Real) -> State {
        let dt2 = dt * dt;
        State {
            s: self.s + self.v * dt + self.a * dt2 * 0.5 + self.j * dt2 * dt / 6.0,
            v: self.v + self.a * dt + self.j * dt2 * 0.5,
            a: self.a + self.j * dt,
            j: self.j,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Real, b: Real) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn trapezoid_by_hand() {
        // d = 2, v = 1, a = 2: 0.5 s to speed (0.25 covered), cruise 1.5 m at 1 → 1.5 s; 2.5 s.
        let p = Profile::rest_to_rest(2.0, 1.0, 2.0, Real::INFINITY);
        assert!(close(p.duration(), 2.5));
        // Triangle: d = 1, v = 10, a = 4: T = 2·√(d/a) = 1.
        let p = Profile::rest_to_rest(1.0, 10.0, 4.0, Real::INFINITY);
        assert!(close(p.duration(), 1.0));
        assert!(close(p.at(0.5).v, 2.0));
    }

    #[test]
    fn s_curve_by_hand() {
        // v = 1, a = 1, j = 2, d = 10: ramps 0.5 s, constant 0.5 s, T_acc = 1.5 s covering
        // 0.75; cruise 8.5 s; T = 11.5 s.
        let p = Profile::rest_to_rest(10.0, 1.0, 1.0, 2.0);
        assert!(close(p.duration(), 11.5), "{}", p.duration());
        // Short move, acceleration not reached: d = 0.25, j = 2 → v_p = ∛(d²j/4) = ∛(1/32);
        // T = 4·√(v_p/j).
        let p = Profile::rest_to_rest(0.25, 1.0, 10.0, 2.0);
        let vp = libm::cbrt(0.25 * 0.25 * 2.0 / 4.0);
        assert!(close(p.duration(), 4.0 * libm::sqrt(vp / 2.0)));
        // Acceleration reached, velocity not: d = 1, a = 1, j = 10: v_p solves
        // v²/a + v·a/j = d → v = (−0.1 + √(0.01 + 4))/2; T = 2·(v/a + a/j).
        let p = Profile::rest_to_rest(1.0, 5.0, 1.0, 10.0);
        let vp = (-0.1 + libm::sqrt(0.01 + 4.0)) / 2.0;
        assert!(close(p.duration(), 2.0 * (vp + 0.1)));
    }

    #[test]
    fn ends_at_rest_and_continuous() {
        for &(d, v, a, j) in &[
            (1.0, 1.0, 1.0, 2.0),
            (0.01, 3.0, 0.5, 100.0),
            (5.0, 0.3, 7.0, 1.0),
            (2.0, 1.0, 2.0, Real::INFINITY),
        ] {
            let p = Profile::rest_to_rest(d, v, a, j);
            let end = p.k[6].advance(p.t[7] - p.t[6]);
            assert!((end.s - d).abs() < 1e-12 * d.max(1.0), "{end:?}");
            assert!(end.v.abs() < 1e-12);
            // Without a jerk limit the acceleration steps to 0 at the end.
            assert!(!j.is_finite() || end.a.abs() < 1e-9 * a, "{end:?}");
            for i in 1..7 {
                let prev = p.k[i - 1].advance(p.t[i] - p.t[i - 1]);
                assert!((prev.s - p.k[i].s).abs() < 1e-12);
                assert!((prev.v - p.k[i].v).abs() < 1e-12);
                if j.is_finite() {
                    assert!((prev.a - p.k[i].a).abs() < 1e-9 * a);
                }
            }
        }
    }
}
