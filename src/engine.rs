//! The simulation driver: a validated scene → a wire model brought to static equilibrium → time
//! integration on demand → outputs. This is the API the CLI and the FMU call:
//! [`Simulation::new`], [`Simulation::advance_to`], [`Simulation::outputs`], and
//! [`Simulation::snapshot`] / [`Simulation::restore`] for rollback (the snapshot is the complete
//! state: restoring it and advancing again gives bit-identical results).

use crate::geometry::ProjectionHint;
use crate::integrator::explicit::BogackiShampine;
use crate::integrator::quasi_static::QuasiStatic;
use crate::integrator::tr_bdf2::{StepperCache, TrBdf2};
use crate::integrator::{
    IntegrationError, IntegratorState, IntegratorStats, MechanicalSystem, NodeStates,
};
use crate::model::natural_frequency::{self, Criterion};
use crate::model::{BroadPhaseAnchor, MotionSource, WireModel};
use crate::outputs::{LoadCells, Outputs};
use crate::scene::{Method, Switch, ValidatedScene};
use nalgebra::Vector3;

mod snapshot;
mod static_equilibrium;
pub use snapshot::{SnapshotData, SNAPSHOT_VERSION};
pub use static_equilibrium::{static_equilibrium, static_equilibrium_with, StaticOptions};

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

    /// Drops the snapshot's share of the integrator's tangents: a snapshot kept only for its
    /// storage would otherwise make the integrator copy them when it next changes them.
    pub(crate) fn release_tangents(&mut self) {
        self.cache = None;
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
    /// [`Simulation::advance_to`]'s snapshot at the start of a chunk, kept for its storage (its
    /// tangents are dropped after each chunk, so that it never makes the integrator copy them).
    chunk_start: Option<Snapshot>,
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
            chunk_start: None,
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

    /// Forgets the integrator's kept tangents and factorisation: the next step evaluates them
    /// afresh, as it does after the planar model drops to 3-D (a change of the model under a
    /// running integrator, or a comparison run that must do the same work from an instant on).
    pub fn forget_tangents(&mut self) {
        self.invalidate_caches();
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
    /// `max_step`), never half-way through a step, with the integrator's tangents forgotten (the
    /// chunk's snapshot does not share them: a share would make the integrator copy them at the
    /// chunk's first change of its iteration matrix; a caller that needs the exact continuation,
    /// as the FMU's rollback does, restores a [`Simulation::snapshot`] of its own).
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
            let kept = self.chunk_start.take();
            let mut before = self.snapshot_reusing(kept);
            before.release_tangents();
            let res = match &mut self.stepper {
                Stepper::Implicit(s) => s.advance(&mut self.model, &mut self.state, t_next),
                Stepper::Explicit(s) => s.advance(&mut self.model, &mut self.state, t_next),
                Stepper::QuasiStatic(s) => s.advance(&mut self.model, &mut self.state, t_next),
            };
            if let Err(e) = res {
                self.restore(&before)?;
                return Err(e.into());
            }
            self.chunk_start = Some(before);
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
            cache: self.stepper_cache(),
        }
    }

    /// [`Simulation::snapshot`] in the storage of `kept` when there is one (no allocation when it
    /// came from this simulation: the FMU and [`Simulation::advance_to`] take one at every step).
    pub fn snapshot_reusing(&self, kept: Option<Snapshot>) -> Snapshot {
        match kept {
            Some(mut snap) => {
                self.snapshot_into(&mut snap);
                snap
            }
            None => self.snapshot(),
        }
    }

    fn snapshot_into(&self, snap: &mut Snapshot) {
        snap.state.clone_from(&self.state);
        (snap.theta_out, snap.twist_prev) = self.model.tip_twist();
        snap.hints.clear();
        snap.hints.extend_from_slice(self.model.hints());
        snap.anchors.clear();
        snap.anchors
            .extend_from_slice(self.model.broad_phase_anchors());
        snap.planar = self.model.plane_of_motion().is_some();
        snap.cache = self.stepper_cache();
    }

    fn stepper_cache(&self) -> Option<StepperCache> {
        match &self.stepper {
            Stepper::Implicit(s) => Some(s.cache()),
            _ => None,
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
        let nodes = &self.state.nodes;
        let report = self
            .model
            .report(t, nodes)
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
