//! The simulation driver: a validated scene → a wire model brought to static equilibrium → time
//! integration on demand → outputs. This is the API the CLI and the FMU call:
//! [`Simulation::new`], [`Simulation::advance_to`], [`Simulation::outputs`], and
//! [`Simulation::snapshot`] / [`Simulation::restore`] for rollback (the snapshot is the complete
//! state: restoring it and advancing again gives bit-identical results).

use crate::geometry::ProjectionHint;
use crate::integrator::constraints::{self, Link};
use crate::integrator::explicit::BogackiShampine;
use crate::integrator::quasi_static::QuasiStatic;
use crate::integrator::tr_bdf2::{StepperCache, TrBdf2};
use crate::integrator::{
    IntegrationError, IntegratorState, IntegratorStats, MechanicalSystem, NodeStates,
};
use crate::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use crate::math::{exp_so3, orthonormalize};
use crate::model::natural_frequency::{self, Criterion};
use crate::model::{BroadPhaseAnchor, MotionSource, WireModel};
use crate::outputs::{LoadCells, Outputs};
use crate::scene::{Method, PlaneOfMotion, Switch, ValidatedScene};
use nalgebra::Vector3;

mod snapshot;
pub use snapshot::{SnapshotData, SNAPSHOT_VERSION};

/// A failure of the engine, typed so that the FMU can map it onto a status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    #[error("static equilibrium at t = 0 did not converge: {0}")]
    Equilibrium(String),
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    #[error("the platform matrix of Eq. 3.2 is singular (a = {a}, b = {b})")]
    Platform { a: f64, b: f64 },
    #[error("non-finite output {0}")]
    NonFiniteOutput(String),
    #[error("model: {0}")]
    Model(String),
}

enum Stepper {
    Implicit(Box<TrBdf2>),
    Explicit(Box<BogackiShampine>),
    /// No inertia ([`crate::integrator::quasi_static`], docs/quasi_static.md).
    QuasiStatic(Box<QuasiStatic>),
}

/// Complete restorable state of a [`Simulation`].
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    state: IntegratorState,
    theta_out: f64,
    twist_prev: f64,
    hints: Vec<Option<ProjectionHint>>,
    /// Broad-phase anchors of the contact sites (see [`crate::model::BroadPhaseAnchor`]).
    anchors: Vec<Option<BroadPhaseAnchor>>,
    /// The planar model was still in use (it is dropped for good when the motion leaves the plane).
    planar: bool,
    /// TR-BDF2's tangents and iteration matrix (None: another stepper, or nothing to keep).
    cache: Option<StepperCache>,
}

impl Snapshot {
    /// Simulated time of the snapshot \[s\].
    pub fn time(&self) -> f64 {
        self.state.t
    }
}

/// A running simulation.
pub struct Simulation {
    scene: ValidatedScene,
    model: WireModel,
    stepper: Stepper,
    /// The quasi-static criterion, when `fidelity.quasi_static` was `auto` with known inputs.
    criterion: Option<Criterion>,
    state: IntegratorState,
    cells: LoadCells,
    tip_x0: Vector3<f64>,
    exit_tangent: Vector3<f64>,
    section_modulus_inv: f64,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("t", &self.state.t)
            .field("model", &self.model)
            .finish()
    }
}

impl Simulation {
    /// Builds the model with the scene's own input profiles and brings it to static equilibrium.
    pub fn new(scene: &ValidatedScene) -> Result<Self, EngineError> {
        let model = WireModel::from_scene(scene);
        Self::from_model(scene, model, true)
    }

    /// As [`Simulation::new`] with an external source of proximal motion (the FMU's inputs).
    /// The inputs are not known in advance, so `fidelity.quasi_static: "auto"` means dynamic here
    /// (`"on"` forces the quasi-static stepper).
    pub fn with_motion(
        scene: &ValidatedScene,
        motion: Box<dyn MotionSource>,
    ) -> Result<Self, EngineError> {
        let model = WireModel::new(scene, motion);
        Self::from_model(scene, model, false)
    }

    /// As [`Simulation::new`] with `motion` standing in for the scene's own input profiles (the
    /// same motion, e.g. wrapped by a benchmark's watchdog): `fidelity` `auto` is decided from the
    /// scene's profiles as in [`Simulation::new`].
    pub fn with_scene_motion(
        scene: &ValidatedScene,
        motion: Box<dyn MotionSource>,
    ) -> Result<Self, EngineError> {
        let model = WireModel::new(scene, motion);
        Self::from_model(scene, model, true)
    }

    /// `profiles_known`: the motion is the scene's own profiles (so `quasi_static: "auto"` can be
    /// decided from their frequencies); false for an external source.
    fn from_model(
        scene: &ValidatedScene,
        mut model: WireModel,
        profiles_known: bool,
    ) -> Result<Self, EngineError> {
        let cells =
            LoadCells::new(scene.platform.a, scene.platform.b).ok_or(EngineError::Platform {
                a: scene.platform.a,
                b: scene.platform.b,
            })?;
        let n = model.n_nodes();
        let mut nodes = model.initial_states();
        let lambda = if scene.solver.start_in_equilibrium {
            static_equilibrium(&mut model, &mut nodes)?
        } else {
            // Laid out at rest; an axially rigid wire's link tensions come from the integrator's
            // consistent first stage.
            vec![
                0.0;
                if model.chain_lengths().is_some() {
                    n
                } else {
                    0
                }
            ]
        };
        if scene.wire.axially_rigid && scene.solver.method == Method::Explicit {
            return Err(EngineError::Model(
                "wire.axially_rigid needs solver.method \"implicit\": the explicit reference integrates unconstrained ODEs only".into(),
            ));
        }
        if scene.fidelity.quasi_static == Switch::On && scene.solver.method == Method::Explicit {
            return Err(EngineError::Model(
                "fidelity.quasi_static \"on\" needs solver.method \"implicit\": the quasi-static mode solves implicit equilibrium equations; the explicit reference integrates the dynamics".into(),
            ));
        }
        // A run that starts out of equilibrium (`initial_state: "laid_out"`, a drop test) is about
        // its transient: dynamic.
        let criterion = if scene.fidelity.quasi_static == Switch::Auto
            && profiles_known
            && scene.solver.method == Method::Implicit
            && scene.solver.start_in_equilibrium
        {
            // f₁ of the full 3-D model, also for a run that starts planar: it drops to 3-D at the
            // first proximal rotation, and the out-of-plane modes can be the lower ones (chapter-5
            // wire: 1.40 Hz out of plane, 1.49 Hz in plane). For a run that stays planar this is
            // conservative.
            let plane = model.plane_of_motion();
            model.set_plane_of_motion(None);
            let nf = natural_frequency::lowest_natural_frequency(&mut model, 0.0, &nodes, &lambda);
            model.set_plane_of_motion(plane);
            let nf = nf.map_err(EngineError::Model)?;
            Some(Criterion::new(
                nf.f1,
                natural_frequency::input_frequency(&scene.inputs),
                natural_frequency::is_dissipative(scene),
                natural_frequency::inertia_ratio(scene),
            ))
        } else {
            None
        };
        let quasi_static = match scene.fidelity.quasi_static {
            Switch::On => true,
            Switch::Off => false,
            Switch::Auto => criterion.is_some_and(|c| c.quasi_static),
        };
        let stepper = match scene.solver.method {
            Method::Implicit if quasi_static => {
                let mut m = QuasiStatic::new(scene.solver, n);
                m.jacobian_reuse = scene.fidelity.jacobian_reuse;
                Stepper::QuasiStatic(Box::new(m))
            }
            Method::Implicit => {
                let mut m = TrBdf2::new(scene.solver, n);
                m.jacobian_reuse = scene.fidelity.jacobian_reuse;
                Stepper::Implicit(Box::new(m))
            }
            Method::Explicit => Stepper::Explicit(Box::new(BogackiShampine::new(scene.solver, n))),
        };
        let exit_tangent = model.exit_tangent();
        let tip_x0 = nodes.x[n - 1];
        model.set_twist_reference(&nodes.r[n - 1]);
        let r = scene.wire.radius;
        let i_geom = std::f64::consts::PI * r.powi(4) / 4.0;
        let state = IntegratorState {
            t: 0.0,
            nodes,
            quadrature: Default::default(),
            h_next: scene.solver.initial_step,
            lambda,
        };
        Ok(Simulation {
            scene: scene.clone(),
            model,
            stepper,
            criterion,
            state,
            cells,
            tip_x0,
            exit_tangent,
            section_modulus_inv: r / i_geom,
        })
    }

    pub fn scene(&self) -> &ValidatedScene {
        &self.scene
    }
    pub fn model(&self) -> &WireModel {
        &self.model
    }
    pub fn model_mut(&mut self) -> &mut WireModel {
        &mut self.model
    }
    /// Current time \[s\].
    pub fn time(&self) -> f64 {
        self.state.t
    }
    pub fn nodes(&self) -> &NodeStates {
        &self.state.nodes
    }
    /// Work done on the wire by the prescribed proximal motion since t = 0 \[J\].
    pub fn proximal_work(&self) -> f64 {
        self.state.quadrature[1]
    }
    pub fn stats(&self) -> IntegratorStats {
        match &self.stepper {
            Stepper::Implicit(s) => s.stats,
            Stepper::Explicit(s) => s.stats,
            Stepper::QuasiStatic(s) => s.stats,
        }
    }

    /// True when the run uses the quasi-static stepper (no inertia).
    pub fn quasi_static(&self) -> bool {
        matches!(self.stepper, Stepper::QuasiStatic(_))
    }

    /// How `fidelity.quasi_static: "auto"` was decided (f₁, input frequency); None when the
    /// switch was `on`/`off`, the inputs come from outside (FMU) or the method is explicit.
    pub fn quasi_static_criterion(&self) -> Option<Criterion> {
        self.criterion
    }

    /// Replaces the proximal motion source. TR-BDF2 keeps its tangents and iteration matrix: the
    /// new motion continues the old one (the FMU's C¹ input segments), Newton's convergence
    /// monitor refreshes them when they no longer serve, and they are part of the snapshot, so a
    /// rollback still repeats the run bit for bit (forgetting them at every communication point
    /// cost a fresh Jacobian per 1 ms step: 125 against 85 µs per fmi2DoStep). The other
    /// steppers forget their caches.
    pub fn set_motion(&mut self, motion: Box<dyn MotionSource>) {
        self.model.set_motion(motion);
        if !matches!(self.stepper, Stepper::Implicit(_)) {
            self.invalidate_caches();
        }
    }

    fn invalidate_caches(&mut self) {
        match &mut self.stepper {
            Stepper::Implicit(s) => s.invalidate(),
            Stepper::QuasiStatic(s) => s.invalidate(),
            Stepper::Explicit(_) => {}
        }
    }

    /// Advances to time `t_end` ≥ now with adaptive internal steps, tracking the tip twist.
    /// On failure the simulation is left at the last good chunk boundary (chunks of four
    /// `max_step`), never half-way through a step.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), EngineError> {
        let max_chunk = self.scene.solver.max_step.max(1e-6) * 4.0;
        while self.state.t < t_end {
            let t_next = (self.state.t + max_chunk).min(t_end);
            if self.model.plane_of_motion().is_some()
                && !self
                    .model
                    .motion()
                    .rotation_is_zero_on(self.state.t, t_next)
            {
                // The proximal rotation leaves the plane: the full model from here on (exact, a
                // planar state is a 3-D state).
                self.model.leave_plane();
            }
            let before = self.snapshot();
            let res = match &mut self.stepper {
                Stepper::Implicit(s) => s.advance(&mut self.model, &mut self.state, t_next),
                Stepper::Explicit(s) => s.advance(&mut self.model, &mut self.state, t_next),
                Stepper::QuasiStatic(s) => s.advance(&mut self.model, &mut self.state, t_next),
            };
            if let Err(e) = res {
                self.restore(&before)?;
                return Err(e.into());
            }
        }
        Ok(())
    }

    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            state: self.state.clone(),
            theta_out: self.model.tip_twist().0,
            twist_prev: self.model.tip_twist().1,
            hints: self.model.hints().to_vec(),
            anchors: self.model.broad_phase_anchors().to_vec(),
            planar: self.model.plane_of_motion().is_some(),
            cache: match &self.stepper {
                Stepper::Implicit(s) => Some(s.cache()),
                _ => None,
            },
        }
    }

    /// Restores a snapshot taken from a simulation of the same scene. Err if its sizes do not fit.
    pub fn restore(&mut self, snap: &Snapshot) -> Result<(), EngineError> {
        if snap.state.nodes.len() != self.state.nodes.len()
            || snap.hints.len() != self.model.hints().len()
        {
            return Err(EngineError::Model(format!(
                "state of a {}-node model cannot be restored into a {}-node model",
                snap.state.nodes.len() + 1,
                self.state.nodes.len() + 1
            )));
        }
        self.state = snap.state.clone();
        self.model.set_tip_twist(snap.theta_out, snap.twist_prev);
        self.model.set_hints(&snap.hints);
        self.model.set_broad_phase_anchors(&snap.anchors);
        self.model
            .set_plane_of_motion(self.scene.fidelity.planar.filter(|_| snap.planar));
        let plane = self.model.plane_of_motion();
        match (&mut self.stepper, &snap.cache) {
            (Stepper::Implicit(s), Some(c)) => {
                s.set_cache(c, plane);
            }
            _ => self.invalidate_caches(),
        }
        Ok(())
    }

    /// All outputs at the current time. Fails (rather than return NaN) if anything is not finite.
    pub fn outputs(&mut self) -> Result<Outputs, EngineError> {
        let t = self.state.t;
        let nodes = self.state.nodes.clone();
        let report = self
            .model
            .report(t, &nodes)
            .map_err(|e| EngineError::Model(e.0))?;
        let (mut f_prox, m_prox) = report.actuator_wrench;
        if let Some(l0) = self.state.lambda.first() {
            // The tension of the first link of an axially rigid wire pulls node 0 toward node 1;
            // the actuator holds against it.
            let (x0, ..) = self.model.proximal_state(t);
            f_prox -= (nodes.x[0] - x0).normalize() * *l0;
        }
        let motion = self.model.motion().sample(t);
        let n = nodes.len();
        let tip = nodes.x[n - 1];
        let et = self.exit_tangent;
        // Without a spring: the axial force in the last element (its link tension when rigid).
        let f_out = if self.model.has_tip_spring() {
            report.spring_force
        } else if let Some(l) = self.state.lambda.last() {
            *l
        } else {
            report.sigma.last().map_or(0.0, |s| s[0])
        };
        let mut max_moment: f64 = 0.0;
        for (props, s) in self.model.elements().iter().zip(report.sigma.iter()) {
            let l0 = props.l0;
            let mp = (s[2] * l0).hypot(s[4] * l0);
            let mq = (s[3] * l0).hypot(s[5] * l0);
            max_moment = max_moment.max(mp).max(mq);
        }
        let out = Outputs {
            time: t,
            x_in: motion.translation.position,
            theta_in: motion.rotation.position,
            x_out: (tip - self.tip_x0).dot(&et),
            theta_out: self.model.tip_twist().0,
            v_out: nodes.v[n - 1].dot(&et),
            omega_out: nodes.w[n - 1].dot(&et),
            tip,
            f_in: -f_prox.x,
            m_in: m_prox.x,
            f_prox,
            m_prox,
            f_out,
            f_platform: report.contact.tube_force,
            m_platform: report.contact.tube_moment,
            f_cell: self
                .cells
                .forces(&report.contact.tube_force, &report.contact.tube_moment),
            contact_count: report.contact.count,
            max_contact_force: report.contact.max_force,
            max_bending_stress: max_moment * self.section_modulus_inv,
            friction_energy: self.state.quadrature[0],
        };
        if !out.is_finite() {
            return Err(EngineError::NonFiniteOutput(format!("at t = {t} s")));
        }
        Ok(out)
    }
}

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
