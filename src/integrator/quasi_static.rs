//! Quasi-static stepper: the wire without inertia, in equilibrium at every instant with
//! velocity-dependent friction and damping (criterion and measurements in
//! docs/quasi_static.md).
//!
//! Unknowns of a step from t to t + h: the node configurations (x, R) at t + h and, with distance
//! constraints ([`super::constraints`]), the link tensions λ \[N\]. The velocities follow by the
//! backward (implicit Euler) difference on the node chart,
//!
//! v = (x − x_n)/h [m/s],   ω = ψ/h [rad/s] with R = exp(ψ)·R_n,
//!
//! (for R(τ) = exp(τψ/h)·R_n the spatial angular velocity is T(τψ/h)·ψ/h = ψ/h exactly), and the
//! equations are the load balance without inertia
//!
//! f(t + h, x, R, v, ω) − Gᵀλ = 0 \[N\],   τ(t + h, x, R, v, ω) = 0 [N·m],   c(x) = 0 \[m\].
//!
//! Newton's method with the system's exact tangents K = ∂(f, τ)/∂(δx, δθ), C = ∂(f, τ)/∂(v, ω):
//! the iteration matrix is −K − C/h (+ λ·H, the links' geometric stiffness), bordered by the
//! constraint rows G: the same block-tridiagonal 7×7 structure as TR-BDF2 and the static solver,
//! factorised in O(n) by [`BlockTridiagonalLu`] and kept across iterations and steps while Newton
//! converges (refreshed on slow convergence, a rejected step or a change of h). Each correction is
//! followed by a line search on the step's potential (`QuasiStatic::solve_line_search`).
//!
//! Why backward Euler: it is L-stable and stiffly accurate (the equations are algebraic for every
//! node with no damping or friction acting on it), its velocities cannot oscillate from step to
//! step (the BDF2 difference can, which the regularised friction tanh(c_v v_t) would amplify), and
//! it is exact for uniform motion — steady sliding at constant input speed, most of a
//! constant-speed stroke — so the error control lets the step grow to `max_step` there. Its local
//! error −h²ẍ/2 is estimated against the predictor x_n + h·v_n (the previous step's velocity):
//! e = (x_{n+1} − x_n − h·v_n)/2, and the rotation likewise with ψ − h·ω_n. The test uses the
//! positions and rotations (absolute, `atol_position` and `atol_position`/1 cm, as TR-BDF2's);
//! the velocities are differences of tested positions. Step factor 0.9·err^(−1/2), in [0.2, 5].
//!
//! The quadratures (friction work, work of the prescribed proximal motion, the latter with the
//! first link's −λ₀e₀·v_base) are integrated with the method's own weight: h·p(t + h).
//!
//! A planar system ([`MechanicalSystem::plane`]) has tangents only for the in-plane DOFs; the
//! out-of-plane rows (translation along the normal n, rotations about e1 and e2) get
//! n·nᵀ and e1·e1ᵀ + e2·e2ᵀ added to their diagonal blocks. Their residual is zero, so their
//! correction is zero.

use super::constraints::{self, Link};
use super::newton::{self, Progress};
use super::{
    ErrorScales, IntegrationError, IntegratorState, IntegratorStats, MechanicalSystem, NodeStates,
    QuadratureRates,
};
use crate::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use crate::math::{exp_so3, orthonormalize};
use crate::scene::{PlaneOfMotion, SolverParams, StageSolver};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Newton corrections per step that the system's trust region may shorten, on top of
/// `max_newton_iterations`.
const MAX_LIMITED_ITERATIONS: usize = 12;
/// Newton iterations per step that the line search shortened, on top of
/// `max_newton_iterations`.
const MAX_DAMPED_ITERATIONS: usize = 12;
/// Load evaluations of one line search.
const MAX_LINE_SEARCH_EVALUATIONS: usize = 8;

/// Work space of the quasi-static stepper; allocate once per model.
pub struct QuasiStatic {
    params: SolverParams,
    scales: ErrorScales,
    n: usize,
    k: BlockTridiagonal<6>,
    c: BlockTridiagonal<6>,
    a_mat: BlockTridiagonal<7>,
    lu: BlockTridiagonalLu<7>,
    links: Vec<Link>,
    /// h of the current factorisation (NaN = none).
    factored_h: f64,
    /// Plane of the current tangents (None: 3-D).
    factored_plane: Option<PlaneOfMotion>,
    /// Keep the tangents across steps while Newton converges well; false refreshes them at every
    /// step ([`crate::scene::FidelityParams::jacobian_reuse`]).
    pub jacobian_reuse: bool,
    tangents_valid: bool,
    /// The tangents were evaluated at the current step's iterates (not carried over).
    tangents_fresh: bool,
    f: Vec<Vector3<f64>>,
    tau: Vec<Vector3<f64>>,
    rhs: Vec<f64>,
    dv: Vec<Vector3<f64>>,
    dw: Vec<Vector3<f64>>,
    trial: NodeStates,
    lambda: Vec<f64>,
    /// Newton direction of the line-search solver (7 entries per node).
    dir: Vec<f64>,
    /// The iterate the line search moves from, and its link tensions.
    base: NodeStates,
    base_lambda: Vec<f64>,
    relag_f: Vec<Vector3<f64>>,
    relag_tau: Vec<Vector3<f64>>,
    /// Error-test rejections at one instant whose error did not fall with the step: (time, step
    /// of the first such rejection, last step, last error, count) — a jump of the quasi-static
    /// solution.
    stall: Option<(f64, f64, f64, f64, usize)>,
    /// Jumps of the quasi-static solution accepted (see [`JUMP_STEP_RATIO`]).
    pub jumps: u64,
    pub stats: IntegratorStats,
}

/// A quasi-static solution may jump: where the elastic load exceeds what the (saturating)
/// friction can hold, the dynamic wire slips in a fast transient that has no quasi-static
/// counterpart (a stick–slip snap). Then the error estimate stops falling with the step. When it
/// has not fallen below half its value over a series of at least three rejections at one instant
/// that cut the step by this ratio (or down to 1000·`min_step`), the step is accepted as a jump: the configuration after it is the
/// equilibrium the slip ends in (with friction saturated over the jump), the jump's friction work
/// is F·Δx, and the velocities restart from zero (they are undefined at a jump).
pub const JUMP_STEP_RATIO: f64 = 1e-3;

impl QuasiStatic {
    pub fn new(params: SolverParams, n_nodes: usize) -> Self {
        QuasiStatic {
            params,
            scales: ErrorScales::from(&params),
            n: n_nodes,
            k: BlockTridiagonal::zeros(n_nodes),
            c: BlockTridiagonal::zeros(n_nodes),
            a_mat: BlockTridiagonal::zeros(n_nodes),
            lu: BlockTridiagonalLu::new(n_nodes),
            links: vec![Link::default(); n_nodes],
            factored_h: f64::NAN,
            factored_plane: None,
            jacobian_reuse: true,
            tangents_valid: false,
            tangents_fresh: false,
            f: vec![Vector3::zeros(); n_nodes],
            tau: vec![Vector3::zeros(); n_nodes],
            rhs: vec![0.0; 7 * n_nodes],
            dv: vec![Vector3::zeros(); n_nodes],
            dw: vec![Vector3::zeros(); n_nodes],
            trial: NodeStates::zeros(n_nodes),
            lambda: vec![0.0; n_nodes],
            dir: vec![0.0; 7 * n_nodes],
            base: NodeStates::zeros(n_nodes),
            base_lambda: vec![0.0; n_nodes],
            relag_f: vec![Vector3::zeros(); n_nodes],
            relag_tau: vec![Vector3::zeros(); n_nodes],
            stall: None,
            jumps: 0,
            stats: IntegratorStats::default(),
        }
    }

    pub fn params(&self) -> &SolverParams {
        &self.params
    }

    /// Forgets the cached tangents (call after an external change of the state or the inputs).
    pub fn invalidate(&mut self) {
        self.tangents_valid = false;
        self.factored_h = f64::NAN;
    }

    /// Advances `state` to `t_end`.
    pub fn advance<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        t_end: f64,
    ) -> Result<(), IntegrationError> {
        super::drive(self, sys, state, t_end)
    }

    /// Velocities of `trial` from its configuration: v = (x − x_n)/h, ω = log(R·R_nᵀ)/h.
    fn set_rates(trial: &mut NodeStates, xn: &NodeStates, h: f64) {
        for i in 0..trial.len() {
            trial.v[i] = (trial.x[i] - xn.x[i]) / h;
            trial.w[i] = rotation_vector(&(trial.r[i] * xn.r[i].transpose())) / h;
        }
    }

    /// −K − C/h (+ λH) bordered by the constraint rows, plus the out-of-plane projector of a
    /// planar system; factorised. False if singular.
    fn factor<S: MechanicalSystem>(&mut self, sys: &S, h: f64) -> bool {
        let n = self.n;
        let inv_h = 1.0 / h;
        self.a_mat.set_zero();
        let plane = sys.plane();
        let mut out_of_plane = SMatrix::<f64, 7, 7>::zeros();
        if let Some(p) = plane {
            let (pt, pr) = p.out_of_plane_projectors();
            out_of_plane.fixed_view_mut::<3, 3>(0, 0).copy_from(&pt);
            out_of_plane.fixed_view_mut::<3, 3>(3, 3).copy_from(&pr);
        }
        for i in 0..n {
            let d = -self.k.diag(i) - self.c.diag(i) * inv_h;
            self.a_mat
                .diag_mut(i)
                .fixed_view_mut::<6, 6>(0, 0)
                .copy_from(&d);
            if plane.is_some() {
                *self.a_mat.diag_mut(i) += out_of_plane;
            }
            if i + 1 < n {
                let up = -self.k.upper(i) - self.c.upper(i) * inv_h;
                self.a_mat
                    .upper_mut(i)
                    .fixed_view_mut::<6, 6>(0, 0)
                    .copy_from(&up);
                let lo = -self.k.lower(i + 1) - self.c.lower(i + 1) * inv_h;
                self.a_mat
                    .lower_mut(i + 1)
                    .fixed_view_mut::<6, 6>(0, 0)
                    .copy_from(&lo);
            }
        }
        let links = sys.chain_lengths().map(|_| &self.links[..]);
        constraints::add_blocks(&mut self.a_mat, links, &self.lambda, 1.0);
        self.stats.factorizations += 1;
        let res = self.lu.factor(&self.a_mat);
        if let (Err(e), true) = (&res, crate::debug_enabled()) {
            eprintln!("quasi-static factorisation failed (h {h:e}): {e}");
        }
        if res.is_ok() {
            self.factored_h = h;
            self.factored_plane = plane;
            true
        } else {
            self.factored_h = f64::NAN;
            false
        }
    }

    /// Newton solve of one step into `self.trial` / `self.lambda`, starting from the predictor
    /// already in `self.trial`. Ok(Some(power)) on convergence (the quadrature rates at the
    /// solution), Ok(None) on failure. `solver.stage_solver` picks the globalisation: the line
    /// search on the step's potential ([`QuasiStatic::solve_line_search`], the default) or the
    /// system's trust region on the friction ([`QuasiStatic::solve_trust_region`]).
    fn solve<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t1: f64,
        h: f64,
        xn: &NodeStates,
    ) -> Result<Option<QuadratureRates>, IntegrationError> {
        let result = match self.params.stage_solver {
            StageSolver::LineSearch => self.solve_line_search(sys, t1, h, xn),
            StageSolver::TrustRegion => self.solve_trust_region(sys, t1, h, xn),
        };
        sys.release_friction_lag();
        result
    }

    /// Loads at `self.trial` (velocities set from xn and h), with the links' forces: Some(the
    /// quadrature rates) or None when the evaluation failed.
    fn evaluate<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t1: f64,
        h: f64,
        xn: &NodeStates,
    ) -> Option<QuadratureRates> {
        Self::set_rates(&mut self.trial, xn, h);
        let mut power = match sys.loads(t1, &self.trial, &mut self.f, &mut self.tau) {
            Ok(p) => p,
            Err(e) => {
                if crate::debug_enabled() {
                    eprintln!("t {t1:.6e}: quasi-static load evaluation failed: {e}");
                }
                return None;
            }
        };
        self.stats.load_evaluations += 1;
        if let Some(lengths) = sys.chain_lengths() {
            let (xb, vb, _) = sys.base_motion(t1);
            constraints::links(&xb, &self.trial.x, lengths, &mut self.links);
            constraints::add_forces(&self.links, &self.lambda, &mut self.f);
            power[1] -= self.lambda[0] * self.links[0].e.dot(&vb);
        }
        Some(power)
    }

    /// The Newton correction at `self.trial` from the last evaluation's loads, into `self.rhs`
    /// (tangents taken afresh when invalid, refactorised when h changed). Ok(false) when the
    /// factorisation failed or the loads are not finite.
    fn newton_direction<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t1: f64,
        h: f64,
    ) -> Result<bool, IntegrationError> {
        if self.factored_plane != sys.plane() {
            self.tangents_valid = false;
        }
        if !self.tangents_valid {
            sys.tangents(t1, &self.trial, &mut self.k, &mut self.c)
                .map_err(|e| IntegrationError::System { t: t1, source: e })?;
            self.stats.tangent_evaluations += 1;
            self.tangents_valid = true;
            self.tangents_fresh = true;
            self.factored_h = f64::NAN;
        }
        if self.factored_h != h && !self.factor(sys, h) {
            return Ok(false);
        }
        let constrained = sys.chain_lengths().is_some();
        for i in 0..self.n {
            for a in 0..3 {
                self.rhs[7 * i + a] = self.f[i][a];
                self.rhs[7 * i + 3 + a] = self.tau[i][a];
            }
            self.rhs[7 * i + 6] = if constrained { -self.links[i].c } else { 0.0 };
        }
        if !self.rhs.iter().all(|z| z.is_finite()) {
            return Ok(false);
        }
        self.lu.solve_in_place(&mut self.rhs);
        Ok(true)
    }

    /// [`QuasiStatic::solve`] with the system's trust region: each correction is shortened to
    /// the fraction the friction's linearisation is trusted for
    /// ([`MechanicalSystem::newton_step_limit`]).
    fn solve_trust_region<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t1: f64,
        h: f64,
        xn: &NodeStates,
    ) -> Result<Option<QuadratureRates>, IntegrationError> {
        let n = self.n;
        let max_it = self.params.max_newton_iterations;
        let mut prev_norm = f64::INFINITY;
        let mut refreshed = false;
        let mut limited_steps = 0;
        let mut it = 0;
        let sc = self.scales;
        while it < max_it {
            it += 1;
            let Some(power) = self.evaluate(sys, t1, h, xn) else {
                return Ok(None);
            };
            self.stats.newton_iterations += 1;
            let constrained = sys.chain_lengths().is_some();
            if !self.newton_direction(sys, t1, h)? {
                return Ok(None);
            }
            for i in 0..n {
                let (dx, dth) = node_correction(&self.rhs, i);
                self.dv[i] = dx / h;
                self.dw[i] = dth / h;
            }
            let alpha = sys.newton_step_limit(&self.dv, &self.dw);
            let limited = alpha < 1.0;
            if limited {
                self.stats.limited_iterations += 1;
                self.rhs.iter_mut().for_each(|z| *z *= alpha);
            }
            let mut acc = 0.0;
            let z = Vector3::zeros();
            for i in 0..n {
                let (dx, dth) = node_correction(&self.rhs, i);
                acc += sc.node_sq(&dx, &dth, &z, &z, 0.0, 0.0);
            }
            let norm = (acc / (6.0 * n as f64)).sqrt();
            if !norm.is_finite() {
                return Ok(None);
            }
            if it > 1 && !limited && norm > 2.0 * prev_norm {
                // Diverging: with carried-over tangents, refresh them here and go on; with fresh
                // ones, give up (the step is retried smaller).
                if refreshed || (self.tangents_fresh && it > 2) {
                    return Ok(None);
                }
                self.tangents_valid = false;
                refreshed = true;
                prev_norm = f64::INFINITY;
                continue;
            }
            for i in 0..n {
                let (dx, dth) = node_correction(&self.rhs, i);
                self.trial.x[i] += dx;
                self.trial.r[i] = orthonormalize(&(exp_so3(&dth) * self.trial.r[i]));
                if constrained {
                    self.lambda[i] += self.rhs[7 * i + 6];
                }
            }
            if limited {
                // A shortened correction is no Newton step: refresh the tangents where it ended.
                limited_steps += 1;
                if limited_steps > MAX_LIMITED_ITERATIONS {
                    return Ok(None);
                }
                it -= 1;
                prev_norm = f64::INFINITY;
                self.tangents_valid = false;
                continue;
            }
            if newton::converged(it, norm, prev_norm, self.params.newton_tolerance) {
                Self::set_rates(&mut self.trial, xn, h);
                return Ok(Some(power));
            }
            match newton::progress(it, norm / prev_norm, refreshed) {
                Progress::Continue => {}
                Progress::Refresh => {
                    self.tangents_valid = false;
                    refreshed = true;
                }
                Progress::Fail => return Ok(None),
            }
            prev_norm = norm;
        }
        Ok(None)
    }

    /// [`QuasiStatic::solve`] as the minimisation of the step's potential: elastic energy, wall
    /// potential and, with the friction lagged ([`MechanicalSystem::lag_friction`]), h times the
    /// friction's dissipation potential in v = (x − x_n)/h, whose gradient is −(f, τ). Each Newton
    /// direction d is followed by a line search on that potential along d (the root of its slope
    /// g(s) = −d·(f, τ)(y + s·d) by the Illinois method when the full step overshoots, as
    /// TR-BDF2's stage solver does). The lag follows the iterate, so the converged step
    /// satisfies the thesis law. (Taking stale tangents afresh when their d points uphill, as
    /// TR-BDF2 does, took 2.7× more tangent evaluations here for the same failures.)
    fn solve_line_search<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t1: f64,
        h: f64,
        xn: &NodeStates,
    ) -> Result<Option<QuadratureRates>, IntegrationError> {
        let max_it = self.params.max_newton_iterations;
        let constrained = sys.chain_lengths().is_some();
        let mut prev_norm = f64::INFINITY;
        let (mut it, mut damped) = (0, 0);
        let mut refreshed = false;
        sys.release_friction_lag();
        let Some(mut power) = self.evaluate(sys, t1, h, xn) else {
            return Ok(None);
        };
        sys.lag_friction();
        let mut lag_moved = false;
        while it < max_it {
            it += 1;
            self.stats.newton_iterations += 1;
            if !self.newton_direction(sys, t1, h)? {
                return Ok(None);
            }
            self.dir.copy_from_slice(&self.rhs);
            let norm = self.correction_norm();
            if !norm.is_finite() {
                return Ok(None);
            }
            let converged = if lag_moved {
                norm < self.params.newton_tolerance
            } else {
                newton::converged(it, norm, prev_norm, self.params.newton_tolerance)
            };
            self.base.clone_from(&self.trial);
            self.base_lambda.clone_from(&self.lambda);
            if converged {
                self.move_along(1.0, constrained);
                Self::set_rates(&mut self.trial, xn, h);
                return Ok(Some(power));
            }
            let g0 = self.slope();
            let Some((s, p)) = self.line_search(sys, t1, h, xn, g0, constrained) else {
                return Ok(None);
            };
            power = p;
            let dp = sys.relag_friction(&mut self.relag_f, &mut self.relag_tau);
            power[0] += dp;
            lag_moved = false;
            for i in 0..self.n {
                self.f[i] += self.relag_f[i];
                self.tau[i] += self.relag_tau[i];
                lag_moved |=
                    self.relag_f[i] != Vector3::zeros() || self.relag_tau[i] != Vector3::zeros();
            }
            if s < 1.0 {
                // A shortened step is no Newton step: no rate test, its own budget, and the
                // tangents afresh where it ended.
                self.stats.limited_iterations += 1;
                damped += 1;
                if damped > MAX_DAMPED_ITERATIONS {
                    return Ok(None);
                }
                it -= 1;
                prev_norm = f64::INFINITY;
                self.tangents_valid = false;
                refreshed = true;
                continue;
            }
            if newton::progress(it, norm / prev_norm, refreshed) == Progress::Refresh {
                // Slow with carried-over tangents: take them afresh at the iterate. Slow with
                // fresh ones is no failure: the line search keeps each step on the potential's
                // way down.
                self.tangents_valid = false;
                refreshed = true;
            }
            prev_norm = norm;
        }
        Ok(None)
    }

    /// Weighted RMS size of the Newton correction in `dir` (positions and rotations), in units
    /// of the error tolerance.
    fn correction_norm(&self) -> f64 {
        let z = Vector3::zeros();
        let acc: f64 = (0..self.n)
            .map(|i| {
                let (dx, dth) = node_correction(&self.dir, i);
                self.scales.node_sq(&dx, &dth, &z, &z, 0.0, 0.0)
            })
            .sum();
        (acc / (6.0 * self.n as f64)).sqrt()
    }

    /// −Σ d·(f, τ) over the nodes' rows of `dir` and the last evaluation's loads: the slope of
    /// the step's potential along `dir`.
    fn slope(&self) -> f64 {
        -(0..self.n)
            .map(|i| {
                let (dx, dth) = node_correction(&self.dir, i);
                dx.dot(&self.f[i]) + dth.dot(&self.tau[i])
            })
            .sum::<f64>()
    }

    /// Moves `trial` (and the link tensions) to `base` + s·`dir`.
    fn move_along(&mut self, s: f64, constrained: bool) {
        for i in 0..self.n {
            let (dx, dth) = node_correction(&self.dir, i);
            self.trial.x[i] = self.base.x[i] + dx * s;
            self.trial.r[i] = orthonormalize(&(exp_so3(&(dth * s)) * self.base.r[i]));
            if constrained {
                self.lambda[i] = self.base_lambda[i] + s * self.dir[7 * i + 6];
            }
        }
    }

    /// The line search of [`QuasiStatic::solve_line_search`] from `base` along `dir` (slope `g0`
    /// there): moves `trial` to base + s·d with s ∈ (0, 1], its loads evaluated; returns s and
    /// their quadrature rates, or None when no point along d could be evaluated.
    fn line_search<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t1: f64,
        h: f64,
        xn: &NodeStates,
        g0: f64,
        constrained: bool,
    ) -> Option<(f64, QuadratureRates)> {
        let mut power = None;
        let s = newton::line_search(g0, MAX_LINE_SEARCH_EVALUATIONS, |s| {
            self.move_along(s, constrained);
            if s < 1.0 {
                self.stats.backtracks += 1;
            }
            power = Some(self.evaluate(sys, t1, h, xn)?);
            Some(self.slope())
        })?;
        power.map(|p| (s, p))
    }

    /// One step of size h: Ok(Some(h_next)) if accepted, Ok(None) if rejected.
    fn step_impl<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        h: f64,
    ) -> Result<Option<f64>, IntegrationError> {
        let n = self.n;
        let t1 = state.t + h;
        if !self.jacobian_reuse {
            self.tangents_valid = false;
        }
        self.tangents_fresh = false;
        let xn = &state.nodes;
        // Predictor: the previous step's velocities carried on.
        for i in 0..n {
            self.trial.x[i] = xn.x[i] + xn.v[i] * h;
            self.trial.r[i] = orthonormalize(&(exp_so3(&(xn.w[i] * h)) * xn.r[i]));
        }
        if sys.chain_lengths().is_some() {
            if state.lambda.len() == n {
                self.lambda.copy_from_slice(&state.lambda);
            } else {
                self.lambda.iter_mut().for_each(|l| *l = 0.0);
            }
        }
        let xn = state.nodes.clone();
        let Some(power) = self.solve(sys, t1, h, &xn)? else {
            if crate::debug_enabled() {
                eprintln!("t {:.6e} h {h:.3e}: quasi-static Newton failed", state.t);
            }
            self.stats.newton_failures += 1;
            // Carried-over tangents: retry at the same size with fresh ones; else smaller.
            let fresh = self.tangents_fresh;
            self.tangents_valid = false;
            state.h_next = if fresh { 0.25 * h } else { h };
            return Ok(None);
        };
        // Local error of backward Euler, −h²ẍ/2, estimated against the predictor.
        let sc = self.scales;
        let z = Vector3::zeros();
        let mut acc = 0.0;
        for i in 0..n {
            let ex = (self.trial.x[i] - xn.x[i] - xn.v[i] * h) * 0.5;
            let ep = (self.trial.w[i] - xn.w[i]) * (0.5 * h);
            acc += sc.node_sq(&ex, &ep, &z, &z, 0.0, 0.0);
        }
        let err = (acc / (6.0 * n as f64)).sqrt();
        if !err.is_finite() {
            state.h_next = 0.25 * h;
            self.tangents_valid = false;
            return Ok(None);
        }
        let fac = if err > 0.0 { 0.9 / err.sqrt() } else { 5.0 };
        // Jump detection: rejections at this instant with a shrinking step whose error does not
        // halve (a smooth solution's error falls as h²).
        let mut jump = false;
        if err > 1.0 {
            self.stall = match self.stall {
                Some((ts, h0, hp, ep, count)) if ts == state.t && h < hp && err > 0.5 * ep => {
                    jump = count + 1 >= 3
                        && (h <= JUMP_STEP_RATIO * h0 || h <= 1e3 * self.params.min_step);
                    Some((ts, h0, h, err, count + 1))
                }
                _ => Some((state.t, h, h, err, 0)),
            };
        }
        if err > 1.0 && !jump {
            if crate::debug_enabled() {
                let worst = (0..n)
                    .map(|i| {
                        let ex = (self.trial.x[i] - xn.x[i] - xn.v[i] * h) * 0.5;
                        let ep = (self.trial.w[i] - xn.w[i]) * (0.5 * h);
                        (i, sc.node_sq(&ex, &ep, &z, &z, 0.0, 0.0), ex, ep)
                    })
                    .fold((0, 0.0, z, z), |a, b| if b.1 > a.1 { b } else { a });
                eprintln!(
                    "t {:.6e} h {h:.3e}: error {err:.3e} rejected (worst node {}: dx {:?} dpsi {:?}; stall {:?})",
                    state.t, worst.0, worst.2.as_slice(), worst.3.as_slice(), self.stall
                );
            }
            state.h_next = h * fac.clamp(0.2, 0.9);
            return Ok(None);
        }
        self.stall = None;
        state.nodes.clone_from(&self.trial);
        if jump {
            self.jumps += 1;
            if crate::debug_enabled() {
                eprintln!(
                    "t {:.6e} h {h:.3e}: error {err:.3e}, accepted as a jump",
                    state.t
                );
            }
            for i in 0..n {
                state.nodes.v[i] = Vector3::zeros();
                state.nodes.w[i] = Vector3::zeros();
            }
        }
        state.quadrature += power * h;
        if sys.chain_lengths().is_some() {
            state.lambda.clone_from(&self.lambda);
        }
        state.t = t1;
        sys.accept_step(state.t, &state.nodes);
        Ok(Some(if jump {
            5.0 * h
        } else {
            h * fac.clamp(0.2, 5.0)
        }))
    }
}

/// The rotation vector ψ of a rotation A = exp([ψ]×), |ψ| < π, robust near the identity and to
/// round-off in A (θ from atan2 of the skew and symmetric parts, never acos of a clipped trace).
fn rotation_vector(a: &Matrix3<f64>) -> Vector3<f64> {
    let s = Vector3::new(
        a[(2, 1)] - a[(1, 2)],
        a[(0, 2)] - a[(2, 0)],
        a[(1, 0)] - a[(0, 1)],
    ) * 0.5;
    let sin = s.norm();
    let cos = 0.5 * (a.trace() - 1.0);
    let th = sin.atan2(cos);
    if th < 1e-4 {
        s * (1.0 + th * th / 6.0)
    } else {
        s * (th / sin)
    }
}

impl super::StepMethod for QuasiStatic {
    fn params(&self) -> &SolverParams {
        &self.params
    }
    fn stats_mut(&mut self) -> &mut IntegratorStats {
        &mut self.stats
    }
    fn step<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        h: f64,
    ) -> Result<Option<f64>, IntegrationError> {
        self.step_impl(sys, state, h)
    }
}

/// Node i's (δx [m], δθ [rad]) in a Newton right-hand side of 7 entries per node.
fn node_correction(rhs: &[f64], i: usize) -> (Vector3<f64>, Vector3<f64>) {
    let b = &rhs[7 * i..7 * i + 6];
    (
        Vector3::new(b[0], b[1], b[2]),
        Vector3::new(b[3], b[4], b[5]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot_z(a: f64) -> Matrix3<f64> {
        exp_so3(&Vector3::new(0.0, 0.0, a))
    }

    #[test]
    fn rates_follow_the_chart_difference() {
        let mut xn = NodeStates::zeros(1);
        xn.r[0] = rot_z(0.3);
        let mut tr = xn.clone();
        tr.x[0] = Vector3::new(1e-3, 0.0, 0.0);
        tr.r[0] = rot_z(0.35);
        QuasiStatic::set_rates(&mut tr, &xn, 0.01);
        assert!((tr.v[0].x - 0.1).abs() < 1e-12);
        assert!((tr.w[0].z - 5.0).abs() < 1e-9);
    }
}
