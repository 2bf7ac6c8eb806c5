//! Running one benchmark case: a (modified) scene simulated for a given duration, sampled on a fixed
//! output grid, under a wall-time budget, with the integrator's counters and the wall and CPU
//! time of the integration.
//!
//! Units: times in seconds (simulated and wall), forces in N, displacements in m, angles in rad.
//! Wall time is `std::time::Instant`; CPU time is the calling thread's on-CPU time
//! (`CLOCK_THREAD_CPUTIME_ID`), which waiting for the CPU on a shared machine does not inflate.
//!
//! A run stops at the first sample past its CPU-time budget, or, if it is stuck inside one sample
//! interval, soon after the budget through the [`Watchdog`] motion source.
//!
//! Two drivers:
//! * [`simulate`]: the engine's own driver ([`Simulation::new`] → static equilibrium →
//!   `advance_to` each sample → `outputs`), exactly what `wire_sim` and the FMU do;
//! * [`simulate_from_rest`]: the public integrators ([`TrBdf2`], [`BogackiShampine`]) on the
//!   [`WireModel`] started from the laid-out configuration at rest, without the static equilibrium
//!   at t = 0. The free-falling wire needs it: its initial state is the straight wire at rest, not
//!   an equilibrium (and `Simulation::new` cannot find the hanging equilibrium of an 0.8 m wire
//!   with its capped Newton steps; see `scenes/free_wire_gravity.json`).

use instrument_in_tube::engine::Simulation;
use instrument_in_tube::integrator::explicit::BogackiShampine;
use instrument_in_tube::integrator::tr_bdf2::TrBdf2;
use instrument_in_tube::integrator::{IntegratorState, IntegratorStats, MechanicalSystem};
use instrument_in_tube::model::{MotionSource, ProfileMotion, ProximalMotion, WireModel};
use instrument_in_tube::scene::{Method, Scene, ValidatedScene};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// A CPU-time deadline of the calling thread, shared with [`Watchdog`]; unarmed until
/// [`Deadline::arm`]. CPU time, not wall time, so that a budget means the same on a shared machine.
#[derive(Clone)]
struct Deadline {
    /// Thread CPU time at which the budget ends [ns]; u64::MAX = unarmed.
    at_ns: Arc<AtomicU64>,
    /// Calls since the clock was last read (it is read every [`Deadline::CHECK_EVERY`] calls).
    calls: Arc<AtomicU64>,
    /// Latched once the deadline has passed.
    expired: Arc<AtomicU64>,
}

impl Deadline {
    const CHECK_EVERY: u64 = 32;

    fn new() -> Self {
        Deadline {
            at_ns: Arc::new(AtomicU64::new(u64::MAX)),
            calls: Arc::new(AtomicU64::new(0)),
            expired: Arc::new(AtomicU64::new(0)),
        }
    }
    fn arm(&self, seconds: f64) {
        let at = (thread_cpu_seconds() + seconds) * 1e9;
        self.at_ns.store(at as u64, Ordering::Relaxed);
    }
    /// Reads the clock (every call when `now`, else every CHECK_EVERY calls).
    fn expired(&self, now: bool) -> bool {
        if self.expired.load(Ordering::Relaxed) != 0 {
            return true;
        }
        let at = self.at_ns.load(Ordering::Relaxed);
        if at == u64::MAX {
            return false;
        }
        if !now
            && !self
                .calls
                .fetch_add(1, Ordering::Relaxed)
                .is_multiple_of(Self::CHECK_EVERY)
        {
            return false;
        }
        let late = thread_cpu_seconds() * 1e9 > at as f64;
        if late {
            self.expired.store(1, Ordering::Relaxed);
        }
        late
    }
}

/// The scene's own input profiles, which turn into NaN once the deadline has passed: the engine
/// then rejects every step and returns an error from `advance_to`, restoring its state to the
/// last good chunk boundary, so that a run stuck inside one sample interval (tiny steps) still
/// stops near its budget. Before the deadline it is exactly the motion `Simulation::new` uses.
struct Watchdog {
    inner: ProfileMotion,
    deadline: Deadline,
}

impl Watchdog {
    fn new(scene: &ValidatedScene, deadline: Deadline) -> Self {
        Watchdog {
            inner: ProfileMotion {
                translation: scene.inputs.translation.clone(),
                rotation: scene.inputs.rotation.clone(),
            },
            deadline,
        }
    }
}

impl MotionSource for Watchdog {
    fn sample(&self, t: f64) -> ProximalMotion {
        if self.deadline.expired(false) {
            let mut m = ProximalMotion::default();
            m.translation.position = f64::NAN;
            m.rotation.position = f64::NAN;
            return m;
        }
        self.inner.sample(t)
    }
    fn breakpoints(&self, t0: f64, t1: f64, out: &mut Vec<f64>) {
        self.inner.breakpoints(t0, t1, out);
    }
    fn rotation_is_zero_on(&self, t0: f64, t1: f64) -> bool {
        self.inner.rotation_is_zero_on(t0, t1)
    }
}

/// The outputs the benchmark compares, at one sample time.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sample {
    /// Simulated time [s].
    pub t: f64,
    /// Proximal rotation θ_in [rad].
    pub theta_in: f64,
    /// Proximal axial force F_in [N], tension positive.
    pub f_in: f64,
    /// Tip displacement along the exit tangent x_out [m].
    pub x_out: f64,
    /// Tip rotation about the exit tangent θ_out [rad], unwrapped.
    pub theta_out: f64,
    /// Tip position in the tube frame [m].
    pub tip: [f64; 3],
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Completed,
    /// The wall-time budget ran out at `Run::t_reached`.
    OverBudget,
    /// Not run: a looser tolerance of the same method already exceeded the budget.
    Skipped,
    /// The engine returned an error (message).
    Failed(String),
}

impl Status {
    pub fn label(&self) -> String {
        match self {
            Status::Completed => "ok".into(),
            Status::OverBudget => "over budget".into(),
            Status::Skipped => "skipped".into(),
            Status::Failed(m) => format!("failed: {m}"),
        }
    }
}

/// One simulation run.
#[derive(Debug, Clone)]
pub struct Run {
    pub samples: Vec<Sample>,
    pub status: Status,
    /// Simulated time of the last sample [s].
    pub t_reached: f64,
    /// Requested duration [s].
    pub duration: f64,
    /// Wall time of `Simulation::new` (validation, model, static equilibrium) [s].
    pub setup_wall: f64,
    /// Wall time of the time integration and output evaluation [s].
    pub wall: f64,
    /// CPU time of the same [s] (NaN when /proc is unavailable).
    pub cpu: f64,
    pub stats: IntegratorStats,
    /// Number of elements of the mesh.
    pub elements: usize,
}

impl Run {
    fn not_run(status: Status, duration: f64) -> Run {
        Run {
            samples: Vec::new(),
            status,
            t_reached: 0.0,
            duration,
            setup_wall: 0.0,
            wall: 0.0,
            cpu: f64::NAN,
            stats: IntegratorStats::default(),
            elements: 0,
        }
    }

    /// A placeholder for a run that was not started.
    pub fn skipped(duration: f64) -> Run {
        Run::not_run(Status::Skipped, duration)
    }

    /// Simulated seconds per wall second of the integration (the real-time factor).
    pub fn realtime_factor(&self) -> f64 {
        if self.wall > 0.0 && self.t_reached > 0.0 {
            self.t_reached / self.wall
        } else {
            f64::NAN
        }
    }

    /// Simulated seconds per CPU second of the integration: the real-time factor on a core of
    /// its own (what the targets are judged on; the wall figure includes waiting for the CPU).
    pub fn realtime_factor_cpu(&self) -> f64 {
        if self.cpu > 0.0 && self.t_reached > 0.0 {
            self.t_reached / self.cpu
        } else {
            f64::NAN
        }
    }

    /// Wall time the whole duration would take at the rate of the part that ran [s]: the wall
    /// time itself for a completed run, the linear projection for one stopped by the budget.
    pub fn projected_wall(&self) -> f64 {
        match self.status {
            Status::Completed => self.wall,
            Status::OverBudget if self.t_reached > 0.0 => {
                self.wall * self.duration / self.t_reached
            }
            _ => f64::NAN,
        }
    }

    /// As [`Run::projected_wall`] for the CPU time [s].
    pub fn projected_cpu(&self) -> f64 {
        match self.status {
            Status::Completed => self.cpu,
            Status::OverBudget if self.t_reached > 0.0 => self.cpu * self.duration / self.t_reached,
            _ => f64::NAN,
        }
    }

    pub fn completed(&self) -> bool {
        self.status == Status::Completed
    }
}

/// On-CPU time of the calling thread [s] (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`), or NaN.
pub fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc == 0 {
        ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
    } else {
        f64::NAN
    }
}

/// Number of sample intervals of `dt` in `duration` (at least one).
fn sample_count(duration: f64, dt: f64) -> usize {
    ((duration / dt).round() as usize).max(1)
}

/// Simulates `scene` with its own input profiles through [`Simulation`] for `duration` seconds,
/// sampling every `dt`; stops once the integration has used `budget` seconds of CPU time.
pub fn simulate(scene: &Scene, duration: f64, dt: f64, budget: f64) -> Run {
    let started = Instant::now();
    let valid = match scene.validate() {
        Ok(v) => v,
        Err(e) => return Run::not_run(Status::Failed(format!("scene: {e}")), duration),
    };
    let elements = valid.wire.element_lengths.len();
    let deadline = Deadline::new();
    let motion = Watchdog::new(&valid, deadline.clone());
    let mut sim = match Simulation::with_scene_motion(&valid, Box::new(motion)) {
        Ok(s) => s,
        Err(e) => {
            let mut r = Run::not_run(Status::Failed(e.to_string()), duration);
            r.elements = elements;
            r.setup_wall = started.elapsed().as_secs_f64();
            return r;
        }
    };
    let setup_wall = started.elapsed().as_secs_f64();
    let n = sample_count(duration, dt);
    let mut samples = Vec::with_capacity(n + 1);
    let cpu0 = thread_cpu_seconds();
    let t0 = Instant::now();
    deadline.arm(budget);
    let mut status = Status::Completed;
    for k in 0..=n {
        let t = (k as f64 * dt).min(duration);
        if let Err(e) = sim.advance_to(t) {
            status = if deadline.expired(true) {
                Status::OverBudget
            } else {
                Status::Failed(format!("t = {:.6} s: {e}", sim.time()))
            };
            break;
        }
        match sim.outputs() {
            Ok(o) => samples.push(Sample {
                t,
                theta_in: o.theta_in,
                f_in: o.f_in,
                x_out: o.x_out,
                theta_out: o.theta_out,
                tip: [o.tip.x, o.tip.y, o.tip.z],
            }),
            Err(e) => {
                status = if deadline.expired(true) {
                    Status::OverBudget
                } else {
                    Status::Failed(format!("outputs at t = {t:.6} s: {e}"))
                };
                break;
            }
        }
        if k < n && deadline.expired(true) {
            status = Status::OverBudget;
            break;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_seconds() - cpu0;
    Run {
        t_reached: samples.last().map_or(0.0, |s| s.t),
        samples,
        status,
        duration,
        setup_wall,
        wall,
        cpu,
        stats: sim.stats(),
        elements,
    }
}

/// Integrates `scene` from its laid-out configuration at rest (no static equilibrium), with the
/// scene's method and tolerances, sampling the tip every `dt`. Only the tip position is sampled
/// (the other fields of [`Sample`] stay zero).
pub fn simulate_from_rest(scene: &Scene, duration: f64, dt: f64, budget: f64) -> Run {
    let started = Instant::now();
    let valid = match scene.validate() {
        Ok(v) => v,
        Err(e) => return Run::not_run(Status::Failed(format!("scene: {e}")), duration),
    };
    let elements = valid.wire.element_lengths.len();
    let deadline = Deadline::new();
    let mut model = WireModel::new(&valid, Box::new(Watchdog::new(&valid, deadline.clone())));
    let n_nodes = model.n_nodes();
    let mut state = IntegratorState {
        t: 0.0,
        nodes: model.initial_states(),
        quadrature: Default::default(),
        h_next: valid.solver.initial_step,
        lambda: if model.chain_lengths().is_some() {
            vec![0.0; n_nodes]
        } else {
            Vec::new()
        },
    };
    enum Stepper {
        Implicit(Box<TrBdf2>),
        Explicit(Box<BogackiShampine>),
    }
    let mut stepper = match valid.solver.method {
        Method::Implicit => Stepper::Implicit(Box::new(TrBdf2::new(valid.solver, n_nodes))),
        Method::Explicit => {
            Stepper::Explicit(Box::new(BogackiShampine::new(valid.solver, n_nodes)))
        }
    };
    let setup_wall = started.elapsed().as_secs_f64();
    let n = sample_count(duration, dt);
    let mut samples = Vec::with_capacity(n + 1);
    let tip = |s: &IntegratorState| {
        let x = s.nodes.x[s.nodes.len() - 1];
        [x.x, x.y, x.z]
    };
    samples.push(Sample {
        tip: tip(&state),
        ..Default::default()
    });
    let cpu0 = thread_cpu_seconds();
    let t0 = Instant::now();
    deadline.arm(budget);
    let mut status = Status::Completed;
    for k in 1..=n {
        let t = (k as f64 * dt).min(duration);
        let res = match &mut stepper {
            Stepper::Implicit(s) => s.advance(&mut model, &mut state, t),
            Stepper::Explicit(s) => s.advance(&mut model, &mut state, t),
        };
        if let Err(e) = res {
            status = if deadline.expired(true) {
                Status::OverBudget
            } else {
                Status::Failed(format!("t = {:.6} s: {e}", state.t))
            };
            break;
        }
        samples.push(Sample {
            t,
            tip: tip(&state),
            ..Default::default()
        });
        if k < n && deadline.expired(true) {
            status = Status::OverBudget;
            break;
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_seconds() - cpu0;
    let stats = match &stepper {
        Stepper::Implicit(s) => s.stats,
        Stepper::Explicit(s) => s.stats,
    };
    Run {
        t_reached: samples.last().map_or(0.0, |s| s.t),
        samples,
        status,
        duration,
        setup_wall,
        wall,
        cpu,
        stats,
        elements,
    }
}
