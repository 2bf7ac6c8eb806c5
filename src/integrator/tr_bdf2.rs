//! TR-BDF2 on the node chart (see the module doc of [`crate::integrator`]).
//!
//! Butcher tableau (γ = 2 − √2, d = γ/2, w = √2/4): c = (0, γ, 1), A = [[0, 0, 0], [d, d, 0], [w, w, d]],
//! b = (w, w, d), embedded b̂ = ((1 − w)/3, (3w + 1)/3, d/3). Both implicit stages share the diagonal
//! d, so one iteration matrix serves the whole step.
//!
//! Each implicit stage is solved for the nodal accelerations (a, α) by Newton's method:
//! residual r = [m·a − f; J_s·α + ω × J_s·ω − τ] at the stage configuration implied by (a, α), with
//! the iteration matrix A = M − hd·C − (hd)²·K (+ the gyroscopic term), K = ∂(f, τ)/∂(δx, δθ),
//! C = ∂(f, τ)/∂(v, ω); A is block-tridiagonal and factorised in O(n). The error estimate
//! e = h·Σ(b − b̂)ⱼkⱼ is filtered as (I − hd·J)⁻¹e (Hosea & Shampine), which removes the
//! overestimation of stiff components at no extra factorisation.
//!
//! With distance constraints ([`super::constraints`], the axially rigid wire) each block gains the
//! link tension λ as a seventh unknown and the stage equations become
//! [m·a − f + Gᵀλ; c(x)/(hd)²] = 0, the constraint held exactly at every stage position (index-3
//! form, sound for this stiffly accurate method); the first, explicit stage uses consistent
//! accelerations from [M, Gᵀ; G, 0]·[a; λ] = [f; −(c̈ − G·a)].

use super::constraints::{self, Link};
use super::newton::{self, Progress};
use super::system::{spatial_inertia, TangentPart};
use super::{
    ErrorScales, IntegrationError, IntegratorState, IntegratorStats, MechanicalSystem, NodeStates,
    QuadratureRates, SystemError,
};
use crate::linalg::{unit_column_selection, BlockTridiagonal, BlockTridiagonalLu};
use crate::math::{dexp_inv_apply, exp_so3, orthonormalize, skew};
use crate::scene::{PlaneOfMotion, SolverParams, StageSolver};
use nalgebra::{Matrix3, SMatrix, Vector3};
use std::sync::Arc;

const SQRT2: f64 = std::f64::consts::SQRT_2;
const GAMMA: f64 = 2.0 - SQRT2;
const D: f64 = GAMMA / 2.0;
const W: f64 = SQRT2 / 4.0;
/// b − b̂.
const E1: f64 = W - (1.0 - W) / 3.0;
const E2: f64 = W - (3.0 * W + 1.0) / 3.0;
const E3: f64 = D - D / 3.0;
/// Newton iterations per stage whose step the line search shortened, on top of
/// `max_newton_iterations`.
const MAX_DAMPED_ITERATIONS: usize = 12;
/// Contraction rate of the line-search stage solver above which stale tangents are taken afresh
/// (from the second iteration on). A tangent evaluation and factorisation cost a few residual
/// evaluations, so a rate above this loses more iterations than a refresh costs (docs/engine.md
/// has the counts: Hairer–Wanner's 0.5 from the third iteration on needed more iterations and
/// more Newton failures on every contact scene).
const STALE_TANGENT_RATE: f64 = 0.15;
/// Residual evaluations of one line search.
const MAX_LINE_SEARCH_EVALUATIONS: usize = 8;
/// Correction norm (in units of the error tolerance) above which a direction along stale
/// tangents that is not downhill makes the stage solver take all tangents afresh before moving.
/// Below it the correction is within the error tolerance and the sign of the slope is noise.
const UPHILL_REFRESH_NORM: f64 = 1.0;
/// Newton iterations per stage whose correction the system may shorten (its trust region), on
/// top of `max_newton_iterations`.
const MAX_LIMITED_ITERATIONS: usize = 12;
/// Step halvings of the Newton backtracking per stage.
const MAX_BACKTRACKS: usize = 4;

/// The tangents' age within one stage solve of [`TrBdf2::solve_stage`].
#[derive(Debug, Default)]
struct TangentRefresh {
    /// Take the fast part (contact and friction) afresh at the next iteration.
    fast_stale: bool,
    /// The fast part was taken afresh during this solve.
    fast_done: bool,
    /// All tangents were taken afresh during this solve.
    all: bool,
}

impl TangentRefresh {
    /// The tangents were wrong where the iterate went (a shortened step, slow contraction): the
    /// fast part afresh first, all of them once that was done (or when there is no split).
    fn escalate(&mut self, split: bool, tangents_valid: &mut bool) {
        if self.fast_done || !split {
            *tangents_valid = false;
            self.all = true;
        } else {
            self.fast_stale = true;
            self.fast_done = true;
        }
    }
}

/// Accelerations of all free nodes at one stage, with the stage's velocities and chart coordinates.
#[derive(Debug, Clone, Default)]
struct Stage {
    a: Vec<Vector3<f64>>,
    alpha: Vec<Vector3<f64>>,
    x: Vec<Vector3<f64>>,
    /// Displacement x − x_n from the step's start (the constraints are evaluated on it).
    dx: Vec<Vector3<f64>>,
    psi: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    w: Vec<Vector3<f64>>,
    /// Chart velocity ψ̇ = T(ψ)⁻¹ω.
    psidot: Vec<Vector3<f64>>,
    lambda: Vec<f64>,
    power: QuadratureRates,
}

impl Stage {
    fn new(n: usize) -> Self {
        let z = vec![Vector3::zeros(); n];
        Stage {
            a: z.clone(),
            alpha: z.clone(),
            x: z.clone(),
            dx: z.clone(),
            psi: z.clone(),
            v: z.clone(),
            w: z.clone(),
            psidot: z,
            lambda: vec![0.0; n],
            power: QuadratureRates::zeros(),
        }
    }
}

/// What TR-BDF2 carries from one step to the next besides the state: the tangents and the
/// factorised iteration matrix, reused while Newton converges well. A snapshot holds it (shared,
/// copied only when the integrator changes it), so that a rollback repeats the run bit for bit
/// without forcing fresh tangents at every communication point.
#[derive(Debug, Clone)]
pub struct IterationCache {
    pub(crate) k: BlockTridiagonal<6>,
    pub(crate) c: BlockTridiagonal<6>,
    /// The slow part of `k` and `c` ([`TangentPart::Slow`]) when `split`: a refresh of the fast
    /// part alone adds it back.
    pub(crate) k_slow: BlockTridiagonal<6>,
    pub(crate) c_slow: BlockTridiagonal<6>,
    /// `k_slow` and `c_slow` belong to the tangents `k` and `c`.
    pub(crate) split: bool,
    pub(crate) lu: BlockTridiagonalLu<7>,
    /// The planar model's reduced factorisation.
    pub(crate) lu_red: BlockTridiagonalLu<4>,
}

impl IterationCache {
    /// K and C = the system's fast part at `s` plus the kept slow part; false (K and C
    /// unspecified) when the system does not split its tangents.
    fn fast_plus_slow<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        s: &NodeStates,
    ) -> Result<bool, SystemError> {
        if !sys.tangent_part(t, s, TangentPart::Fast, &mut self.k, &mut self.c)? {
            return Ok(false);
        }
        self.k.add_assign(&self.k_slow);
        self.c.add_assign(&self.c_slow);
        Ok(true)
    }
}

/// A restorable copy of TR-BDF2's cross-step data ([`TrBdf2::cache`]).
#[derive(Debug, Clone)]
pub struct StepperCache {
    shared: Arc<IterationCache>,
    factored_hd: f64,
    tangents_valid: bool,
    /// The reduced (planar) factorisation is the valid one.
    planar: bool,
}

impl PartialEq for StepperCache {
    /// Equal flags and equal numbers (the same shared storage, or equal entries).
    fn eq(&self, o: &Self) -> bool {
        let same_data = Arc::ptr_eq(&self.shared, &o.shared) || {
            let (a, b) = (&*self.shared, &*o.shared);
            let f64s = |w: &dyn Fn(&mut Vec<f64>)| {
                let mut v = Vec::new();
                w(&mut v);
                v.iter().map(|z| z.to_bits()).collect::<Vec<u64>>()
            };
            a.k == b.k
                && a.c == b.c
                && a.split == b.split
                && (!a.split || (a.k_slow == b.k_slow && a.c_slow == b.c_slow))
                && f64s(&|v| a.lu.write_f64s(v)) == f64s(&|v| b.lu.write_f64s(v))
                && f64s(&|v| a.lu_red.write_f64s(v)) == f64s(&|v| b.lu_red.write_f64s(v))
        };
        same_data
            && self.factored_hd.to_bits() == o.factored_hd.to_bits()
            && self.tangents_valid == o.tangents_valid
            && self.planar == o.planar
    }
}

impl StepperCache {
    /// The tangents K and C, and whether they (and the factorisation at `factored_hd`) are valid.
    pub fn parts(
        &self,
    ) -> (
        &BlockTridiagonal<6>,
        &BlockTridiagonal<6>,
        &BlockTridiagonalLu<7>,
        &BlockTridiagonalLu<4>,
        f64,
        bool,
    ) {
        let c = &*self.shared;
        (
            &c.k,
            &c.c,
            &c.lu,
            &c.lu_red,
            self.factored_hd,
            self.tangents_valid,
        )
    }

    /// The slow parts of K and C ([`TangentPart::Slow`]) when the tangents were taken split.
    pub fn slow_parts(&self) -> Option<(&BlockTridiagonal<6>, &BlockTridiagonal<6>)> {
        let c = &*self.shared;
        c.split.then_some((&c.k_slow, &c.c_slow))
    }

    /// Rebuilds a cache from its parts (deserialisation); `slow`: the slow parts of `k` and `c`
    /// ([`StepperCache::slow_parts`]).
    #[allow(clippy::too_many_arguments)]
    pub fn from_parts(
        k: BlockTridiagonal<6>,
        c: BlockTridiagonal<6>,
        slow: Option<(BlockTridiagonal<6>, BlockTridiagonal<6>)>,
        lu: BlockTridiagonalLu<7>,
        lu_red: BlockTridiagonalLu<4>,
        factored_hd: f64,
        tangents_valid: bool,
        planar: bool,
    ) -> Self {
        let n = k.n_blocks();
        let split = slow.is_some();
        let (k_slow, c_slow) =
            slow.unwrap_or_else(|| (BlockTridiagonal::zeros(n), BlockTridiagonal::zeros(n)));
        StepperCache {
            shared: Arc::new(IterationCache {
                k,
                c,
                k_slow,
                c_slow,
                split,
                lu,
                lu_red,
            }),
            factored_hd,
            tangents_valid,
            planar,
        }
    }

    /// Whether the cache belongs to a planar model (its reduced factorisation is the valid one).
    pub fn planar(&self) -> bool {
        self.planar
    }
}

/// Work space of the TR-BDF2 integrator; allocate once per model.
pub struct TrBdf2 {
    params: SolverParams,
    scales: ErrorScales,
    n: usize,
    /// Tangents and factorised iteration matrix, shared with snapshots until either changes.
    cache: Arc<IterationCache>,
    a_mat: BlockTridiagonal<7>,
    links: Vec<Link>,
    /// Work space of the chain's lumped-mass solves ([`constraints::solve_lumped`]): the
    /// constraint right-hand side, the multipliers of a projection and Thomas' eliminated
    /// super-diagonal.
    kkt_g: Vec<f64>,
    kkt_lambda: Vec<f64>,
    kkt_work: Vec<f64>,
    /// Link vectors and base position at the step's start (see [`constraints::links_moved`]).
    chain_n: Vec<Vector3<f64>>,
    base_n: Vector3<f64>,
    /// The plane of the system when its tangents were taken (planar model: the Newton systems
    /// are solved in the reduced unknowns (a·e1, a·e2, α·n, λ) per node, 4×4 blocks).
    plane: Option<PlaneOfMotion>,
    /// Columns of the reduced unknowns in a node's 7 (a, α, λ).
    reduction: SMatrix<f64, 7, 4>,
    /// When every column of `reduction` is one ±1 entry: (row, sign) per column.
    selection: Option<[(usize, f64); 4]>,
    a_red: BlockTridiagonal<4>,
    rhs_red: Vec<f64>,
    /// hd of the current factorisation (NaN = none).
    factored_hd: f64,
    /// Keep the tangents (and the iteration matrix) across steps while Newton converges well;
    /// false refreshes them at every step ([`crate::scene::FidelityParams::jacobian_reuse`]).
    pub jacobian_reuse: bool,
    tangents_valid: bool,
    f: Vec<Vector3<f64>>,
    tau: Vec<Vector3<f64>>,
    /// What moving the friction's lag changes in the last evaluation's loads (per free node).
    relag_f: Vec<Vector3<f64>>,
    relag_tau: Vec<Vector3<f64>>,
    rhs: Vec<f64>,
    /// The stage residual (7 entries per node) and the Newton direction (line search).
    res: Vec<f64>,
    dir: Vec<f64>,
    /// Velocity corrections hd·δa, hd·δα of one Newton iteration (for the system's step limit).
    dv: Vec<Vector3<f64>>,
    dw: Vec<Vector3<f64>>,
    /// The last Newton correction applied (δa, δα, δλ per node), for backtracking.
    last_step: Vec<f64>,
    s1: Stage,
    /// The time at which `s1` holds the first stage (the accelerations, tensions and
    /// quadrature rates of the state there): the explicit evaluation of a rejected attempt,
    /// reused by the line-search solver when it retries from the same state. None: evaluate.
    first_stage_at: Option<f64>,
    step_storage: StepStorage,
    trial: NodeStates,
    pub stats: IntegratorStats,
}

/// Base quantities of a stage: v_b, x_b, ω_b, ψ_b with
/// v = v_b + hd·a, x = x_b + hd·v, ω = ω_b + hd·α, ψ = ψ_b + hd·T(ψ)⁻¹ω; `dxb` = x_b − x_n,
/// formed from the velocities (not by subtraction).
#[derive(Debug, Default)]
struct StageBase {
    vb: Vec<Vector3<f64>>,
    xb: Vec<Vector3<f64>>,
    dxb: Vec<Vector3<f64>>,
    wb: Vec<Vector3<f64>>,
    psib: Vec<Vector3<f64>>,
}

impl StageBase {
    /// Sets the `n` nodes' base quantities to `f(i)` = (v_b, x_b, x_b − x_n, ω_b, ψ_b), in the
    /// storage already there.
    fn fill(&mut self, n: usize, f: impl Fn(usize) -> [Vector3<f64>; 5]) {
        for v in [
            &mut self.vb,
            &mut self.xb,
            &mut self.dxb,
            &mut self.wb,
            &mut self.psib,
        ] {
            v.resize(n, Vector3::zeros());
        }
        for i in 0..n {
            [
                self.vb[i],
                self.xb[i],
                self.dxb[i],
                self.wb[i],
                self.psib[i],
            ] = f(i);
        }
    }
}

/// The storage of one step besides the stepper's own buffers, taken out of the stepper for the
/// step (so that the stage solver can borrow the stepper mutably beside it) and put back after
/// it: the two implicit stages, the state at the step's start, the stages' bases and the error
/// estimate's vectors.
#[derive(Debug, Default)]
struct StepStorage {
    s2: Stage,
    s3: Stage,
    xn: NodeStates,
    base2: StageBase,
    base3: StageBase,
    eq: Vec<f64>,
    keq: Vec<f64>,
}

impl TrBdf2 {
    pub fn new(params: SolverParams, n_nodes: usize) -> Self {
        TrBdf2 {
            params,
            scales: ErrorScales::from(&params),
            n: n_nodes,
            cache: Arc::new(IterationCache {
                k: BlockTridiagonal::zeros(n_nodes),
                c: BlockTridiagonal::zeros(n_nodes),
                k_slow: BlockTridiagonal::zeros(n_nodes),
                c_slow: BlockTridiagonal::zeros(n_nodes),
                split: false,
                lu: BlockTridiagonalLu::new(n_nodes),
                lu_red: BlockTridiagonalLu::new(n_nodes),
            }),
            a_mat: BlockTridiagonal::zeros(n_nodes),
            links: vec![Link::default(); n_nodes],
            kkt_g: vec![0.0; n_nodes],
            kkt_lambda: vec![0.0; n_nodes],
            kkt_work: vec![0.0; n_nodes],
            chain_n: vec![Vector3::zeros(); n_nodes],
            base_n: Vector3::zeros(),
            plane: None,
            reduction: SMatrix::zeros(),
            selection: None,
            a_red: BlockTridiagonal::zeros(n_nodes),
            rhs_red: vec![0.0; 4 * n_nodes],
            factored_hd: f64::NAN,
            tangents_valid: false,
            jacobian_reuse: true,
            f: vec![Vector3::zeros(); n_nodes],
            tau: vec![Vector3::zeros(); n_nodes],
            relag_f: vec![Vector3::zeros(); n_nodes],
            relag_tau: vec![Vector3::zeros(); n_nodes],
            rhs: vec![0.0; 7 * n_nodes],
            res: vec![0.0; 7 * n_nodes],
            dir: vec![0.0; 7 * n_nodes],
            dv: vec![Vector3::zeros(); n_nodes],
            dw: vec![Vector3::zeros(); n_nodes],
            last_step: vec![0.0; 7 * n_nodes],
            s1: Stage::new(n_nodes),
            first_stage_at: None,
            step_storage: StepStorage {
                s2: Stage::new(n_nodes),
                s3: Stage::new(n_nodes),
                ..StepStorage::default()
            },
            trial: NodeStates::zeros(n_nodes),
            stats: IntegratorStats::default(),
        }
    }

    pub fn params(&self) -> &SolverParams {
        &self.params
    }

    /// The tangents and iteration matrix carried to the next step, for a snapshot (shares the
    /// storage until the integrator next changes it).
    pub fn cache(&self) -> StepperCache {
        StepperCache {
            shared: Arc::clone(&self.cache),
            factored_hd: self.factored_hd,
            tangents_valid: self.tangents_valid,
            planar: self.plane.is_some(),
        }
    }

    /// Restores [`TrBdf2::cache`] taken from an integrator of the same model, whose plane is
    /// `plane` now; false (and the cache forgotten) when the sizes or the plane do not fit.
    pub fn set_cache(&mut self, c: &StepperCache, plane: Option<PlaneOfMotion>) -> bool {
        if c.shared.k.n_blocks() != self.n
            || c.shared.lu.n_blocks() != self.n
            || c.planar != plane.is_some()
        {
            self.invalidate();
            return false;
        }
        self.cache = Arc::clone(&c.shared);
        self.set_plane(plane);
        self.factored_hd = c.factored_hd;
        self.tangents_valid = c.tangents_valid;
        true
    }

    /// Forgets the cached tangents (call after an external change of the state or the inputs).
    pub fn invalidate(&mut self) {
        self.first_stage_at = None;
        self.tangents_valid = false;
        self.factored_hd = f64::NAN;
    }

    /// Advances `state` to `t_end`.
    pub fn advance<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        t_end: f64,
    ) -> Result<(), IntegrationError> {
        // Each call starts from an explicit evaluation (the inputs may have changed, and a
        // rollback to this point then repeats the run bit for bit).
        self.first_stage_at = None;
        super::drive(self, sys, state, t_end)
    }

    /// Accelerations from loads at a given configuration: a = f/m, α = J_s⁻¹(τ − ω × J_s ω); with
    /// constraints, the consistent accelerations and link tensions of [M, Gᵀ; G, 0].
    fn explicit_accelerations<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        s: &NodeStates,
    ) -> Result<QuadratureRates, IntegrationError> {
        let p = sys
            .loads(t, s, &mut self.f, &mut self.tau)
            .map_err(|e| IntegrationError::System { t, source: e })?;
        self.stats.load_evaluations += 1;
        let n = self.n;
        // The constraints act on the translations only: the rotations are the same either way.
        for i in 0..n {
            let js = spatial_inertia(&s.r[i], &sys.inertia(i));
            let rhs = self.tau[i] - s.w[i].cross(&(js * s.w[i]));
            self.s1.alpha[i] = js.lu().solve(&rhs).unwrap_or_else(Vector3::zeros);
        }
        let Some(lengths) = sys.chain_lengths() else {
            for i in 0..n {
                self.s1.a[i] = self.f[i] / sys.mass(i);
            }
            return Ok(p);
        };
        let (xb, vb, ab) = sys.base_motion(t);
        constraints::links(&xb, &s.x, lengths, &mut self.links);
        for i in 0..n {
            self.kkt_g[i] = -constraints::velocity_term(i, &self.links[i], &vb, &ab, &s.v);
        }
        if !constraints::solve_lumped(
            &self.links,
            |i| 1.0 / sys.mass(i),
            &mut self.f,
            &self.kkt_g,
            &mut self.s1.lambda,
            &mut self.kkt_work,
        ) {
            return Err(IntegrationError::System {
                t,
                source: super::SystemError("singular constrained mass matrix".into()),
            });
        }
        self.s1.a.copy_from_slice(&self.f);
        let mut p = p;
        p[1] -= self.s1.lambda[0] * self.links[0].e.dot(&vb);
        Ok(p)
    }

    fn refresh_tangents<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        s: &NodeStates,
    ) -> Result<(), IntegrationError> {
        let cache = Arc::make_mut(&mut self.cache);
        let err = |e| IntegrationError::System { t, source: e };
        let split = sys
            .tangent_part(
                t,
                s,
                TangentPart::Slow,
                &mut cache.k_slow,
                &mut cache.c_slow,
            )
            .map_err(err)?;
        if split {
            cache.fast_plus_slow(sys, t, s).map_err(err)?;
        } else {
            sys.tangents(t, s, &mut cache.k, &mut cache.c)
                .map_err(err)?;
        }
        cache.split = split;
        self.stats.tangent_evaluations += 1;
        self.tangents_valid = true;
        self.factored_hd = f64::NAN;
        Ok(())
    }

    /// Re-evaluates the fast part of the tangents at `s` ([`TangentPart::Fast`]: contact and
    /// friction) and keeps the slow part of the last full evaluation; a full refresh when the
    /// tangents are not valid or were not taken split.
    fn refresh_fast_tangents<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        s: &NodeStates,
    ) -> Result<(), IntegrationError> {
        if !self.tangents_valid || !self.cache.split {
            return self.refresh_tangents(sys, t, s);
        }
        let split = Arc::make_mut(&mut self.cache)
            .fast_plus_slow(sys, t, s)
            .map_err(|e| IntegrationError::System { t, source: e })?;
        if !split {
            return self.refresh_tangents(sys, t, s);
        }
        self.stats.fast_tangent_evaluations += 1;
        self.factored_hd = f64::NAN;
        Ok(())
    }

    /// A = M − hd·C − (hd)²·K + hd·G (gyroscopic), bordered by the constraint blocks (with the
    /// geometric stiffness (hd)²·λ·H of the current iterate), factorised.
    fn factor<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        hd: f64,
        s: &NodeStates,
        lambda: &[f64],
    ) -> bool {
        let n = self.n;
        let hd2 = hd * hd;
        self.a_mat.set_zero();
        for i in 0..n {
            let d = self.a_mat.diag_mut(i);
            let (kt, ct) = (&self.cache.k, &self.cache.c);
            damping_and_stiffness(d, ct.diag(i), kt.diag(i), hd, hd2);
            let m = sys.mass(i);
            for a in 0..3 {
                d[(a, a)] += m;
            }
            let js = spatial_inertia(&s.r[i], &sys.inertia(i));
            let w = s.w[i];
            let gyro = (skew(&w) * js - skew(&(js * w))) * hd;
            let mut rot = d.fixed_view_mut::<3, 3>(3, 3);
            rot += js + gyro;
            if i + 1 < n {
                damping_and_stiffness(self.a_mat.upper_mut(i), ct.upper(i), kt.upper(i), hd, hd2);
                damping_and_stiffness(
                    self.a_mat.lower_mut(i + 1),
                    ct.lower(i + 1),
                    kt.lower(i + 1),
                    hd,
                    hd2,
                );
            }
        }
        let links = sys.chain_lengths().map(|_| &self.links[..]);
        constraints::add_blocks(&mut self.a_mat, links, lambda, hd * hd);
        self.stats.factorizations += 1;
        let res = if self.plane.is_some() {
            self.reduce_a_mat();
            Arc::make_mut(&mut self.cache).lu_red.factor(&self.a_red)
        } else {
            Arc::make_mut(&mut self.cache).lu.factor(&self.a_mat)
        };
        if let (Err(e), true) = (&res, crate::debug_enabled()) {
            eprintln!("factorisation failed (hd {hd:e}): {e}");
        }
        if res.is_ok() {
            self.factored_hd = hd;
            true
        } else {
            self.factored_hd = f64::NAN;
            false
        }
    }

    /// Solves the factorised iteration matrix in place on `rhs` (7 entries per node): directly, or
    /// for a planar system in the reduced unknowns (the out-of-plane entries of the result are 0).
    /// `a_red` = Qᵀ·`a_mat`·Q block by block (the planar model's unknowns).
    fn reduce_a_mat(&mut self) {
        let n = self.n;
        if let Some(sel) = self.selection {
            // A plane normal along a coordinate axis: Q picks entries (with signs).
            let pick = |b: &SMatrix<f64, 7, 7>| {
                SMatrix::<f64, 4, 4>::from_fn(|r, c| {
                    b[(sel[r].0, sel[c].0)] * (sel[r].1 * sel[c].1)
                })
            };
            for i in 0..n {
                *self.a_red.diag_mut(i) = pick(self.a_mat.diag(i));
                if i + 1 < n {
                    *self.a_red.upper_mut(i) = pick(self.a_mat.upper(i));
                    *self.a_red.lower_mut(i + 1) = pick(self.a_mat.lower(i + 1));
                }
            }
            return;
        }
        let q = self.reduction;
        let qt = q.transpose();
        for i in 0..n {
            *self.a_red.diag_mut(i) = qt * self.a_mat.diag(i) * q;
            if i + 1 < n {
                *self.a_red.upper_mut(i) = qt * self.a_mat.upper(i) * q;
                *self.a_red.lower_mut(i + 1) = qt * self.a_mat.lower(i + 1) * q;
            }
        }
    }

    fn solve_rhs(&mut self) {
        solve_reduced(
            self.plane.is_some(),
            &self.reduction,
            &self.cache.lu,
            &self.cache.lu_red,
            &mut self.rhs,
            &mut self.rhs_red,
        );
    }

    /// Follows the system's plane: a change (the planar model dropped to 3-D) makes the tangents
    /// and the factorisation stale.
    fn follow_plane<S: MechanicalSystem>(&mut self, sys: &S) {
        let plane = sys.plane();
        if plane == self.plane {
            return;
        }
        self.set_plane(plane);
        self.invalidate();
    }

    /// Sets the plane of the reduced solves (and the reduction of the unknowns).
    fn set_plane(&mut self, plane: Option<PlaneOfMotion>) {
        self.plane = plane;
        if let Some(p) = plane {
            let mut q = SMatrix::<f64, 7, 4>::zeros();
            q.fixed_view_mut::<6, 3>(0, 0)
                .copy_from(&p.in_plane_basis());
            q[(6, 3)] = 1.0;
            self.reduction = q;
            self.selection = unit_column_selection(&q);
        }
    }

    /// Mass-weighted projection of an accepted state onto the constraint manifold: positions
    /// (c(x) = 0, two Gauss–Newton sweeps) and then velocities (G·v = ġ_base), each solving
    /// [M, Gᵀ; G, 0]·[Δ; μ] = [0; −residual]. Without it the velocities drift off the tangent space
    /// (the stages hold c = 0 only), the next explicit stage sees accelerations inconsistent with
    /// the implicit ones, and the error estimate stops shrinking with the step. True when it moved
    /// the state.
    fn project_onto_constraints<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t: f64,
        s: &mut NodeStates,
    ) -> Result<bool, IntegrationError> {
        let Some(lengths) = sys.chain_lengths() else {
            return Ok(false);
        };
        let n = self.n;
        let (xb, vb, _) = sys.base_motion(t);
        // Only project what exceeds the noise the error control allows anyway: every projection
        // removes the kinetic energy of the velocity component it takes out.
        constraints::links(&xb, &s.x, lengths, &mut self.links);
        let c_max = self.links.iter().fold(0.0f64, |m, l| m.max(l.c.abs()));
        let cdot_max = (0..n).fold(0.0f64, |m, i| {
            let vp = if i == 0 { vb } else { s.v[i - 1] };
            m.max(self.links[i].e.dot(&(s.v[i] - vp)).abs())
        });
        // Any position residual is amplified as c/(hd)² by the stage equations: remove it all.
        let project_x = c_max > 1e-15;
        let project_v = cdot_max > 0.1 * self.scales.atol_v;
        if !(project_x || project_v) {
            return Ok(false);
        }
        for sweep in 0..3 {
            if (sweep < 2 && !project_x) || (sweep == 2 && !project_v) {
                continue;
            }
            constraints::links(&xb, &s.x, lengths, &mut self.links);
            for i in 0..n {
                self.kkt_g[i] = if sweep < 2 {
                    -self.links[i].c
                } else {
                    // ċ = e·(v_k − v_{k−1}) with v_{−1} the base velocity.
                    let vp = if i == 0 { vb } else { s.v[i - 1] };
                    -self.links[i].e.dot(&(s.v[i] - vp))
                };
                self.f[i] = Vector3::zeros();
            }
            // The mass-orthogonal correction d of [M Gᵀ; G 0]·[d; μ] = [0; −c].
            if !constraints::solve_lumped(
                &self.links,
                |i| 1.0 / sys.mass(i),
                &mut self.f,
                &self.kkt_g,
                &mut self.kkt_lambda,
                &mut self.kkt_work,
            ) {
                return Err(IntegrationError::System {
                    t,
                    source: super::SystemError("singular constraint projection".into()),
                });
            }
            for i in 0..n {
                if sweep < 2 {
                    s.x[i] += self.f[i];
                } else {
                    s.v[i] += self.f[i];
                }
            }
        }
        Ok(true)
    }

    /// Builds the stage configuration from (a, α) into `trial` and the stage's rate vectors.
    fn stage_configuration(
        stage: &mut Stage,
        base: &StageBase,
        hd: f64,
        rn: &[Matrix3<f64>],
        trial: &mut NodeStates,
    ) {
        for (i, r_n) in rn.iter().enumerate().take(stage.a.len()) {
            stage.v[i] = base.vb[i] + stage.a[i] * hd;
            stage.x[i] = base.xb[i] + stage.v[i] * hd;
            stage.dx[i] = base.dxb[i] + stage.v[i] * hd;
            stage.w[i] = base.wb[i] + stage.alpha[i] * hd;
            // ψ = ψ_b + hd·T(ψ)⁻¹ω: fixed point, contracting since |ψ| ≪ 1.
            // Stops once an iterate repeats to round-off (at once when ψ_b ∥ ω, e.g. planar).
            let mut psi = base.psib[i] + stage.w[i] * hd;
            for _ in 0..4 {
                let next = base.psib[i] + dexp_inv_apply(&psi, &stage.w[i]) * hd;
                let settled = (next - psi).norm_squared() <= 1e-32 * next.norm_squared();
                psi = next;
                if settled {
                    break;
                }
            }
            stage.psi[i] = psi;
            stage.psidot[i] = dexp_inv_apply(&psi, &stage.w[i]);
            trial.x[i] = stage.x[i];
            trial.r[i] = exp_so3(&psi) * r_n;
            trial.v[i] = stage.v[i];
            trial.w[i] = stage.w[i];
        }
    }

    /// Newton solve of one implicit stage with the thesis' friction law as it is (normal force
    /// not lagged), globalised by the system's trust region on the sliding velocity
    /// ([`MechanicalSystem::newton_step_limit`]) and Deuflhard's natural monotonicity test
    /// (`solver.stage_solver: "trust_region"`); true on convergence.
    fn solve_stage_trust_region<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        stage: &mut Stage,
        t_stage: f64,
        (hd, base, rn): (f64, &StageBase, &[Matrix3<f64>]),
        xn: &NodeStates,
    ) -> Result<bool, IntegrationError> {
        let n = self.n;
        let max_it = self.params.max_newton_iterations;
        let mut prev_norm = f64::INFINITY;
        let mut refreshed = false;
        let mut limited_steps = 0;
        // Backtracking (Deuflhard's natural monotonicity test) on corrections computed with fresh
        // tangents: the iterate is base + ls·last_step; `base_fresh` says whether last_step came
        // from tangents evaluated at the base.
        let mut base_fresh = false;
        let mut ls = 1.0;
        let mut backtracks = 0;
        // A shortened step left the friction's linearisation behind: refresh its tangents (the
        // fast part alone) before the next correction.
        let mut fast_stale = false;
        let mut fast_refreshed = false;
        let mut it = 0;
        while it < max_it {
            it += 1;
            let mut fresh_now = false;
            Self::stage_configuration(stage, base, hd, rn, &mut self.trial);
            let power = match sys.loads(t_stage, &self.trial, &mut self.f, &mut self.tau) {
                Ok(p) => p,
                Err(e) => {
                    if crate::debug_enabled() {
                        eprintln!("t {t_stage:.6e}: load evaluation failed: {e}");
                    }
                    return Ok(false);
                }
            };
            let base_v = self.add_link_forces(sys, t_stage, stage);
            let constrained = base_v.is_some();
            let mut power = power;
            self.stats.load_evaluations += 1;
            self.stats.newton_iterations += 1;
            if !self.tangents_valid || fast_stale || self.factored_hd != hd {
                // Borrow the trial state and the stage tensions out of self without copying.
                let trial = std::mem::replace(&mut self.trial, NodeStates::zeros(0));
                let lambda = std::mem::take(&mut stage.lambda);
                let mut ok = true;
                if !self.tangents_valid || fast_stale {
                    let refreshed = if self.tangents_valid {
                        self.refresh_fast_tangents(sys, t_stage, &trial)
                    } else {
                        self.refresh_tangents(sys, t_stage, &trial)
                    };
                    if let Err(e) = refreshed {
                        self.trial = trial;
                        return Err(e);
                    }
                    fast_stale = false;
                    fresh_now = true;
                }
                if self.factored_hd != hd {
                    ok = self.factor(sys, hd, &trial, &lambda);
                }
                self.trial = trial;
                stage.lambda = lambda;
                if !ok {
                    return Ok(false);
                }
            }
            if let Some(vb) = base_v {
                power[1] -= stage.lambda[0] * self.links[0].e.dot(&vb);
            }
            stage.power = power;
            for i in 0..n {
                let m = sys.mass(i);
                let js = spatial_inertia(&self.trial.r[i], &sys.inertia(i));
                let w = stage.w[i];
                let rf = stage.a[i] * m - self.f[i];
                let rm = js * stage.alpha[i] + w.cross(&(js * w)) - self.tau[i];
                for a in 0..3 {
                    self.rhs[7 * i + a] = -rf[a];
                    self.rhs[7 * i + 3 + a] = -rm[a];
                }
                // c is the link's length change over the step (from the increments, see
                // `constraints::links_moved`): divided by (hd)², an absolute length's rounding
                // would be noise of newtons in the tensions of short steps.
                let c = self.links[i].c;
                self.rhs[7 * i + 6] = if constrained { -c / (hd * hd) } else { 0.0 };
            }
            if !self.rhs.iter().all(|z| z.is_finite()) {
                if crate::debug_enabled() {
                    eprintln!("t {t_stage:.6e}: non-finite residual");
                }
                return Ok(false);
            }
            solve_reduced(
                self.plane.is_some(),
                &self.reduction,
                &self.cache.lu,
                &self.cache.lu_red,
                &mut self.rhs,
                &mut self.rhs_red,
            );
            // The system's trust region (regularised friction): scale the whole correction.
            for i in 0..n {
                self.dv[i] =
                    Vector3::new(self.rhs[7 * i], self.rhs[7 * i + 1], self.rhs[7 * i + 2]) * hd;
                self.dw[i] = Vector3::new(
                    self.rhs[7 * i + 3],
                    self.rhs[7 * i + 4],
                    self.rhs[7 * i + 5],
                ) * hd;
            }
            let alpha = sys.newton_step_limit(&self.dv, &self.dw);
            let limited = alpha < 1.0;
            if limited {
                self.stats.limited_iterations += 1;
                for z in self.rhs.iter_mut() {
                    *z *= alpha;
                }
            }
            // Size of the correction in state terms: Δv = hd·Δa, Δx = (hd)²·Δa, weighted.
            let mut acc = 0.0;
            let sc = self.scales;
            for i in 0..n {
                let da = Vector3::new(self.rhs[7 * i], self.rhs[7 * i + 1], self.rhs[7 * i + 2]);
                let dal = Vector3::new(
                    self.rhs[7 * i + 3],
                    self.rhs[7 * i + 4],
                    self.rhs[7 * i + 5],
                );
                let v_ref = xn.v[i].norm().max(stage.v[i].norm());
                let w_ref = xn.w[i].norm().max(stage.w[i].norm());
                acc += sc.node_sq(
                    &(da * hd * hd),
                    &(dal * hd * hd),
                    &(da * hd),
                    &(dal * hd),
                    v_ref,
                    w_ref,
                );
            }
            let norm = (acc / (12.0 * n as f64)).sqrt();
            if !norm.is_finite() {
                return Ok(false);
            }
            // Natural monotonicity: with tangents fresh at the base, the simplified correction at
            // base + ls·last_step must be smaller than (1 − ls/4) times the full one; otherwise go
            // back to base + (ls/2)·last_step and test again (at most MAX_BACKTRACKS halvings).
            if it > 1 && base_fresh && !limited && norm > (1.0 - 0.25 * ls) * prev_norm {
                if backtracks >= MAX_BACKTRACKS {
                    return Ok(false);
                }
                backtracks += 1;
                self.stats.backtracks += 1;
                let half = 0.5 * ls;
                for i in 0..n {
                    for c in 0..3 {
                        stage.a[i][c] -= half * self.last_step[7 * i + c];
                        stage.alpha[i][c] -= half * self.last_step[7 * i + 3 + c];
                    }
                    if constrained {
                        stage.lambda[i] -= half * self.last_step[7 * i + 6];
                    }
                }
                ls = half;
                it -= 1;
                continue;
            }
            for i in 0..n {
                for c in 0..3 {
                    stage.a[i][c] += self.rhs[7 * i + c];
                    stage.alpha[i][c] += self.rhs[7 * i + 3 + c];
                }
                if constrained {
                    stage.lambda[i] += self.rhs[7 * i + 6];
                }
            }
            self.last_step.copy_from_slice(&self.rhs);
            base_fresh = fresh_now;
            ls = 1.0;
            if limited {
                // A shortened step is no Newton step: no convergence or rate test; it does not
                // count against the iteration budget, up to its own budget.
                limited_steps += 1;
                if limited_steps > MAX_LIMITED_ITERATIONS {
                    return Ok(false);
                }
                // The iterate moved to where the old friction tangents are wrong (that is why
                // the step was cut): refresh them there; the beam's barely moved.
                it -= 1;
                prev_norm = f64::INFINITY;
                fast_stale = true;
                continue;
            }
            if newton::converged(it, norm, prev_norm, self.params.newton_tolerance) {
                // Update the configuration to the final iterate.
                Self::stage_configuration(stage, base, hd, rn, &mut self.trial);
                return Ok(true);
            }
            let rate = norm / prev_norm;
            if crate::debug_enabled() && std::env::var_os("WIRE_DEBUG_NEWTON").is_some() {
                eprintln!("  it {it}: norm {norm:.3e} rate {rate:.3} refreshed {refreshed}");
            }
            match newton::progress(it, rate, refreshed) {
                Progress::Continue => {}
                Progress::Refresh if !fast_refreshed && self.cache.split => {
                    // Slow with stale tangents: first the fast part (contact and friction,
                    // what usually went stale), and only if that does not help, all of them.
                    fast_stale = true;
                    fast_refreshed = true;
                }
                Progress::Refresh => {
                    self.tangents_valid = false;
                    refreshed = true;
                }
                Progress::Fail => return Ok(false),
            }
            prev_norm = norm;
        }
        Ok(false)
    }

    /// Solves one implicit stage with the scene's stage solver; true on convergence.
    fn solve<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        stage: &mut Stage,
        t_stage: f64,
        geometry: (f64, &StageBase, &[Matrix3<f64>]),
        xn: &NodeStates,
    ) -> Result<bool, IntegrationError> {
        match self.params.stage_solver {
            StageSolver::TrustRegion => {
                self.solve_stage_trust_region(sys, stage, t_stage, geometry, xn)
            }
            StageSolver::LineSearch => self.solve_stage(sys, stage, t_stage, geometry, xn),
        }
    }

    /// For an axially rigid wire: the stage's links from its displacements
    /// ([`constraints::links_moved`]) into `links`, and their tensions' forces added to `f`;
    /// returns the base's velocity (for the power of the first link's tension). None (nothing
    /// done) for a wire without link constraints.
    fn add_link_forces<S: MechanicalSystem>(
        &mut self,
        sys: &S,
        t_stage: f64,
        stage: &Stage,
    ) -> Option<Vector3<f64>> {
        sys.chain_lengths()?;
        let (xb, vb, _) = sys.base_motion(t_stage);
        constraints::links_moved(
            &self.chain_n,
            &(xb - self.base_n),
            &stage.dx,
            &mut self.links,
        );
        constraints::add_forces(&self.links, &stage.lambda, &mut self.f);
        Some(vb)
    }

    /// Evaluates the stage residual r = [m·a − f + Gᵀλ; J_s·α + ω × J_s·ω − τ; c/(hd)²] at the
    /// configuration implied by `stage`'s (a, α) into `res` (7 entries per node), and the stage's
    /// quadrature rates. False when the system cannot be evaluated there or the residual is not
    /// finite (the caller treats it as a step too far).
    fn stage_residual<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        stage: &mut Stage,
        t_stage: f64,
        (hd, base, rn): (f64, &StageBase, &[Matrix3<f64>]),
    ) -> bool {
        Self::stage_configuration(stage, base, hd, rn, &mut self.trial);
        let mut power = match sys.loads(t_stage, &self.trial, &mut self.f, &mut self.tau) {
            Ok(p) => p,
            Err(e) => {
                if crate::debug_enabled() {
                    eprintln!("t {t_stage:.6e}: load evaluation failed: {e}");
                }
                return false;
            }
        };
        self.stats.load_evaluations += 1;
        let base_v = self.add_link_forces(sys, t_stage, stage);
        let constrained = base_v.is_some();
        if let Some(vb) = base_v {
            power[1] -= stage.lambda[0] * self.links[0].e.dot(&vb);
        }
        stage.power = power;
        for i in 0..self.n {
            let js = spatial_inertia(&self.trial.r[i], &sys.inertia(i));
            let w = stage.w[i];
            let rf = stage.a[i] * sys.mass(i) - self.f[i];
            let rm = js * stage.alpha[i] + w.cross(&(js * w)) - self.tau[i];
            for a in 0..3 {
                self.res[7 * i + a] = rf[a];
                self.res[7 * i + 3 + a] = rm[a];
            }
            self.res[7 * i + 6] = if constrained {
                self.links[i].c / (hd * hd)
            } else {
                0.0
            };
        }
        self.res.iter().all(|z| z.is_finite())
    }

    /// Makes the iteration matrix valid for `hd` at the current trial state: refreshes the
    /// tangents if they were invalidated and refactorises. Ok(None) when the factorisation fails,
    /// Ok(Some(fresh)) with `fresh` true when the tangents were evaluated here.
    fn ensure_iteration_matrix<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        t_stage: f64,
        hd: f64,
        lambda: &[f64],
        fast_stale: bool,
    ) -> Result<Option<bool>, IntegrationError> {
        let mut fresh = false;
        if self.tangents_valid && !fast_stale && self.factored_hd == hd {
            return Ok(Some(false));
        }
        let trial = std::mem::replace(&mut self.trial, NodeStates::zeros(0));
        let mut result = Ok(Some(true));
        if !self.tangents_valid {
            result = self
                .refresh_tangents(sys, t_stage, &trial)
                .map(|_| Some(true));
            fresh = true;
        } else if fast_stale {
            result = self
                .refresh_fast_tangents(sys, t_stage, &trial)
                .map(|_| Some(true));
        }
        if result.is_ok() && self.factored_hd != hd && !self.factor(sys, hd, &trial, lambda) {
            result = Ok(None);
        }
        self.trial = trial;
        result.map(|o| o.map(|_| fresh))
    }

    /// Σ d·r over the dynamic rows (a, α) of the Newton direction `dir` and the residual `res`:
    /// the derivative along `dir` of the stage's incremental potential (up to the factor (hd)²),
    /// for the line search.
    fn directional_derivative(&self) -> f64 {
        self.dir
            .chunks_exact(7)
            .zip(self.res.chunks_exact(7))
            .map(|(d, r)| (0..6).map(|k| d[k] * r[k]).sum::<f64>())
            .sum()
    }

    /// Adds `s`·`dir` to the stage's unknowns (a, α, λ).
    fn move_stage(stage: &mut Stage, dir: &[f64], s: f64, constrained: bool) {
        for (i, d) in dir.chunks_exact(7).enumerate() {
            for c in 0..3 {
                stage.a[i][c] += s * d[c];
                stage.alpha[i][c] += s * d[3 + c];
            }
            if constrained {
                stage.lambda[i] += s * d[6];
            }
        }
    }

    /// Weighted RMS size of the Newton correction `dir` in state terms (Δv = hd·Δa,
    /// Δx = (hd)²·Δa), in units of the error tolerance.
    fn correction_norm(&self, stage: &Stage, hd: f64, xn: &NodeStates) -> f64 {
        let sc = self.scales;
        let mut acc = 0.0;
        for (i, d) in self.dir.chunks_exact(7).enumerate() {
            let da = Vector3::new(d[0], d[1], d[2]);
            let dal = Vector3::new(d[3], d[4], d[5]);
            let v_ref = xn.v[i].norm().max(stage.v[i].norm());
            let w_ref = xn.w[i].norm().max(stage.w[i].norm());
            acc += sc.node_sq(
                &(da * hd * hd),
                &(dal * hd * hd),
                &(da * hd),
                &(dal * hd),
                v_ref,
                w_ref,
            );
        }
        (acc / (12.0 * self.n as f64)).sqrt()
    }

    /// Newton solve of one implicit stage; true on convergence.
    ///
    /// The stage is the minimisation of an incremental potential: inertia, elastic energy, the
    /// wall's potential and the friction's dissipation potential with the normal force and
    /// contact frame lagged ([`MechanicalSystem::lag_friction`]), whose gradient is the residual.
    /// Each Newton direction d is followed by an exact line search along d on that potential:
    /// the root of g(s) = d·r(y + s·d) (the potential's slope along d) in (0, 1] by the Illinois
    /// method when the full step overshoots the minimum (g(1) > ½|g(0)|). On regularised friction
    /// a full step across a reversal of the sliding (where tanh saturates between iterate and
    /// solution) overshoots by orders of magnitude; the search stops it where the potential is
    /// least.
    ///
    /// The lag follows the iterate: it is taken at the predictor and moved to each new iterate
    /// ([`TrBdf2::relag`]). The lagged law at its own lag is the thesis law, so every Newton
    /// direction is the thesis residual's, each line search runs on a convex potential, and the
    /// converged stage satisfies the thesis law with no outer iteration on the lag. While the lag
    /// moves, the residual function changes from one iteration to the next and the contraction
    /// rate bounds nothing: the correction itself must then be within Newton's tolerance.
    fn solve_stage<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        stage: &mut Stage,
        t_stage: f64,
        geometry: (f64, &StageBase, &[Matrix3<f64>]),
        xn: &NodeStates,
    ) -> Result<bool, IntegrationError> {
        let hd = geometry.0;
        let constrained = sys.chain_lengths().is_some();
        let max_it = self.params.max_newton_iterations;
        let mut prev_norm = f64::INFINITY;
        let mut refresh = TangentRefresh::default();
        let (mut it, mut damped) = (0, 0);
        sys.release_friction_lag();
        if !self.stage_residual(sys, stage, t_stage, geometry) {
            return Ok(false);
        }
        sys.lag_friction();
        let mut lag_moved = false;
        while it < max_it {
            it += 1;
            self.stats.newton_iterations += 1;
            let Some(fresh) =
                self.ensure_iteration_matrix(sys, t_stage, hd, &stage.lambda, refresh.fast_stale)?
            else {
                return Ok(false);
            };
            refresh.fast_stale = false;
            refresh.all |= fresh;
            for (d, r) in self.dir.iter_mut().zip(&self.res) {
                *d = -r;
            }
            solve_reduced(
                self.plane.is_some(),
                &self.reduction,
                &self.cache.lu,
                &self.cache.lu_red,
                &mut self.dir,
                &mut self.rhs_red,
            );
            let norm = self.correction_norm(stage, hd, xn);
            if !norm.is_finite() {
                return Ok(false);
            }
            let converged = if lag_moved {
                norm < self.params.newton_tolerance
            } else {
                newton::converged(it, norm, prev_norm, self.params.newton_tolerance)
            };
            if converged {
                Self::move_stage(stage, &self.dir, 1.0, constrained);
                Self::stage_configuration(stage, geometry.1, hd, geometry.2, &mut self.trial);
                return Ok(true);
            }
            let g0 = self.directional_derivative();
            if g0 >= 0.0 && !fresh && norm > UPHILL_REFRESH_NORM {
                // Uphill along stale tangents: no step along them, all of them afresh here.
                self.tangents_valid = false;
                refresh.all = true;
                damped += 1;
                if damped > MAX_DAMPED_ITERATIONS {
                    return Ok(false);
                }
                it -= 1;
                continue;
            }
            let s = self.line_search(sys, stage, t_stage, geometry, constrained, g0)?;
            if s == 0.0 {
                return Ok(false);
            }
            lag_moved = self.relag(sys, stage);
            if s < 1.0 {
                // A damped step is no Newton step: no rate test, its own budget; the tangents
                // were wrong where the step went, so take them again at the new iterate.
                self.stats.limited_iterations += 1;
                damped += 1;
                if damped > MAX_DAMPED_ITERATIONS {
                    return Ok(false);
                }
                it -= 1;
                prev_norm = f64::INFINITY;
                refresh.escalate(self.cache.split, &mut self.tangents_valid);
                continue;
            }
            let rate = norm / prev_norm;
            if crate::debug_enabled() && std::env::var_os("WIRE_DEBUG_NEWTON").is_some() {
                eprintln!(
                    "  t {t_stage:.6e} it {it}: norm {norm:.3e} rate {rate:.3} refreshed {}",
                    refresh.all
                );
            }
            // Slow convergence: take the tangents afresh at the iterate (full Newton from then
            // on while it stays slow). A large correction after a refresh is no failure: the
            // line search keeps each step on the potential's way down.
            // The fast part first (contact and friction), all of them if that was not enough.
            if it > 1 && rate > STALE_TANGENT_RATE {
                refresh.escalate(self.cache.split, &mut self.tangents_valid);
            }
            prev_norm = norm;
        }
        Ok(false)
    }

    /// Moves the friction's lag to the stage's current iterate, whose residual is in `res`, and
    /// corrects `res` (and the stage's friction power) to the new lag: the residual of the thesis
    /// law there ([`MechanicalSystem::relag_friction`]). True when that changed the residual.
    fn relag<S: MechanicalSystem>(&mut self, sys: &mut S, stage: &mut Stage) -> bool {
        let dp = sys.relag_friction(&mut self.relag_f[..self.n], &mut self.relag_tau[..self.n]);
        stage.power[0] += dp;
        let mut moved = false;
        for i in 0..self.n {
            for a in 0..3 {
                let (df, dt) = (self.relag_f[i][a], self.relag_tau[i][a]);
                moved |= df != 0.0 || dt != 0.0;
                self.res[7 * i + a] -= df;
                self.res[7 * i + 3 + a] -= dt;
            }
        }
        moved
    }

    /// The line search of [`TrBdf2::solve_stage`] along `dir` from the stage's current unknowns,
    /// whose residual is in `res`: moves the stage to y + s·d with s ∈ (0, 1] and leaves its
    /// residual in `res`; returns s (0: no point along d could be evaluated).
    fn line_search<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        stage: &mut Stage,
        t_stage: f64,
        geometry: (f64, &StageBase, &[Matrix3<f64>]),
        constrained: bool,
        g0: f64,
    ) -> Result<f64, IntegrationError> {
        let mut s_now = 0.0;
        let s = newton::line_search(g0, MAX_LINE_SEARCH_EVALUATIONS, |s| {
            Self::move_stage(stage, &self.dir, s - s_now, constrained);
            s_now = s;
            if s < 1.0 {
                self.stats.backtracks += 1;
            }
            self.stage_residual(sys, stage, t_stage, geometry)
                .then(|| self.directional_derivative())
        });
        Ok(s.unwrap_or(0.0))
    }

    /// One TR-BDF2 step of size h from `state`. Ok(Some(h_next)) if accepted (state advanced),
    /// Ok(None) if rejected (state.h_next reduced).
    fn step_impl<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        h: f64,
    ) -> Result<Option<f64>, IntegrationError> {
        let mut storage = std::mem::take(&mut self.step_storage);
        let result = self.step_stages(sys, state, h, &mut storage);
        sys.release_friction_lag();
        self.step_storage = storage;
        result
    }

    /// [`TrBdf2::step_impl`] with the two implicit stages' storage.
    fn step_stages<S: MechanicalSystem>(
        &mut self,
        sys: &mut S,
        state: &mut IntegratorState,
        h: f64,
        storage: &mut StepStorage,
    ) -> Result<Option<f64>, IntegrationError> {
        let StepStorage {
            s2,
            s3,
            xn,
            base2,
            base3,
            eq,
            keq,
        } = storage;
        let n = self.n;
        let t = state.t;
        self.follow_plane(sys);
        if !self.jacobian_reuse {
            self.tangents_valid = false;
        }
        // Start on the constraint manifold with the base's current velocity (a velocity jump of the
        // prescribed motion is an impulse on a rigid chain; this applies it).
        if self.project_onto_constraints(sys, t, &mut state.nodes)? {
            self.first_stage_at = None;
        }
        xn.clone_from(&state.nodes);
        let xn = &*xn;
        if sys.chain_lengths().is_some() {
            self.base_n = sys.base_motion(t).0;
            constraints::link_vectors(&self.base_n, &xn.x, &mut self.chain_n);
        }
        let reuse = self.params.stage_solver == StageSolver::LineSearch
            && self.first_stage_at == Some(t)
            && {
                // Not across a kink of the prescribed motion (the loads jump there).
                let mut kinks = Vec::new();
                sys.breakpoints(t - 1e-13 * t.abs().max(1.0), t, &mut kinks);
                kinks.is_empty()
            };
        let p1 = if reuse {
            self.s1.power
        } else {
            let p = self.explicit_accelerations(sys, t, xn)?;
            self.s1.power = p;
            self.first_stage_at = Some(t);
            p
        };
        for i in 0..n {
            self.s1.v[i] = xn.v[i];
            self.s1.w[i] = xn.w[i];
            self.s1.psidot[i] = xn.w[i];
        }
        let hd = h * D;
        // Stage 2 (trapezoidal rule to t + γh).
        let s1 = &self.s1;
        base2.fill(n, |i| {
            [
                xn.v[i] + s1.a[i] * hd,
                xn.x[i] + xn.v[i] * hd,
                xn.v[i] * hd,
                xn.w[i] + s1.alpha[i] * hd,
                xn.w[i] * hd,
            ]
        });
        s2.a.clone_from(&self.s1.a);
        s2.alpha.clone_from(&self.s1.alpha);
        s2.lambda.clone_from(&self.s1.lambda);
        let ok2 = self.solve(sys, s2, t + GAMMA * h, (hd, base2, &xn.r), xn)?;
        if !ok2 {
            if crate::debug_enabled() {
                eprintln!("t {t:.6e} h {h:.3e}: stage 2 Newton failed");
            }
            self.stats.newton_failures += 1;
            self.tangents_valid = false;
            state.h_next = 0.25 * h;
            return Ok(None);
        }
        // Stage 3 (BDF2 to t + h).
        let hw = h * W;
        let s1 = &self.s1;
        base3.fill(n, |i| {
            [
                xn.v[i] + (s1.a[i] + s2.a[i]) * hw,
                xn.x[i] + (xn.v[i] + s2.v[i]) * hw,
                (xn.v[i] + s2.v[i]) * hw,
                xn.w[i] + (s1.alpha[i] + s2.alpha[i]) * hw,
                (xn.w[i] + s2.psidot[i]) * hw,
            ]
        });
        s3.lambda.clone_from(&s2.lambda);
        // Predictor: stage 2's accelerations, held (as stage 2 starts from stage 1's). Their
        // linear extrapolation a₁ + (a₂ − a₁)/γ was the predictor before: on contact scenes the
        // accelerations carry the wire's fast modes, which the step does not resolve, and
        // extrapolating over 1/γ ≈ 1.7 stage lengths amplified them (docs/engine.md has the counts).
        s3.a.clone_from(&s2.a);
        s3.alpha.clone_from(&s2.alpha);
        let ok3 = self.solve(sys, s3, t + h, (hd, base3, &xn.r), xn)?;
        if !ok3 {
            if crate::debug_enabled() {
                eprintln!("t {t:.6e} h {h:.3e}: stage 3 Newton failed");
            }
            self.stats.newton_failures += 1;
            self.tangents_valid = false;
            state.h_next = 0.25 * h;
            return Ok(None);
        }
        // Error estimate e = h·Σ(b − b̂)ⱼkⱼ for (x, ψ, v, ω), filtered by (I − hd·J)⁻¹:
        // (M − hd·C − (hd)²K)·z_u = M·e_u + hd·K·e_q, z_q = e_q + hd·z_u.
        eq.resize(6 * n, 0.0);
        keq.resize(6 * n, 0.0);
        for i in 0..n {
            let ex = (xn.v[i] * E1 + s2.v[i] * E2 + s3.v[i] * E3) * h;
            let ep = (xn.w[i] * E1 + s2.psidot[i] * E2 + s3.psidot[i] * E3) * h;
            for a in 0..3 {
                eq[6 * i + a] = ex[a];
                eq[6 * i + 3 + a] = ep[a];
            }
        }
        self.cache.k.mul_vec(eq, keq);
        for i in 0..n {
            let ev = (self.s1.a[i] * E1 + s2.a[i] * E2 + s3.a[i] * E3) * h;
            let ew = (self.s1.alpha[i] * E1 + s2.alpha[i] * E2 + s3.alpha[i] * E3) * h;
            let js = spatial_inertia(&self.trial.r[i], &sys.inertia(i));
            let mev = ev * sys.mass(i);
            let mew = js * ew;
            for a in 0..3 {
                self.rhs[7 * i + a] = mev[a] + hd * keq[6 * i + a];
                self.rhs[7 * i + 3 + a] = mew[a] + hd * keq[6 * i + 3 + a];
            }
            self.rhs[7 * i + 6] = 0.0;
        }
        self.solve_rhs();
        let sc = self.scales;
        let mut acc = 0.0;
        for i in 0..n {
            let zv = Vector3::new(self.rhs[7 * i], self.rhs[7 * i + 1], self.rhs[7 * i + 2]);
            let zw = Vector3::new(
                self.rhs[7 * i + 3],
                self.rhs[7 * i + 4],
                self.rhs[7 * i + 5],
            );
            let zx = Vector3::new(eq[6 * i], eq[6 * i + 1], eq[6 * i + 2]) + zv * hd;
            let zp = Vector3::new(eq[6 * i + 3], eq[6 * i + 4], eq[6 * i + 5]) + zw * hd;
            let v_ref = xn.v[i].norm().max(s3.v[i].norm());
            let w_ref = xn.w[i].norm().max(s3.w[i].norm());
            acc += sc.node_sq(&zx, &zp, &zv, &zw, v_ref, w_ref);
            if crate::debug_enabled() && std::env::var_os("WIRE_DEBUG_ERR").is_some() {
                let z = Vector3::zeros();
                eprintln!(
                    "    node {i}: x {:.2e} psi {:.2e} v {:.2e} w {:.2e}",
                    sc.node_sq(&zx, &z, &z, &z, v_ref, w_ref).sqrt(),
                    sc.node_sq(&z, &zp, &z, &z, v_ref, w_ref).sqrt(),
                    sc.node_sq(&z, &z, &zv, &z, v_ref, w_ref).sqrt(),
                    sc.node_sq(&z, &z, &z, &zw, v_ref, w_ref).sqrt()
                );
            }
        }
        let err = (acc / (12.0 * n as f64)).sqrt();
        if !err.is_finite() {
            state.h_next = 0.25 * h;
            self.tangents_valid = false;
            return Ok(None);
        }
        let fac = if err > 0.0 {
            0.9 * err.powf(-1.0 / 3.0)
        } else {
            5.0
        };
        if err > 1.0 {
            if crate::debug_enabled() {
                eprintln!("t {t:.6e} h {h:.3e}: error {err:.3e} rejected");
            }
            state.h_next = h * fac.clamp(0.2, 0.9);
            return Ok(None);
        }
        // Accept: y_{n+1} = Y₃ (stiffly accurate).
        for i in 0..n {
            state.nodes.x[i] = s3.x[i];
            state.nodes.r[i] = orthonormalize(&(exp_so3(&s3.psi[i]) * xn.r[i]));
            state.nodes.v[i] = s3.v[i];
            state.nodes.w[i] = s3.w[i];
        }
        state.quadrature += h * (W * p1 + W * s2.power + D * s3.power);
        if sys.chain_lengths().is_some() {
            state.lambda.clone_from(&s3.lambda);
        }
        state.t = t + h;
        // On the constraint manifold at once (the stages hold c = 0 to Newton's tolerance only),
        // so that the outputs at t + h are those of the state the next step starts from.
        self.project_onto_constraints(sys, state.t, &mut state.nodes)?;
        sys.accept_step(state.t, &state.nodes);
        // No first-same-as-last: the final stage's accelerations satisfy the equations only to
        // Newton's tolerance. Tried twice (docs/engine.md has the counts): with the line search
        // it cut the free wire's steps 2.4× at rtol 1e-2, but stress seed 23 (μ = 1.45, steep
        // friction) then took 40 steps in 20 s of CPU where it takes 285.
        // Tangents are reused across steps while Newton converges well (refreshed on slow
        // convergence inside the stage solver).
        Ok(Some(h * fac.clamp(0.2, 5.0)))
    }
}

/// Solves `lu` in place on `rhs` (7 entries per node), or with `planar` the reduced system
/// `lu_red` in the unknowns `q`ᵀ·(a, α, λ) (4 per node); the result is expanded back (its
/// out-of-plane entries are zero).
fn solve_reduced(
    planar: bool,
    q: &SMatrix<f64, 7, 4>,
    lu: &BlockTridiagonalLu<7>,
    lu_red: &BlockTridiagonalLu<4>,
    rhs: &mut [f64],
    rhs_red: &mut [f64],
) {
    if !planar {
        lu.solve_in_place(rhs);
        return;
    }
    for (r7, r4) in rhs.chunks_exact(7).zip(rhs_red.chunks_exact_mut(4)) {
        for (c, z) in r4.iter_mut().enumerate() {
            *z = (0..7).map(|k| q[(k, c)] * r7[k]).sum();
        }
    }
    lu_red.solve_in_place(rhs_red);
    for (r7, r4) in rhs.chunks_exact_mut(7).zip(rhs_red.chunks_exact(4)) {
        for (k, z) in r7.iter_mut().enumerate() {
            *z = (0..4).map(|c| q[(k, c)] * r4[c]).sum();
        }
    }
}

impl super::StepMethod for TrBdf2 {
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

/// The stiffness and damping part of an iteration-matrix block: its top-left 6×6 set to
/// −C·h_d − K·h_d² (`hd2` = h_d²), entry by entry (the same operations, in the same order, as the
/// matrix expression, without its temporaries).
#[inline]
fn damping_and_stiffness(
    out: &mut SMatrix<f64, 7, 7>,
    c: &SMatrix<f64, 6, 6>,
    k: &SMatrix<f64, 6, 6>,
    hd: f64,
    hd2: f64,
) {
    for col in 0..6 {
        for row in 0..6 {
            out[(row, col)] = -c[(row, col)] * hd - k[(row, col)] * hd2;
        }
    }
}
