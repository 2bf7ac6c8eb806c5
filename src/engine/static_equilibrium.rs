//! The static equilibrium of the laid-out wire at t = 0: a damped Newton method on the nodal
//! forces and moments \[N, N·m\] (and the link tensions λ \[N\] of an axially rigid wire), with
//! capped steps, Deuflhard's natural monotonicity test and a Levenberg shift. Positions in metres,
//! rotations in radians.

use super::EngineError;
use crate::integrator::constraints::{self, Link};
use crate::integrator::{MechanicalSystem, NodeStates};
use crate::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use crate::math::{exp_so3, orthonormalize};
use crate::model::WireModel;
use crate::scene::PlaneOfMotion;
use nalgebra::Vector3;

/// Brings the laid-out wire to static equilibrium at t = 0 (velocities zero, so friction and
/// damping vanish) by a damped Newton method: K·Δq = −f with every step capped (by default no node
/// moves more than 0.1 mm or turns more than 0.05 rad per iteration, so that contacts engage
/// gradually) and Deuflhard's natural monotonicity test as the line search: a step of length λ is
/// accepted when the simplified Newton correction at the trial point, K⁻¹f(q + λΔq) with the old
/// factorisation, is smaller than (1 − λ/4) times the current one. This level function is invariant
/// to the scaling of the equations, which matters here: the axial stiffness exceeds the bending
/// stiffness by seven orders of magnitude, so a plain residual norm rejects good steps.
/// Returns the link tensions λ \[N\] of an axially rigid wire (empty otherwise).
pub fn static_equilibrium(
    model: &mut WireModel,
    nodes: &mut NodeStates,
) -> Result<Vec<f64>, EngineError> {
    static_equilibrium_with(model, nodes, &StaticOptions::default())
}

/// Escalations (×10 from 1e-6) of the static solver's Levenberg shift before it gives up.
const MAX_SHIFTS: usize = 12;
/// Newton corrections of the static solver below which no monotone step need exist (the level
/// function is rounding noise there): largest nodal move \[m\] and turn \[rad\]. A wire of
/// 166 nodes stalls at 4e-13 m and 2e-10 rad.
const ROUNDING_FLOOR_MOVE: f64 = 1e-10;
const ROUNDING_FLOOR_TURN: f64 = 1e-8;
/// Halvings of the capped Newton step before the static solver raises the shift instead.
const LINE_SEARCH_HALVINGS: usize = 10;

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
    let result = solve_static(model, nodes, opts);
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

fn solve_static(
    model: &mut WireModel,
    nodes: &mut NodeStates,
    opts: &StaticOptions,
) -> Result<Vec<f64>, EngineError> {
    let (max_move, max_turn) = (opts.max_move, opts.max_turn);
    const MOMENT_LENGTH: f64 = 0.01;
    let n = model.n_nodes();
    let mut f = vec![Vector3::zeros(); n];
    let mut tau = vec![Vector3::zeros(); n];
    let mut k = BlockTridiagonal::<6>::zeros(n);
    let mut c = BlockTridiagonal::<6>::zeros(n);
    let mut a = BlockTridiagonal::<7>::zeros(n);
    let mut lu = BlockTridiagonalLu::<7>::new(n);
    let mut rhs = vec![0.0; 7 * n];
    // Axially rigid wire: link tensions λ as the seventh unknown of each block.
    let lengths: Option<Vec<f64>> = model.chain_lengths().map(|l| l.to_vec());
    let mut links = vec![Link::default(); n];
    let mut lambda = vec![0.0; n];
    let (x_base, _, _) = model.base_motion(0.0);
    let load = |model: &mut WireModel,
                s: &NodeStates,
                lambda: &[f64],
                links: &mut [Link],
                f: &mut [Vector3<f64>],
                tau: &mut [Vector3<f64>],
                rhs: &mut [f64]|
     -> Result<(), EngineError> {
        model
            .loads(0.0, s, f, tau)
            .map_err(|e| EngineError::Equilibrium(e.0))?;
        if let Some(l) = &lengths {
            constraints::links(&x_base, &s.x, l, links);
            constraints::add_forces(links, lambda, f);
        }
        for i in 0..f.len() {
            for r in 0..3 {
                rhs[7 * i + r] = f[i][r];
                rhs[7 * i + 3 + r] = tau[i][r];
            }
            rhs[7 * i + 6] = if lengths.is_some() { -links[i].c } else { 0.0 };
        }
        Ok(())
    };
    // Weighted norm of a correction: metres, and radians times ℓ (the tensions are not measured).
    let norm = |d: &[f64]| -> f64 {
        d.chunks(7)
            .map(|b| {
                b[0] * b[0]
                    + b[1] * b[1]
                    + b[2] * b[2]
                    + MOMENT_LENGTH * MOMENT_LENGTH * (b[3] * b[3] + b[4] * b[4] + b[5] * b[5])
            })
            .sum::<f64>()
            .sqrt()
    };
    let debug = crate::debug_enabled();
    let mut trial_rhs = vec![0.0; 7 * n];
    let mut shift = 0.0;
    for iter in 0..opts.max_iterations {
        // Levenberg shift σ·|diag(K)| (σ adaptive, 0 while plain Newton works): far from
        // equilibrium the stiffness can be indefinite (a wire laid along a non-planar centerline
        // is bent by moments that twisting out of its planes would relax) and the Newton direction
        // then leads away; the shift turns it toward a scaled steepest descent until it works.
        let mut moved = false;
        let mut last_err = String::new();
        for attempt in 0..MAX_SHIFTS {
            // The residual at the current nodes (after a failed attempt: the line search
            // overwrote it); the tangents once per iteration, right after it.
            load(
                model, nodes, &lambda, &mut links, &mut f, &mut tau, &mut rhs,
            )?;
            if attempt == 0 {
                model
                    .tangents(0.0, nodes, &mut k, &mut c)
                    .map_err(|e| EngineError::Equilibrium(e.0))?;
            }
            a.set_zero();
            for i in 0..n {
                a.diag_mut(i)
                    .fixed_view_mut::<6, 6>(0, 0)
                    .copy_from(&(-k.diag(i)));
                for d in 0..6 {
                    let kd = a.diag(i)[(d, d)];
                    a.diag_mut(i)[(d, d)] += shift * kd.abs();
                }
                if i + 1 < n {
                    a.upper_mut(i)
                        .fixed_view_mut::<6, 6>(0, 0)
                        .copy_from(&(-k.upper(i)));
                    a.lower_mut(i + 1)
                        .fixed_view_mut::<6, 6>(0, 0)
                        .copy_from(&(-k.lower(i + 1)));
                }
            }
            if let Some(plane) = model.plane_of_motion() {
                hold_out_of_plane(&mut a, &plane);
            }
            constraints::add_blocks(&mut a, lengths.as_ref().map(|_| &links[..]), &lambda, 1.0);
            if let Err(e) = lu.factor(&a) {
                last_err = format!("singular stiffness: {e}");
                shift = (shift * 10.0).max(1e-6);
                continue;
            }
            lu.solve_in_place(&mut rhs);
            let mut dmax: f64 = 0.0;
            let mut rmax: f64 = 0.0;
            for b in rhs.chunks(7) {
                dmax = dmax.max(Vector3::new(b[0], b[1], b[2]).norm());
                rmax = rmax.max(Vector3::new(b[3], b[4], b[5]).norm());
            }
            if !(dmax.is_finite() && rmax.is_finite()) {
                return Err(EngineError::Equilibrium("non-finite Newton step".into()));
            }
            if shift == 0.0 && dmax < 1e-13 && rmax < 1e-11 {
                return Ok(if lengths.is_some() {
                    lambda
                } else {
                    Vec::new()
                });
            }
            let dlambda: Vec<f64> = rhs.chunks(7).map(|b| b[6]).collect();
            let step_norm = norm(&rhs);
            let mut alpha = (max_move / dmax).min(max_turn / rmax).min(1.0);
            let mut accepted = false;
            for _ in 0..LINE_SEARCH_HALVINGS {
                let mut trial = nodes.clone();
                for i in 0..n {
                    let dx = Vector3::new(rhs[7 * i], rhs[7 * i + 1], rhs[7 * i + 2]) * alpha;
                    let dth = Vector3::new(rhs[7 * i + 3], rhs[7 * i + 4], rhs[7 * i + 5]) * alpha;
                    trial.x[i] += dx;
                    trial.r[i] = orthonormalize(&(exp_so3(&dth) * nodes.r[i]));
                }
                let trial_lambda: Vec<f64> = lambda
                    .iter()
                    .zip(&dlambda)
                    .map(|(l, d)| l + alpha * d)
                    .collect();
                load(
                    model,
                    &trial,
                    &trial_lambda,
                    &mut links,
                    &mut f,
                    &mut tau,
                    &mut trial_rhs,
                )?;
                lu.solve_in_place(&mut trial_rhs);
                let trial_norm = norm(&trial_rhs);
                if debug {
                    eprintln!("static {iter}: shift {shift:.1e} alpha {alpha:.3e} correction {step_norm:.3e} -> {trial_norm:.3e} (step {dmax:.2e} m, {rmax:.2e} rad)");
                }
                if trial_norm.is_finite()
                    && (trial_norm <= (1.0 - 0.25 * alpha) * step_norm || trial_norm < 1e-14)
                {
                    *nodes = trial;
                    lambda = trial_lambda;
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                // At the rounding floor no step decreases the level function any more: converged
                // if the plain Newton correction is that small too (checked with the shift off).
                let at_floor = dmax < ROUNDING_FLOOR_MOVE && rmax < ROUNDING_FLOOR_TURN;
                if at_floor && shift == 0.0 {
                    return Ok(if lengths.is_some() {
                        lambda
                    } else {
                        Vec::new()
                    });
                }
                last_err = format!("no monotone Newton step (correction {step_norm:e} m)");
                shift = if at_floor {
                    0.0
                } else {
                    (shift * 10.0).max(1e-6)
                };
                continue;
            }
            shift = if shift < 1e-8 { 0.0 } else { 0.5 * shift };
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
