//! The quasi-static mode (`fidelity.quasi_static`, docs/quasi_static.md): the stepper
//! without inertia against the dynamic TR-BDF2 run, the `auto` criterion (f_input ≤ f₁/N), a
//! closed-form check through the quasi-static stepper, and the explicit-method error.
//! Run with `cargo test --release --test quasi_static -- --nocapture` to see the numbers.
//!
//! Scenes: `scenes/ch5_combined.json` (Tables 5.1, 5.2) with its inputs replaced by the
//! experiments of Table 5.3 as fmpy_checks/test_thesis_ch5.py builds them: translation at
//! v_in = 0.25, 0.5, 1 mm/s pushing first and reversing every 5 mm stroke (P = 5 mm / v_in), the
//! rotation ramped to a constant ω over 1 s (an insertion profile: constant angular acceleration
//! ω/1 s, then constant rate; the fmpy check uses a raised-cosine ramp, which a scene profile cannot
//! express).
//!
//! Metric of the acceptance test ("within 1 % of the dynamic result"), on samples every 10 ms:
//! - the relative RMS difference of F_in and of F_out over the whole run,
//!   √(mean (F_qs − F_dyn)²) / √(mean F_dyn²), each ≤ 1 %;
//! - for rows with rotation, ζ (Eq. 5.11): the mean over the window of ln(F_in/F_out) of the
//!   combined run divided by |mean ln(F_in/F_out)| of the translation-only run of the same mode,
//!   |ζ_qs − ζ_dyn| ≤ 1 % of |ζ_dyn|; the window is 2 s to the end (after the 1 s ramp and
//!   the settling after it);
//! - the speed-up, dynamic wall / quasi-static wall, printed per row and over all rows, not
//!   asserted (wall time is the benchmark's business, docs/benchmarks.md); measured in release:
//!   3–5× on every row of the default test (0.63 s dynamic against 0.16 s quasi-static).
//!
//! Durations: the default test runs 3 s of the rows 1 mm/s (ω = π), 0.5 mm/s (ω = 0, π),
//! 0.25 mm/s (ω = 0), and 6 s of 1 mm/s ω = 0 to include a reversal (at 5 s), about 1 s of wall
//! in release; the `#[ignore]`d test runs 3 s of all nine rows.

use instrument_in_tube::engine::Simulation;
use instrument_in_tube::integrator::MechanicalSystem;
use instrument_in_tube::model::natural_frequency::{self, FREQUENCY_RATIO};
use instrument_in_tube::model::ProfileMotion;
use instrument_in_tube::outputs::Outputs;
use instrument_in_tube::scene::Scene;
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

/// The scene file `name` of `scenes/` as JSON.
fn scene_json(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(path).expect("scene file")).expect("JSON")
}

/// `ch5_combined.json` with a Table 5.3 row's inputs: v_in [m/s] reversing every 5 mm, rotation
/// ramped over `ramp` s to `omega` [rad/s] (none when 0), run for `duration` s, `quasi_static`
/// "on"/"off"/"auto".
fn table_5_3_scene(v_in: f64, omega: f64, ramp: f64, duration: f64, quasi_static: &str) -> Scene {
    let mut s = scene_json("ch5_combined.json");
    let rotation = if omega > 0.0 {
        json!({ "type": "insertion", "distance": omega * 1e4, "speed": omega,
                "acceleration": omega / ramp })
    } else {
        json!({ "type": "zero" })
    };
    s["inputs"] = json!({
        "translation": { "type": "constant_speed", "speed": v_in, "reversal_period": 5e-3 / v_in },
        "rotation": rotation,
        "duration": duration,
        "output_interval": 0.01
    });
    s["fidelity"] = json!({ "quasi_static": quasi_static });
    Scene::from_json_str(&s.to_string()).expect("scene parses")
}

/// One run: the outputs every 10 ms, its wall time [s] and whether it was quasi-static.
struct Run {
    out: Vec<Outputs>,
    wall: f64,
    quasi_static: bool,
    /// The run started on the planar model (`MechanicalSystem::plane`).
    planar: bool,
}

fn run(scene: &Scene) -> Run {
    let v = scene.validate().expect("valid scene");
    let t0 = Instant::now();
    let mut sim = Simulation::new(&v).expect("static equilibrium");
    let planar = sim.model().plane().is_some();
    let n = (v.inputs.duration / v.inputs.output_interval).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        sim.advance_to(k as f64 * v.inputs.output_interval)
            .unwrap_or_else(|e| panic!("advance at t = {}: {e}", sim.time()));
        out.push(sim.outputs().expect("outputs"));
    }
    Run {
        out,
        wall: t0.elapsed().as_secs_f64(),
        quasi_static: sim.quasi_static(),
        planar,
    }
}

/// √(mean (a − b)²) / √(mean b²) of one output.
fn rel_rms(a: &[Outputs], b: &[Outputs], f: impl Fn(&Outputs) -> f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let d: f64 = a.iter().zip(b).map(|(x, y)| (f(x) - f(y)).powi(2)).sum();
    let s: f64 = b.iter().map(|y| f(y).powi(2)).sum();
    (d / s).sqrt()
}

/// Mean ln(F_in/F_out) over t ∈ [t0, t1].
fn mean_ln(out: &[Outputs], t0: f64, t1: f64) -> f64 {
    let w: Vec<f64> = out
        .iter()
        .filter(|o| o.time >= t0 - 1e-9 && o.time <= t1 + 1e-9)
        .map(|o| (o.f_in / o.f_out).ln())
        .collect();
    w.iter().sum::<f64>() / w.len() as f64
}

/// Failures and wall times [s] (dynamic, quasi-static) of the compared rows.
#[derive(Default)]
struct Tally {
    failures: Vec<String>,
    wall_dynamic: f64,
    wall_quasi_static: f64,
}

impl Tally {
    /// Fails on any recorded failure. The speed-up over all rows is printed, not asserted: wall
    /// time depends on the machine and its load, and the speed of each mode is measured by the
    /// benchmark (docs/benchmarks.md).
    fn finish(self) {
        let speed_up = self.wall_dynamic / self.wall_quasi_static;
        println!(
            "total wall: dynamic {:.2} s, quasi-static {:.3} s, speed-up {speed_up:.0}x",
            self.wall_dynamic, self.wall_quasi_static
        );
        assert!(self.failures.is_empty(), "{:#?}", self.failures);
    }
}

/// Quasi-static vs dynamic on one Table 5.3 row, into `tally` (no failure: within 1 %).
/// `refs` are the translation-only (quasi-static, dynamic) runs at the same speed for ζ.
fn compare_row(tally: &mut Tally, v_in: f64, omega: f64, duration: f64, refs: Option<&(Run, Run)>) {
    let qs = run(&table_5_3_scene(v_in, omega, 1.0, duration, "on"));
    let dy = run(&table_5_3_scene(v_in, omega, 1.0, duration, "off"));
    assert!(qs.quasi_static && !dy.quasi_static);
    let e_in = rel_rms(&qs.out, &dy.out, |o| o.f_in);
    let e_out = rel_rms(&qs.out, &dy.out, |o| o.f_out);
    let failures = &mut tally.failures;
    tally.wall_dynamic += dy.wall;
    tally.wall_quasi_static += qs.wall;
    let mut line = format!(
        "v_in {:.2} mm/s omega {:.3} rad/s, {duration} s: F_in {:.3} %, F_out {:.4} %",
        v_in * 1e3,
        omega,
        100.0 * e_in,
        100.0 * e_out
    );
    if let Some((rq, rd)) = refs {
        let (t0, t1) = (2.0, duration);
        let zq = mean_ln(&qs.out, t0, t1) / mean_ln(&rq.out, t0, t1).abs();
        let zd = mean_ln(&dy.out, t0, t1) / mean_ln(&rd.out, t0, t1).abs();
        let ez = (zq - zd).abs() / zd.abs();
        line += &format!(", zeta qs {zq:+.4} dyn {zd:+.4} ({:.3} %)", 100.0 * ez);
        if ez > 0.01 {
            failures.push(format!("{line}: zeta differs by more than 1 %"));
        }
    }
    line += &format!(
        "; {}; wall dynamic {:.2} s, quasi-static {:.3} s, speed-up {:.0}x",
        if qs.planar { "started planar" } else { "3-D" },
        dy.wall,
        qs.wall,
        dy.wall / qs.wall
    );
    println!("{line}");
    if e_in > 0.01 || e_out > 0.01 {
        failures.push(format!("{line}: F_in or F_out differs by more than 1 %"));
    }
}

/// The translation-only (quasi-static, dynamic) pair at v_in for `duration` s.
fn reference(v_in: f64, duration: f64) -> (Run, Run) {
    (
        run(&table_5_3_scene(v_in, 0.0, 1.0, duration, "on")),
        run(&table_5_3_scene(v_in, 0.0, 1.0, duration, "off")),
    )
}

/// On the Table 5.3 experiments at their real speeds the quasi-static run is within 1 % of the
/// dynamic one (F_in, F_out, ζ); the speed-up is printed.
/// Default subset (see the module doc for the durations).
#[test]
fn table_5_3_quasi_static_within_1_percent_of_dynamic() {
    let mut tally = Tally::default();
    // 1 mm/s translation only over a reversal (t = 5 s).
    compare_row(&mut tally, 1e-3, 0.0, 6.0, None);
    let refs = reference(1e-3, 3.0);
    compare_row(&mut tally, 1e-3, PI, 3.0, Some(&refs));
    let refs = reference(0.5e-3, 3.0);
    compare_row(&mut tally, 0.5e-3, PI, 3.0, Some(&refs));
    compare_row(&mut tally, 0.5e-3, 0.0, 3.0, None);
    compare_row(&mut tally, 0.25e-3, 0.0, 3.0, None);
    tally.finish();
}

/// All nine rows of Table 5.3 (TABLE_5_3 of fmpy_checks/test_thesis_ch5.py), 3 s each.
#[test]
#[ignore]
fn table_5_3_all_rows_quasi_static_within_1_percent_of_dynamic() {
    let rows: [(f64, &[f64]); 3] = [
        (0.25e-3, &[0.0, PI / 3.0, PI / 2.0]),
        (0.5e-3, &[0.0, PI / 2.0, PI]),
        (1e-3, &[0.0, PI / 2.0, PI]),
    ];
    let mut tally = Tally::default();
    for (v_in, omegas) in rows {
        let refs = reference(v_in, 3.0);
        for &omega in omegas {
            let r = (omega > 0.0).then_some(&refs);
            compare_row(&mut tally, v_in, omega, 3.0, r);
        }
    }
    tally.finish();
}

/// The `auto` decision for a scene run stand-alone: (quasi-static?, f₁ [Hz], f_input [Hz]).
fn auto_decision(scene: &Scene) -> (bool, f64, f64) {
    let v = scene.validate().expect("valid");
    let sim = Simulation::new(&v).expect("static equilibrium");
    let c = sim
        .quasi_static_criterion()
        .expect("auto with the scene's own inputs is decided by the criterion");
    assert_eq!(sim.quasi_static(), c.quasi_static);
    (c.quasi_static, c.f1, c.f_input)
}

/// Guards the criterion: `auto` picks quasi-static on the slow Table 5.3 scenes and on the
/// spring-loaded chapter-4 translation scene (1 Hz on f₁ = 228 Hz; quasi-static within 0.08 % of
/// F_in there, docs/quasi_static.md), dynamic on the chapter-4 rotation (10 Hz) and chapter-5
/// combined (1 Hz rotation) scenes, and inside the FMU (inputs from the master, unknown in
/// advance).
#[test]
fn auto_criterion_picks_quasi_static_only_for_slow_inputs() {
    for (v_in, omega) in [(0.25e-3, PI / 3.0), (0.5e-3, PI), (1e-3, PI), (1e-3, 0.0)] {
        let (qs, f1, fin) = auto_decision(&table_5_3_scene(v_in, omega, 1.0, 3.0, "auto"));
        println!("Table 5.3 {:.2} mm/s omega {omega:.3}: f1 {f1:.4} Hz, f_input {fin:.4} Hz -> quasi-static {qs}", v_in * 1e3);
        assert!(
            qs,
            "auto must pick quasi-static at {v_in} m/s, {omega} rad/s"
        );
    }
    let (qs, f1, fin) = auto_decision(
        &Scene::from_json_str(&scene_json("ch4_translation.json").to_string()).unwrap(),
    );
    println!("ch4_translation.json: f1 {f1:.4} Hz, f_input {fin:.4} Hz -> quasi-static {qs}");
    assert!(qs, "ch4_translation: auto must pick quasi-static");
    for name in ["ch4_rotation.json", "ch5_combined.json"] {
        let mut s = scene_json(name);
        s["fidelity"] = json!({ "quasi_static": "auto" });
        let scene = Scene::from_json_str(&s.to_string()).unwrap();
        let (qs, f1, fin) = auto_decision(&scene);
        // Where the lowest mode lives (for the docs).
        let mut sim = Simulation::new(&scene.validate().unwrap()).unwrap();
        let nodes = sim.nodes().clone();
        let lambda = vec![
            0.0;
            if sim.model().chain_lengths().is_some() {
                nodes.len()
            } else {
                0
            }
        ];
        // As the engine: the full 3-D model.
        sim.model_mut().set_plane_of_motion(None);
        let nf = natural_frequency::lowest_natural_frequency(sim.model_mut(), 0.0, &nodes, &lambda)
            .unwrap();
        if lambda.is_empty() {
            // (An axially rigid wire's link tensions are not exposed: without their geometric
            // stiffness the recomputed f₁ differs slightly; the mode's location is what matters.)
            assert!((nf.f1 - f1).abs() < 1e-9 * f1);
        }
        println!(
            "{name}: f1 {f1:.4} Hz (free node {} of {}, DOF {}; {} iterations), f_input {fin:.4} Hz -> quasi-static {qs}",
            nf.dominant.0,
            nodes.len(),
            nf.dominant.1,
            nf.iterations
        );
        assert!(!qs, "{name}: auto must stay dynamic");
        assert!(fin > f1 / FREQUENCY_RATIO);
    }
    // The FMU's constructor: auto = dynamic, on = quasi-static.
    for (switch, expect) in [("auto", false), ("on", true)] {
        let s = table_5_3_scene(1e-3, 0.0, 1.0, 3.0, switch);
        let v = s.validate().unwrap();
        let motion = ProfileMotion {
            translation: v.inputs.translation.clone(),
            rotation: v.inputs.rotation.clone(),
        };
        let sim = Simulation::with_motion(&v, Box::new(motion)).unwrap();
        assert_eq!(sim.quasi_static(), expect, "with_motion, {switch}");
        assert!(sim.quasi_static_criterion().is_none());
    }
}

/// Guards the criterion's honesty: where it says no, the quasi-static result is indeed off by more
/// than 1 %. The 1 mm/s, π rad/s row time-scaled by 5 (the thesis' own 5 mm/s: 1 s strokes, 5π
/// rad/s reached in 0.2 s; f_input = 0.5 Hz = f₁/2.8), 1.5 s.
#[test]
fn where_auto_says_dynamic_quasi_static_is_off_by_more_than_1_percent() {
    let k = 5.0;
    let (v_in, omega, ramp, dur) = (1e-3 * k, PI * k, 1.0 / k, 1.5);
    let (qs_auto, f1, fin) = auto_decision(&table_5_3_scene(v_in, omega, ramp, dur, "auto"));
    assert!(
        !qs_auto,
        "auto must say dynamic (f1 {f1} Hz, f_input {fin} Hz)"
    );
    let qs = run(&table_5_3_scene(v_in, omega, ramp, dur, "on"));
    let dy = run(&table_5_3_scene(v_in, omega, ramp, dur, "off"));
    let e_in = rel_rms(&qs.out, &dy.out, |o| o.f_in);
    println!(
        "5x time-scaled row: f1 {f1:.3} Hz, f_input {fin:.3} Hz; quasi-static F_in off by {:.2} %",
        100.0 * e_in
    );
    assert!(e_in > 0.01, "F_in differs by only {:.3} %", 100.0 * e_in);
}

/// Guards the criterion's second condition (input inertia against the tip preload): scenes
/// without a tip load have f_input ≤ f₁/10 but forces of a few to a hundred millinewtons, the
/// wire's own friction, which its inertia rivals; `auto` says dynamic there, and the quasi-static
/// result is indeed off by more than 1 % (measured over 1 s: ch4_translation_unloaded 31 %, f₁/f_input = 11;
/// ch2_bending_rigidity_ss 4.8 %, f₁/f_input = 25). 1 s of each.
#[test]
fn without_a_tip_load_auto_says_dynamic_and_quasi_static_is_off() {
    for name in [
        "ch4_translation_unloaded.json",
        "ch2_bending_rigidity_ss.json",
    ] {
        let mut s = scene_json(name);
        s["inputs"]["duration"] = json!(1.0);
        s["inputs"]["output_interval"] = json!(0.01);
        let with = |s: &Value, m: &str| {
            let mut s = s.clone();
            s["fidelity"] = json!({ "quasi_static": m });
            Scene::from_json_str(&s.to_string()).unwrap()
        };
        let (qs_auto, f1, fin) = auto_decision(&with(&s, "auto"));
        assert!(!qs_auto, "{name}: auto must say dynamic");
        assert!(
            fin <= f1 / FREQUENCY_RATIO,
            "{name}: the frequencies alone would allow it"
        );
        let qs = run(&with(&s, "on"));
        let dy = run(&with(&s, "off"));
        let e_in = rel_rms(&qs.out, &dy.out, |o| o.f_in);
        println!(
            "{name}: f1 {f1:.3} Hz, f_input {fin:.3} Hz, no tip load; quasi-static F_in off by {:.2} %",
            100.0 * e_in
        );
        assert!(
            e_in > 0.01,
            "{name}: F_in differs by only {:.3} %",
            100.0 * e_in
        );
    }
}

/// Guards the natural frequency against a closed form: a straight cantilever (no tube, no
/// gravity), lowest bending mode f₁ = (1.8751²/2π)·√(EI/(ρA L⁴)); lumped masses on 16 elements
/// come within 1 %. Also: without dissipation `auto` stays dynamic, and the planar branch of the
/// eigen-solver finds the same mode.
#[test]
fn lowest_natural_frequency_of_a_cantilever() {
    let s = Scene::from_json_str(
        r#"{ "wire": { "diameter": 5e-4, "length": 0.2, "E": 2e11, "G": 7.9e10, "density": 7800,
              "elements": 16 },
             "fidelity": { "quasi_static": "auto", "planar": "off" },
             "inputs": { "translation": { "type": "sine", "amplitude": 1e-3, "frequency": 0.1 } } }"#,
    )
    .expect("scene parses");
    let v = s.validate().unwrap();
    let ei = v.wire.ei;
    let rho_a = v.wire.rho_a;
    let l = v.wire.length;
    let exact = 1.875_104_f64.powi(2) / (2.0 * PI) * (ei / (rho_a * l.powi(4))).sqrt();
    let (qs, f1, fin) = auto_decision(&s);
    println!("cantilever: f1 {f1:.4} Hz vs {exact:.4} Hz, input {fin} Hz -> quasi-static {qs}");
    assert!((f1 - exact).abs() < 0.01 * exact, "f1 {f1} vs {exact}");
    // f_input = f₁/88, but nothing dissipates (no tube, no structural damping): the start's
    // transient would ring for ever, so auto stays dynamic.
    assert!(!qs, "an undamped wire must stay dynamic");
    // The planar branch (out-of-plane rows held, iterate projected): the same in-plane mode of
    // the round section.
    let mut s2 = s.clone();
    s2.fidelity.planar = instrument_in_tube::scene::Switch::On;
    let mut sim = Simulation::new(&s2.validate().unwrap()).unwrap();
    assert!(
        sim.model().plane().is_some(),
        "the straight wire runs planar"
    );
    let nodes = sim.nodes().clone();
    let planar =
        natural_frequency::lowest_natural_frequency(sim.model_mut(), 0.0, &nodes, &[]).unwrap();
    println!("cantilever, planar model: f1 {:.4} Hz", planar.f1);
    assert!((planar.f1 - f1).abs() < 1e-6 * f1);
    assert_eq!(
        natural_frequency::profile_frequency(&v.inputs.translation),
        0.1
    );
}

/// Guards the quasi-static stepper on a closed-form answer: the capstan law ln(F_in/F_out) = ±μθ
/// (θ = π/2 of contact) in steady sliding, on the chapter-4 scene with a 0.55 m straight entry
/// (where the clamp tilt is negligible; the dynamic run gives +0.03 %, −0.06 %, docs/engine.md),
/// 20 mm at 1 Hz, |v_in| above half its peak, t > 0.5 s: within 0.5 %.
#[test]
fn quasi_static_capstan_on_the_long_entry_scene() {
    let mut s = scene_json("ch4_capstan_long_entry.json");
    s["fidelity"] = json!({ "quasi_static": "on" });
    let s = Scene::from_json_str(&s.to_string()).unwrap();
    let v = s.validate().unwrap();
    let mut sim = Simulation::new(&v).unwrap();
    assert!(sim.quasi_static());
    let dt = 1e-3;
    let n = (v.inputs.duration / dt).round() as usize;
    let mut out = Vec::new();
    for k in 0..=n {
        sim.advance_to(k as f64 * dt).expect("advance");
        out.push(sim.outputs().unwrap());
    }
    let v_peak = 0.02 * 2.0 * PI;
    let (mut r, mut nr, mut p, mut np) = (0.0, 0, 0.0, 0);
    for w in out.windows(3) {
        let o = &w[1];
        let vin = (w[2].x_in - w[0].x_in) / (w[2].time - w[0].time);
        if o.time < 0.5 || vin.abs() < 0.5 * v_peak {
            continue;
        }
        let l = (o.f_in / o.f_out).ln();
        if vin < 0.0 {
            r += l;
            nr += 1;
        } else {
            p += l;
            np += 1;
        }
    }
    let (r, p) = (r / nr as f64, p / np as f64);
    let mu_theta = v.contact.mu * PI / 2.0;
    let (dr, dp) = ((r - mu_theta) / mu_theta, (-p - mu_theta) / mu_theta);
    let st = sim.stats();
    println!(
        "quasi-static capstan: retract {r:.5} ({:+.3} %), push {p:.5} ({:+.3} %) vs mu pi/2 = {mu_theta:.5}; {} steps, {} rejected, {} Newton failures",
        100.0 * dr,
        100.0 * dp,
        st.steps,
        st.rejected,
        st.newton_failures
    );
    assert!(dr.abs() < 0.005 && dp.abs() < 0.005);
    // Friction dissipates: the friction work is positive and at most the work of the input.
    let last = out.last().unwrap();
    assert!(last.friction_energy > 0.0);
    assert!(last.friction_energy <= sim.proximal_work() * (1.0 + 1e-3) + 1e-9);
}

/// Guards the error message: quasi-static with the explicit method is refused, naming both.
#[test]
fn quasi_static_with_the_explicit_method_is_a_clear_error() {
    // ch5_combined: an elastic wire (an axially rigid one is refused with the explicit method
    // for its own reason).
    let mut s = scene_json("ch5_combined.json");
    s["fidelity"] = json!({ "quasi_static": "on" });
    s["solver"] = json!({ "method": "explicit" });
    let v = Scene::from_json_str(&s.to_string())
        .unwrap()
        .validate()
        .expect("the scene itself is valid");
    let err = Simulation::new(&v)
        .expect_err("must be refused")
        .to_string();
    println!("{err}");
    assert!(
        err.contains("quasi_static") && err.contains("explicit") && err.contains("implicit"),
        "{err}"
    );
    // auto with the explicit method: dynamic (the explicit reference), no error.
    s["fidelity"] = json!({ "quasi_static": "auto" });
    let v = Scene::from_json_str(&s.to_string())
        .unwrap()
        .validate()
        .unwrap();
    assert!(!Simulation::new(&v).unwrap().quasi_static());
}
