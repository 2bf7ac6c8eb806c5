//! Model assembly: the wire (beam elements, lumped inertia), the tube contact, the tip load and the
//! prescribed proximal node, put together as a [`MechanicalSystem`](crate::integrator::MechanicalSystem).
//!
//! Nodes are numbered 0..=N from the proximal end; node 0 is driven (x_in along +X, θ_in about +X,
//! thesis §4.3.1) and is not a degree of freedom; free node i is node i + 1. Mass is lumped:
//! node i carries ρA·(l_{i−1} + l_i)/2 and the rotational inertia ρ·[J, I, I]·(l_{i−1} + l_i)/2 in its
//! material frame; the tip node adds the tip mass and inertia. Units SI.

pub mod assembly;
pub mod beam;
pub mod beam_tangent;
pub mod contact;
pub mod layout;
pub mod natural_frequency;

pub use assembly::{BroadPhaseAnchor, ContactSummary, Energy, LoadReport, WireModel};
pub use beam::ElementProps;
pub use contact::ContactLaw;

use crate::inputs::MotionSample;

/// The prescribed proximal motion at one instant: translation along +X and rotation about +X.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ProximalMotion {
    pub translation: MotionSample,
    pub rotation: MotionSample,
}

/// Supplies the prescribed proximal motion as a function of time (scene profiles for stand-alone
/// runs, interpolated master inputs in the FMU).
pub trait MotionSource: Send {
    fn sample(&self, t: f64) -> ProximalMotion;
    /// Instants in (t0, t1] where the motion's velocity or acceleration jumps.
    fn breakpoints(&self, _t0: f64, _t1: f64, _out: &mut Vec<f64>) {}
    /// True when the proximal rotation is certainly zero (angle, rate, acceleration) on
    /// [t0, t1], so that a planar model may go on; false when unknown.
    fn rotation_is_zero_on(&self, _t0: f64, _t1: f64) -> bool {
        false
    }
}

/// Motion given by the scene's input profiles.
#[derive(Debug, Clone)]
pub struct ProfileMotion {
    pub translation: crate::inputs::Profile,
    pub rotation: crate::inputs::Profile,
}

impl MotionSource for ProfileMotion {
    fn sample(&self, t: f64) -> ProximalMotion {
        ProximalMotion {
            translation: self.translation.sample(t),
            rotation: self.rotation.sample(t),
        }
    }
    fn breakpoints(&self, t0: f64, t1: f64, out: &mut Vec<f64>) {
        self.translation.breakpoints(t0, t1, out);
        self.rotation.breakpoints(t0, t1, out);
    }
    fn rotation_is_zero_on(&self, _t0: f64, t1: f64) -> bool {
        self.rotation.is_zero_until(t1)
    }
}
