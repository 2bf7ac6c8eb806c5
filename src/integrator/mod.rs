//! Time integration of a [`MechanicalSystem`] with error control.
//!
//! - [`Method::Implicit`](crate::scene::Method): TR-BDF2 (Bank et al. 1985; Hosea & Shampine 1996), an
//!   L-stable, stiffly accurate ESDIRK of order 2 with an embedded order-3 error estimate, filtered
//!   through the iteration matrix for stiff components. The regularised friction (∂F_t/∂v ≈ μF_n c_v),
//!   the wall penalty and the axial and torsional waves make the wire's equations stiff; an
//!   L-stable method steps at the accuracy the slow motion needs instead of the stability limit.
//! - [`Method::Explicit`](crate::scene::Method): Bogacki–Shampine RK3(2), the thesis-like reference
//!   (SPACAR's explicit third-order Runge–Kutta with variable step, §4.2.1).
//!
//! Rotations: both methods are Runge–Kutta–Munthe-Kaas schemes. Within a step the orientation of
//! each node is R = exp(ψ)·R_n with ψ̇ = T(ψ)⁻¹ω ([`crate::math::dexp`]), so every stage lives in a
//! vector space and the update exp(ψ)·R_n stays exactly on SO(3).
//!
//! The state ([`IntegratorState`]) holds everything needed to continue (time, nodes, quadrature,
//! the next step size), so copying it is a complete rollback point.

pub mod constraints;
pub mod explicit;
mod newton;
pub mod quasi_static;
pub mod system;
pub mod tr_bdf2;

pub use system::{
    spatial_inertia, MechanicalSystem, NodeStates, QuadratureRates, SystemError, TangentPart,
};

use crate::scene::SolverParams;
use nalgebra::Vector3;

/// Length \[m\] converting the position tolerance into a rotation tolerance (rad = m / this) and the
/// velocity tolerance into an angular-velocity tolerance.
pub const ROTATION_TOLERANCE_LENGTH: f64 = 0.01;

/// The integrated state: time, free nodes, the scalar quadrature (dissipated energy) and the step
/// size the controller proposes next.
#[derive(Debug, PartialEq)]
pub struct IntegratorState {
    pub t: f64,
    pub nodes: NodeStates,
    /// Integrals of the system's quadrature rates (for the wire: [friction work, work done by the
    /// prescribed proximal motion] in J).
    pub quadrature: QuadratureRates,
    /// Proposed size of the next step \[s\].
    pub h_next: f64,
    /// Constraint forces λ_k \[N\] (link tensions) of the last accepted step; empty when the system
    /// is unconstrained.
    pub lambda: Vec<f64>,
}

impl Clone for IntegratorState {
    fn clone(&self) -> Self {
        IntegratorState {
            t: self.t,
            nodes: self.nodes.clone(),
            quadrature: self.quadrature,
            h_next: self.h_next,
            lambda: self.lambda.clone(),
        }
    }

    /// Into the storage already there (see [`NodeStates`]' `clone_from`).
    fn clone_from(&mut self, o: &Self) {
        self.t = o.t;
        self.nodes.clone_from(&o.nodes);
        self.quadrature = o.quadrature;
        self.h_next = o.h_next;
        self.lambda.clone_from(&o.lambda);
    }
}

/// Counters, for benchmarks and logs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    pub steps: u64,
    pub rejected: u64,
    pub newton_failures: u64,
    pub newton_iterations: u64,
    pub load_evaluations: u64,
    pub tangent_evaluations: u64,
    /// Evaluations of the fast part of the tangents alone (contact and friction, see
    /// [`TangentPart`]).
    pub fast_tangent_evaluations: u64,
    pub factorizations: u64,
    /// Newton iterations whose correction the system's step limit shortened.
    pub limited_iterations: u64,
    /// Newton corrections halved by the backtracking (natural monotonicity test).
    pub backtracks: u64,
}

/// Why an integration stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    #[error("step size {h:e} s fell below the minimum {min:e} s at t = {t} s ({reason})")]
    StepTooSmall {
        t: f64,
        h: f64,
        min: f64,
        reason: String,
    },
    #[error("more than {0} steps in one call")]
    TooManySteps(usize),
    #[error("model evaluation failed at t = {t} s: {source}")]
    System { t: f64, source: SystemError },
    #[error("non-finite state at t = {0} s")]
    NonFinite(f64),
    #[error("invalid request: {0}")]
    InvalidRequest(String),
}

/// Weighted RMS norm helper: scales for the error test.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ErrorScales {
    pub atol_x: f64,
    pub atol_v: f64,
    pub rtol: f64,
}

impl ErrorScales {
    pub fn from(p: &SolverParams) -> Self {
        ErrorScales {
            atol_x: p.atol_position,
            atol_v: p.atol_velocity,
            rtol: p.rtol,
        }
    }

    /// Σ (component / scale)² of one node's errors in position x, chart rotation ψ, velocity v and
    /// angular velocity ω. Positions and rotations are tested absolutely (a relative test on
    /// absolute coordinates has no meaning), rotations with atol_x / [`ROTATION_TOLERANCE_LENGTH`];
    /// rates mixed absolute/relative with the reference magnitudes `v_ref`, `w_ref`.
    pub fn node_sq(
        &self,
        ex: &Vector3<f64>,
        ep: &Vector3<f64>,
        ev: &Vector3<f64>,
        ew: &Vector3<f64>,
        v_ref: f64,
        w_ref: f64,
    ) -> f64 {
        let sx = self.atol_x;
        let sp = self.atol_x / ROTATION_TOLERANCE_LENGTH;
        let sv = self.atol_v + self.rtol * v_ref;
        let sw = self.atol_v / ROTATION_TOLERANCE_LENGTH + self.rtol * w_ref;
        ex.norm_squared() / (sx * sx)
            + ep.norm_squared() / (sp * sp)
            + ev.norm_squared() / (sv * sv)
            + ew.norm_squared() / (sw * sw)
    }
}

/// What [`drive`] needs from a one-step method.
pub(crate) trait StepMethod {
    fn params(&self) -> &SolverParams;
    fn stats_mut(&mut self) -> &mut IntegratorStats;
    /// One step of size h: Ok(Some(h_next)) if accepted (state advanced), Ok(None) if rejected
    /// (state.h_next reduced).
    fn step<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        h: f64,
    ) -> Result<Option<f64>, IntegrationError>;
}

/// Common driver: advances `state` to exactly `t_end`, ending steps on the system's breakpoints.
pub(crate) fn drive<S: MechanicalSystem, M: StepMethod>(
    method: &mut M,
    sys: &mut S,
    state: &mut IntegratorState,
    t_end: f64,
) -> Result<(), IntegrationError> {
    let params = *method.params();
    if !(t_end.is_finite()) || t_end < state.t {
        return Err(IntegrationError::InvalidRequest(format!(
            "cannot integrate from t = {} s to t = {t_end} s",
            state.t
        )));
    }
    let mut bps = Vec::new();
    let mut steps_this_call = 0usize;
    let eps_t = 1e-13 * t_end.abs().max(1.0);
    while state.t < t_end - eps_t {
        bps.clear();
        sys.breakpoints(state.t + eps_t, t_end, &mut bps);
        let target = bps
            .iter()
            .copied()
            .filter(|&b| b > state.t + eps_t)
            .fold(t_end, f64::min);
        let remaining = target - state.t;
        let mut h = state.h_next.clamp(params.min_step, params.max_step);
        let landing = h >= remaining - eps_t;
        if landing {
            h = remaining;
        } else if h > 0.8 * remaining {
            // Avoid leaving a sliver before the target: take two near-equal steps instead.
            h = 0.5 * remaining;
        }
        let h_saved = state.h_next;
        match method.step(sys, state, h)? {
            Some(h_prop) => {
                if landing {
                    state.t = target;
                    // A landing step was shortened: keep the controller's earlier proposal if larger.
                    state.h_next = h_prop.max(h_saved.min(5.0 * h_prop));
                } else {
                    state.h_next = h_prop;
                }
                method.stats_mut().steps += 1;
                steps_this_call += 1;
                if steps_this_call > params.max_steps {
                    return Err(IntegrationError::TooManySteps(params.max_steps));
                }
            }
            None => {
                // rejected: state.h_next was reduced by the step function
                method.stats_mut().rejected += 1;
                if state.h_next < params.min_step {
                    return Err(IntegrationError::StepTooSmall {
                        t: state.t,
                        h: state.h_next,
                        min: params.min_step,
                        reason: "error test or Newton failure".into(),
                    });
                }
            }
        }
        if !state.nodes.is_finite() || !state.quadrature.iter().all(|q| q.is_finite()) {
            return Err(IntegrationError::NonFinite(state.t));
        }
    }
    state.t = t_end;
    Ok(())
}
