//! A timed exact-stop trajectory over a joint-space polyline, in caller memory.

use super::TrajectoryError;
use super::limits::Limits;
use super::profile::{Profile, State};
use crate::kinematics::{Joints, MAX_DOF};
use crate::math::{MinMax, Real};

/// One straight move `q(s) = start + s·delta`, `s ∈ [0, 1]`, timed from rest to rest.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Segment {
    start: [Real; MAX_DOF],
    delta: [Real; MAX_DOF],
    /// The time the move begins, from the trajectory's start.
    t0: Real,
    profile: Profile,
}

impl Segment {
    /// An unused segment, to fill caller storage with.
    pub const EMPTY: Segment = Segment {
        start: [0.0; MAX_DOF],
        delta: [0.0; MAX_DOF],
        t0: 0.0,
        profile: Profile::ZERO,
    };

    /// The time the move begins (s).
    pub fn start_time(&self) -> Real {
        self.t0
    }

    /// The move's duration (s).
    pub fn duration(&self) -> Real {
        self.profile.duration()
    }

    /// The path parameter's profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }
}

/// The segments a path of `points` configurations needs: one per move.
pub const fn segments_needed(points: usize) -> usize {
    points.saturating_sub(1)
}

/// The duration of [`Trajectory::exact_stop`] on `path` without building it (no storage, no
/// position-limit check): the motion time of a path, e.g. to rank multi-goal sequences by.
pub fn exact_stop_duration(path: &[Joints], limits: &Limits) -> Result<Real, TrajectoryError> {
    limits.validate()?;
    let n = limits.dof;
    let mut t = 0.0;
    for w in path.windows(2) {
        if w[0].dof() != n || w[1].dof() != n {
            return Err(TrajectoryError::DofMismatch);
        }
        let (mut v, mut a, mut jk) = (Real::INFINITY, Real::INFINITY, Real::INFINITY);
        for (j, (&a0, &b0)) in w[0].iter().zip(w[1].iter()).enumerate() {
            let m = libm::fabs(b0 - a0);
            if !m.is_finite() {
                return Err(TrajectoryError::NonFinite);
            }
            if m > 0.0 {
                v = v.det_min(limits.vel[j] / m);
                a = a.det_min(limits.acc[j] / m);
                jk = jk.det_min(limits.jerk[j] / m);
            }
        }
        if v.is_infinite() && a.is_infinite() {
            continue;
        }
        if !(v.is_finite() && a.is_finite()) {
            return Err(TrajectoryError::NonFinite);
        }
        t += Profile::rest_to_rest(1.0, v, a, jk).duration();
    }
    Ok(t)
}

/// A joint-space state at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time from the trajectory's start (s).
    pub t: Real,
    /// Positions.
    pub q: Joints,
    /// Velocities.
    pub v: Joints,
    /// Accelerations.
    pub a: Joints,
}

/// A time-optimal trajectory through a polyline that stops at every corner: each straight move
/// is timed from rest to rest by [`Profile::rest_to_rest`] under the scalar limits of its
/// direction (velocity + acceleration, and jerk when [`Limits::jerk_limited`]). The segments
/// live in the caller's slice; nothing is allocated.
#[derive(Debug)]
pub struct Trajectory<'m> {
    segs: &'m mut [Segment],
    len: usize,
    dof: usize,
    duration: Real,
    end: Joints,
}

impl<'m> Trajectory<'m> {
    /// Times `path` (at least one configuration, all within `limits`' position limits) into
    /// `memory` (at least [`segments_needed`]`(path.len())` segments). Repeated configurations
    /// (zero-length moves) take no time and no segment.
    pub fn exact_stop(
        path: &[Joints],
        limits: &Limits,
        memory: &'m mut [Segment],
    ) -> Result<Trajectory<'m>, TrajectoryError> {
        if path.iter().any(|q| q.dof() != limits.dof) {
            return Err(TrajectoryError::DofMismatch);
        }
        Self::from_points(path.len(), |i| path[i].as_slice(), limits, memory)
    }

    /// As [`Trajectory::exact_stop`] for a flat path: `limits.dof` values per configuration
    /// (a length that is not a multiple is [`TrajectoryError::DofMismatch`]).
    pub fn exact_stop_flat(
        path: &[Real],
        limits: &Limits,
        memory: &'m mut [Segment],
    ) -> Result<Trajectory<'m>, TrajectoryError> {
        let n = limits.dof;
        if n == 0 || !path.len().is_multiple_of(n) {
            return Err(TrajectoryError::DofMismatch);
        }
        Self::from_points(
            path.len() / n,
            |i| &path[i * n..(i + 1) * n],
            limits,
            memory,
        )
    }

    fn from_points<'p>(
        points: usize,
        point: impl Fn(usize) -> &'p [Real],
        limits: &Limits,
        memory: &'m mut [Segment],
    ) -> Result<Trajectory<'m>, TrajectoryError> {
        limits.validate()?;
        let n = limits.dof;
        if points == 0 {
            return Err(TrajectoryError::EmptyPath);
        }
        let needed = segments_needed(points);
        if memory.len() < needed {
            return Err(TrajectoryError::BufferTooSmall { needed });
        }
        for i in 0..points {
            for (j, &x) in point(i)[..n].iter().enumerate() {
                if !x.is_finite() {
                    return Err(TrajectoryError::NonFinite);
                }
                if x < limits.q_min[j] || x > limits.q_max[j] {
                    return Err(TrajectoryError::OutOfLimits { index: i as u32 });
                }
            }
        }
        let mut len = 0;
        let mut t = 0.0;
        for i in 1..points {
            let (qa, qb) = (point(i - 1), point(i));
            let (mut v, mut a, mut jk) = (Real::INFINITY, Real::INFINITY, Real::INFINITY);
            let mut seg = Segment::EMPTY;
            let mut moving = false;
            for (j, (&a0, &b0)) in qa.iter().zip(qb.iter()).enumerate() {
                let d = b0 - a0;
                seg.start[j] = a0;
                seg.delta[j] = d;
                let m = libm::fabs(d);
                if m > 0.0 {
                    moving = true;
                    v = v.det_min(limits.vel[j] / m);
                    a = a.det_min(limits.acc[j] / m);
                    jk = jk.det_min(limits.jerk[j] / m);
                }
            }
            if !moving {
                continue;
            }
            if !(v.is_finite() && a.is_finite()) {
                // A move so short that v/|Δq| overflows: not representable.
                return Err(TrajectoryError::NonFinite);
            }
            seg.t0 = t;
            seg.profile = Profile::rest_to_rest(1.0, v, a, jk);
            t += seg.profile.duration();
            memory[len] = seg;
            len += 1;
        }
        let mut end = Joints::zeros(n);
        end.as_mut_slice().copy_from_slice(point(points - 1));
        Ok(Trajectory {
            segs: memory,
            len,
            dof: n,
            duration: t,
            end,
        })
    }

    /// The total duration (s).
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The timed moves, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segs[..self.len]
    }

    /// The number of samples at controller period `period`: `t_k = k·period` for
    /// `k = 0..count`, the last at or after the end (the final rest state).
    pub fn sample_count(&self, period: Real) -> Result<u64, TrajectoryError> {
        if !(period > 0.0 && period.is_finite()) {
            return Err(TrajectoryError::InvalidPeriod);
        }
        let n = libm::ceil(self.duration / period);
        if n >= 1e15 {
            return Err(TrajectoryError::InvalidPeriod);
        }
        Ok(n as u64 + 1)
    }

    /// The state at time `t` (clamped into `[0, duration]`) into `out`.
    pub fn sample(&self, t: Real, out: &mut Sample) -> Result<(), TrajectoryError> {
        if t.is_nan() {
            return Err(TrajectoryError::NonFinite);
        }
        let i = self.segment_at(t, 0);
        self.eval(i, t, out);
        Ok(())
    }

    /// As [`Trajectory::sample`], searching for the segment from `*hint` (set to the segment of
    /// `t`) when `t` is not before it: O(1) per call for increasing times, as a controller
    /// asks.
    pub fn sample_from(
        &self,
        t: Real,
        hint: &mut usize,
        out: &mut Sample,
    ) -> Result<(), TrajectoryError> {
        if t.is_nan() {
            return Err(TrajectoryError::NonFinite);
        }
        let from = if *hint < self.len && t >= self.segs[*hint].t0 {
            *hint
        } else {
            0
        };
        *hint = self.segment_at(t, from);
        self.eval(*hint, t, out);
        Ok(())
    }

    /// A stream of samples at controller period `period` (see [`Trajectory::sample_count`]):
    /// each [`Stream::next_sample`] costs O(1), with no array of samples.
    pub fn stream(&self, period: Real) -> Result<Stream<'_, 'm>, TrajectoryError> {
        let count = self.sample_count(period)?;
        Ok(Stream {
            traj: self,
            period,
            k: 0,
            count,
            seg: 0,
        })
    }

    /// The index of the segment that time `t` falls in, searching forward from `from`
    /// (`len` after the last).
    fn segment_at(&self, t: Real, from: usize) -> usize {
        let mut i = from;
        while i < self.len && t >= self.segs[i].t0 + self.segs[i].profile.duration() {
            i += 1;
        }
        i
    }

    fn eval(&self, i: usize, t: Real, out: &mut Sample) {
        out.t = t;
        out.q = Joints::zeros(self.dof);
        out.v = Joints::zeros(self.dof);
        out.a = Joints::zeros(self.dof);
        if i >= self.len {
            out.q = self.end;
            return;
        }
        let s = &self.segs[i];
        let st: State = s.profile.at(t - s.t0);
        for j in 0..self.dof {
            out.q[j] = s.start[j] + st.s * s.delta[j];
            out.v[j] = st.v * s.delta[j];
            out.a[j] = st.a * s.delta[j];
        }
    }
}

/// Samples of a [`Trajectory`] at a fixed controller period, one at a time.
#[derive(Debug)]
pub struct Stream<'t, 'm> {
    traj: &'t Trajectory<'m>,
    period: Real,
    k: u64,
    count: u64,
    seg: usize,
}

impl Stream<'_, '_> {
    /// Writes the next sample into `out`; `false` (and `out` untouched) after the last.
    pub fn next_sample(&mut self, out: &mut Sample) -> bool {
        if self.k >= self.count {
            return false;
        }
        // k·period, not a running sum, so the times do not drift.
        let t = self.k as Real * self.period;
        self.seg = self.traj.segment_at(t, self.seg);
        self.traj.eval(self.seg, t, out);
        self.k += 1;
        true
    }

    /// Samples left.
    pub fn remaining(&self) -> u64 {
        self.count - self.k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joints(q: &[Real]) -> Joints {
        Joints::from_slice(q).unwrap()
    }

    fn limits(n: usize, vel: Real, acc: Real, jerk: Real) -> Limits {
        let mut l =
            Limits::with_defaults(&[-10.0; 8][..n], &[10.0; 8][..n], &[vel; 8][..n]).unwrap();
        l.acc = [acc; MAX_DOF];
        l.jerk = [jerk; MAX_DOF];
        l
    }

    /// Largest relative excess over the limits found by sampling every `dt`, with velocity,
    /// acceleration and jerk also taken by finite differences of the samples (so a sampled
    /// value that disagrees with the positions is caught too).
    fn worst_excess(tr: &Trajectory<'_>, l: &Limits, dt: Real) -> (Real, Real, Real) {
        let n = (tr.duration() / dt) as usize + 2;
        let mut prev = Sample::default();
        let (mut ev, mut ea, mut ej) = (0.0 as Real, 0.0 as Real, 0.0 as Real);
        for k in 0..=n {
            let mut s = Sample::default();
            tr.sample(k as Real * dt, &mut s).unwrap();
            for j in 0..l.dof {
                assert!(s.q[j] >= l.q_min[j] - 1e-12 && s.q[j] <= l.q_max[j] + 1e-12);
                ev = ev.max(s.v[j].abs() / l.vel[j] - 1.0);
                ea = ea.max(s.a[j].abs() / l.acc[j] - 1.0);
                if k > 0 {
                    let fd_v = (s.q[j] - prev.q[j]) / dt;
                    ev = ev.max(fd_v.abs() / l.vel[j] - 1.0);
                    if l.jerk[j].is_finite() {
                        let fd_j = (s.a[j] - prev.a[j]) / dt;
                        ej = ej.max(fd_j.abs() / l.jerk[j] - 1.0);
                        // Acceleration continuous: the step between samples is O(dt).
                        assert!((s.a[j] - prev.a[j]).abs() <= l.jerk[j] * dt * (1.0 + 1e-9));
                    }
                }
                // Position and velocity continuous.
                if k > 0 {
                    assert!((s.q[j] - prev.q[j]).abs() <= l.vel[j] * dt * (1.0 + 1e-9) + 1e-12);
                    assert!((s.v[j] - prev.v[j]).abs() <= l.acc[j] * dt * (1.0 + 1e-9) + 1e-12);
                }
            }
            prev = s;
        }
        (ev, ea, ej)
    }

    #[test]
    fn single_joint_trapezoid_by_hand() {
        // 1 rad at v = 1, a = 2: 0.5 s up (0.25 rad), 0.5 rad cruise, 0.5 s down: 1.5 s.
        let l = limits(2, 1.0, 2.0, Real::INFINITY);
        let path = [joints(&[0.0, 0.0]), joints(&[1.0, 0.0])];
        let mut mem = [Segment::EMPTY; 1];
        let tr = Trajectory::exact_stop(&path, &l, &mut mem).unwrap();
        assert!((tr.duration() - 1.5).abs() < 1e-12);
        let mut s = Sample::default();
        tr.sample(0.75, &mut s).unwrap();
        assert!((s.q[0] - 0.5).abs() < 1e-12 && (s.v[0] - 1.0).abs() < 1e-12);
        assert_eq!(s.q[1], 0.0);
    }

    #[test]
    fn tightest_joint_limits_the_move() {
        // Joint 1 moves 2 rad at v = 1, joint 2 moves 1 rad at v = 4, a large: joint 1 limits,
        // scalar v = 0.5 /s, a = 5 /s²: T = 1/0.5 + 0.5/5 = 2.1 s.
        let mut l = limits(2, 1.0, 10.0, Real::INFINITY);
        l.vel[1] = 4.0;
        let path = [joints(&[0.0, 0.0]), joints(&[2.0, -1.0])];
        let mut mem = [Segment::EMPTY; 1];
        let tr = Trajectory::exact_stop(&path, &l, &mut mem).unwrap();
        assert!((tr.duration() - 2.1).abs() < 1e-12, "{}", tr.duration());
    }

    #[test]
    fn stops_at_corners_and_respects_limits() {
        let path = [
            joints(&[0.0, 0.0, 0.0]),
            joints(&[1.0, 0.5, -0.2]),
            joints(&[1.0, 0.5, -0.2]),
            joints(&[0.2, 1.5, 0.3]),
            joints(&[0.21, 1.5, 0.3]),
            joints(&[-2.0, -1.0, 3.0]),
        ];
        let mut mem = [Segment::EMPTY; 5];
        for jerk in [Real::INFINITY, 30.0, 4.0] {
            let mut l = limits(3, 1.5, 3.0, jerk);
            l.vel[2] = 0.7;
            l.acc[1] = 1.1;
            let tr = Trajectory::exact_stop(&path, &l, &mut mem).unwrap();
            // The duplicate configuration takes no segment.
            assert_eq!(tr.segments().len(), 4);
            let (ev, ea, ej) = worst_excess(&tr, &l, 1e-4);
            assert!(ev <= 1e-6 && ea <= 1e-6 && ej <= 1e-6, "{ev} {ea} {ej}");
            let mut s = Sample::default();
            for seg in tr.segments() {
                tr.sample(seg.start_time(), &mut s).unwrap();
                assert!(s.v.iter().all(|v| v.abs() < 1e-12));
            }
            tr.sample(tr.duration() + 1.0, &mut s).unwrap();
            assert_eq!(s.q, path[5]);
        }
    }

    #[test]
    fn stream_matches_sampling() {
        let path = [joints(&[0.0]), joints(&[1.0]), joints(&[-0.5])];
        let l = limits(1, 1.0, 2.0, 20.0);
        let mut mem = [Segment::EMPTY; 2];
        let tr = Trajectory::exact_stop(&path, &l, &mut mem).unwrap();
        let period = 0.004;
        let mut st = tr.stream(period).unwrap();
        let count = tr.sample_count(period).unwrap();
        assert_eq!(st.remaining(), count);
        let (mut a, mut b) = (Sample::default(), Sample::default());
        let mut k = 0;
        while st.next_sample(&mut a) {
            tr.sample(k as Real * period, &mut b).unwrap();
            assert_eq!(a, b);
            k += 1;
        }
        assert_eq!(k, count);
        assert!((count - 1) as Real * period >= tr.duration());
        assert_eq!(a.q, path[2]);
    }

    #[test]
    fn flat_paths_and_hinted_sampling_agree() {
        let path = [
            joints(&[0.0, 1.0]),
            joints(&[1.0, -1.0]),
            joints(&[-0.5, 0.0]),
        ];
        let flat = [0.0, 1.0, 1.0, -1.0, -0.5, 0.0];
        let l = limits(2, 1.0, 2.0, 20.0);
        let (mut m1, mut m2) = ([Segment::EMPTY; 2], [Segment::EMPTY; 2]);
        let a = Trajectory::exact_stop(&path, &l, &mut m1).unwrap();
        let b = Trajectory::exact_stop_flat(&flat, &l, &mut m2).unwrap();
        assert_eq!(a.segments(), b.segments());
        assert_eq!(exact_stop_duration(&path, &l), Ok(a.duration()));
        assert_eq!(
            Trajectory::exact_stop_flat(&flat[..5], &l, &mut m2).err(),
            Some(TrajectoryError::DofMismatch)
        );
        let (mut x, mut y) = (Sample::default(), Sample::default());
        let mut hint = 0;
        // Forward, then back to an earlier time: the hint never changes the answer.
        for &t in &[0.0, 0.3, 1.7, 2.5, 2.6, 9.0, 0.1, 3.0] {
            a.sample(t, &mut x).unwrap();
            a.sample_from(t, &mut hint, &mut y).unwrap();
            assert_eq!(x, y);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let l = limits(2, 1.0, 1.0, 1.0);
        let mut mem = [Segment::EMPTY; 1];
        let p = [joints(&[0.0, 0.0]), joints(&[1.0, 0.0])];
        assert_eq!(
            Trajectory::exact_stop(&[], &l, &mut mem).err(),
            Some(TrajectoryError::EmptyPath)
        );
        assert_eq!(
            Trajectory::exact_stop(&p, &l, &mut []).err(),
            Some(TrajectoryError::BufferTooSmall { needed: 1 })
        );
        let nan = [joints(&[0.0, Real::NAN]), joints(&[1.0, 0.0])];
        assert_eq!(
            Trajectory::exact_stop(&nan, &l, &mut mem).err(),
            Some(TrajectoryError::NonFinite)
        );
        let far = [joints(&[0.0, 0.0]), joints(&[11.0, 0.0])];
        assert_eq!(
            Trajectory::exact_stop(&far, &l, &mut mem).err(),
            Some(TrajectoryError::OutOfLimits { index: 1 })
        );
        for bad in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            let mut b = l;
            b.acc[1] = bad;
            assert_eq!(
                Trajectory::exact_stop(&p, &b, &mut mem).err(),
                Some(TrajectoryError::InvalidLimit { joint: 1 })
            );
        }
        let tr = Trajectory::exact_stop(&p, &l, &mut mem).unwrap();
        assert_eq!(tr.sample_count(0.0), Err(TrajectoryError::InvalidPeriod));
        assert_eq!(
            tr.sample_count(Real::NAN),
            Err(TrajectoryError::InvalidPeriod)
        );
        let mut s = Sample::default();
        assert_eq!(
            tr.sample(Real::NAN, &mut s),
            Err(TrajectoryError::NonFinite)
        );
        // A single configuration: a trajectory of zero duration that holds it.
        let one = [joints(&[0.3, 0.0])];
        let tr = Trajectory::exact_stop(&one, &l, &mut []).unwrap();
        assert_eq!(tr.duration(), 0.0);
        assert_eq!(tr.sample_count(0.001), Ok(1));
    }
}
