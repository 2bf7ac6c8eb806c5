//! The child process's side of the stress test: one case driven through the FMU's exported
//! FMI 2.0 functions in-process, as a co-simulation master would (instantiate, set parameters and
//! the `scene_file` string, initialise, then per communication point: set x_in, θ_in (and their
//! derivatives), fmi2DoStep, get every output). It classifies the run and returns a [`RunResult`].
//! A schedule without derivatives samples smooth profiles, so its master sets
//! `input_interpolation = extrapolate` (the FMU's default `hold` would make each sampled value a
//! held step; tests/input_convention.rs covers that convention).
//!
//! What counts as a failure (the property under test: no panic, no NaN ever reaches an output):
//! a panic (fmi2Fatal with "panic" in the log, or a panic of the master itself), any other
//! fmi2Fatal, an fmi2GetReal/GetInteger that fails after a successful step (the FMU's non-finite
//! chokepoint fired: something non-finite got past the engine), a non-finite value, a non-OK status
//! without a log message, and for conservative cases energy created beyond the tolerance (see
//! [`ENERGY_TOLERANCE`]). Stopping with fmi2Discard or fmi2Error and a message is an accepted
//! outcome. The time budget is enforced by the parent process (`harness.rs`).
//!
//! Units: SI (s, m, rad, J).

use super::generator::Case;
use fmi_sys::fmi2::*;
use instrument_in_tube::fmi::instance::{Failure, Instance, ModelState};
use instrument_in_tube::fmi::model_description::GUID;
use instrument_in_tube::fmi::variables::{self as vars, Causality, VarType};
use instrument_in_tube::fmi::*;
use serde::{Deserialize, Serialize};
use std::ffi::CString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::ptr::null_mut;
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

/// Energy balance of a conservative case: E(t) − E(0) − W(t) (E: kinetic + strain + contact +
/// spring + gravity potential; W: work of the prescribed proximal motion) must stay below this
/// fraction of the run's energy scale: the largest, over the run so far, of the mechanical energy
/// content E_kin + E_strain + E_contact + E_spring (gravity's potential has an arbitrary zero),
/// |E − E0| and |W|. The stored energy belongs in the scale: a wire bent into the tube holds
/// 1e-4 J while a slow input may exchange 1e-8 J, and the integrator's error on the stored part is
/// O(rtol). TR-BDF2 is L-stable and dissipates; the axially rigid wire's projection changes the
/// energy by O(tol) (docs/engine.md: 2e-4 elastic, 5e-3 rigid at rtol 1e-5). An instability
/// grows without bound, so 5 % separates "bounded" from "energy created" with a wide margin even
/// at the loosest tolerance the generator draws (rtol 1e-2).
pub const ENERGY_TOLERANCE: f64 = 0.05;
/// Energies below this [J] are round-off (the wire's energies are 1e-6..1e-1 J).
pub const ENERGY_FLOOR: f64 = 1e-12;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outcome {
    /// Every step OK, every output finite (and the energy bounded when checked).
    Completed,
    /// The scene validator (or a parameter check) refused the scene at
    /// fmi2ExitInitializationMode with a message.
    Rejected,
    /// fmi2ExitInitializationMode failed with a message for another reason (e.g. the static
    /// equilibrium did not converge).
    InitError,
    /// fmi2DoStep returned fmi2Discard with a message; the last outputs are still finite.
    Discarded,
    /// fmi2DoStep returned fmi2Error with a message.
    StepError,
    /// A property was violated: panic, fatal, non-finite output, unbounded energy, status
    /// without a message, or the child process died.
    Failed,
    /// Killed at its wall-time budget (the message says how far it got): slow or hung. Listed
    /// with the failures; the issue counts a hang as one.
    OverBudget,
}

impl Outcome {
    /// Failed or over the budget: what the stress test must not see.
    pub fn is_failure(self) -> bool {
        matches!(self, Outcome::Failed | Outcome::OverBudget)
    }
}

/// What a child reports to the parent (one JSON line).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunResult {
    pub name: String,
    pub summary: String,
    pub outcome: Outcome,
    /// The FMU's message for a non-completed run (or the failure's description).
    pub message: String,
    pub steps_done: usize,
    pub steps_planned: usize,
    /// Simulated time reached / planned [s].
    pub t_reached: f64,
    pub t_planned: f64,
    /// Wall time of the whole run in the child and of fmi2ExitInitializationMode alone [s].
    pub wall: f64,
    /// CPU time of the child process [s] (the budget is on this: the machine may be shared).
    pub cpu: f64,
    pub init_wall: f64,
    /// Conservative cases: max (E − E0 − W) / scale over the run.
    pub energy_excess: Option<f64>,
    /// Extra numbers of a special run (the long default-scene run).
    pub notes: Vec<String>,
}

impl RunResult {
    pub fn new(name: String, summary: String, steps_planned: usize, t_planned: f64) -> Self {
        RunResult {
            name,
            summary,
            outcome: Outcome::Completed,
            message: String::new(),
            steps_done: 0,
            steps_planned,
            t_reached: 0.0,
            t_planned,
            wall: 0.0,
            cpu: 0.0,
            init_wall: 0.0,
            energy_excess: None,
            notes: Vec::new(),
        }
    }
    fn fail(&mut self, msg: impl Into<String>) {
        self.outcome = Outcome::Failed;
        self.message = msg.into();
    }
}

/// CPU time (user + system) of a process [s], from /proc/<pid>/stat (Linux; clock ticks of
/// 1/100 s, the kernel's fixed USER_HZ). `which` is a pid or "self".
pub fn process_cpu(which: &str) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{which}/stat")).ok()?;
    let rest = &stat[stat.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Log messages of the FMU (level, text), captured through fmi-sys's logger and the `log` crate.
static LOG: Mutex<Vec<(log::Level, String)>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOG.lock().unwrap().push((r.level(), r.args().to_string()));
    }
    fn flush(&self) {}
}

fn install_logger() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Messages logged since the last call (and forgets them).
fn take_log() -> Vec<String> {
    std::mem::take(&mut *LOG.lock().unwrap())
        .into_iter()
        .map(|(_, m)| m)
        .collect()
}

/// The last message logged that is not an informational event.
fn last_problem(log: &[String]) -> Option<String> {
    log.iter()
        .rev()
        .find(|m| !m.starts_with("fmi2Instantiate: resources"))
        .cloned()
}

/// Every Real output's value reference, in table order.
pub fn output_vrs() -> Vec<u32> {
    vars::VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.var_type == VarType::Real)
        .map(|v| v.vr)
        .collect()
}

fn output_name(vr: u32) -> &'static str {
    vars::by_vr(vr).map_or("?", |v| v.name)
}

/// Streams progress to the parent (so that a run killed over its budget says how far it got).
pub struct Progress {
    last: Instant,
}
impl Progress {
    pub fn new() -> Self {
        Progress {
            last: Instant::now(),
        }
    }
    pub fn report(&mut self, t: f64, steps: usize) {
        if self.last.elapsed().as_secs_f64() > 0.2 {
            println!("STRESS-PROGRESS {t} {steps}");
            let _ = std::io::stdout().flush();
            self.last = Instant::now();
        }
    }
}

/// A thin, checked FMI master over the exported functions.
pub struct Master {
    c: fmi2Component,
    pub outputs: Vec<u32>,
}

impl Master {
    /// fmi2Instantiate with logging on (every category), resources = the repository's scenes/.
    pub fn instantiate(name: &str) -> Result<Master, String> {
        install_logger();
        let name = CString::new(name).unwrap();
        let guid = CString::new(GUID).unwrap();
        let res = CString::new(format!("file://{}/scenes/", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let cb = Box::leak(Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        }));
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                res.as_ptr(),
                cb,
                0,
                1,
            )
        };
        if c.is_null() {
            return Err(format!("fmi2Instantiate returned null: {:?}", take_log()));
        }
        Ok(Master {
            c,
            outputs: output_vrs(),
        })
    }

    pub fn setup(&self, tolerance: Option<f64>) -> fmi2Status {
        unsafe {
            fmi2SetupExperiment(
                self.c,
                tolerance.is_some() as i32,
                tolerance.unwrap_or(0.0),
                0.0,
                0,
                0.0,
            )
        }
    }
    pub fn enter_init(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    pub fn set_real(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    pub fn set_integer(&self, vr: u32, v: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &v) }
    }
    /// `input_interpolation = extrapolate`: the master samples a smooth profile without derivatives.
    pub fn extrapolate_inputs(&self) -> fmi2Status {
        self.set_integer(
            vars::VR_INPUT_INTERPOLATION,
            vars::INTERPOLATION_EXTRAPOLATE,
        )
    }
    pub fn set_string(&self, vr: u32, s: &str) -> fmi2Status {
        let s = CString::new(s).unwrap();
        let p = s.as_ptr();
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }
    /// Sets the first and second derivatives of x_in and θ_in.
    pub fn set_derivatives(&self, dx: [f64; 2], dtheta: [f64; 2]) -> fmi2Status {
        let vrs = [
            vars::VR_X_IN,
            vars::VR_X_IN,
            vars::VR_THETA_IN,
            vars::VR_THETA_IN,
        ];
        let orders = [1, 2, 1, 2];
        let vals = [dx[0], dx[1], dtheta[0], dtheta[1]];
        unsafe {
            fmi2SetRealInputDerivatives(self.c, vrs.as_ptr(), 4, orders.as_ptr(), vals.as_ptr())
        }
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    /// Every Real output and contact_count, or the failing status.
    pub fn get_outputs(&self) -> Result<(Vec<f64>, i32), fmi2Status> {
        let mut out = vec![0.0; self.outputs.len()];
        let s = unsafe {
            fmi2GetReal(
                self.c,
                self.outputs.as_ptr(),
                self.outputs.len(),
                out.as_mut_ptr(),
            )
        };
        if s != fmi2Status_fmi2OK {
            return Err(s);
        }
        let mut n = 0;
        let s = unsafe { fmi2GetInteger(self.c, &vars::VR_CONTACT_COUNT, 1, &mut n) };
        if s != fmi2Status_fmi2OK {
            return Err(s);
        }
        Ok((out, n))
    }
    /// Checks that every output is readable and finite; Err describes the first that is not.
    pub fn check_outputs(&self, at: &str) -> Result<Vec<f64>, String> {
        match self.get_outputs() {
            Err(s) => Err(format!(
                "fmi2GetReal/GetInteger returned status {s} {at}: {}",
                take_log().join(" | ")
            )),
            Ok((out, n)) => {
                if let Some((k, v)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(format!(
                        "output {} = {v} {at}",
                        output_name(self.outputs[k])
                    ));
                }
                if n < 0 {
                    return Err(format!("contact_count = {n} {at}"));
                }
                Ok(out)
            }
        }
    }
}

impl Drop for Master {
    fn drop(&mut self) {
        unsafe {
            fmi2Terminate(self.c);
            fmi2FreeInstance(self.c);
        }
    }
}

fn status_name(s: fmi2Status) -> &'static str {
    match s {
        0 => "fmi2OK",
        1 => "fmi2Warning",
        2 => "fmi2Discard",
        3 => "fmi2Error",
        4 => "fmi2Fatal",
        5 => "fmi2Pending",
        _ => "unknown status",
    }
}

/// Classifies a non-OK status of fmi2DoStep (or initialisation) with its log.
fn classify(r: &mut RunResult, what: &str, s: fmi2Status, log: &[String], accepted: Outcome) {
    let Some(msg) = last_problem(log) else {
        r.fail(format!(
            "{what} returned {} without a log message",
            status_name(s)
        ));
        return;
    };
    if s == fmi2Status_fmi2Fatal {
        let kind = if msg.contains("panic") {
            "PANIC"
        } else {
            "fatal"
        };
        r.fail(format!("{what}: {kind}: {} — {msg}", status_name(s)));
        return;
    }
    if s != fmi2Status_fmi2Discard && s != fmi2Status_fmi2Error {
        r.fail(format!(
            "{what}: unexpected status {} — {msg}",
            status_name(s)
        ));
        return;
    }
    r.outcome = accepted;
    r.message = msg;
}

/// The scene file of a case, written to `dir`.
pub fn write_scene(case: &Case, dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(format!("seed_{}.json", case.seed));
    std::fs::write(&path, serde_json::to_string_pretty(&case.scene).unwrap()).unwrap();
    path
}

/// The inputs a master sets at communication point t: ([x, ẋ, ẍ], [θ, θ̇, θ̈]).
fn inputs_at(case: &Case, t: f64) -> ([f64; 3], [f64; 3]) {
    (
        case.schedule.translation.eval(t),
        case.schedule.rotation.eval(t),
    )
}

/// Runs one case through the C API. `scene_path` is the absolute path of its scene file.
pub fn run_case(case: &Case, scene_path: &Path) -> RunResult {
    let start = Instant::now();
    let sched = &case.schedule;
    let mut r = RunResult::new(
        format!("seed {}", case.seed),
        case.summary.clone(),
        sched.steps.len(),
        sched.duration(),
    );
    let m = match Master::instantiate(&format!("stress{}", case.seed)) {
        Ok(m) => m,
        Err(e) => {
            r.fail(e);
            return r;
        }
    };
    let mut steps_outputs: Vec<Vec<f64>> = Vec::new();
    let ok = fmi2Status_fmi2OK;
    // Initialisation: anything but OK here is a misuse of ours, hence a failure.
    let init_calls = [
        ("fmi2SetupExperiment", m.setup(case.tolerance)),
        ("fmi2EnterInitializationMode", m.enter_init()),
        (
            "fmi2SetString(scene_file)",
            m.set_string(vars::VR_SCENE_FILE, scene_path.to_str().unwrap()),
        ),
        (
            "fmi2SetInteger(input_interpolation)",
            if sched.derivatives {
                ok
            } else {
                m.extrapolate_inputs()
            },
        ),
    ];
    for (what, s) in init_calls {
        if s != ok {
            r.fail(format!(
                "{what} returned {}: {:?}",
                status_name(s),
                take_log()
            ));
            return r;
        }
    }
    for &(vr, v) in &case.params {
        let s = m.set_real(vr, v);
        if s != ok {
            r.fail(format!(
                "fmi2SetReal({}) returned {}: {:?}",
                output_name(vr),
                status_name(s),
                take_log()
            ));
            return r;
        }
    }
    let t_init = Instant::now();
    let s = m.exit_init();
    r.init_wall = t_init.elapsed().as_secs_f64();
    let log = take_log();
    if s != ok {
        // "scene: …" is the validator's message, "scene_file …" the parser's (docs/scene.md).
        let rejected = last_problem(&log)
            .is_some_and(|msg| msg.contains(": scene: ") || msg.contains(": scene_file "));
        let accepted = if rejected {
            Outcome::Rejected
        } else {
            Outcome::InitError
        };
        classify(&mut r, "fmi2ExitInitializationMode", s, &log, accepted);
        r.wall = start.elapsed().as_secs_f64();
        return r;
    }
    println!("\nSTRESS-INITIALISED");
    if let Err(e) = m.check_outputs("after initialisation") {
        r.fail(e);
        r.wall = start.elapsed().as_secs_f64();
        return r;
    }
    let mut progress = Progress::new();
    let mut t = 0.0;
    for (k, &h) in sched.steps.iter().enumerate() {
        let (x, th) = inputs_at(case, t);
        for (vr, v) in [(vars::VR_X_IN, x[0]), (vars::VR_THETA_IN, th[0])] {
            let s = m.set_real(vr, v);
            if s != ok {
                r.fail(format!("fmi2SetReal(input) returned {}", status_name(s)));
                break;
            }
        }
        if sched.derivatives {
            let s = m.set_derivatives([x[1], x[2]], [th[1], th[2]]);
            if s != ok {
                r.fail(format!(
                    "fmi2SetRealInputDerivatives returned {}: {:?}",
                    status_name(s),
                    take_log()
                ));
            }
        }
        if r.outcome == Outcome::Failed {
            break;
        }
        let s = m.do_step(t, h);
        let log = take_log();
        if s != ok {
            let accepted = if s == fmi2Status_fmi2Discard {
                Outcome::Discarded
            } else {
                Outcome::StepError
            };
            classify(
                &mut r,
                &format!("fmi2DoStep #{k} at t = {t} s, h = {h:e} s"),
                s,
                &log,
                accepted,
            );
            if r.outcome == Outcome::Discarded {
                // The instance must still hold finite outputs (those of the last good step).
                if let Err(e) = m.check_outputs("after the discarded step") {
                    r.fail(e);
                }
            }
            break;
        }
        t += h;
        match m.check_outputs(&format!("after step #{k} (t = {t} s)")) {
            Ok(out) => steps_outputs.push(out),
            Err(e) => {
                r.fail(e);
                break;
            }
        }
        r.steps_done = k + 1;
        r.t_reached = t;
        progress.report(t, k + 1);
    }
    drop(m);
    if case.conservative && r.outcome != Outcome::Failed && r.steps_done > 0 {
        energy_twin(case, scene_path, &steps_outputs, &mut r);
    }
    r.wall = start.elapsed().as_secs_f64();
    r
}

/// The energy check of a conservative case. The FMU has no energy output, so the same case is
/// run a second time on the Rust side of the same boundary (`fmi::instance::Instance`, the object
/// behind every exported function, with the same calls in the same order), whose simulation gives
/// the mechanical energy and the proximal work. Its outputs must equal the C run's bit for bit
/// (so the energy belongs to that trajectory); then E(t) − E(0) − W(t) ≤ tol·scale at every step.
/// The largest E − E0 − W of an energy run, as a fraction of its energy scale [J], and when [s].
#[derive(Debug, Clone, Copy)]
struct EnergyExcess {
    worst: f64,
    scale: f64,
    worst_at: f64,
}

/// The rtol a case runs at: an FMU parameter, else fmi2SetupExperiment's tolerance, else the
/// scene's own, else the default 1e-4.
fn effective_rtol(case: &Case) -> f64 {
    case.params
        .iter()
        .rev()
        .find(|(vr, _)| *vr == vars::VR_RTOL)
        .map(|p| p.1)
        .or(case.tolerance)
        .or_else(|| case.scene["solver"]["rtol"].as_f64())
        .unwrap_or(1e-4)
}

/// The energy check of a conservative case. The FMU has no energy output, so the same case is
/// run a second time on the Rust side of the same boundary (`fmi::instance::Instance`, the object
/// behind every exported function, with the same calls in the same order), whose simulation gives
/// the mechanical energy and the proximal work. Its outputs must equal the C run's bit for bit
/// (so the energy belongs to that trajectory); then E(t) − E(0) − W(t) ≤ tol·scale at every step.
///
/// Above the tolerance, the case is run again at rtol/10 and rtol/100: an integration error
/// (TR-BDF2's local error control bounds the state, not the energy; an input jump of hundreds of
/// m/s puts tens of joules through the proximal node in microseconds) shrinks with the tolerance,
/// energy created by an instability or a non-conservative model does not. The case passes when
/// the excess falls by at least half per decade and ends below the tolerance (a note records the
/// sequence); otherwise it fails with the sequence in the message.
fn energy_twin(case: &Case, scene_path: &Path, c_outputs: &[Vec<f64>], r: &mut RunResult) {
    let steps = c_outputs.len();
    let first = match energy_run(case, scene_path, Some(c_outputs), steps, 1.0) {
        Ok(e) => e,
        Err(m) => return r.fail(format!("energy twin: {m}")),
    };
    r.energy_excess = Some(first.worst);
    if first.worst <= ENERGY_TOLERANCE {
        return;
    }
    let rtol = effective_rtol(case);
    let mut seq = vec![(rtol, first.worst)];
    for factor in [0.1, 0.01] {
        match energy_run(case, scene_path, None, steps, factor) {
            Ok(e) => seq.push((rtol * factor, e.worst)),
            Err(m) => return r.fail(format!("energy twin at rtol {:.0e}: {m}", rtol * factor)),
        }
    }
    let shrinks = seq.windows(2).all(|w| w[1].1 <= 0.5 * w[0].1);
    let listed = seq
        .iter()
        .map(|(t, e)| format!("{e:.3} at rtol {t:.0e}"))
        .collect::<Vec<_>>()
        .join(", ");
    if shrinks && seq[seq.len() - 1].1 <= ENERGY_TOLERANCE {
        r.notes.push(format!(
            "energy error converges with the tolerance (integration error, not energy created): E − E0 − W = {listed} of the energy scale {:.3e} J",
            first.scale
        ));
    } else {
        r.fail(format!(
            "energy grew: E − E0 − W reached {:.3} of the energy scale {:.3e} J at t = {} s (tolerance {ENERGY_TOLERANCE}) and does not converge with the tolerance: {listed}",
            first.worst, first.scale, first.worst_at
        ));
    }
}

fn energy_run(
    case: &Case,
    scene_path: &Path,
    c_outputs: Option<&[Vec<f64>]>,
    steps: usize,
    rtol_factor: f64,
) -> Result<EnergyExcess, String> {
    let sched = &case.schedule;
    let mut inst = Instance::new(
        "twin".into(),
        Some(PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes"
        ))),
    );
    if let Some(tol) = case.tolerance {
        if !inst.rtol_was_set() {
            inst.set_real(vars::VR_RTOL, tol).unwrap();
        }
    }
    inst.model_state = ModelState::InitializationMode;
    inst.set_string(vars::VR_SCENE_FILE, scene_path.to_str().unwrap())
        .unwrap();
    if !sched.derivatives {
        inst.set_integer(
            vars::VR_INPUT_INTERPOLATION,
            vars::INTERPOLATION_EXTRAPOLATE,
        )
        .unwrap();
    }
    for &(vr, v) in &case.params {
        inst.set_real(vr, v).unwrap();
    }
    if rtol_factor != 1.0 {
        inst.set_real(vars::VR_RTOL, effective_rtol(case) * rtol_factor)
            .unwrap();
    }
    if let Err(e) = inst.initialize() {
        return Err(format!(
            "initialisation failed where the C run's did not: {e:?}"
        ));
    }
    inst.model_state = ModelState::StepComplete;
    let energy = |inst: &mut Instance| {
        let sim = inst.sim.as_mut().unwrap();
        let (t, nodes) = (sim.time(), sim.nodes().clone());
        let e = sim.model_mut().energy(t, &nodes);
        (e, sim.proximal_work())
    };
    let (e0, w0) = energy(&mut inst);
    // STRESS_ENERGY_TRACE=file: t, kinetic, strain, contact, spring, gravity, work [s, J] per step.
    let mut trace = std::env::var_os("STRESS_ENERGY_TRACE")
        .filter(|_| rtol_factor == 1.0)
        .and_then(|p| std::fs::File::create(p).ok())
        .map(std::io::BufWriter::new);
    let e0t = e0.total();
    let mut scale = (e0.kinetic + e0.strain + e0.contact + e0.spring).max(ENERGY_FLOOR);
    let mut worst = 0.0f64;
    let mut worst_at = 0.0;
    let mut t = 0.0;
    let vrs = output_vrs();
    for (k, &h) in sched.steps.iter().enumerate().take(steps) {
        let (x, th) = inputs_at(case, t);
        inst.set_real(vars::VR_X_IN, x[0]).unwrap();
        inst.set_real(vars::VR_THETA_IN, th[0]).unwrap();
        if sched.derivatives {
            for (vr, d) in [(vars::VR_X_IN, x), (vars::VR_THETA_IN, th)] {
                inst.set_input_derivative(vr, 1, d[1]).unwrap();
                inst.set_input_derivative(vr, 2, d[2]).unwrap();
            }
        }
        if let Err(e) = inst.do_step(t, h) {
            let msg = match e {
                Failure::Discard(m) | Failure::Error(m) | Failure::Fatal(m) => m,
            };
            return Err(format!("step #{k} failed where the C run's did not: {msg}"));
        }
        t += h;
        let out: Vec<f64> = vrs.iter().map(|&vr| inst.get_real(vr).unwrap()).collect();
        if c_outputs.is_some_and(|c| out != c[k]) {
            return Err(format!(
                "outputs differ from the C run at step #{k} (t = {t} s)"
            ));
        }
        let (e, w) = energy(&mut inst);
        let (de, dw) = (e.total() - e0t, w - w0);
        if let Some(trace) = &mut trace {
            use std::io::Write as _;
            let _ = writeln!(
                trace,
                "{t},{},{},{},{},{},{w}",
                e.kinetic, e.strain, e.contact, e.spring, e.gravity
            );
        }
        let content = e.kinetic + e.strain + e.contact + e.spring;
        scale = scale.max(content).max(de.abs()).max(dw.abs());
        let excess = (de - dw) / scale;
        if excess > worst {
            worst = excess;
            worst_at = t;
        }
        if !e.total().is_finite() || !w.is_finite() {
            return Err(format!("non-finite energy {e:?} or work {w} at t = {t} s"));
        }
    }
    Ok(EnergyExcess {
        worst,
        scale,
        worst_at,
    })
}

/// Bound of the long default-scene run: the response to a 20 mm, 1 Hz sine settles into a
/// periodic steady state within the first cycle (friction and wall damping), so the last cycle
/// must repeat the second one, relative to the quantity's range over the cycle. The integrator
/// works at rtol 1e-4, so 1e-3 is ten times what accuracy allows; measured over 20 s: 2.3e-5
/// (F_in), 7e-7 (x_out), 2.5e-7 (friction energy per cycle). A drift, a slowly growing mode or
/// an accumulating input or time error would show here.
pub const PERIODIC_TOLERANCE: f64 = 1e-3;

/// The long run of the default scene: x_in = 20 mm·sin(2π·1 Hz·t), 1 ms communication steps
/// (sampled, extrapolated: `input_interpolation = extrapolate`), the other parameters at their defaults (the product's default experiment, run for `duration` s). Every output of
/// every step must be finite and the last cycle must repeat the second one (F_in, x_out within
/// [`PERIODIC_TOLERANCE`] of their range, the friction energy dissipated per cycle likewise).
pub fn run_default(duration: f64) -> RunResult {
    let start = Instant::now();
    let h = 1e-3;
    let n = (duration / h).round() as usize;
    let mut r = RunResult::new(
        format!("default scene, {duration} s"),
        "default scene (ch4_translation), x_in = 20 mm·sin(2π·1 Hz·t), 1 ms steps".into(),
        n,
        duration,
    );
    let m = match Master::instantiate("default_long") {
        Ok(m) => m,
        Err(e) => {
            r.fail(e);
            return r;
        }
    };
    let ok = fmi2Status_fmi2OK;
    if m.setup(None) != ok || m.enter_init() != ok || m.extrapolate_inputs() != ok {
        r.fail(format!("initialisation calls failed: {:?}", take_log()));
        return r;
    }
    let t_init = Instant::now();
    if m.exit_init() != ok {
        r.fail(format!(
            "default scene failed to initialise: {:?}",
            take_log()
        ));
        return r;
    }
    r.init_wall = t_init.elapsed().as_secs_f64();
    println!("\nSTRESS-INITIALISED");
    let idx = |vr: u32| m.outputs.iter().position(|&v| v == vr).unwrap();
    let (i_fin, i_xout, i_fric) = (
        idx(vars::VR_F_IN),
        idx(vars::VR_X_OUT),
        idx(vars::VR_FRICTION_ENERGY),
    );
    let per_cycle = (1.0 / h).round() as usize;
    // (F_in, x_out, friction energy) over the second and the last cycle.
    let mut second = Vec::with_capacity(per_cycle);
    let mut last = Vec::with_capacity(per_cycle);
    let mut progress = Progress::new();
    let mut t = 0.0;
    for k in 0..n {
        let x = 0.02 * (2.0 * std::f64::consts::PI * t).sin();
        if m.set_real(vars::VR_X_IN, x) != ok {
            r.fail("fmi2SetReal(x_in) failed");
            break;
        }
        let s = m.do_step(t, h);
        if s != ok {
            classify(
                &mut r,
                &format!("fmi2DoStep #{k} at t = {t} s"),
                s,
                &take_log(),
                Outcome::Discarded,
            );
            // The default scene must run through: a discard here is a failure too.
            if r.outcome != Outcome::Failed {
                let msg = std::mem::take(&mut r.message);
                r.fail(format!("default scene stopped: {msg}"));
            }
            break;
        }
        t += h;
        let out = match m.check_outputs(&format!("after step #{k} (t = {t} s)")) {
            Ok(o) => o,
            Err(e) => {
                r.fail(e);
                break;
            }
        };
        let row = (out[i_fin], out[i_xout], out[i_fric]);
        if (per_cycle..2 * per_cycle).contains(&k) {
            second.push(row);
        }
        if k + per_cycle >= n {
            last.push(row);
        }
        r.steps_done = k + 1;
        r.t_reached = t;
        progress.report(t, k + 1);
    }
    drop(m);
    if r.outcome == Outcome::Completed && second.len() == per_cycle && last.len() == per_cycle {
        let range = |v: &dyn Fn(&(f64, f64, f64)) -> f64| {
            let (lo, hi) = second
                .iter()
                .map(v)
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            hi - lo
        };
        let worst = |v: &dyn Fn(&(f64, f64, f64)) -> f64| {
            second
                .iter()
                .zip(&last)
                .map(|(a, b)| (v(a) - v(b)).abs())
                .fold(0.0, f64::max)
        };
        let f_in = worst(&|p| p.0) / range(&|p| p.0);
        let x_out = worst(&|p| p.1) / range(&|p| p.1);
        let fr = |c: &[(f64, f64, f64)]| c[per_cycle - 1].2 - c[0].2;
        let e2 = fr(&second);
        let el = fr(&last);
        let fric = (el - e2).abs() / e2.abs();
        r.notes.push(format!(
            "last cycle vs second: max |ΔF_in| = {f_in:.2e} of the F_in range {:.3} N, max |Δx_out| = {x_out:.2e} of the x_out range {:.3e} m; friction energy per cycle {e2:.4e} J (cycle 2) vs {el:.4e} J (last), {fric:.2e} relative; total friction energy {:.4e} J",
            range(&|p| p.0),
            range(&|p| p.1),
            last[per_cycle - 1].2,
        ));
        let mut bad = Vec::new();
        for (name, v) in [
            ("F_in", f_in),
            ("x_out", x_out),
            ("friction energy per cycle", fric),
        ] {
            if v.is_nan() || v > PERIODIC_TOLERANCE {
                bad.push(format!("{name} {v:.2e}"));
            }
        }
        if !bad.is_empty() {
            r.fail(format!(
                "the last cycle does not repeat the second within {PERIODIC_TOLERANCE}: {}",
                bad.join(", ")
            ));
        }
    }
    r.wall = start.elapsed().as_secs_f64();
    r
}
