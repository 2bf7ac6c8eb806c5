//! The static equilibrium of the laid-out wire at t = 0, found as the minimum of its potential
//! energy Π (beam strain, wall potential, gravity, tip spring and tip load) over the free nodes'
//! positions \[m\] and rotations \[rad\], subject to the link constraints of an axially rigid wire
//! (tensions λ \[N\]). At rest friction and damping vanish, so the loads are −∇Π and the stiffness
//! is its Hessian.
//!
//! Each iteration is a Newton step on the equilibrium equations (with the links' Lagrange
//! multipliers, [`constraints`]) inside a trust region:
//! * a Levenberg shift σ·|diag K| (Levenberg–Marquardt) where the stiffness is indefinite: it is
//!   raised until the step is a descent direction of the merit function and fits the trust region
//!   within a factor [`MIN_CAP`], and lowered again after full steps;
//! * the trust region caps the largest nodal move and turn (from the options' limits, so that
//!   contacts engage gradually), grows while the energy still falls at its edge and shrinks when
//!   the step's model of the energy fails well inside it;
//! * a line search on the merit function's slope along the step (the Illinois method on the
//!   root of the slope), which stops the step where the energy stops falling.
//!
//! The merit function is the Lagrangian Π + λ⁺·c with λ⁺ the step's tensions (c the link
//! violations, which each Newton step removes to second order); for a wire without links it is Π
//! itself. Only slopes are evaluated (virtual work of the loads along the step), never Π: its
//! round-off is relative to the stored energy, which near the solution exceeds the changes the
//! last iterations make.

use super::EngineError;
use crate::integrator::constraints::{self, Link};
use crate::integrator::{MechanicalSystem, NodeStates};
use crate::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use crate::math::{exp_so3, orthonormalize};
use crate::model::WireModel;
use crate::scene::PlaneOfMotion;
use nalgebra::Vector3;

/// Brings the laid-out wire to static equilibrium at t = 0 (velocities zero, so friction and
/// damping vanish) by minimising its potential energy (see the module documentation), with the
/// default step limits ([`StaticOptions`]). Returns the link tensions λ \[N\] of an axially rigid
/// wire (empty otherwise).
pub fn static_equilibrium(
    model: &mut WireModel,
    nodes: &mut NodeStates,
) -> Result<Vec<f64>, EngineError> {
    static_equilibrium_with(model, nodes, &StaticOptions::default())
}

/// Escalations (×10 from 1e-6) of the Levenberg shift before the solver gives up.
const MAX_SHIFTS: usize = 14;
/// Newton corrections below which the solver stops when no step lowers the merit function any
/// more (its slope is rounding noise there): largest nodal move \[m\] and turn \[rad\]. A wire of
/// 166 nodes stalls at 4e-13 m and 2e-10 rad.
const ROUNDING_FLOOR_MOVE: f64 = 1e-10;
const ROUNDING_FLOOR_TURN: f64 = 1e-8;
/// Newton corrections of a converged solve (plain Newton, no shift): move \[m\] and turn \[rad\].
const CONVERGED_MOVE: f64 = 1e-13;
const CONVERGED_TURN: f64 = 1e-11;
/// Smallest fraction of a Newton step that the trust region may cut it to before the shift is
/// raised instead.
const MIN_CAP: f64 = 0.01;
/// Largest trust radius, in units of the options' step limits.
const MAX_RADIUS: f64 = 100.0;
/// Largest nodal turn per iteration of a grown trust region \[rad\] (the links of an axially
/// rigid wire follow a step to first order only).
const MAX_TURN: f64 = 0.3;
/// A line search that stops below this fraction of the trust region marks a poor step.
const POOR_STEP: f64 = 0.1;
/// Slope evaluations of the line search.
const LINE_SEARCH_EVALUATIONS: usize = 30;
/// The line search stops where the slope's magnitude is below this fraction of its initial one.
const LINE_SEARCH_SLOPE_RATIO: f64 = 0.5;

/// Step limits of the static solver.
#[derive(Debug, Clone, Copy)]
pub struct StaticOptions {
    /// Largest nodal displacement per iteration \[m\].
    pub max_move: f64,
    /// Largest nodal rotation per iteration \[rad\].
    pub max_turn: f64,
    pub max_iterations: usize,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            max_move: 1e-4,
            max_turn: 0.05,
            max_iterations: 500,
        }
    }
}

/// [`static_equilibrium`] with explicit step limits (large free-wire deformations need larger steps).
/// The proximal node is held at rest during the solve (a motion starting at full speed would
/// otherwise bring damping and friction into the static equations).
pub fn static_equilibrium_with(
    model: &mut WireModel,
    nodes: &mut NodeStates,
    opts: &StaticOptions,
) -> Result<Vec<f64>, EngineError> {
    model.set_at_rest(true);
    let result = StaticProblem::new(model).solve(nodes, opts);
    model.set_at_rest(false);
    result
}

/// The planar model's stiffness has no out-of-plane rows or columns: put the diagonal's scale on
/// the out-of-plane translation (along the normal) and rotations (about e1, e2) of every node, so
/// that their (zero) correction is determined.
fn hold_out_of_plane(a: &mut BlockTridiagonal<7>, plane: &PlaneOfMotion) {
    let (hold_x, hold_r) = plane.out_of_plane_projectors();
    for i in 0..a.n_blocks() {
        let d = a.diag_mut(i);
        let scale_x = d.fixed_view::<3, 3>(0, 0).amax().max(1.0);
        let scale_r = d.fixed_view::<3, 3>(3, 3).amax().max(1e-6);
        let mut dx = d.fixed_view_mut::<3, 3>(0, 0);
        dx += hold_x * scale_x;
        let mut dr = d.fixed_view_mut::<3, 3>(3, 3);
        dr += hold_r * scale_r;
    }
}

/// A Newton step in blocks of 7 per free node (δx, δθ, δλ) and its largest move and turn.
struct Step {
    d: Vec<f64>,
    max_move: f64,
    max_turn: f64,
}

impl Step {
    fn new(d: Vec<f64>) -> Self {
        let (mut max_move, mut max_turn) = (0.0f64, 0.0f64);
        for b in d.chunks(7) {
            max_move = max_move.max(Vector3::new(b[0], b[1], b[2]).norm());
            max_turn = max_turn.max(Vector3::new(b[3], b[4], b[5]).norm());
        }
        Step {
            d,
            max_move,
            max_turn,
        }
    }
    fn dx(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.d[7 * i], self.d[7 * i + 1], self.d[7 * i + 2])
    }
    fn dtheta(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.d[7 * i + 3], self.d[7 * i + 4], self.d[7 * i + 5])
    }
    fn dlambda(&self, i: usize) -> f64 {
        self.d[7 * i + 6]
    }
    fn is_finite(&self) -> bool {
        self.max_move.is_finite() && self.max_turn.is_finite()
    }
    /// Below the rounding floor: the merit function's slope along it is noise.
    fn at_rounding_floor(&self) -> bool {
        self.max_move < ROUNDING_FLOOR_MOVE && self.max_turn < ROUNDING_FLOOR_TURN
    }
}

/// The wire at rest with its links: loads, stiffness and the merit function's slope.
struct StaticProblem<'m> {
    model: &'m mut WireModel,
    /// Rest lengths of the links of an axially rigid wire.
    lengths: Option<Vec<f64>>,
    x_base: Vector3<f64>,
    links: Vec<Link>,
    f: Vec<Vector3<f64>>,
    tau: Vec<Vector3<f64>>,
    k: BlockTridiagonal<6>,
    c: BlockTridiagonal<6>,
    a: BlockTridiagonal<7>,
    lu: BlockTridiagonalLu<7>,
}

impl<'m> StaticProblem<'m> {
    fn new(model: &'m mut WireModel) -> Self {
        let n = model.n_nodes();
        let lengths = model.chain_lengths().map(|l| l.to_vec());
        let (x_base, _, _) = model.base_motion(0.0);
        StaticProblem {
            model,
            lengths,
            x_base,
            links: vec![Link::default(); n],
            f: vec![Vector3::zeros(); n],
            tau: vec![Vector3::zeros(); n],
            k: BlockTridiagonal::zeros(n),
            c: BlockTridiagonal::zeros(n),
            a: BlockTridiagonal::zeros(n),
            lu: BlockTridiagonalLu::new(n),
        }
    }

    fn n(&self) -> usize {
        self.f.len()
    }

    fn tensions(&self, lambda: Vec<f64>) -> Vec<f64> {
        if self.lengths.is_some() {
            lambda
        } else {
            Vec::new()
        }
    }

    /// Loads (f, τ) with the link tensions λ into `self.f`, `self.tau`, and the links at `s`.
    fn evaluate(&mut self, s: &NodeStates, lambda: &[f64]) -> Result<(), EngineError> {
        self.model
            .loads(0.0, s, &mut self.f, &mut self.tau)
            .map_err(|e| EngineError::Equilibrium(e.0))?;
        if let Some(l) = &self.lengths {
            constraints::links(&self.x_base, &s.x, l, &mut self.links);
            constraints::add_forces(&self.links, lambda, &mut self.f);
        }
        Ok(())
    }

    /// The right-hand side of the Newton system at `s`: the loads and −c.
    fn residual(&mut self, s: &NodeStates, lambda: &[f64]) -> Result<Vec<f64>, EngineError> {
        self.evaluate(s, lambda)?;
        let mut rhs = vec![0.0; 7 * self.n()];
        for (i, b) in rhs.chunks_mut(7).enumerate() {
            for r in 0..3 {
                b[r] = self.f[i][r];
                b[3 + r] = self.tau[i][r];
            }
            b[6] = if self.lengths.is_some() {
                -self.links[i].c
            } else {
                0.0
            };
        }
        Ok(rhs)
    }

    /// Evaluates the stiffness at `s` (kept for the shifted factorisations that follow).
    fn update_tangents(&mut self, s: &NodeStates) -> Result<(), EngineError> {
        self.model
            .tangents(0.0, s, &mut self.k, &mut self.c)
            .map_err(|e| EngineError::Equilibrium(e.0))
    }

    /// Factors −K + shift·|diag K| with the blocks of the links at `s` (a line search leaves
    /// `self.links` at its last trial point, so they are taken afresh here).
    fn factor(&mut self, s: &NodeStates, lambda: &[f64], shift: f64) -> Result<(), String> {
        if let Some(l) = &self.lengths {
            constraints::links(&self.x_base, &s.x, l, &mut self.links);
        }
        self.a.set_leading(&self.k, -1.0);
        for i in 0..self.n() {
            let d = self.a.diag_mut(i);
            for r in 0..6 {
                let kd = d[(r, r)];
                d[(r, r)] += shift * kd.abs();
            }
        }
        if let Some(plane) = self.model.plane_of_motion() {
            hold_out_of_plane(&mut self.a, &plane);
        }
        let links = self.lengths.as_ref().map(|_| &self.links[..]);
        constraints::add_blocks(&mut self.a, links, lambda, 1.0);
        self.lu
            .factor(&self.a)
            .map_err(|e| format!("singular stiffness: {e}"))
    }

    fn solve(
        &mut self,
        nodes: &mut NodeStates,
        opts: &StaticOptions,
    ) -> Result<Vec<f64>, EngineError> {
        let n = self.n();
        let mut lambda = vec![0.0; n];
        let mut shift = 0.0;
        // Trust radius, in units of the options' step limits.
        let mut radius = 1.0;
        let debug = crate::debug_enabled();
        for iter in 0..opts.max_iterations {
            let rhs = self.residual(nodes, &lambda)?;
            let violation = self.links_violation();
            self.update_tangents(nodes)?;
            let mut last_err = String::new();
            let mut moved = false;
            let mut plain_tried = false;
            for attempt in 0..MAX_SHIFTS {
                if let Err(e) = self.factor(nodes, &lambda, shift) {
                    last_err = e;
                    shift = (shift * 10.0).max(1e-6);
                    continue;
                }
                let mut d = rhs.clone();
                self.lu.solve_in_place(&mut d);
                let step = Step::new(d);
                if !step.is_finite() {
                    return Err(EngineError::Equilibrium("non-finite Newton step".into()));
                }
                if shift == 0.0 && step.max_move < CONVERGED_MOVE && step.max_turn < CONVERGED_TURN
                {
                    return Ok(self.tensions(lambda));
                }
                if shift > 0.0 && step.at_rounding_floor() && !plain_tried {
                    // A shifted step at the rounding floor: the plain Newton correction decides
                    // whether this is the solution (else the shift would keep a converged solve
                    // from ever taking the test above: its line search finds rounding noise).
                    plain_tried = true;
                    shift = 0.0;
                    continue;
                }
                let lambda_plus: Vec<f64> = (0..n).map(|i| lambda[i] + step.dlambda(i)).collect();
                let slope0 = self.slope(nodes, &step, 0.0, &lambda_plus)?;
                let cap = (radius * opts.max_move / step.max_move)
                    .min((radius * opts.max_turn).min(MAX_TURN) / step.max_turn)
                    .min(1.0);
                if cap < MIN_CAP && attempt + 1 < MAX_SHIFTS {
                    // Levenberg–Marquardt: a step far outside the trust region is no model of the
                    // energy there (an indefinite stiffness); shift until it fits better.
                    shift = (shift * 10.0).max(1e-6);
                    continue;
                }
                let alpha = if slope0 < 0.0 {
                    self.line_search(nodes, &step, cap, &lambda_plus, slope0)?
                } else {
                    None
                };
                if debug {
                    eprintln!("static {iter}: shift {shift:.1e} slope {slope0:.3e} cap {cap:.3e} alpha {alpha:?} (step {:.2e} m, {:.2e} rad, |c|² {violation:.1e})", step.max_move, step.max_turn);
                }
                let Some(alpha) = alpha else {
                    // At the rounding floor no step lowers the merit function any more: converged
                    // if the plain Newton correction is that small too (checked with the shift off).
                    if step.at_rounding_floor() && shift == 0.0 {
                        return Ok(self.tensions(lambda));
                    }
                    last_err = format!(
                        "no descent step (Newton correction {:.3e} m, {:.3e} rad)",
                        step.max_move, step.max_turn
                    );
                    shift = if step.at_rounding_floor() {
                        0.0
                    } else {
                        (shift * 10.0).max(1e-6)
                    };
                    continue;
                };
                *nodes = Self::moved(nodes, &step, alpha);
                for (i, l) in lambda.iter_mut().enumerate() {
                    *l += alpha * step.dlambda(i);
                }
                // The trust region: grown while the energy still falls at its edge, shrunk (and
                // the shift raised) when the step's model of the energy fails well inside it.
                if alpha == cap && cap < 1.0 {
                    radius = (2.0 * radius).min(MAX_RADIUS);
                } else if alpha < POOR_STEP * cap {
                    radius = (0.5 * radius).max(1.0);
                    shift = (shift * 10.0).max(1e-6);
                }
                if alpha >= 0.5 {
                    shift = if shift < 1e-8 { 0.0 } else { 0.1 * shift };
                } else if alpha >= POOR_STEP * cap {
                    shift = if shift < 1e-8 { 0.0 } else { 0.5 * shift };
                }
                moved = true;
                break;
            }
            if !moved {
                return Err(EngineError::Equilibrium(last_err));
            }
        }
        Err(EngineError::Equilibrium(format!(
            "not converged after {} iterations",
            opts.max_iterations
        )))
    }

    /// |c|² of the links as last evaluated \[m²\] (0 without links).
    fn links_violation(&self) -> f64 {
        if self.lengths.is_none() {
            return 0.0;
        }
        self.links.iter().map(|l| l.c * l.c).sum()
    }

    /// The nodes moved by `alpha` times the step.
    fn moved(nodes: &NodeStates, step: &Step, alpha: f64) -> NodeStates {
        let mut trial = nodes.clone();
        for i in 0..trial.x.len() {
            trial.x[i] += step.dx(i) * alpha;
            trial.r[i] = orthonormalize(&(exp_so3(&(step.dtheta(i) * alpha)) * nodes.r[i]));
        }
        trial
    }

    /// The slope of the merit function along the step at `alpha` \[J\] (per unit of alpha):
    /// −(f·δx + τ·δθ) with the tensions λ⁺. The rotations move as
    /// exp(α δθ)·R, whose spatial angular velocity is δθ, so τ·δθ is their virtual work exactly.
    fn slope(
        &mut self,
        nodes: &NodeStates,
        step: &Step,
        alpha: f64,
        lambda_plus: &[f64],
    ) -> Result<f64, EngineError> {
        let trial = Self::moved(nodes, step, alpha);
        self.evaluate(&trial, lambda_plus)?;
        let mut g = 0.0;
        for i in 0..self.n() {
            g -= self.f[i].dot(&step.dx(i)) + self.tau[i].dot(&step.dtheta(i));
        }
        Ok(g)
    }

    /// The step length in (0, cap] where the merit function stops falling along the step: cap
    /// itself when the slope is still negative there, else a root of the slope by the Illinois
    /// method, accepted once the slope's magnitude is below [`LINE_SEARCH_SLOPE_RATIO`] of the
    /// initial one. None when no such length is found (the slope is noise, or not continuous).
    fn line_search(
        &mut self,
        nodes: &NodeStates,
        step: &Step,
        cap: f64,
        lambda_plus: &[f64],
        slope0: f64,
    ) -> Result<Option<f64>, EngineError> {
        let g_cap = self.slope(nodes, step, cap, lambda_plus)?;
        if !g_cap.is_finite() {
            return Ok(None);
        }
        if g_cap <= 0.0 {
            return Ok(Some(cap));
        }
        let tolerance = LINE_SEARCH_SLOPE_RATIO * slope0.abs();
        let (mut a, mut ga) = (0.0, slope0);
        let (mut b, mut gb) = (cap, g_cap);
        let mut side = 0i8;
        for _ in 0..LINE_SEARCH_EVALUATIONS {
            let s = (a * gb - b * ga) / (gb - ga);
            let gs = self.slope(nodes, step, s, lambda_plus)?;
            if !gs.is_finite() {
                return Ok(None);
            }
            if gs.abs() <= tolerance && s > 0.0 {
                return Ok(Some(s));
            }
            if gs < 0.0 {
                (a, ga) = (s, gs);
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            } else {
                (b, gb) = (s, gs);
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            }
            if b - a <= 1e-12 * cap {
                break;
            }
        }
        // The best point found on the falling side, if the search moved at all.
        Ok((a > 0.0).then_some(a))
    }
}
