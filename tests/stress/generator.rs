//! Random stress cases: one seed → one scene (JSON, as a user would write it) + the FMI parameters
//! a master sets on top of it + one input schedule (communication steps, x_in(t), θ_in(t), input
//! jumps, input derivatives or not).
//!
//! The ranges: μ 0–1.5, c_v 1e2–1e5 s/m, wall stiffness 1e3–1e7
//! (N/m² with contacts at nodes and midpoints, N/m at the nodes only), 4–200 elements, sinuous 3-D
//! chains of cubic Bézier segments (with an arc now and then) between a straight entry and exit,
//! tip masses and inertias, tip springs, anisotropy, pre-curvature, axially rigid or elastic wires,
//! gravity, rotation up to 5 rev/s, communication steps log-uniform in 1e-5..0.5 s, sudden jumps of
//! the set inputs (mm, rad). All quantities SI. The generator aims at valid scenes, but does not
//! pre-validate them: a scene the validator rejects is reported as "rejected at initialisation".
//!
//! About one case in six is *conservative* (μ = 0, no wall damping, no structural damping): its
//! mechanical energy may change only by the work done by the prescribed proximal motion, which the
//! master checks (see `master.rs`).

use super::rng::Rng;
use instrument_in_tube::fmi::variables as vars;
use instrument_in_tube::geometry::{Centerline, SegmentSpec};
use serde_json::{json, Value};
use std::f64::consts::PI;

/// Which variant of a seed to run: the CI prefix of its schedule, or all of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// At most [`SHORT_STEPS`] communication steps and [`SHORT_TIME`] s (at least one step).
    Short,
    Full,
}

/// Bounds of a seed's schedule in the full form: communication steps and simulated time [s].
pub const FULL_STEPS: usize = 300;
pub const FULL_TIME_MAX: f64 = 1.0;
/// The short (CI) form runs the prefix of the same schedule.
pub const SHORT_STEPS: usize = 40;
pub const SHORT_TIME: f64 = 0.05;

/// A smooth input signal [m or rad] as a function of time [s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smooth {
    Zero,
    /// A·sin(2πf t)
    Sine {
        amplitude: f64,
        frequency: f64,
    },
    /// A·cos(2πf t) − A (starts at rest, Eq. 5.15)
    CosineOffset {
        amplitude: f64,
        frequency: f64,
    },
    /// Constant speed v, reversing every `period` s (0: never).
    Speed {
        speed: f64,
        period: f64,
    },
}

impl Smooth {
    /// (value, first derivative, second derivative) at t.
    fn eval(&self, t: f64) -> [f64; 3] {
        match *self {
            Smooth::Zero => [0.0; 3],
            Smooth::Sine {
                amplitude: a,
                frequency: f,
            } => {
                let w = 2.0 * PI * f;
                [
                    a * (w * t).sin(),
                    a * w * (w * t).cos(),
                    -a * w * w * (w * t).sin(),
                ]
            }
            Smooth::CosineOffset {
                amplitude: a,
                frequency: f,
            } => {
                let w = 2.0 * PI * f;
                [
                    a * (w * t).cos() - a,
                    -a * w * (w * t).sin(),
                    -a * w * w * (w * t).cos(),
                ]
            }
            Smooth::Speed { speed, period } => {
                if period <= 0.0 {
                    return [speed * t, speed, 0.0];
                }
                // Triangle wave: up for one period, back for the next.
                let k = (t / period).floor();
                let r = t - k * period;
                let even = (k as i64) % 2 == 0;
                let base = if even { 0.0 } else { speed * period };
                if even {
                    [base + speed * r, speed, 0.0]
                } else {
                    [base - speed * r, -speed, 0.0]
                }
            }
        }
    }

    /// A short tag for the report line.
    fn tag(&self) -> &'static str {
        match self {
            Smooth::Zero => "0",
            Smooth::Sine { .. } => "sin",
            Smooth::CosineOffset { .. } => "cos",
            Smooth::Speed { .. } => "speed",
        }
    }

    fn describe(&self, unit: &str) -> String {
        match *self {
            Smooth::Zero => "0".into(),
            Smooth::Sine {
                amplitude,
                frequency,
            } => format!("{amplitude:.3e}{unit}·sin(2π·{frequency:.3}Hz·t)"),
            Smooth::CosineOffset {
                amplitude,
                frequency,
            } => format!("{amplitude:.3e}{unit}·(cos(2π·{frequency:.3}Hz·t)−1)"),
            Smooth::Speed { speed, period } => {
                format!("{speed:.3e}{unit}/s reversing every {period:.3}s")
            }
        }
    }
}

/// A set input: a smooth signal plus sudden jumps (time [s], size [m or rad]).
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    pub smooth: Smooth,
    pub jumps: Vec<(f64, f64)>,
}

impl Signal {
    /// (value, derivative, second derivative) the master knows at t; a jump adds to the value
    /// from its time on and has no derivative.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let mut v = self.smooth.eval(t);
        v[0] += self
            .jumps
            .iter()
            .filter(|(tj, _)| t >= *tj)
            .map(|(_, d)| d)
            .sum::<f64>();
        v
    }

    /// The smooth part's tag, "+jumps" when there are jumps.
    fn tag(&self) -> String {
        let j = if self.jumps.is_empty() { "" } else { "+jumps" };
        format!("{}{j}", self.smooth.tag())
    }

    fn describe(&self, unit: &str) -> String {
        let mut s = self.smooth.describe(unit);
        for (t, d) in &self.jumps {
            s += &format!(" + jump {d:+.3e}{unit} at {t:.4}s");
        }
        s
    }
}

/// The master's side of a case: how it steps and what it sets.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Communication step sizes [s], in order.
    pub steps: Vec<f64>,
    pub translation: Signal,
    pub rotation: Signal,
    /// Whether the master passes the input derivatives (orders 1, 2) of the smooth part.
    pub derivatives: bool,
}

impl Schedule {
    pub fn duration(&self) -> f64 {
        self.steps.iter().sum()
    }
}

/// One stress case.
#[derive(Debug, Clone)]
pub struct Case {
    pub seed: u64,
    /// The scene file's content.
    pub scene: Value,
    /// Real parameters set through fmi2SetReal before fmi2ExitInitializationMode (vr, value).
    pub params: Vec<(u32, f64)>,
    /// Tolerance passed to fmi2SetupExperiment (None: toleranceDefined = false).
    pub tolerance: Option<f64>,
    pub schedule: Schedule,
    /// μ = 0, c_w = 0, β = 0: the energy balance is checked.
    pub conservative: bool,
    /// One line for the report.
    pub summary: String,
    /// The main random draws, for the coverage check of the generator.
    pub draws: Draws,
}

/// The main random draws of a case (effective values, after the FMI parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draws {
    pub mu: f64,
    pub c_v: f64,
    pub wall_stiffness: f64,
    pub elements: usize,
    /// Base communication step [s].
    pub h: f64,
    /// Peak speed of the smooth part of θ_in [rad/s].
    pub rotation_speed: f64,
    pub x_jumps: usize,
    pub theta_jumps: usize,
    pub tip_mass: f64,
    pub tip_inertia: bool,
    pub bezier_segments: usize,
}

impl Smooth {
    /// Peak |first derivative| of the signal.
    pub fn peak_speed(&self) -> f64 {
        match *self {
            Smooth::Zero => 0.0,
            Smooth::Sine {
                amplitude,
                frequency,
            }
            | Smooth::CosineOffset {
                amplitude,
                frequency,
            } => (2.0 * PI * frequency * amplitude).abs(),
            Smooth::Speed { speed, .. } => speed.abs(),
        }
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
fn add(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
fn normalize(v: [f64; 3]) -> [f64; 3] {
    let n = norm(v);
    [v[0] / n, v[1] / n, v[2] / n]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// A random unit vector normal to the unit vector t.
fn normal_to(rng: &mut Rng, t: [f64; 3]) -> [f64; 3] {
    loop {
        let u = rng.unit_vector();
        let n = add(u, t, -dot(u, t));
        if norm(n) > 0.1 {
            return normalize(n);
        }
    }
}

/// The tube's segments: a straight entry, 1–4 curved pieces (mostly cubic Béziers with random 3-D
/// control points, sometimes an arc), a straight exit. Returns (segments, letters like "LBBAL").
fn tube_segments(rng: &mut Rng, entry: f64, exit: f64) -> (Vec<SegmentSpec>, String) {
    let mut segs = vec![SegmentSpec::Line { length: entry }];
    let mut letters = String::from("L");
    let mut p = [entry, 0.0, 0.0];
    let mut t = [1.0, 0.0, 0.0];
    let n_curved = rng.int(1, 4);
    for _ in 0..n_curved {
        if rng.chance(0.2) {
            let radius = rng.log_uniform(0.03, 0.6);
            let angle = rng.uniform(0.2, 2.2);
            let dir = normal_to(rng, t);
            segs.push(SegmentSpec::Arc {
                radius,
                angle,
                bend_direction: dir,
            });
            letters.push('A');
            // End point and tangent of the arc (in the plane of t and dir).
            let (s, c) = angle.sin_cos();
            p = add(add(p, t, radius * s), dir, radius * (1.0 - c));
            t = normalize(add([t[0] * c, t[1] * c, t[2] * c], dir, s));
        } else {
            // Cubic Bézier: chord length L, the tangent turns by α about a random normal axis.
            let len = rng.log_uniform(0.04, 0.3);
            let alpha = rng.uniform(0.0, 1.3);
            let axis = normal_to(rng, t);
            let turn = normalize(cross(axis, t));
            let t_end = normalize(add([t[0], t[1], t[2]], turn, alpha.tan().min(8.0)));
            let chord_dir = normalize(add(
                add(t, t_end, 1.0),
                normal_to(rng, t),
                rng.uniform(0.0, 0.3),
            ));
            let p4 = add(p, chord_dir, len);
            let p2 = add(p, t, rng.uniform(0.2, 0.45) * len);
            let p3 = add(p4, t_end, -rng.uniform(0.2, 0.45) * len);
            segs.push(SegmentSpec::Bezier {
                control_points: [p, p2, p3, p4],
            });
            letters.push('B');
            p = p4;
            t = t_end;
        }
    }
    segs.push(SegmentSpec::Line { length: exit });
    letters.push('L');
    (segs, letters)
}

/// A smooth translation [m].
fn translation_signal(rng: &mut Rng, duration: f64) -> Signal {
    let smooth = match rng.unit() {
        u if u < 0.15 => Smooth::Zero,
        u if u < 0.55 => Smooth::Sine {
            amplitude: rng.log_uniform(1e-4, 0.02) * rng.sign(),
            frequency: rng.log_uniform(0.1, 10.0),
        },
        u if u < 0.7 => Smooth::CosineOffset {
            amplitude: rng.log_uniform(1e-4, 0.02) * rng.sign(),
            frequency: rng.log_uniform(0.1, 10.0),
        },
        _ => Smooth::Speed {
            speed: rng.log_uniform(1e-3, 0.05) * rng.sign(),
            period: if rng.chance(0.5) {
                rng.uniform(0.02, 1.0)
            } else {
                0.0
            },
        },
    };
    let mut jumps = Vec::new();
    if rng.chance(0.4) {
        for _ in 0..rng.int(1, 3) {
            jumps.push((
                rng.uniform(0.0, duration),
                rng.log_uniform(1e-4, 5e-3) * rng.sign(),
            ));
        }
    }
    Signal { smooth, jumps }
}

/// A rotation [rad]: peak speed up to 5 rev/s.
fn rotation_signal(rng: &mut Rng, duration: f64) -> Signal {
    let max_speed = 2.0 * PI * 5.0;
    let smooth = match rng.unit() {
        u if u < 0.35 => Smooth::Zero,
        u if u < 0.65 => {
            let a = rng.log_uniform(0.01, 2.0 * PI);
            Smooth::Sine {
                amplitude: a * rng.sign(),
                frequency: rng.log_uniform(0.1, (max_speed / (2.0 * PI * a)).min(20.0)),
            }
        }
        u if u < 0.8 => {
            let a = rng.log_uniform(0.01, 2.0 * PI);
            Smooth::CosineOffset {
                amplitude: a * rng.sign(),
                frequency: rng.log_uniform(0.1, (max_speed / (2.0 * PI * a)).min(20.0)),
            }
        }
        _ => Smooth::Speed {
            speed: rng.log_uniform(0.1, max_speed) * rng.sign(),
            period: if rng.chance(0.5) {
                rng.uniform(0.02, 1.0)
            } else {
                0.0
            },
        },
    };
    let mut jumps = Vec::new();
    if rng.chance(0.3) {
        for _ in 0..rng.int(1, 2) {
            jumps.push((
                rng.uniform(0.0, duration),
                rng.log_uniform(0.01, PI) * rng.sign(),
            ));
        }
    }
    Signal { smooth, jumps }
}

/// The case of a seed, in the given form (the short form is a prefix of the full schedule).
pub fn generate(seed: u64, form: Form) -> Case {
    let mut rng = Rng::new(seed);
    let conservative = rng.chance(0.17);

    // Wire section and material.
    let diameter = rng.log_uniform(0.2e-3, 1.2e-3);
    let r_o = diameter / 2.0;
    let inner_radius = r_o + rng.log_uniform(0.1e-3, 2.0e-3);
    let transition = rng.uniform(0.1e-3, 1.0e-3);
    let mut wire = serde_json::Map::new();
    wire.insert("diameter".into(), json!(diameter));
    let material = match rng.unit() {
        u if u < 0.5 => {
            wire.insert("E".into(), json!(200e9));
            wire.insert("G".into(), json!(79e9));
            wire.insert("density".into(), json!(7800.0));
            "steel"
        }
        u if u < 0.7 => {
            wire.insert("E".into(), json!(60e9));
            wire.insert("G".into(), json!(23e9));
            wire.insert("density".into(), json!(6450.0));
            "nitinol"
        }
        _ => {
            let e = rng.log_uniform(1e9, 2.5e11);
            let nu = rng.uniform(0.3, 0.45);
            let rho = rng.uniform(1000.0, 8000.0);
            let a = PI * r_o * r_o;
            let i = PI * r_o.powi(4) / 4.0;
            wire.insert("EA".into(), json!(e * a));
            wire.insert("EI".into(), json!(e * i));
            wire.insert("GJ".into(), json!(e / (2.0 * (1.0 + nu)) * 2.0 * i));
            wire.insert("mass_per_length".into(), json!(rho * a));
            if rng.chance(0.5) {
                wire.insert(
                    "rotational_inertia_per_length".into(),
                    json!(rho * i * rng.uniform(0.5, 2.0)),
                );
            }
            "direct"
        }
    };

    // Tube.
    let entry = rng.uniform(0.02, 0.3);
    let exit = rng.uniform(0.03, 0.2);
    let (segments, letters) = tube_segments(&mut rng, entry, exit);
    let tube_length = Centerline::new(&segments).map_or(entry + exit, |c| c.length());
    let wall_stiffness = rng.log_uniform(1e3, 1e7);
    let wall_damping = if conservative || rng.chance(0.2) {
        0.0
    } else {
        wall_stiffness * rng.log_uniform(1e-5, 1e-3)
    };
    let nodes_only = rng.chance(0.2);

    // Wire placement: proximal end before or in the entry straight, tip inside the tube (in 5 % of
    // the cases beyond the exit).
    let s0 = rng.uniform(-0.1, entry);
    let s_tip = if rng.chance(0.05) {
        tube_length + rng.uniform(0.0, 0.05)
    } else {
        tube_length - rng.uniform(0.02, 0.8 * exit)
    };
    let length = s_tip - s0;
    wire.insert("length".into(), json!(length));
    wire.insert("proximal_arclength".into(), json!(s0));
    let n_el = rng.log_int(4, 200);
    if rng.chance(0.1) {
        // Unequal elements: random weights, the last one closes the sum exactly.
        let w: Vec<f64> = (0..n_el).map(|_| rng.uniform(0.3, 1.0)).collect();
        let total: f64 = w.iter().sum();
        let mut lengths: Vec<f64> = w.iter().map(|x| x / total * length).collect();
        let head: f64 = lengths[..n_el - 1].iter().sum();
        lengths[n_el - 1] = length - head;
        wire.insert("element_lengths".into(), json!(lengths));
    } else {
        wire.insert("elements".into(), json!(n_el));
    }
    let rigid = rng.chance(0.4);
    wire.insert("axially_rigid".into(), json!(rigid));
    let aniso = if rng.chance(0.25) {
        rng.uniform(-0.6, 0.6)
    } else {
        0.0
    };
    wire.insert("anisotropy_p".into(), json!(aniso));
    let precurv = rng.chance(0.2).then(|| rng.log_uniform(0.05, 2.0));
    if let Some(r) = precurv {
        wire.insert("precurvature_radius".into(), json!(r));
    }
    let beta = if !conservative && rng.chance(0.3) {
        rng.log_uniform(1e-7, 1e-4)
    } else {
        0.0
    };
    wire.insert("structural_damping".into(), json!(beta));

    // Contact law.
    let mu = if conservative {
        0.0
    } else {
        rng.uniform(0.0, 1.5)
    };
    let c_v = rng.log_uniform(1e2, 1e5);

    // Tip.
    let spring = rng
        .chance(0.3)
        .then(|| (rng.log_uniform(10.0, 500.0), rng.uniform(0.0, 0.06)));
    let tip_mass = if rng.chance(0.3) {
        rng.log_uniform(1e-4, 0.2)
    } else {
        0.0
    };
    let inertia = if rng.chance(0.25) {
        [
            rng.log_uniform(1e-10, 2e-5),
            rng.log_uniform(1e-9, 2e-4),
            rng.log_uniform(1e-9, 2e-4),
        ]
    } else {
        [0.0; 3]
    };
    let mut tip = json!({ "mass": tip_mass, "inertia": inertia });
    if let Some((k, x0)) = spring {
        tip["spring"] = json!({ "stiffness": k, "initial_extension": x0 });
    }
    let gravity = if rng.chance(0.25) {
        let g = rng.unit_vector();
        [9.81 * g[0], 9.81 * g[1], 9.81 * g[2]]
    } else {
        [0.0; 3]
    };

    // Solver.
    let explicit = !rigid && n_el <= 12 && rng.chance(0.05);
    let mut rtol = 1e-4;
    // The absolute tolerances pinned at the defaults of rtol 1e-4 (1e-7 m, 1e-5 m/s), so that
    // a drawn rtol (the scene's, the master's tolerance or the rtol parameter) changes the
    // relative test alone, as when the seeds were drawn.
    let mut solver = json!({
        "method": if explicit { "explicit" } else { "implicit" },
        "atol_position": 1e-7,
        "atol_velocity": 1e-5,
    });
    if rng.chance(0.2) {
        rtol = rng.log_uniform(1e-6, 1e-2);
        solver["rtol"] = json!(rtol);
    }

    // Schedule: base communication step log-uniform in 1e-5..0.5 s, simulated time bounded.
    let h = rng.log_uniform(1e-5, 0.5);
    let t_max = rng.log_uniform(0.05, FULL_TIME_MAX);
    let n_full = ((t_max / h).ceil() as usize).clamp(2, FULL_STEPS);
    let variable = rng.chance(0.3);
    let mut steps: Vec<f64> = (0..n_full)
        .map(|_| {
            if variable {
                (h * rng.uniform(-1.0, 1.0).exp()).clamp(1e-5, 0.5)
            } else {
                h
            }
        })
        .collect();
    let full_duration: f64 = steps.iter().sum();
    let translation = translation_signal(&mut rng, full_duration);
    let rotation = rotation_signal(&mut rng, full_duration);
    let derivatives = rng.chance(0.3);

    // Some parameters go through fmi2SetReal instead of the scene file (the scene then holds a
    // different value, which the parameter must override).
    let mut params = Vec::new();
    let mut contact = json!({ "mu": mu, "c_v": c_v });
    let mut tube_wall = wall_stiffness;
    if rng.chance(0.3) {
        contact["mu"] = json!(if conservative { 0.7 } else { 0.2 });
        params.push((vars::VR_MU, mu));
    }
    if rng.chance(0.2) {
        contact["c_v"] = json!(1e3);
        params.push((vars::VR_C_V, c_v));
    }
    if rng.chance(0.2) {
        tube_wall = 2e4;
        params.push((vars::VR_WALL_STIFFNESS, wall_stiffness));
    }
    if tip_mass > 0.0 && rng.chance(0.3) {
        tip["mass"] = json!(0.0);
        params.push((vars::VR_TIP_MASS, tip_mass));
    }
    let tolerance = rng.chance(0.1).then(|| rng.log_uniform(1e-6, 1e-2));
    if let Some(tol) = tolerance {
        // fmi2SetupExperiment's tolerance sets rtol (the scene's own rtol is overridden).
        rtol = tol;
    }
    if rng.chance(0.1) {
        let r = rng.log_uniform(1e-6, 1e-2);
        params.push((vars::VR_RTOL, r));
        rtol = r;
    }

    let tube = json!({
        "inner_radius": inner_radius,
        "transition": transition,
        "wall_stiffness": tube_wall,
        "wall_damping": wall_damping,
        "contact_points": if nodes_only { "nodes" } else { "nodes_and_midpoints" },
        "segments": segments,
    });

    if form == Form::Short {
        let mut t = 0.0;
        let mut k = 0;
        while k < steps.len() && k < SHORT_STEPS && (k == 0 || t + steps[k] <= SHORT_TIME) {
            t += steps[k];
            k += 1;
        }
        steps.truncate(k);
    }
    let schedule = Schedule {
        steps,
        translation,
        rotation,
        derivatives,
    };

    let mut flags = Vec::new();
    if conservative {
        flags.push("conservative".to_string());
    }
    if rigid {
        flags.push("rigid".into());
    }
    if explicit {
        flags.push("explicit".into());
    }
    if nodes_only {
        flags.push("nodes".into());
    }
    if aniso != 0.0 {
        flags.push(format!("p={aniso:.2}"));
    }
    if let Some(r) = precurv {
        flags.push(format!("R0={r:.3}"));
    }
    if beta > 0.0 {
        flags.push(format!("β={beta:.1e}"));
    }
    if let Some((k, x0)) = spring {
        flags.push(format!("spring {k:.0}N/m@{:.0}mm", x0 * 1e3));
    }
    if tip_mass > 0.0 {
        flags.push(format!("m_tip={tip_mass:.2e}"));
    }
    if inertia[0] > 0.0 {
        flags.push("J_tip".into());
    }
    if gravity != [0.0; 3] {
        flags.push("g".into());
    }
    if schedule.derivatives {
        flags.push("derivs".into());
    }
    if variable {
        flags.push("var-h".into());
    }
    if !params.is_empty() {
        flags.push(format!("{} params", params.len()));
    }
    let summary = format!(
        "{letters} {material} d={:.2}mm n={n_el} L={length:.3} μ={mu:.2} c_v={c_v:.1e} k={wall_stiffness:.1e} c_w={wall_damping:.1e} rtol={rtol:.0e} h={h:.1e}×{} T={:.3}s x:{} θ:{} [{}]",
        diameter * 1e3,
        schedule.steps.len(),
        schedule.duration(),
        schedule.translation.tag(),
        schedule.rotation.tag(),
        flags.join(", ")
    );
    let description = format!(
        "stress seed {seed} ({form:?} form). FMI parameters set by the master: {params:?}; fmi2SetupExperiment tolerance: {tolerance:?}. Communication steps: {} steps, {:.6} s in all (first {:.3e} s{}). x_in = {}. theta_in = {}. Input derivatives passed: {}.",
        schedule.steps.len(),
        schedule.duration(),
        schedule.steps[0],
        if variable { ", variable" } else { ", constant" },
        schedule.translation.describe("m"),
        schedule.rotation.describe("rad"),
        schedule.derivatives,
    );
    let scene = json!({
        "name": format!("stress_seed_{seed}"),
        "description": description,
        "wire": Value::Object(wire),
        "tube": tube,
        "contact": contact,
        "tip": tip,
        "gravity": gravity,
        "solver": solver,
    });
    let draws = Draws {
        mu,
        c_v,
        wall_stiffness,
        elements: n_el,
        h,
        rotation_speed: schedule.rotation.smooth.peak_speed(),
        x_jumps: schedule.translation.jumps.len(),
        theta_jumps: schedule.rotation.jumps.len(),
        tip_mass,
        tip_inertia: inertia[0] > 0.0,
        bezier_segments: letters.matches('B').count(),
    };
    Case {
        seed,
        scene,
        params,
        tolerance,
        schedule,
        conservative,
        summary,
        draws,
    }
}
