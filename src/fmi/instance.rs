//! One FMU instance: its state machine, parameters and inputs, the simulation, and the FMU state
//! (get/set, and its byte encoding). No FMI types cross into the engine; [`super`] holds the thin
//! `extern "C"` layer, which prefixes every message of a [`Failure`] with the function's name.
//!
//! Every variable is reached through the value-reference table (`src/fmi/variables.rs`): its
//! [`Role`] says whether it is an input channel, an output column of `outputs::COLUMNS`, a Real
//! parameter or the scene file. Units are those of the table (SI).
//!
//! The serialized FMU state (framed by `src/codec.rs`) is `IITF`, [`STATE_VERSION`] (u32, little
//! endian), the postcard encoding of the instance's restorable part ([`InstanceState`]: state machine, time, inputs,
//! outputs, parameters and scene file, the engine snapshot), then a CRC-32 of everything before it
//! (u32, little endian). A state carries its parameters, so it can be set into a freshly
//! instantiated instance: the simulation is built from them and the snapshot restored into it.

use super::input_motion::{EndSample, InputChannel, InputSegment, Interpolation, StepMotion};
pub use super::states::ModelState;
use super::variables::{self as vars, Indicator, Param, Role, VarType, Variable, N_PARAMS};
use crate::codec::Frame;
use crate::engine::{Simulation, Snapshot, SnapshotData};
use crate::geometry::SegmentSpec;
use crate::inputs::Profile;
use crate::outputs::{Outputs, COLUMNS};
use crate::scene::{FrictionSpec, Scene, Switch, TipSpringSpec, ValidatedScene};
use crate::transfer_block::{self, ChainState, TransferBlock};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// An FMI status with the message to log.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// fmi2Discard: the step could not be completed; the state is the last good one.
    Discard(String),
    /// fmi2Error: the call is rejected and the instance left as it was before the call.
    Error(String),
    /// fmi2Fatal: the instance is unusable.
    Fatal(String),
}

impl Failure {
    /// The message to log.
    pub fn message(&self) -> &str {
        match self {
            Failure::Discard(m) | Failure::Error(m) | Failure::Fatal(m) => m,
        }
    }
}

pub type FmiResult<T = ()> = Result<T, Failure>;

fn err<T>(msg: impl Into<String>) -> FmiResult<T> {
    Err(Failure::Error(msg.into()))
}

/// What the master chose before fmi2ExitInitializationMode: the parameters and the experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    /// Real parameter values, indexed by [`Param`] (start values until set).
    pub params: Vec<f64>,
    /// Whether the master set each parameter (only those override the scene file).
    pub params_set: Vec<bool>,
    /// The `scene_file` parameter.
    pub scene_file: String,
    /// Start time of the experiment \[s\].
    pub start_time: f64,
    /// Stop time of the experiment \[s\], if defined.
    pub stop_time: Option<f64>,
}

impl Default for Setup {
    fn default() -> Self {
        let mut params = vec![0.0; N_PARAMS];
        for v in vars::VARIABLES {
            if let Role::Param(p) = v.role {
                params[p as usize] = v.start;
            }
        }
        Setup {
            params,
            params_set: vec![false; N_PARAMS],
            scene_file: String::new(),
            start_time: 0.0,
            stop_time: None,
        }
    }
}

/// Everything of an instance that fmi2GetFMUstate saves and fmi2SetFMUstate restores.
#[derive(Debug, Clone)]
pub struct InstanceState {
    pub model_state: ModelState,
    pub time: f64,
    pub last_successful_time: f64,
    pub inputs: [InputChannel; 2],
    pub outputs: Outputs,
    pub setup: Setup,
    pub snapshot: Option<Snapshot>,
    /// The transfer block's state (`model = transfer_block`).
    pub block: Option<ChainState>,
}

/// A running FMU instance.
pub struct Instance {
    pub name: String,
    pub resources: Option<PathBuf>,
    pub model_state: ModelState,
    pub setup: Setup,
    /// Current communication point \[s\].
    pub time: f64,
    /// The input channels, indexed by [`InputId`](super::variables::InputId).
    pub inputs: [InputChannel; 2],
    pub sim: Option<Simulation>,
    /// The reduced model, when `model = transfer_block` (then `sim` is None).
    pub block: Option<TransferBlock>,
    /// The scene's stability index β (the `stability_index` output, the transfer block's; 0 before
    /// initialisation and where no block can be made of the scene).
    pub stability_index: f64,
    pub outputs: Outputs,
    /// [`Outputs::values`] of `outputs`, in the order of `outputs::COLUMNS`.
    output_values: Vec<f64>,
    /// Last time a step completed, for fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub last_successful_time: f64,
    /// Why the last fmi2DoStep returned fmi2Discard (repeated when a call is refused after it).
    pub last_discard: Option<String>,
    /// The simulation's snapshot at the start of the current step (restored when the step
    /// fails), kept between steps for its storage.
    step_start: Option<Snapshot>,
}

impl Instance {
    pub fn new(name: String, resources: Option<PathBuf>) -> Self {
        let outputs = Outputs::default();
        Instance {
            name,
            resources,
            model_state: ModelState::Instantiated,
            setup: Setup::default(),
            time: 0.0,
            inputs: [InputChannel::default(); 2],
            sim: None,
            block: None,
            stability_index: 0.0,
            output_values: outputs.values(),
            outputs,
            last_successful_time: 0.0,
            last_discard: None,
            step_start: None,
        }
    }

    /// Back to the freshly instantiated state (fmi2Reset).
    pub fn reset(&mut self) {
        let (name, resources) = (std::mem::take(&mut self.name), self.resources.take());
        *self = Instance::new(name, resources);
    }

    /// Whether the master set the rtol parameter.
    pub fn rtol_was_set(&self) -> bool {
        self.setup.params_set[Param::Rtol as usize]
    }

    /// The table entry of `vr` if it has type `t`.
    fn variable(vr: u32, t: VarType) -> FmiResult<&'static Variable> {
        vars::by_vr(vr).filter(|v| v.var_type == t).ok_or_else(|| {
            let name = match t {
                VarType::Real => "Real",
                VarType::Integer => "Integer",
                VarType::String => "String",
                VarType::Enumeration(_) => "Enumeration",
            };
            Failure::Error(format!("unknown {name} value reference {vr}"))
        })
    }

    fn fixed_parameter_check(&self, var: &Variable) -> FmiResult {
        if matches!(
            self.model_state,
            ModelState::Instantiated | ModelState::InitializationMode
        ) {
            Ok(())
        } else {
            err(format!(
                "parameter {} is fixed and can only be set before fmi2ExitInitializationMode",
                var.name
            ))
        }
    }

    /// The value of an output column.
    fn column_value(&self, var: &Variable) -> FmiResult<f64> {
        vars::column(var)
            .and_then(|k| self.output_values.get(k).copied())
            .ok_or_else(|| Failure::Fatal(format!("output {} has no column", var.name)))
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> FmiResult {
        let var = Self::variable(vr, VarType::Real)?;
        if !value.is_finite() {
            return err(format!("{} = {value} is not finite", var.name));
        }
        match var.role {
            Role::Output | Role::Indicator(_) | Role::SceneFile => {
                err(format!("{} is an output and cannot be set", var.name))
            }
            Role::Param(p) => {
                self.fixed_parameter_check(var)?;
                match p {
                    Param::InputSmoothing if value <= 0.0 => {
                        return err(format!("{} = {value} s must be > 0", var.name))
                    }
                    Param::InputBandwidth | Param::InputSpeed if value < 0.0 => {
                        return err(format!("{} = {value} must be >= 0", var.name))
                    }
                    _ => {}
                }
                self.setup.params[p as usize] = value;
                self.setup.params_set[p as usize] = true;
                Ok(())
            }
            Role::Input(i) => {
                let ch = &mut self.inputs[i as usize];
                ch.value = value;
                Ok(())
            }
        }
    }

    pub fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> FmiResult {
        if !(1..=2).contains(&order) {
            return err(format!(
                "derivative order {order} is not supported (1 or 2)"
            ));
        }
        let var = Self::variable(vr, VarType::Real)?;
        let Role::Input(i) = var.role else {
            return err(format!(
                "{} (value reference {vr}) is not an input",
                var.name
            ));
        };
        if !value.is_finite() {
            return err(format!(
                "derivative of order {order} of {} = {value} is not finite",
                var.name
            ));
        }
        self.inputs[i as usize].derivative[(order - 1) as usize] = Some(value);
        Ok(())
    }

    pub fn get_real(&self, vr: u32) -> FmiResult<f64> {
        let var = Self::variable(vr, VarType::Real)?;
        let v = match var.role {
            Role::Input(i) => self.inputs[i as usize].value,
            Role::Output => self.column_value(var)?,
            Role::Indicator(i) => self.indicator(i),
            Role::Param(p) => self.setup.params[p as usize],
            Role::SceneFile => return err(format!("{} is not a Real", var.name)),
        };
        if !v.is_finite() {
            // The chokepoint: nothing non-finite leaves the FMU.
            return err(format!("{} (value reference {vr}) is not finite", var.name));
        }
        Ok(v)
    }

    /// fmi2SetInteger: an Enumeration parameter (the only settable Integer-typed variables).
    pub fn set_integer(&mut self, vr: u32, value: i32) -> FmiResult {
        let var = vars::by_vr(vr)
            .filter(|v| matches!(v.var_type, VarType::Integer | VarType::Enumeration(_)))
            .ok_or_else(|| Failure::Error(format!("unknown Integer value reference {vr}")))?;
        let (VarType::Enumeration(t), Role::Param(p)) = (var.var_type, var.role) else {
            return err(format!("{} is an output and cannot be set", var.name));
        };
        self.fixed_parameter_check(var)?;
        if t.item(value).is_none() {
            return err(format!(
                "{} = {value} is not an item of {}: {}",
                var.name,
                t.name,
                t.listing()
            ));
        }
        self.setup.params[p as usize] = value as f64;
        self.setup.params_set[p as usize] = true;
        Ok(())
    }

    /// The value of an output that describes the model.
    fn indicator(&self, i: Indicator) -> f64 {
        match i {
            Indicator::WhipFlag => {
                let whipped = self.block.as_ref().is_some_and(|b| b.state.whipped);
                f64::from(u8::from(whipped))
            }
            Indicator::StabilityIndex => self.stability_index,
        }
    }

    /// Whether `model = transfer_block`.
    fn uses_block(&self) -> bool {
        self.param(Param::Model) as i32 == vars::MODEL_TRANSFER_BLOCK
    }

    /// A parameter's current value.
    fn param(&self, p: Param) -> f64 {
        self.setup.params[p as usize]
    }

    /// What the inputs mean within a step (`input_interpolation`).
    fn interpolation(&self) -> Interpolation {
        if self.param(Param::InputInterpolation) as i32 == vars::INTERPOLATION_EXTRAPOLATE {
            Interpolation::Extrapolate
        } else {
            Interpolation::Hold
        }
    }

    pub fn get_integer(&self, vr: u32) -> FmiResult<i32> {
        let var = vars::by_vr(vr)
            .filter(|v| matches!(v.var_type, VarType::Integer | VarType::Enumeration(_)))
            .ok_or_else(|| Failure::Error(format!("unknown Integer value reference {vr}")))?;
        let v = match var.role {
            Role::Param(p) => return Ok(self.param(p) as i32),
            Role::Indicator(i) => self.indicator(i),
            _ => self.column_value(var)?,
        };
        if !(v.is_finite() && v.abs() <= i32::MAX as f64) {
            return err(format!("{} = {v} is not an fmi2Integer", var.name));
        }
        Ok(v as i32)
    }

    pub fn get_string(&self, vr: u32) -> FmiResult<&str> {
        let var = Self::variable(vr, VarType::String)?;
        match var.role {
            Role::SceneFile => Ok(&self.setup.scene_file),
            _ => err(format!("{} has no String value", var.name)),
        }
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> FmiResult {
        let var = Self::variable(vr, VarType::String)?;
        self.fixed_parameter_check(var)?;
        self.setup.scene_file = value.to_owned();
        Ok(())
    }

    /// Loads the scene, applies the parameters the master set, builds the simulation and brings
    /// it to static equilibrium (fmi2ExitInitializationMode). On failure the instance is as it
    /// was (still in initialization mode, the parameters can be corrected).
    pub fn initialize(&mut self) -> FmiResult {
        let mut scene = self.load_scene()?;
        self.apply_overrides(&mut scene)?;
        // quasi_static auto: decided from the declared input bandwidth and speed, standing in for
        // the scene's own input profiles in the criterion (docs/quasi_static.md).
        let bandwidth = self.param(Param::InputBandwidth);
        let declared = bandwidth > 0.0 && scene.fidelity.quasi_static == Switch::Auto;
        if declared {
            let speed = self.param(Param::InputSpeed);
            scene.inputs.translation = if speed > 0.0 {
                Profile::Sine {
                    amplitude: speed / (std::f64::consts::TAU * bandwidth),
                    frequency: bandwidth,
                    start_time: 0.0,
                }
            } else {
                Profile::Zero {}
            };
            scene.inputs.rotation = Profile::Sine {
                amplitude: 1.0,
                frequency: bandwidth,
                start_time: 0.0,
            };
        }
        let valid = scene
            .validate()
            .map_err(|e| Failure::Error(format!("scene: {e}")))?;
        let start = self.setup.start_time;
        // The stability index is the block's, for both models (0 where no block can be made).
        let block = TransferBlock::from_scene(&valid, &self.corrections(&valid));
        let beta = block.as_ref().map_or(0.0, |b| b.stability_index());
        if self.uses_block() {
            let block = block.map_err(Failure::Error)?;
            let outputs = block.outputs(start).map_err(Failure::Error)?;
            self.begin(outputs, beta);
            self.block = Some(block);
            self.sim = None;
            return Ok(());
        }
        let motion = Box::new(StepMotion {
            translation: InputSegment::hold(0.0, 0.0),
            rotation: InputSegment::hold(0.0, 0.0),
        });
        let sim = if declared {
            Simulation::with_scene_motion(&valid, motion)
        } else {
            Simulation::with_motion(&valid, motion)
        };
        let mut sim = sim.map_err(|e| Failure::Error(e.to_string()))?;
        let outputs = sim.outputs().map_err(|e| Failure::Error(e.to_string()))?;
        self.begin(outputs, beta);
        self.sim = Some(sim);
        self.block = None;
        Ok(())
    }

    /// The instance at the start time with the model's first outputs and stability index `beta`.
    fn begin(&mut self, mut outputs: Outputs, beta: f64) {
        let start = self.setup.start_time;
        outputs.time = start;
        self.time = start;
        self.set_outputs(outputs);
        for ch in &mut self.inputs {
            ch.start(start);
        }
        self.stability_index = beta;
        self.last_successful_time = start;
    }

    /// The identified corrections of each bend of the scene, from the table in `resources/`
    /// (compiled in when the master gives no resources folder).
    fn corrections(&self, scene: &ValidatedScene) -> Vec<transfer_block::Corrections> {
        let table = self
            .resources
            .as_ref()
            .map(|r| r.join(transfer_block::table::FILE_NAME))
            .filter(|p| p.exists())
            .and_then(|p| transfer_block::table::Table::from_file(&p).ok())
            .unwrap_or_else(transfer_block::table::Table::built_in);
        table.corrections_for(scene)
    }

    /// Which stepper runs and, for `quasi_static = auto` with a declared bandwidth, the numbers
    /// of the criterion (logged at fmi2ExitInitializationMode).
    pub fn mode_summary(&self) -> String {
        if let Some(b) = &self.block {
            return format!(
                "model transfer_block: a chain of {} bend block(s), quasi-static, stability index {:.3}",
                b.chain.blocks.len(),
                b.stability_index()
            );
        }
        let Some(sim) = &self.sim else {
            return "not initialised".into();
        };
        let mode = if sim.quasi_static() {
            "quasi-static"
        } else {
            "dynamic"
        };
        let planar = if sim.model().plane_of_motion().is_some() {
            ", planar model"
        } else {
            ""
        };
        match sim.quasi_static_criterion() {
            Some(c) => format!(
                "{mode}{planar} (quasi_static auto: input_bandwidth {} Hz, lowest natural frequency {:.4} Hz, quasi-static when input_bandwidth <= f1/{}; input inertia / tip preload {:.2e}{})",
                c.f_input,
                c.f1,
                crate::model::natural_frequency::FREQUENCY_RATIO,
                c.inertia_ratio,
                if c.dissipative { "" } else { "; nothing dissipates: dynamic" }
            ),
            None => format!("{mode}{planar}"),
        }
    }

    fn set_outputs(&mut self, outputs: Outputs) {
        self.outputs = outputs;
        self.output_values.clear();
        self.output_values.extend_from_slice(&outputs.value_array());
    }

    fn load_scene(&self) -> FmiResult<Scene> {
        let name = if self.setup.scene_file.is_empty() {
            "default_scene.json"
        } else {
            self.setup.scene_file.as_str()
        };
        let path = PathBuf::from(name);
        let path = if path.is_absolute() {
            path
        } else {
            match &self.resources {
                Some(r) => r.join(path),
                None if self.setup.scene_file.is_empty() => {
                    return Scene::from_json_str(crate::scene::DEFAULT_SCENE_JSON)
                        .map_err(|e| Failure::Error(format!("default scene: {e}")))
                }
                None => path,
            }
        };
        if self.setup.scene_file.is_empty() && !path.exists() {
            // No resources folder given by the master: the default scene is compiled in.
            return Scene::from_json_str(crate::scene::DEFAULT_SCENE_JSON)
                .map_err(|e| Failure::Error(format!("default scene: {e}")));
        }
        Scene::from_file(&path)
            .map_err(|e| Failure::Error(format!("scene_file {}: {e}", path.display())))
    }

    /// Applies every parameter the master set to the scene, in table order; one that does not
    /// apply to the scene is an error naming it.
    fn apply_overrides(&self, scene: &mut Scene) -> FmiResult {
        let mut reshaped = false;
        for v in vars::VARIABLES {
            let Role::Param(p) = v.role else { continue };
            if !self.setup.params_set[p as usize] {
                continue;
            }
            apply_param(scene, p, self.setup.params[p as usize])
                .map_err(|m| Failure::Error(format!("parameter {} {m}", v.name)))?;
            reshaped |= matches!(
                p,
                Param::WireLength
                    | Param::BendRadius
                    | Param::BendAngle
                    | Param::EntryLength
                    | Param::ExitLength
            );
        }
        if reshaped && !self.setup.params_set[Param::WireLength as usize] {
            // The default rule: the tip 50 mm into the exit straight (§4.3.1).
            if let Some(
                [SegmentSpec::Line { length: entry }, SegmentSpec::Arc { radius, angle, .. }, _],
            ) = scene.tube.as_ref().map(|t| &t.segments[..])
            {
                scene.wire.length = entry + radius * angle + 0.05 - scene.wire.proximal_arclength;
            }
        }
        if reshaped {
            // A new geometry gets a new mesh: l_e/R_min ≤ 0.15 (§4.2.1).
            scene.wire.element_lengths = None;
            scene.wire.elements = None;
        }
        Ok(())
    }

    /// fmi2DoStep: advances exactly to t + h with the engine's adaptive sub-steps.
    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        if !(h > 0.0 && h.is_finite()) {
            return err(format!("communication step size {h} must be > 0"));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if (t - self.time).abs() > tol {
            return err(format!(
                "communication point {t} s does not match the instance's time {} s",
                self.time
            ));
        }
        let (mode, tau) = (self.interpolation(), self.param(Param::InputSmoothing));
        let (t0, t1) = (self.time, self.time + h);
        let [x, theta] = &self.inputs;
        let motion = StepMotion {
            translation: x.segment(t0, h, mode, tau),
            rotation: theta.segment(t0, h, mode, tau),
        };
        if let Some(block) = self.block.as_mut() {
            // The path at the step's end, sampled once for the block's last substep and the input
            // channels.
            let end = [
                motion.translation.sample_with_parts(t1),
                motion.rotation.sample_with_parts(t1),
            ];
            let input = |s: f64| {
                let t = t0 + s;
                if t.to_bits() == t1.to_bits() {
                    (end[0].0.position, end[1].0.position)
                } else {
                    (
                        motion.translation.sample(t).position,
                        motion.rotation.sample(t).position,
                    )
                }
            };
            // A failed step leaves the block exactly at the start of the step.
            return match block.step(h, t1, input) {
                Ok(out) => {
                    self.complete_step(out, &motion, t1, Some(end));
                    Ok(())
                }
                Err(e) => {
                    let m = format!("step from t = {t0} s to {t1} s failed: {e}");
                    self.last_discard = Some(m.clone());
                    Err(Failure::Discard(m))
                }
            };
        }
        let Some(sim) = self.sim.as_mut() else {
            return Err(Failure::Fatal(
                "no simulation (instance not initialised)".into(),
            ));
        };
        // The engine runs on its own clock from 0; the FMU's start time is an offset.
        let offset = self.setup.start_time;
        let shift = |s: InputSegment| InputSegment {
            t0: s.t0 - offset,
            ..s
        };
        sim.set_motion(Box::new(StepMotion {
            translation: shift(motion.translation),
            rotation: shift(motion.rotation),
        }));
        // A failed step leaves the instance exactly at the start of the step.
        let mut start = sim.snapshot_reusing(self.step_start.take());
        let result = sim
            .advance_to(t1 - offset)
            .map_err(|e| format!("step from t = {t0} s to {t1} s failed: {e}"))
            .and_then(|()| {
                sim.outputs()
                    .map_err(|e| format!("outputs at t = {t1} s: {e}"))
            });
        if result.is_err() {
            let _ = sim.restore(&start);
        }
        start.release_tangents();
        self.step_start = Some(start);
        let mut out = match result {
            Ok(o) => o,
            Err(m) => {
                self.last_discard = Some(m.clone());
                return Err(Failure::Discard(m));
            }
        };
        out.time = t1;
        self.complete_step(out, &motion, t1, None);
        Ok(())
    }

    /// A completed step to `t1`: its outputs, and the input channels moved along `motion`.
    /// `end`: the paths sampled at `t1` when that was done already.
    fn complete_step(
        &mut self,
        out: Outputs,
        motion: &StepMotion,
        t1: f64,
        end: Option<[EndSample; 2]>,
    ) {
        self.set_outputs(out);
        let [x, theta] = end.unwrap_or_else(|| {
            [
                motion.translation.sample_with_parts(t1),
                motion.rotation.sample_with_parts(t1),
            ]
        });
        self.inputs[0].advance_to_sample(&motion.translation, x);
        self.inputs[1].advance_to_sample(&motion.rotation, theta);
        self.time = t1;
        self.last_successful_time = t1;
        self.last_discard = None;
    }

    /// The restorable part of the instance (fmi2GetFMUstate).
    pub fn save(&self) -> InstanceState {
        InstanceState {
            model_state: self.model_state,
            time: self.time,
            last_successful_time: self.last_successful_time,
            inputs: self.inputs,
            outputs: self.outputs,
            setup: self.setup.clone(),
            snapshot: self.sim.as_ref().map(|s| s.snapshot()),
            block: self.block.as_ref().map(|b| b.state.clone()),
        }
    }

    /// An instance of `setup` initialised aside (a failure leaves this one as it was), for
    /// restoring a state whose `what` ("simulation", "transfer block") cannot go into this one.
    fn rebuilt(&self, setup: &Setup, what: &str) -> FmiResult<Instance> {
        let mut fresh = Instance::new(self.name.clone(), self.resources.clone());
        fresh.setup = setup.clone();
        fresh.initialize().map_err(|e| {
            Failure::Error(format!(
                "the state's {what} cannot be rebuilt here: {}",
                e.message()
            ))
        })?;
        Ok(fresh)
    }

    /// The state machine, time, inputs and outputs of a restored state.
    fn adopt(&mut self, st: &InstanceState) {
        self.model_state = st.model_state;
        self.time = st.time;
        self.last_successful_time = st.last_successful_time;
        self.inputs = st.inputs;
        self.set_outputs(st.outputs);
        self.last_discard = None;
    }

    /// fmi2SetFMUstate. A state that holds a simulation is restored into this instance's
    /// simulation when both were set up alike; otherwise (a freshly instantiated instance, or other
    /// parameters) the simulation of the saved setup is built first, from this instance's
    /// resources, and the snapshot restored into it.
    pub fn restore(&mut self, st: &InstanceState) -> FmiResult {
        if let Some(bs) = &st.block {
            let same_setup = self.setup == st.setup;
            let mut beta = self.stability_index;
            let mut block = match self.block.clone() {
                Some(b) if same_setup => b,
                _ => {
                    let mut fresh = self.rebuilt(&st.setup, "transfer block")?;
                    beta = fresh.stability_index;
                    fresh.block.take().ok_or_else(|| {
                        Failure::Error(
                            "the state's setup does not select model transfer_block".into(),
                        )
                    })?
                }
            };
            if bs.sigma.len() != block.chain.element_count() {
                return err(format!(
                    "the state's transfer block has {} friction elements, this one {}",
                    bs.sigma.len(),
                    block.chain.element_count()
                ));
            }
            block.state = bs.clone();
            self.stability_index = beta;
            self.setup = st.setup.clone();
            self.block = Some(block);
            self.sim = None;
            self.adopt(st);
            return Ok(());
        }
        match &st.snapshot {
            Some(snap) => {
                let same_setup = self.setup == st.setup;
                match self.sim.as_mut() {
                    Some(sim) if same_setup => sim
                        .restore(snap)
                        .map_err(|e| Failure::Error(e.to_string()))?,
                    _ => {
                        let mut fresh = self.rebuilt(&st.setup, "simulation")?;
                        let mut sim = fresh.sim.take().ok_or_else(|| {
                            Failure::Error("the state's setup selects model transfer_block".into())
                        })?;
                        sim.restore(snap)
                            .map_err(|e| Failure::Error(e.to_string()))?;
                        self.stability_index = fresh.stability_index;
                        self.setup = st.setup.clone();
                        self.sim = Some(sim);
                        self.block = None;
                    }
                }
            }
            None => {
                self.setup = st.setup.clone();
                self.sim = None;
                self.block = None;
            }
        }
        self.adopt(st);
        Ok(())
    }
}

/// Sets parameter `p` to `v` in the scene; Err(why) when it does not apply to the scene.
fn apply_param(scene: &mut Scene, p: Param, v: f64) -> Result<(), &'static str> {
    use Param::*;
    const NO_TUBE: &str = "does not apply: the scene has no tube";
    match p {
        Mu => scene.contact.mu = v,
        CV => scene.contact.c_v = v,
        Friction => {
            scene.contact.friction = match v as i32 {
                vars::FRICTION_COULOMB => FrictionSpec::Coulomb,
                _ => FrictionSpec::Regularised,
            }
        }
        WallStiffness => scene.tube.as_mut().ok_or(NO_TUBE)?.wall_stiffness = v,
        WallDamping => scene.tube.as_mut().ok_or(NO_TUBE)?.wall_damping = v,
        TubeInnerRadius => scene.tube.as_mut().ok_or(NO_TUBE)?.inner_radius = v,
        WireDiameter => scene.wire.diameter = v,
        WireLength => scene.wire.length = v,
        YoungsModulus | ShearModulus | Density => {
            let w = &mut scene.wire;
            if w.youngs_modulus.is_none() {
                return Err(
                    "does not apply: the scene gives EA, EI, GJ and mass per length directly",
                );
            }
            let field = match p {
                YoungsModulus => &mut w.youngs_modulus,
                ShearModulus => &mut w.shear_modulus,
                _ => &mut w.density,
            };
            *field = Some(v);
        }
        AnisotropyP => scene.wire.anisotropy_p = v,
        PrecurvatureRadius => scene.wire.precurvature_radius = (v != 0.0).then_some(v),
        BendRadius | BendAngle | EntryLength | ExitLength => {
            let segs = scene.tube.as_mut().map(|t| &mut t.segments[..]);
            let Some(
                [SegmentSpec::Line { length: entry }, SegmentSpec::Arc { radius, angle, .. }, SegmentSpec::Line { length: exit }],
            ) = segs
            else {
                return Err("applies only to a single-bend tube (line, arc, line); this scene's tube is different");
            };
            *match p {
                BendRadius => radius,
                BendAngle => angle,
                EntryLength => entry,
                _ => exit,
            } = v;
        }
        SpringStiffness => {
            scene.tip.spring = (v != 0.0).then(|| TipSpringSpec {
                stiffness: v,
                initial_extension: scene.tip.spring.map_or(0.0, |s| s.initial_extension),
            });
        }
        SpringExtension => {
            scene
                .tip
                .spring
                .as_mut()
                .ok_or("does not apply: the scene has no tip spring (set spring_stiffness > 0)")?
                .initial_extension = v
        }
        TipMass => scene.tip.mass = v,
        TipJx => scene.tip.inertia[0] = v,
        TipJy => scene.tip.inertia[1] = v,
        TipJz => scene.tip.inertia[2] = v,
        PlatformA => scene.platform.a = v,
        PlatformB => scene.platform.b = v,
        Rtol => scene.solver.rtol = v,
        QuasiStatic | Planar | BroadPhase | JacobianReuse => {
            let switch = match v as i32 {
                vars::FIDELITY_ON => Switch::On,
                vars::FIDELITY_OFF => Switch::Off,
                _ => Switch::Auto,
            };
            let f = &mut scene.fidelity;
            *match p {
                QuasiStatic => &mut f.quasi_static,
                Planar => &mut f.planar,
                BroadPhase => &mut f.broad_phase,
                _ => &mut f.jacobian_reuse,
            } = switch;
        }
        // Read by the instance itself, not by the scene.
        InputInterpolation | InputSmoothing | InputBandwidth | InputSpeed | Model => {}
    }
    Ok(())
}

const STATE_MAGIC: &[u8; 4] = b"IITF";
/// Version of the serialized FMU state layout (the `StateData` struct of this module).
pub const STATE_VERSION: u32 = 6;

/// The framing of the serialized FMU state (`src/codec.rs`).
const STATE_FRAME: Frame = Frame {
    magic: STATE_MAGIC,
    version: STATE_VERSION,
    checksum: true,
    what: "FMU state",
};

/// The serde form of an [`InstanceState`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct StateData {
    model_state: ModelState,
    time: f64,
    last_successful_time: f64,
    inputs: [InputChannel; 2],
    /// [`Outputs::values`], in the order of `outputs::COLUMNS`.
    outputs: Vec<f64>,
    setup: Setup,
    snapshot: Option<SnapshotData>,
    block: Option<ChainState>,
}

impl InstanceState {
    /// The serialized FMU state (layout in the module doc).
    pub fn to_bytes(&self) -> Vec<u8> {
        STATE_FRAME.encode(&StateData {
            model_state: self.model_state,
            time: self.time,
            last_successful_time: self.last_successful_time,
            inputs: self.inputs,
            outputs: self.outputs.values(),
            setup: self.setup.clone(),
            snapshot: self.snapshot.as_ref().map(SnapshotData::from),
            block: self.block.clone(),
        })
    }

    /// Inverse of [`InstanceState::to_bytes`]. The bytes come from the host: anything but a state
    /// this FMU wrote (wrong magic, version or checksum, truncated, malformed or inconsistent
    /// contents) is an error with the reason.
    pub fn from_bytes(b: &[u8]) -> Result<InstanceState, String> {
        let d: StateData = STATE_FRAME.decode(b)?;
        if d.model_state == ModelState::Fatal {
            return Err("serialized FMU state is in the fatal state".into());
        }
        let s = &d.setup;
        if s.params.len() != N_PARAMS || s.params_set.len() != N_PARAMS {
            return Err(format!(
                "serialized FMU state has {} parameters, this FMU has {N_PARAMS}",
                s.params.len()
            ));
        }
        let channel_values = d.inputs.iter().flat_map(|c| c.values());
        let finite = [d.time, d.last_successful_time, s.start_time]
            .into_iter()
            .chain(s.stop_time)
            .chain(s.params.iter().copied())
            .chain(d.outputs.iter().copied())
            .chain(channel_values)
            .chain(d.block.iter().flat_map(|b| b.values()))
            .all(f64::is_finite);
        if !finite {
            return Err("serialized FMU state holds a non-finite value".into());
        }
        let outputs = Outputs::from_values(&d.outputs).ok_or_else(|| {
            format!(
                "serialized FMU state has {} outputs, this FMU has {}",
                d.outputs.len(),
                COLUMNS.len()
            )
        })?;
        let snapshot = d.snapshot.map(Snapshot::try_from).transpose()?;
        if let Some(b) = &d.block {
            b.check()?;
        }
        if snapshot.is_some() && d.block.is_some() {
            return Err("serialized FMU state holds both a simulation and a transfer block".into());
        }
        if snapshot.is_none()
            && d.block.is_none()
            && !matches!(
                d.model_state,
                ModelState::Instantiated | ModelState::InitializationMode | ModelState::Error
            )
        {
            return Err(format!(
                "serialized FMU state in state {} holds no simulation",
                d.model_state.name()
            ));
        }
        Ok(InstanceState {
            model_state: d.model_state,
            time: d.time,
            last_successful_time: d.last_successful_time,
            inputs: d.inputs,
            outputs,
            setup: d.setup,
            snapshot,
            block: d.block,
        })
    }
}
