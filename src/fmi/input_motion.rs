//! How the master's inputs become the prescribed proximal motion within a communication step.
//!
//! **The input.** The master sets `x_in`, `theta_in` before `fmi2DoStep(t_k, h)`. Over the step the
//! input is u(t_k + s) = x_k + ẋ_k s + ½ẍ_k s², where ẋ_k, ẍ_k are
//! - the input derivatives of `fmi2SetRealInputDerivatives` (orders 1 and 2) when the master set
//!   them for this step, in both modes;
//! - otherwise, with `input_interpolation = hold` (the default): zero, a zero-order hold. A value
//!   the master keeps setting is held, whatever the step;
//! - otherwise, with `input_interpolation = extrapolate`: the slope and curvature of the quadratic
//!   through the last three set values (the slope of the last two while only two are known), a
//!   smooth ramp for a smooth input sampled without derivatives. A value held after a move is
//!   held from the second communication point that repeats it.
//!
//! **The path.** Positions and velocities of the proximal end must not jump, but u can: at a new
//! value (zero-order hold), at the start (the wire starts at rest at the initial placement, the
//! input need not), or where the extrapolation of the last step missed. The prescribed path is
//! p(t) = u(t) + m(t), where the mismatch m is the sum of two parts, each a critically damped
//! second-order decay m(s) = (m₀ + (ṁ₀ + m₀/τ) s)·e^(−s/τ) of its own time constant τ:
//! - the **start-up** part: what separates the input from the wire at rest during the first
//!   [`START_UP`] (10 ms) after the start time, with τ = [`START_UP_TAU`] (2.5 ms), whatever the
//!   steps;
//! - the **join** part: what a later communication point adds (a new held value, a missed
//!   extrapolation), with τ = max(`input_smoothing`, h) for the step h that brings it (default
//!   `input_smoothing` 1 ms): no step, however short, forces a join faster than
//!   `input_smoothing`, and a long step joins its value over about the step (a quarter of the
//!   mismatch is left at its end; the next steps continue the join).
//!
//! Each part is memoryless (it obeys m̈ + 2ṁ/τ + m/τ² = 0 and carries its τ), and a
//! communication point that sets the value the input already has (a held value, or derivatives
//! consistent with the last ones) adds nothing, so the parts continue exactly: the path, and with
//! it the outputs, do not depend on how the master splits a held (or derivative-consistent) input
//! into communication steps. The acceleration of a part is bounded by |m₀|/τ² + 2|ṁ₀|/τ; a jump is
//! followed with a delay of about 2τ. Positions and velocities never jump; the acceleration jumps
//! only at communication points.

use crate::inputs::MotionSample;
use crate::model::{MotionSource, ProximalMotion};

/// What an input means within a step (the `input_interpolation` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Interpolation {
    /// Zero-order hold (or the input derivatives when set).
    #[default]
    Hold,
    /// Finite-difference slope and curvature of the last set values (or the input derivatives
    /// when set).
    Extrapolate,
}

/// One decaying part of the mismatch between path and input (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Blend {
    /// Position and velocity of the part at the segment's start.
    pub m0: f64,
    pub m1: f64,
    /// 1/τ \[1/s\] (0 while the part is zero).
    pub rate: f64,
}

impl Blend {
    /// (position, velocity, acceleration) of the part `s` after its start.
    fn at(&self, s: f64) -> (f64, f64, f64) {
        let w = self.rate;
        let (a, b) = (self.m0, self.m1 + w * self.m0);
        if a == 0.0 && b == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let e = (-w * s).exp();
        (
            (a + b * s) * e,
            (self.m1 - w * b * s) * e,
            (w * w * (a + b * s) - 2.0 * w * b) * e,
        )
    }

    /// The part as a part starting where it is at (position `m0`, velocity `m1`).
    fn restarted(&self, (m0, m1, _): (f64, f64, f64)) -> Blend {
        Blend {
            m0,
            m1,
            rate: self.rate,
        }
    }

    fn is_zero(&self) -> bool {
        self.m0 == 0.0 && self.m1 == 0.0
    }
}

/// One coordinate's prescribed path from a communication point on: the input polynomial plus the
/// two decaying parts of the mismatch (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputSegment {
    /// Communication point \[s\].
    pub t0: f64,
    /// The input's value, slope and curvature at `t0`.
    pub value: f64,
    pub slope: f64,
    pub acceleration: f64,
    /// The start-up part and the join part of the mismatch at `t0`.
    pub start_up: Blend,
    pub join: Blend,
}

impl InputSegment {
    /// A segment that holds `p` at rest.
    pub fn hold(t0: f64, p: f64) -> Self {
        InputSegment {
            t0,
            value: p,
            slope: 0.0,
            acceleration: 0.0,
            start_up: Blend::default(),
            join: Blend::default(),
        }
    }

    /// Whether position, velocity and acceleration are zero throughout.
    pub fn is_zero(&self) -> bool {
        [self.value, self.slope, self.acceleration]
            .iter()
            .all(|&v| v == 0.0)
            && self.start_up.is_zero()
            && self.join.is_zero()
    }

    /// Position, velocity and acceleration at t ≥ t0.
    pub fn sample(&self, t: f64) -> MotionSample {
        self.sample_with_parts(t).0
    }

    /// [`InputSegment::sample`] with the start-up and join parts at t (each evaluated once).
    pub fn sample_with_parts(&self, t: f64) -> EndSample {
        let s = (t - self.t0).max(0.0);
        let (p1, v1, a1) = self.start_up.at(s);
        let (p2, v2, a2) = self.join.at(s);
        let sample = MotionSample {
            position: self.value + self.slope * s + 0.5 * self.acceleration * s * s + p1 + p2,
            velocity: self.slope + self.acceleration * s + v1 + v2,
            acceleration: self.acceleration + a1 + a2,
        };
        (sample, [(p1, v1, a1), (p2, v2, a2)])
    }
}

/// A path's sample at a time with its start-up and join parts there (position, velocity,
/// acceleration of each), as [`InputSegment::sample_with_parts`] gives it.
pub type EndSample = (MotionSample, [(f64, f64, f64); 2]);

/// The proximal motion of the current communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMotion {
    pub translation: InputSegment,
    pub rotation: InputSegment,
}

impl MotionSource for StepMotion {
    fn sample(&self, t: f64) -> ProximalMotion {
        ProximalMotion {
            translation: self.translation.sample(t),
            rotation: self.rotation.sample(t),
        }
    }
    /// The rotation is zero when its input and its mismatch are.
    fn rotation_is_zero_on(&self, _t0: f64, _t1: f64) -> bool {
        self.rotation.is_zero()
    }
}

/// Duration of the start-up \[s\]: what separates the input from the wire at rest until
/// `start time + START_UP` is joined with the time constant [`START_UP_TAU`].
pub const START_UP: f64 = 0.01;

/// Time constant of the start-up part of the blend \[s\].
pub const START_UP_TAU: f64 = 0.0025;

/// What is known of one input channel at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct InputChannel {
    /// Value set by the master for the current communication point.
    pub value: f64,
    /// (time, value) of the previous communication point (for the finite differences).
    pub previous: Option<(f64, f64)>,
    /// (time, value) of the one before.
    pub before_previous: Option<(f64, f64)>,
    /// Input derivatives set for the current step (order 1, order 2).
    pub derivative: [Option<f64>; 2],
    /// Where the prescribed path currently is (position, velocity).
    pub position: f64,
    pub velocity: f64,
    /// The two parts of the mismatch at the current communication point.
    pub start_up: Blend,
    pub join: Blend,
    /// End of the start-up \[s\].
    pub start_up_end: f64,
}

impl InputChannel {
    /// At the start time `t0` (fmi2ExitInitializationMode): the path is at rest at the initial
    /// placement (zero), whatever the master has set.
    pub fn start(&mut self, t0: f64) {
        self.position = 0.0;
        self.velocity = 0.0;
        self.previous = None;
        self.before_previous = None;
        self.start_up = Blend::default();
        self.join = Blend::default();
        self.start_up_end = t0 + START_UP;
    }

    /// Every number the channel holds (for the checks of a deserialized state).
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        [self.value, self.position, self.velocity, self.start_up_end]
            .into_iter()
            .chain(
                [self.start_up, self.join]
                    .into_iter()
                    .flat_map(|b| [b.m0, b.m1, b.rate]),
            )
            .chain(self.derivative.iter().flatten().copied())
            .chain(self.previous.iter().flat_map(|&(t, x)| [t, x]))
            .chain(self.before_previous.iter().flat_map(|&(t, x)| [t, x]))
    }

    /// The input's slope and curvature at `t` (module documentation).
    fn slope_and_curvature(&self, t: f64, mode: Interpolation) -> (f64, f64) {
        if self.derivative.iter().any(Option::is_some) {
            return (
                self.derivative[0].unwrap_or(0.0),
                self.derivative[1].unwrap_or(0.0),
            );
        }
        if mode == Interpolation::Hold {
            return (0.0, 0.0);
        }
        // Newton divided differences of the set values at t_{k−2}, t_{k−1}, t_k.
        let d1 = self
            .previous
            .filter(|(tp, _)| t > *tp)
            .map(|(tp, xp)| (self.value - xp) / (t - tp));
        let d2 = match (self.previous, self.before_previous, d1) {
            (Some((tp, xp)), Some((tq, xq)), Some(d1)) if tp > tq && t > tq => {
                Some((tp, (d1 - (xp - xq) / (tp - tq)) / (t - tq)))
            }
            _ => None,
        };
        match (d1, d2) {
            (Some(d1), Some((tp, dd))) => (d1 + dd * (t - tp), 2.0 * dd),
            (Some(d1), None) => (d1, 0.0),
            _ => (0.0, 0.0),
        }
    }

    /// The path over the step [t, t + h], with the join time constant `tau` \[s\].
    pub fn segment(&self, t: f64, h: f64, mode: Interpolation, tau: f64) -> InputSegment {
        let (slope, acceleration) = self.slope_and_curvature(t, mode);
        // What the two continuing parts do not account for of the mismatch at t.
        let new0 = self.position - self.value - self.start_up.m0 - self.join.m0;
        let new1 = self.velocity - slope - self.start_up.m1 - self.join.m1;
        let (mut start_up, mut join) = (self.start_up, self.join);
        let rounding = |x: f64, scale: f64| x.abs() <= 1e-12 * scale + f64::MIN_POSITIVE;
        let scale0 = self.position.abs() + self.value.abs() + 1e-9;
        let scale1 = self.velocity.abs() + slope.abs() + 1e-9;
        if rounding(new0, scale0) && rounding(new1, scale1) {
            // The input continues: so do the parts.
        } else if t < self.start_up_end {
            start_up.m0 += new0;
            start_up.m1 += new1;
            start_up.rate = 1.0 / START_UP_TAU;
        } else {
            join.m0 += new0;
            join.m1 += new1;
            join.rate = 1.0 / tau.max(h);
        }
        InputSegment {
            t0: t,
            value: self.value,
            slope,
            acceleration,
            start_up,
            join,
        }
    }

    /// After a completed step: the path and its parts are at the segment's end; the set value
    /// becomes the previous one.
    pub fn advance(&mut self, seg: &InputSegment, t_end: f64) {
        self.advance_to_sample(seg, seg.sample_with_parts(t_end));
    }

    /// [`InputChannel::advance`] with the segment's end already sampled
    /// ([`InputSegment::sample_with_parts`] at the step's end).
    pub fn advance_to_sample(&mut self, seg: &InputSegment, end: EndSample) {
        let (s, [start_up, join]) = end;
        self.position = s.position;
        self.velocity = s.velocity;
        // Relative to the input at t_end as the next step will see it if the master continues it.
        self.start_up = seg.start_up.restarted(start_up);
        self.join = seg.join.restarted(join);
        self.before_previous = self.previous;
        self.previous = Some((seg.t0, self.value));
        self.derivative = [None, None];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(seg: &InputSegment, t: f64) -> (f64, f64) {
        let e = 1e-7;
        let (a, b) = (seg.sample(t - e), seg.sample(t + e));
        (
            (b.position - a.position) / (2.0 * e),
            (b.velocity - a.velocity) / (2.0 * e),
        )
    }

    #[test]
    fn the_path_starts_where_it_is_and_its_derivatives_are_consistent() {
        let seg = InputSegment {
            t0: 1.0,
            value: 0.3,
            slope: -2.0,
            acceleration: 4.0,
            start_up: Blend {
                m0: 0.004,
                m1: -0.2,
                rate: 400.0,
            },
            join: Blend {
                m0: 0.006,
                m1: 0.7,
                rate: 1e3,
            },
        };
        let a = seg.sample(1.0);
        assert!((a.position - 0.31).abs() < 1e-15 && (a.velocity + 1.5).abs() < 1e-12);
        for t in [1.0001, 1.001, 1.003] {
            let s = seg.sample(t);
            let (v, acc) = fd(&seg, t);
            assert!((v - s.velocity).abs() < 1e-6 * s.velocity.abs().max(1.0));
            assert!((acc - s.acceleration).abs() < 1e-4 * s.acceleration.abs().max(1.0));
        }
        // The mismatch has decayed after many time constants: the input polynomial remains.
        let s = seg.sample(1.2);
        let q = 0.3 - 2.0 * 0.2 + 2.0 * 0.2 * 0.2;
        assert!((s.position - q).abs() < 1e-15, "{}", s.position - q);
    }

    /// Steps of `hs` from t = 0 on a held value; returns the channel at the end.
    fn held(mut ch: InputChannel, hs: &[f64]) -> InputChannel {
        let mut t = 0.0;
        for &h in hs {
            let seg = ch.segment(t, h, Interpolation::Hold, 1e-3);
            ch.advance(&seg, t + h);
            t += h;
        }
        ch
    }

    #[test]
    fn a_held_value_continues_the_blend_whatever_the_steps() {
        // 2 mm set at the start: the start-up part; then a jump to 3 mm at 20 ms: the join part.
        let mut ch = InputChannel {
            value: 0.002,
            ..Default::default()
        };
        ch.start(0.0);
        let mut fine = vec![1e-9, 3e-4, 1e-6, 7e-4];
        fine.push(0.02 - fine.iter().sum::<f64>());
        let splits: [&[f64]; 3] = [&[0.02], &fine, &[0.005; 4]];
        let mut ends = Vec::new();
        for hs in splits {
            let mut a = held(ch, hs);
            a.value = 0.003;
            let t = 0.02;
            let seg = a.segment(t, 1e-3, Interpolation::Hold, 1e-3);
            a.advance(&seg, t + 1e-3);
            // Then held at 3 mm, in steps of 0.5 ms or one of 5 ms.
            let mut b = a;
            for k in 0..10 {
                let s = b.segment(t + 1e-3 + k as f64 * 5e-4, 5e-4, Interpolation::Hold, 1e-3);
                b.advance(&s, t + 1e-3 + (k + 1) as f64 * 5e-4);
            }
            let s = a.segment(t + 1e-3, 5e-3, Interpolation::Hold, 1e-3);
            a.advance(&s, t + 6e-3);
            assert!((a.position - b.position).abs() < 1e-15);
            assert!((a.velocity - b.velocity).abs() < 1e-11);
            ends.push((t, b.position, b.velocity));
        }
        for e in &ends[1..] {
            assert!((e.0 - ends[0].0).abs() < 1e-12);
            assert!((e.1 - ends[0].1).abs() < 1e-12, "{} vs {}", e.1, ends[0].1);
        }
    }

    #[test]
    fn finite_differences_are_exact_for_a_quadratic_input() {
        // x = 1 + 2t + 3t², set at t = 0, 0.01, 0.02; the path is on it when there is no mismatch.
        let q = |t: f64| 1.0 + 2.0 * t + 3.0 * t * t;
        let ch = InputChannel {
            value: q(0.02),
            previous: Some((0.01, q(0.01))),
            before_previous: Some((0.0, q(0.0))),
            position: q(0.02),
            velocity: 2.0 + 6.0 * 0.02,
            ..Default::default()
        };
        let seg = ch.segment(0.02, 0.01, Interpolation::Extrapolate, 1e-3);
        let s = seg.sample(0.03);
        assert!((s.position - q(0.03)).abs() < 1e-14);
        assert!((s.velocity - (2.0 + 6.0 * 0.03)).abs() < 1e-10);
        // Held: the same values say nothing of a slope.
        let seg = ch.segment(0.02, 0.01, Interpolation::Hold, 1e-3);
        assert_eq!((seg.slope, seg.acceleration), (0.0, 0.0));
    }

    #[test]
    fn derivatives_are_followed_in_both_modes() {
        for mode in [Interpolation::Hold, Interpolation::Extrapolate] {
            let mut ch = InputChannel {
                value: 0.01,
                previous: Some((0.0, 0.0)),
                position: 0.01,
                velocity: 2.0,
                ..Default::default()
            };
            ch.derivative = [Some(2.0), Some(10.0)];
            let seg = ch.segment(0.01, 0.01, mode, 1e-3);
            let s = seg.sample(0.02);
            assert!((s.position - (0.01 + 0.02 + 0.0005)).abs() < 1e-15);
            assert!((s.velocity - 2.1).abs() < 1e-12);
            ch.advance(&seg, 0.02);
            assert_eq!(ch.derivative, [None, None]);
        }
    }

    #[test]
    fn a_jump_is_joined_with_bounded_acceleration_however_short_the_step() {
        // A 1 mm jump after the start-up: the peak acceleration is m0/τ², τ = max(1 ms, h).
        for (h, tau) in [(1e-9, 1e-3), (1e-3, 1e-3), (4e-3, 4e-3)] {
            let ch = InputChannel {
                value: 1e-3,
                ..Default::default()
            };
            let seg = ch.segment(0.0, h, Interpolation::Hold, 1e-3);
            let peak = (0..1000)
                .map(|k| seg.sample(k as f64 * 1e-5).acceleration.abs())
                .fold(0.0, f64::max);
            assert!(
                (peak - 1e-3 / (tau * tau)).abs() < 1e-9 * peak,
                "{h}: {peak}"
            );
            assert!(seg.sample(h).velocity.abs() < 1e-5 || h > 1e-6);
        }
    }
}
