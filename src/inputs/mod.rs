//! Prescribed proximal motion: translation x_in(t) \[m\] along the entry tangent (+X) and rotation
//! θ_in(t) \[rad\] about it, relative to the initial placement, with their first and second time
//! derivatives (the thesis prescribes position, velocity and acceleration at the input node, §2.3.2).
//!
//! Profiles are plain data (serde) so that a scene file can carry them.

use serde::{Deserialize, Serialize};

/// Position, velocity and acceleration of one prescribed coordinate at one instant
/// (units of the coordinate: m or rad, per s, per s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionSample {
    pub position: f64,
    pub velocity: f64,
    pub acceleration: f64,
}

/// A prescribed motion profile of one coordinate. JSON: internally tagged by `"type"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Profile {
    /// Always zero (the default). A struct variant so that `deny_unknown_fields` applies to it.
    Zero {},
    /// `amplitude · sin(2π·frequency·(t − start_time))` for t ≥ start_time, 0 before (Eqs. 2.24, 4.20, 4.23).
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// Constant `speed` (signed), reversing every `reversal_period` seconds after `start_time`
    /// (triangle wave in position; chapter 5, v_a = ±5 mm/s reversing every 1 s). A
    /// `reversal_period` of 0 means never reverse (constant rate, e.g. 2 rev/s in Fig. 4.17).
    ConstantSpeed {
        speed: f64,
        #[serde(default)]
        reversal_period: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// Chapter-5 rotation, Eq. 5.15: `A·cos(2πf(t − start_time)) − A` for t ≥ start_time, 0 before.
    CosineOffset {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// Insertion of Fig. 2.8: accelerate at `acceleration` to `speed`, cruise, decelerate to rest
    /// after `distance` in total, then stay.
    Insertion {
        distance: f64,
        speed: f64,
        acceleration: f64,
        #[serde(default)]
        start_time: f64,
    },
    /// The sum of several profiles (e.g. an insertion followed by a fine-manipulation sine).
    Sum { terms: Vec<Profile> },
}

/// 2π.
const TWO_PI: f64 = std::f64::consts::TAU;

/// Breakpoints closer together than this (relative to `max(1, |t|)`) are merged into one, so that
/// the same instant computed along two routes (for example the end of an insertion and the start
/// of a fine-manipulation sine in a [`Profile::Sum`]) does not make the integrator take a
/// sub-femtosecond step.
const BREAKPOINT_MERGE_TOLERANCE: f64 = 1e-12;

impl MotionSample {
    /// The sample of a coordinate at rest at zero.
    pub const ZERO: MotionSample = MotionSample {
        position: 0.0,
        velocity: 0.0,
        acceleration: 0.0,
    };
}

impl std::ops::Add for MotionSample {
    type Output = MotionSample;

    fn add(self, rhs: MotionSample) -> MotionSample {
        MotionSample {
            position: self.position + rhs.position,
            velocity: self.velocity + rhs.velocity,
            acceleration: self.acceleration + rhs.acceleration,
        }
    }
}

impl std::ops::AddAssign for MotionSample {
    fn add_assign(&mut self, rhs: MotionSample) {
        *self = *self + rhs;
    }
}

impl Default for Profile {
    fn default() -> Self {
        Profile::Zero {}
    }
}

impl Profile {
    /// True when the profile is identically zero (position, velocity, acceleration) on
    /// [0, `t1`]: `zero`, a zero amplitude, speed or distance, or a start at or after `t1`.
    pub fn is_zero_until(&self, t1: f64) -> bool {
        match self {
            Profile::Zero {} => true,
            &Profile::Sine {
                amplitude,
                frequency,
                start_time,
            }
            | &Profile::CosineOffset {
                amplitude,
                frequency,
                start_time,
            } => amplitude == 0.0 || frequency == 0.0 || start_time >= t1,
            &Profile::ConstantSpeed {
                speed, start_time, ..
            } => speed == 0.0 || start_time >= t1,
            &Profile::Insertion {
                distance,
                start_time,
                ..
            } => distance == 0.0 || start_time >= t1,
            Profile::Sum { terms } => terms.iter().all(|p| p.is_zero_until(t1)),
        }
    }

    /// Position, velocity and acceleration at time `t` (exact derivatives, not finite differences).
    ///
    /// Every profile is at rest at zero before its `start_time`. At a breakpoint (see
    /// [`Profile::breakpoints`]) the position is continuous and the returned velocity and
    /// acceleration are the right-hand limits (the values of the phase that starts there); the
    /// phase boundaries are computed by the same expressions as the breakpoints, so stepping
    /// exactly onto a breakpoint selects the new phase.
    ///
    /// Per variant, with τ = t − `start_time` and ω = 2π·`frequency`:
    ///
    /// * [`Profile::Zero`]: 0, 0, 0.
    /// * [`Profile::Sine`] (Eqs. 2.24a–c, 4.20, 4.23), for τ ≥ 0:
    ///   x = A sin(ωτ), ẋ = ωA cos(ωτ), ẍ = −ω²A sin(ωτ). (Eq. 2.24a of the thesis prints ẋ on
    ///   the left-hand side; it is the displacement x, as the following equations show.) The
    ///   velocity jumps from 0 to ωA at τ = 0.
    /// * [`Profile::ConstantSpeed`] (chapter 5, Eq. 5.17 v_a = ±v_in): a triangle wave. With
    ///   P = `reversal_period` > 0 and k = ⌊τ/P⌋, r = τ − kP: x = v·r, ẋ = v for even k and
    ///   x = v·(P − r), ẋ = −v for odd k, so x oscillates between 0 and v·P; ẍ = 0. With P ≤ 0
    ///   the speed never reverses: x = v·τ.
    /// * [`Profile::CosineOffset`] (Eqs. 5.15, 5.16), for τ ≥ 0: θ = A cos(ωτ) − A,
    ///   θ̇ = −ωA sin(ωτ), θ̈ = −ω²A cos(ωτ). Position and velocity start at zero; the
    ///   acceleration jumps from 0 to −ω²A at τ = 0.
    /// * [`Profile::Insertion`] (Fig. 2.8, §2.3.1): a trapezoidal velocity profile, see
    ///   [`Profile::Insertion`] and [`insertion_duration`].
    /// * [`Profile::Sum`]: the sum of the terms' samples.
    pub fn sample(&self, t: f64) -> MotionSample {
        match self {
            Profile::Zero {} => MotionSample::ZERO,
            &Profile::Sine {
                amplitude,
                frequency,
                start_time,
            } => {
                let tau = t - start_time;
                if tau < 0.0 {
                    return MotionSample::ZERO;
                }
                let omega = TWO_PI * frequency;
                let (s, c) = (omega * tau).sin_cos();
                MotionSample {
                    position: amplitude * s,
                    velocity: omega * amplitude * c,
                    acceleration: -omega * omega * amplitude * s,
                }
            }
            &Profile::ConstantSpeed {
                speed,
                reversal_period,
                start_time,
            } => constant_speed_sample(speed, reversal_period, start_time, t),
            &Profile::CosineOffset {
                amplitude,
                frequency,
                start_time,
            } => {
                let tau = t - start_time;
                if tau < 0.0 {
                    return MotionSample::ZERO;
                }
                let omega = TWO_PI * frequency;
                let (s, c) = (omega * tau).sin_cos();
                MotionSample {
                    position: amplitude * c - amplitude,
                    velocity: -omega * amplitude * s,
                    acceleration: -omega * omega * amplitude * c,
                }
            }
            &Profile::Insertion {
                distance,
                speed,
                acceleration,
                start_time,
            } => match InsertionPlan::new(distance, speed, acceleration, start_time) {
                Some(plan) => plan.sample(t),
                None => MotionSample::ZERO,
            },
            Profile::Sum { terms } => terms
                .iter()
                .fold(MotionSample::ZERO, |acc, term| acc + term.sample(t)),
        }
    }

    /// Times in (`t0`, `t1`] where the profile's velocity or acceleration is discontinuous, in
    /// increasing order, appended to `out` (its earlier contents are left alone); the integrator
    /// steps exactly onto them.
    ///
    /// * [`Profile::Sine`]: `start_time` (velocity jump 0 → ωA), unless A·f = 0.
    /// * [`Profile::CosineOffset`]: `start_time` (acceleration jump 0 → −ω²A), unless A·f = 0.
    /// * [`Profile::ConstantSpeed`]: `start_time` (velocity jump 0 → v) and every reversal
    ///   `start_time + k·reversal_period`, k ≥ 1; none if the speed is 0. The reversals are listed
    ///   only for a finite `t1` (a periodic profile has infinitely many).
    /// * [`Profile::Insertion`]: the start, the end of the acceleration, the start of the
    ///   deceleration and the stop (the middle two coincide for a triangular velocity profile,
    ///   and are listed once); none if there is no motion.
    /// * [`Profile::Sum`]: the union of the terms' breakpoints; instants closer than
    ///   1e-12·max(1, |t|) s are merged (the earliest is kept).
    pub fn breakpoints(&self, t0: f64, t1: f64, out: &mut Vec<f64>) {
        let first = out.len();
        self.push_breakpoints(t0, t1, out);
        let tail = &mut out[first..];
        tail.sort_by(f64::total_cmp);
        // Merge near-duplicates in place.
        let mut kept = 0;
        for i in 0..tail.len() {
            let t = tail[i];
            if kept == 0 || !same_instant(tail[kept - 1], t) {
                tail[kept] = t;
                kept += 1;
            }
        }
        out.truncate(first + kept);
    }

    /// Largest frequency content \[Hz\], for step-size hints: |`frequency`| of a sine or cosine,
    /// 0 for the piecewise-polynomial profiles (zero, constant speed, insertion, whose kinks are
    /// reported by [`Profile::breakpoints`] instead), the maximum over the terms of a sum.
    pub fn max_frequency(&self) -> f64 {
        match self {
            Profile::Sine {
                amplitude,
                frequency,
                ..
            }
            | Profile::CosineOffset {
                amplitude,
                frequency,
                ..
            } => {
                if *amplitude == 0.0 {
                    0.0
                } else {
                    frequency.abs()
                }
            }
            Profile::Zero {} | Profile::ConstantSpeed { .. } | Profile::Insertion { .. } => 0.0,
            Profile::Sum { terms } => terms.iter().map(Profile::max_frequency).fold(0.0, f64::max),
        }
    }

    /// Appends the breakpoints in (t0, t1], unsorted for a sum.
    fn push_breakpoints(&self, t0: f64, t1: f64, out: &mut Vec<f64>) {
        if let Profile::Sum { terms } = self {
            for term in terms {
                term.push_breakpoints(t0, t1, out);
            }
            return;
        }
        let mut push = |t: f64| {
            if t > t0 && t <= t1 {
                out.push(t);
            }
        };
        match self {
            Profile::Zero {} => {}
            &Profile::Sine {
                amplitude,
                frequency,
                start_time,
            }
            | &Profile::CosineOffset {
                amplitude,
                frequency,
                start_time,
            } => {
                if amplitude * frequency != 0.0 {
                    push(start_time);
                }
            }
            &Profile::ConstantSpeed {
                speed,
                reversal_period,
                start_time,
            } => {
                if speed == 0.0 {
                    return;
                }
                push(start_time);
                if reversal_period > 0.0 && reversal_period.is_finite() && t1.is_finite() {
                    // From the last reversal k ≥ 1 at or before t0 (rounding aside) to t1; `push`
                    // keeps those in (t0, t1].
                    let mut k = ((t0 - start_time) / reversal_period).floor().max(1.0);
                    // Guard against a window so far away that k·P no longer advances.
                    if !k.is_finite() || k + 1.0 == k {
                        return;
                    }
                    while k > 1.0 && start_time + (k - 1.0) * reversal_period > t0 {
                        k -= 1.0;
                    }
                    loop {
                        let tk = start_time + k * reversal_period;
                        if tk > t1 {
                            break;
                        }
                        push(tk);
                        k += 1.0;
                    }
                }
            }
            &Profile::Insertion {
                distance,
                speed,
                acceleration,
                start_time,
            } => {
                if let Some(plan) = InsertionPlan::new(distance, speed, acceleration, start_time) {
                    for tb in plan.phase_times() {
                        push(tb);
                    }
                }
            }
            Profile::Sum { .. } => unreachable!("handled above"),
        }
    }
}

/// Whether two breakpoints are the same instant for the integrator.
fn same_instant(a: f64, b: f64) -> bool {
    (a - b).abs() <= BREAKPOINT_MERGE_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// The triangle wave of [`Profile::ConstantSpeed`].
fn constant_speed_sample(speed: f64, period: f64, start_time: f64, t: f64) -> MotionSample {
    let tau = t - start_time;
    if tau < 0.0 || speed == 0.0 {
        return MotionSample::ZERO;
    }
    if !(period > 0.0 && period.is_finite()) {
        return MotionSample {
            position: speed * tau,
            velocity: speed,
            acceleration: 0.0,
        };
    }
    // Segment k: start_time + k·P ≤ t < start_time + (k+1)·P, with the reversal instants computed
    // exactly as in `breakpoints` so that a step ending on a reversal lands in the new segment.
    let mut k = (tau / period).floor();
    if start_time + (k + 1.0) * period <= t {
        k += 1.0;
    }
    if k > 0.0 && start_time + k * period > t {
        k -= 1.0;
    }
    let r = t - (start_time + k * period);
    if k % 2.0 == 0.0 {
        MotionSample {
            position: speed * r,
            velocity: speed,
            acceleration: 0.0,
        }
    } else {
        MotionSample {
            position: speed * (period - r),
            velocity: -speed,
            acceleration: 0.0,
        }
    }
}

/// Duration \[s\] of an insertion profile from its start to its stop, or `None` if it does not move
/// (zero distance, speed or acceleration, or a non-finite value other than an infinite
/// acceleration).
///
/// With D = |distance|, v = |speed|, a = |acceleration|: if D ≥ v²/a the velocity profile is a
/// trapezoid and the duration is D/v + v/a (accelerate for v/a, cruise for D/v − v/a, decelerate for
/// v/a); otherwise `speed` is never reached and the profile is a triangle of peak √(aD) and
/// duration 2√(D/a). An infinite acceleration gives a rectangular velocity profile of duration D/v.
pub fn insertion_duration(distance: f64, speed: f64, acceleration: f64) -> Option<f64> {
    InsertionPlan::new(distance, speed, acceleration, 0.0).map(|p| p.stop - p.start)
}

/// The phases of a [`Profile::Insertion`].
#[derive(Debug, Clone, Copy)]
struct InsertionPlan {
    /// Direction of the motion (sign of `distance`).
    sign: f64,
    /// |distance|.
    distance: f64,
    /// |acceleration| (may be +∞).
    acceleration: f64,
    /// Peak speed: |speed|, or √(aD) for a triangular profile.
    peak_speed: f64,
    /// Distance covered while accelerating (= while decelerating): v_p·t_a/2.
    ramp_distance: f64,
    /// Absolute times: start, end of acceleration, start of deceleration, stop.
    start: f64,
    cruise_start: f64,
    cruise_end: f64,
    stop: f64,
}

impl InsertionPlan {
    fn new(distance: f64, speed: f64, acceleration: f64, start_time: f64) -> Option<Self> {
        let d = distance.abs();
        let v = speed.abs();
        let a = acceleration.abs();
        let finite = d.is_finite() && v.is_finite() && start_time.is_finite() && !a.is_nan();
        if !finite || d == 0.0 || v == 0.0 || a == 0.0 {
            return None;
        }
        let (peak_speed, ramp_time, cruise_time) = if v * v / a > d {
            // Triangular: `speed` is never reached.
            let ramp_time = (d / a).sqrt();
            (a * ramp_time, ramp_time, 0.0)
        } else {
            let ramp_time = v / a;
            (v, ramp_time, (d / v - ramp_time).max(0.0))
        };
        Some(InsertionPlan {
            sign: distance.signum(),
            distance: d,
            acceleration: a,
            peak_speed,
            ramp_distance: 0.5 * peak_speed * ramp_time,
            start: start_time,
            cruise_start: start_time + ramp_time,
            cruise_end: start_time + (ramp_time + cruise_time),
            stop: start_time + (ramp_time + cruise_time + ramp_time),
        })
    }

    fn phase_times(&self) -> [f64; 4] {
        [self.start, self.cruise_start, self.cruise_end, self.stop]
    }

    fn sample(&self, t: f64) -> MotionSample {
        let a = self.acceleration;
        let (x, v, acc) = if t < self.start {
            (0.0, 0.0, 0.0)
        } else if t < self.cruise_start {
            let tau = t - self.start;
            (0.5 * a * tau * tau, a * tau, a)
        } else if t < self.cruise_end {
            let tau = t - self.cruise_start;
            (
                self.ramp_distance + self.peak_speed * tau,
                self.peak_speed,
                0.0,
            )
        } else if t < self.stop {
            let sigma = self.stop - t;
            (self.distance - 0.5 * a * sigma * sigma, a * sigma, -a)
        } else {
            (self.distance, 0.0, 0.0)
        };
        MotionSample {
            position: self.sign * x,
            velocity: self.sign * v,
            acceleration: self.sign * acc,
        }
    }
}
