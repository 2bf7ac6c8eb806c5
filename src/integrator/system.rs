//! The problem interface every integrator consumes: a mechanical system of rigid "nodes", each with
//! a position x \[m\], an orientation R ∈ SO(3), a velocity v [m/s] and a spatial angular velocity
//! ω [rad/s], a lumped mass m \[kg\] and a principal (body-frame) inertia J [kg·m²]. The equations are
//!
//! m·v̇ = f(t, x, R, v, ω),   J_s·ω̇ + ω × J_s ω = τ(t, x, R, v, ω),   J_s = R·diag(J)·Rᵀ,
//!
//! where (f, τ) are the generalised loads the system writes into a preallocated buffer. The tangent
//! ∂(f, τ)/∂(δx, δθ) (δθ a spatial rotation increment, R ← exp(δθ)R) and ∂(f, τ)/∂(v, ω) must be
//! block-tridiagonal in the node index (6×6 blocks), as for a chain of beam elements.

use crate::linalg::BlockTridiagonal;
use crate::scene::PlaneOfMotion;
use nalgebra::{Matrix3, Vector2, Vector3};

/// Rates of the system's two scalar quadratures, integrated with the method's weights: \[0\] is
/// system-defined (the wire's friction power \[W\]); \[1\] is the power delivered through the
/// prescribed base node \[W\], to which the integrator adds the power of the first distance
/// constraint's force on the base, −λ₀e₀·v_base.
pub type QuadratureRates = Vector2<f64>;

/// Configuration and velocities of the free nodes.
#[derive(Debug, Default, PartialEq)]
pub struct NodeStates {
    pub x: Vec<Vector3<f64>>,
    pub r: Vec<Matrix3<f64>>,
    pub v: Vec<Vector3<f64>>,
    pub w: Vec<Vector3<f64>>,
}

impl Clone for NodeStates {
    fn clone(&self) -> Self {
        NodeStates {
            x: self.x.clone(),
            r: self.r.clone(),
            v: self.v.clone(),
            w: self.w.clone(),
        }
    }

    /// Field by field, into the storage already there (no allocation once the sizes fit: the
    /// steppers copy the state at every step).
    fn clone_from(&mut self, o: &Self) {
        self.x.clone_from(&o.x);
        self.r.clone_from(&o.r);
        self.v.clone_from(&o.v);
        self.w.clone_from(&o.w);
    }
}

impl NodeStates {
    pub fn zeros(n: usize) -> Self {
        NodeStates {
            x: vec![Vector3::zeros(); n],
            r: vec![Matrix3::identity(); n],
            v: vec![Vector3::zeros(); n],
            w: vec![Vector3::zeros(); n],
        }
    }
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().all(|a| a.iter().all(|z| z.is_finite()))
            && self.r.iter().all(|a| a.iter().all(|z| z.is_finite()))
            && self.v.iter().all(|a| a.iter().all(|z| z.is_finite()))
            && self.w.iter().all(|a| a.iter().all(|z| z.is_finite()))
    }
}

/// A failure inside the system's load evaluation (e.g. a non-finite value, a geometry failure).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SystemError(pub String);

/// The two parts of a system's tangents ([`MechanicalSystem::tangent_part`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentPart {
    /// The loads that vary smoothly with the configuration over a Newton iteration (for the wire:
    /// the beam elements and the tip spring). Costly to differentiate, worth keeping.
    Slow,
    /// The loads whose linearisation a Newton correction can invalidate (for the wire: the wall
    /// contact and the regularised friction, whose tanh saturates). Cheap, worth refreshing.
    Fast,
}

/// What an integrator needs from a mechanical system.
pub trait MechanicalSystem {
    /// Number of free nodes.
    fn n_nodes(&self) -> usize;
    /// Lumped mass of free node i \[kg\].
    fn mass(&self, i: usize) -> f64;
    /// Principal inertia of free node i in its body frame [kg·m²].
    fn inertia(&self, i: usize) -> Vector3<f64>;
    /// Generalised loads (f_i, τ_i) on every free node, written into `f` and `tau`. Returns the
    /// rates of the system's scalar quadratures ([`QuadratureRates`]).
    fn loads(
        &mut self,
        t: f64,
        s: &NodeStates,
        f: &mut [Vector3<f64>],
        tau: &mut [Vector3<f64>],
    ) -> Result<QuadratureRates, SystemError>;
    /// Tangents K = ∂(f, τ)/∂(δx, δθ) and C = ∂(f, τ)/∂(v, ω), overwriting `k` and `c`.
    fn tangents(
        &mut self,
        t: f64,
        s: &NodeStates,
        k: &mut BlockTridiagonal<6>,
        c: &mut BlockTridiagonal<6>,
    ) -> Result<(), SystemError>;
    /// One part of the tangents ([`TangentPart`]), overwriting `k` and `c`, so that an integrator
    /// can re-evaluate the fast part alone while it keeps the slow one: the two parts sum to
    /// [`MechanicalSystem::tangents`] (up to round-off). Returns false, leaving `k` and `c`
    /// unspecified, when the system does not split its tangents (the default).
    fn tangent_part(
        &mut self,
        _t: f64,
        _s: &NodeStates,
        _part: TangentPart,
        _k: &mut BlockTridiagonal<6>,
        _c: &mut BlockTridiagonal<6>,
    ) -> Result<bool, SystemError> {
        Ok(false)
    }
    /// Instants in (t0, t1] where the loads are not smooth in time (prescribed-motion kinks); the
    /// integrator ends a step exactly on each.
    fn breakpoints(&self, _t0: f64, _t1: f64, _out: &mut Vec<f64>) {}
    /// Largest fraction α ∈ (0, 1] of a Newton correction (δv, δω) of the free nodes' velocities
    /// that the system trusts its last load evaluation's linearisation for (e.g. a trust region on
    /// regularised friction); the integrator scales the correction by α. Default 1.
    fn newton_step_limit(&self, _dv: &[Vector3<f64>], _dw: &[Vector3<f64>]) -> f64 {
        1.0
    }
    /// Lags the friction (see [`crate::model::contact::LaggedNormal`]): from now until
    /// [`MechanicalSystem::release_friction_lag`], the loads and tangents use the normal forces and
    /// contact frames of the last load evaluation in the friction law, which makes the friction a
    /// function of the velocities only, the gradient of a convex dissipation potential. Called
    /// again, it updates the lag to the last evaluation (an outer iteration). Returns the largest
    /// change this update made to a point's normal force (and frame, times |F_n|), relative to
    /// the largest normal force (∞ at the first call); 0 for a system without friction (the
    /// default).
    fn lag_friction(&mut self) -> f64 {
        0.0
    }
    /// Moves the lag to the last load evaluation ([`MechanicalSystem::lag_friction`]) and writes
    /// into `df`, `dtau` (one entry per free node) what that changes in the evaluation's loads:
    /// the lagged law at its own lag is the thesis law, so the loads `loads` returned plus these
    /// are the loads at the same state under the new lag, without evaluating them again. Returns
    /// the change of the friction power \[W\]. Without friction (the default) nothing changes.
    fn relag_friction(&mut self, df: &mut [Vector3<f64>], dtau: &mut [Vector3<f64>]) -> f64 {
        df.fill(Vector3::zeros());
        dtau.fill(Vector3::zeros());
        0.0
    }
    /// Ends the lag: the friction uses the current normal force again.
    fn release_friction_lag(&mut self) {}
    /// The plane the system's motion is confined to when it runs as a planar model (three
    /// degrees of freedom per node: the translations along `e1`, `e2` and the rotation about
    /// `normal`); None for the full 3-D model. A planar system's loads have no out-of-plane
    /// components and its tangents only in-plane entries; integrators solve the reduced systems.
    /// May change from Some to None between steps (the system left its plane).
    fn plane(&self) -> Option<PlaneOfMotion> {
        None
    }
    /// Called after each accepted step with the new state (e.g. to update caches).
    fn accept_step(&mut self, _t: f64, _s: &NodeStates) {}
    /// Lengths of the distance constraints |x_k − x_{k−1}| = l_k between consecutive nodes (node
    /// −1 being the prescribed base node), one per free node; None when unconstrained. See
    /// [`constraints`](super::constraints).
    fn chain_lengths(&self) -> Option<&[f64]> {
        None
    }
    /// Position, velocity and acceleration of the prescribed base node at time t (the first
    /// constraint attaches to it).
    fn base_motion(&self, _t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros())
    }
}

/// Spatial inertia R·diag(J)·Rᵀ.
#[inline]
pub fn spatial_inertia(r: &Matrix3<f64>, j: &Vector3<f64>) -> Matrix3<f64> {
    r * Matrix3::from_diagonal(j) * r.transpose()
}
