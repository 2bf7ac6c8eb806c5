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
//! p(t) = u(t) + m(t), where the mismatch m starts at the communication point as
//! (p − u, ṗ − u̇) and decays as a critically damped second-order system with the time constant
//! τ = `input_smoothing` (default 1 ms): m(s) = (m₀ + (ṁ₀ + m₀/τ) s)·e^(−s/τ). This blend is
//! memoryless (m obeys m̈ + 2ṁ/τ + m/τ² = 0), so a step that sets the value the input already
//! has restarts it exactly where it was: the path, and with it the outputs, do not depend on how
//! the master splits a held (or derivative-consistent) input into communication steps, and a tiny
//! step cannot force a large correction into a short time. The acceleration of the blend is
//! bounded by |m₀|/τ² + 2|ṁ₀|/τ; a jump of the input is followed with a delay of about 2τ.
//! Positions and velocities never jump; the acceleration jumps only at communication points.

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

/// One coordinate's prescribed path from a communication point on: the input polynomial plus the
/// decaying mismatch (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputSegment {
    /// Communication point \[s\].
    pub t0: f64,
    /// The input's value, slope and curvature at `t0`.
    pub value: f64,
    pub slope: f64,
    pub acceleration: f64,
    /// The mismatch path − input at `t0` (position, velocity).
    pub m0: f64,
    pub m1: f64,
    /// 1/τ \[1/s\].
    pub rate: f64,
}

impl InputSegment {
    /// A segment that holds `p` at rest.
    pub fn hold(t0: f64, p: f64) -> Self {
        InputSegment {
            t0,
            value: p,
            slope: 0.0,
            acceleration: 0.0,
            m0: 0.0,
            m1: 0.0,
            rate: 1.0,
        }
    }

    /// Whether position, velocity and acceleration are zero throughout.
    pub fn is_zero(&self) -> bool {
        [self.value, self.slope, self.acceleration, self.m0, self.m1]
            .iter()
            .all(|&v| v == 0.0)
    }

    /// Position, velocity and acceleration at t ≥ t0.
    pub fn sample(&self, t: f64) -> MotionSample {
        let s = (t - self.t0).max(0.0);
        let w = self.rate;
        let (a, b) = (self.m0, self.m1 + w * self.m0);
        let (pos, vel, acc) = if a == 0.0 && b == 0.0 {
            (0.0, 0.0, 0.0)
        } else {
            let e = (-w * s).exp();
            (
                (a + b * s) * e,
                (self.m1 - w * b * s) * e,
                (w * w * (a + b * s) - 2.0 * w * b) * e,
            )
        };
        MotionSample {
            position: self.value + self.slope * s + 0.5 * self.acceleration * s * s + pos,
            velocity: self.slope + self.acceleration * s + vel,
            acceleration: self.acceleration + acc,
        }
    }
}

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
}

impl InputChannel {
    /// At the start time (fmi2ExitInitializationMode): the path is at rest at the initial
    /// placement (zero), whatever the master has set.
    pub fn start(&mut self) {
        self.position = 0.0;
        self.velocity = 0.0;
        self.previous = None;
        self.before_previous = None;
    }

    /// Every number the channel holds (for the checks of a deserialized state).
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        [self.value, self.position, self.velocity]
            .into_iter()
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

    /// The path from the communication point `t` on, with the blend time constant `tau` \[s\].
    pub fn segment(&self, t: f64, mode: Interpolation, tau: f64) -> InputSegment {
        let (slope, acceleration) = self.slope_and_curvature(t, mode);
        InputSegment {
            t0: t,
            value: self.value,
            slope,
            acceleration,
            m0: self.position - self.value,
            m1: self.velocity - slope,
            rate: 1.0 / tau,
        }
    }

    /// After a completed step: the path is at the segment's end; the set value becomes the previous one.
    pub fn advance(&mut self, seg: &InputSegment, t_end: f64) {
        let s = seg.sample(t_end);
        self.position = s.position;
        self.velocity = s.velocity;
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
            m0: 0.01,
            m1: 0.5,
            rate: 1e3,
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
        let s = seg.sample(1.05);
        let q = 0.3 - 2.0 * 0.05 + 2.0 * 0.05 * 0.05;
        assert!((s.position - q).abs() < 1e-15, "{}", s.position - q);
    }

    #[test]
    fn a_restarted_blend_continues_the_old_one() {
        // Holding the value: the mismatch state at the next point restarts the same decay.
        let mut ch = InputChannel {
            value: 0.002,
            ..Default::default()
        };
        let one = ch.segment(0.0, Interpolation::Hold, 1e-3);
        let mut split = ch;
        let mut t = 0.0;
        for h in [1e-9, 3e-4, 1e-6, 7e-4, 2e-3] {
            let seg = split.segment(t, Interpolation::Hold, 1e-3);
            split.advance(&seg, t + h);
            t += h;
        }
        let want = one.sample(t);
        assert!((split.position - want.position).abs() < 1e-17);
        assert!((split.velocity - want.velocity).abs() < 1e-13);
        ch.advance(&one, t);
        assert!((ch.position - split.position).abs() < 1e-17);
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
        let seg = ch.segment(0.02, Interpolation::Extrapolate, 1e-3);
        let s = seg.sample(0.03);
        assert!((s.position - q(0.03)).abs() < 1e-14);
        assert!((s.velocity - (2.0 + 6.0 * 0.03)).abs() < 1e-10);
        // Held: the same values say nothing of a slope.
        let seg = ch.segment(0.02, Interpolation::Hold, 1e-3);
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
            let seg = ch.segment(0.01, mode, 1e-3);
            let s = seg.sample(0.02);
            assert!((s.position - (0.01 + 0.02 + 0.0005)).abs() < 1e-15);
            assert!((s.velocity - 2.1).abs() < 1e-12);
            ch.advance(&seg, 0.02);
            assert_eq!(ch.derivative, [None, None]);
        }
    }

    #[test]
    fn a_jump_is_joined_with_bounded_acceleration() {
        // A 1 mm jump: the peak acceleration is m0/τ² at the jump, whatever the step.
        let ch = InputChannel {
            value: 1e-3,
            ..Default::default()
        };
        let seg = ch.segment(0.0, Interpolation::Hold, 1e-3);
        let peak = (0..1000)
            .map(|k| seg.sample(k as f64 * 1e-5).acceleration.abs())
            .fold(0.0, f64::max);
        assert!((peak - 1e3).abs() < 1e-9, "{peak}");
        assert!(seg.sample(1e-9).velocity.abs() < 1e-5);
    }
}
