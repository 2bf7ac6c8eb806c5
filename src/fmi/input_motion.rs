//! How the master's inputs become the prescribed proximal motion within a communication step.
//!
//! The master sets `x_in`, `theta_in` at communication points t_k. Over the step [t_k, t_k + h]
//! each coordinate follows a cubic Hermite polynomial from the current proximal position and
//! velocity (where the previous step ended) to the set value extrapolated over the step: with the
//! input derivatives of `fmi2SetRealInputDerivatives` (orders 1 and 2) when the master gives them,
//! x(t_k + h) = x_k + ẋ_k h + ½ẍ_k h², ẋ(t_k + h) = ẋ_k + ẍ_k h; without them, ẋ_k and ẍ_k come from
//! the quadratic through the last three set values (the slope of the last two while only two are
//! known). Positions and velocities never jump; the acceleration may, at communication points only,
//! where the integrator ends its steps anyway, by O(h·jerk) with second-order extrapolation (a
//! first-order slope would make it jump by O(ẍ) at every point and cost many rejected steps).
//! For inputs that are polynomials of degree ≤ 2 the path is exact.
//!
//! **Start-up.** The wire starts at rest in static equilibrium at the initial placement, so the
//! path starts there too (position 0, velocity 0), whatever the master's input does at the start
//! time t₀: a value ≠ 0 set during initialisation, or an input that already moves at t₀ (a sine
//! from t = 0 has the velocity Aω there). The path joins the input over the start-up
//! [t₀, t₀ + [`START_UP`]] (10 ms): in each step that ends inside it, the mismatch between the path
//! and the extrapolated input (position and velocity) is blended out by a C¹ cubic that vanishes
//! at t₀ + 10 ms instead of at the end of the step; from the first step that reaches
//! t₀ + 10 ms on, the path is the one described above. So the start no longer depends on the
//! communication step: a velocity jump of the input at t₀ is spread over 10 ms instead of one
//! step (whose acceleration of the wire, ~Aω/h, made F_in spike in the first step), and a run with
//! 1 ms steps follows the same path as one with 0.1 ms steps. With input derivatives the mismatch
//! is known at t₀; without them the slope is known from the second communication point on (one
//! step later), and that step's mismatch is blended out by t₀ + 10 ms likewise. A first step
//! longer than 10 ms joins the input by its end. Measured on the default scene in
//! `tests/input_start.rs`.

use crate::inputs::MotionSample;
use crate::model::{MotionSource, ProximalMotion};

/// One coordinate's cubic Hermite segment on [t0, t0 + h].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HermiteSegment {
    pub t0: f64,
    pub h: f64,
    pub p0: f64,
    pub v0: f64,
    pub p1: f64,
    pub v1: f64,
}

impl HermiteSegment {
    /// A segment that holds `p` at rest.
    pub fn hold(t0: f64, p: f64) -> Self {
        HermiteSegment {
            t0,
            h: 1.0,
            p0: p,
            v0: 0.0,
            p1: p,
            v1: 0.0,
        }
    }

    /// Position, velocity and acceleration at t (the cubic is extended beyond its interval).
    pub fn sample(&self, t: f64) -> MotionSample {
        let h = self.h;
        let s = (t - self.t0) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let (d00, d10, d01, d11) = (
            6.0 * s2 - 6.0 * s,
            3.0 * s2 - 4.0 * s + 1.0,
            -6.0 * s2 + 6.0 * s,
            3.0 * s2 - 2.0 * s,
        );
        let (e00, e10, e01, e11) = (
            12.0 * s - 6.0,
            6.0 * s - 4.0,
            -12.0 * s + 6.0,
            6.0 * s - 2.0,
        );
        let (p0, m0, p1, m1) = (self.p0, self.v0 * h, self.p1, self.v1 * h);
        MotionSample {
            position: h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1,
            velocity: (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h,
            acceleration: (e00 * p0 + e10 * m0 + e01 * p1 + e11 * m1) / (h * h),
        }
    }
}

/// The proximal motion of the current communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMotion {
    pub translation: HermiteSegment,
    pub rotation: HermiteSegment,
}

impl MotionSource for StepMotion {
    fn sample(&self, t: f64) -> ProximalMotion {
        ProximalMotion {
            translation: self.translation.sample(t),
            rotation: self.rotation.sample(t),
        }
    }
    /// The cubic of the step is zero when its end values and slopes are.
    fn rotation_is_zero_on(&self, _t0: f64, _t1: f64) -> bool {
        let r = &self.rotation;
        r.p0 == 0.0 && r.v0 == 0.0 && r.p1 == 0.0 && r.v1 == 0.0
    }
}

/// Duration of the start-up \[s\]: a run starts at rest, and the proximal path joins the master's
/// input by `start time + START_UP` (or by the end of the first step if that is later).
pub const START_UP: f64 = 0.01;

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
    /// End of the start-up \[s\]: until then a mismatch between the path and the extrapolated input
    /// is blended out toward this instant rather than over one step.
    pub start_up_end: f64,
}

impl InputChannel {
    /// At the start time `t0` (fmi2ExitInitializationMode): the path is at rest at the initial
    /// placement (zero), whatever the master has set; the start-up runs until `t0 + START_UP`.
    pub fn start(&mut self, t0: f64) {
        self.position = 0.0;
        self.velocity = 0.0;
        self.previous = None;
        self.before_previous = None;
        self.start_up_end = t0 + START_UP;
    }

    /// Every number the channel holds (for the checks of a deserialized state).
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        [self.value, self.position, self.velocity, self.start_up_end]
            .into_iter()
            .chain(self.derivative.iter().flatten().copied())
            .chain(self.previous.iter().flat_map(|&(t, x)| [t, x]))
            .chain(self.before_previous.iter().flat_map(|&(t, x)| [t, x]))
    }

    /// The segment for the step [t, t + h].
    pub fn segment(&self, t: f64, h: f64) -> HermiteSegment {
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
        let slope = match (self.derivative[0], d1, d2) {
            (Some(d), _, _) => d,
            (None, Some(d1), Some((tp, dd))) => d1 + dd * (t - tp),
            (None, Some(d1), None) => d1,
            _ => 0.0,
        };
        let acc = match (self.derivative[1], self.derivative[0], d2) {
            (Some(a), _, _) => a,
            // The master's slope without a curvature: do not mix in finite differences.
            (None, Some(_), _) => 0.0,
            (None, None, Some((_, dd))) => 2.0 * dd,
            _ => 0.0,
        };
        // The input extrapolated over the step: q(t + s) = value + slope s + ½ acc s².
        let (mut p1, mut v1) = (self.value + slope * h + 0.5 * acc * h * h, slope + acc * h);
        if t + h < self.start_up_end {
            // Start-up: the path's mismatch with the extrapolated input at t (position, velocity)
            // is blended out by a cubic that reaches zero, with zero slope, at the end of the
            // start-up rather than at the end of this step. Path = q + blend is a cubic on the
            // step, so the segment below follows it exactly.
            let blend = HermiteSegment {
                t0: t,
                h: self.start_up_end - t,
                p0: self.position - self.value,
                v0: self.velocity - slope,
                p1: 0.0,
                v1: 0.0,
            }
            .sample(t + h);
            p1 += blend.position;
            v1 += blend.velocity;
        }
        HermiteSegment {
            t0: t,
            h,
            p0: self.position,
            v0: self.velocity,
            p1,
            v1,
        }
    }

    /// After a completed step: the path is at the segment's end; the set value becomes the previous one.
    pub fn advance(&mut self, seg: &HermiteSegment, t_end: f64) {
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

    #[test]
    fn hermite_matches_its_end_conditions_and_is_exact_for_quadratics() {
        let seg = HermiteSegment {
            t0: 1.0,
            h: 0.1,
            p0: 0.3,
            v0: -2.0,
            p1: 0.5,
            v1: 4.0,
        };
        let a = seg.sample(1.0);
        let b = seg.sample(1.1);
        assert!((a.position - 0.3).abs() < 1e-15 && (a.velocity + 2.0).abs() < 1e-12);
        assert!((b.position - 0.5).abs() < 1e-15 && (b.velocity - 4.0).abs() < 1e-12);
        // x = 1 + 2t + 3t² on [0, 0.5]
        let q = |t: f64| 1.0 + 2.0 * t + 3.0 * t * t;
        let seg = HermiteSegment {
            t0: 0.0,
            h: 0.5,
            p0: q(0.0),
            v0: 2.0,
            p1: q(0.5),
            v1: 2.0 + 6.0 * 0.5,
        };
        for t in [0.1, 0.25, 0.4] {
            let s = seg.sample(t);
            assert!(
                (s.position - q(t)).abs() < 1e-14
                    && (s.velocity - (2.0 + 6.0 * t)).abs() < 1e-12
                    && (s.acceleration - 6.0).abs() < 1e-10
            );
        }
    }

    #[test]
    fn finite_differences_are_exact_for_a_quadratic_input() {
        // x = 1 + 2t + 3t², set at t = 0, 0.01, 0.02 (then extrapolated over [0.02, 0.03]).
        let q = |t: f64| 1.0 + 2.0 * t + 3.0 * t * t;
        let ch = InputChannel {
            value: q(0.02),
            previous: Some((0.01, q(0.01))),
            before_previous: Some((0.0, q(0.0))),
            ..Default::default()
        };
        let seg = ch.segment(0.02, 0.01);
        assert!(
            (seg.p1 - q(0.03)).abs() < 1e-14,
            "{} vs {}",
            seg.p1,
            q(0.03)
        );
        assert!((seg.v1 - (2.0 + 6.0 * 0.03)).abs() < 1e-10);
    }

    #[test]
    fn channel_uses_derivatives_or_the_finite_difference_slope() {
        let mut ch = InputChannel {
            value: 0.01,
            previous: Some((0.0, 0.0)),
            ..Default::default()
        };
        let seg = ch.segment(0.01, 0.01);
        assert!((seg.p1 - 0.02).abs() < 1e-15 && (seg.v1 - 1.0).abs() < 1e-12);
        ch.derivative = [Some(2.0), Some(10.0)];
        let seg = ch.segment(0.01, 0.01);
        assert!((seg.p1 - (0.01 + 0.02 + 0.0005)).abs() < 1e-15 && (seg.v1 - 2.1).abs() < 1e-12);
        ch.advance(&seg, 0.02);
        assert_eq!(ch.derivative, [None, None]);
        assert!((ch.position - seg.p1).abs() < 1e-15);
    }
}
