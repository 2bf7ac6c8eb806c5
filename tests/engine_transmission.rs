//! Force transmission and energy checks that need a time integration: capstan (Eq. 4.22),
//! combined motion ζ (Eqs. 5.11, 5.14) and energy conservation of a frictionless, undamped wire.
//! Each test prints the measured numbers (run with `--nocapture`).

use instrument_in_tube::engine::Simulation;
use instrument_in_tube::inputs::Profile;
use instrument_in_tube::outputs::Outputs;
use instrument_in_tube::scene::Scene;
use std::f64::consts::PI;
use std::path::Path;

fn scene(name: &str) -> Scene {
    Scene::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .expect("scene parses")
}

fn run(sc: &Scene, dt: f64) -> Vec<Outputs> {
    let v = sc.validate().expect("valid");
    let mut sim = Simulation::new(&v).expect("equilibrium");
    let n = (v.inputs.duration / dt).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        sim.advance_to(k as f64 * dt).expect("advance");
        out.push(sim.outputs().expect("outputs"));
    }
    out
}

/// Mean ln(F_in/F_out) over the samples of one stroke direction where |v_in| exceeds half its peak.
fn capstan_means(out: &[Outputs], t_min: f64, v_peak: f64) -> (f64, f64) {
    let (mut r, mut nr, mut p, mut np) = (0.0, 0, 0.0, 0);
    for w in out.windows(3) {
        let o = &w[1];
        if o.time < t_min {
            continue;
        }
        let v_in = (w[2].x_in - w[0].x_in) / (w[2].time - w[0].time);
        if v_in.abs() < 0.5 * v_peak {
            continue;
        }
        let l = (o.f_in / o.f_out).ln();
        if v_in < 0.0 {
            r += l;
            nr += 1;
        } else {
            p += l;
            np += 1;
        }
    }
    (r / nr as f64, p / np as f64)
}

/// Mean ln(F_in/F_out) while retracting and pushing (20 mm, 1 Hz sine, t > 0.5 s) and their
/// relative deviations from ±μπ/2.
fn capstan_deviations(sc: &Scene) -> (f64, f64, f64, f64) {
    let out = run(sc, 1e-3);
    let mu_theta = sc.contact.mu * PI / 2.0;
    let (retract, push) = capstan_means(&out, 0.5, 0.02 * 2.0 * PI);
    (
        retract,
        push,
        (retract - mu_theta) / mu_theta,
        (-push - mu_theta) / mu_theta,
    )
}

#[test]
fn capstan_holds_within_1_5_percent_with_a_long_straight_entry() {
    let (retract, push, dr, dp) = capstan_deviations(&scene("ch4_capstan_long_entry.json"));
    println!(
        "long entry: ln(F_in/F_out) retract {retract:.5} ({:+.2} %), push {push:.5} ({:+.2} %)",
        100.0 * dr,
        100.0 * dp
    );
    assert!(
        retract > 0.0 && push < 0.0,
        "sign must flip with the direction"
    );
    assert!(dr.abs() < 0.015 && dp.abs() < 0.015);
}

/// Guards `contact.friction: "coulomb"`: on the long-entry bend with a c_v so small (20 s/m) that
/// the regularised law slides at only tanh(c_v·v) ≈ 0.85–0.99 of μF_n during the strokes, the
/// capstan ln(F_in/F_out) = μθ falls short by several per cent; the Coulomb law, which ignores
/// c_v, must give μθ within 0.5 % in both directions.
#[test]
fn coulomb_friction_gives_the_capstan_where_the_regularised_law_falls_short() {
    use instrument_in_tube::scene::FrictionSpec;
    let mut sc = scene("ch4_capstan_long_entry.json");
    sc.contact.c_v = 20.0;
    let (retract, push, dr, dp) = capstan_deviations(&sc);
    println!(
        "regularised, c_v = 20 s/m: retract {retract:.5} ({:+.2} %), push {push:.5} ({:+.2} %)",
        100.0 * dr,
        100.0 * dp
    );
    assert!(
        dr < -0.03 && dp < -0.03,
        "the regularised law must fall short"
    );
    sc.contact.friction = FrictionSpec::Coulomb;
    let (retract, push, dr, dp) = capstan_deviations(&sc);
    println!(
        "coulomb: retract {retract:.5} ({:+.3} %), push {push:.5} ({:+.3} %)",
        100.0 * dr,
        100.0 * dp
    );
    assert!(dr.abs() < 0.005 && dp.abs() < 0.005);
}

/// Guards the stick half of `contact.friction: "coulomb"` on the full model: the default scene
/// pushed in by 3 mm and held. The regularised law creeps (the spring keeps pulling the tip out
/// through friction that only acts while sliding); Coulomb friction holds the wire where it
/// stopped, to the integrator's tolerance.
#[test]
fn coulomb_friction_holds_a_pushed_wire_that_the_regularised_law_lets_creep() {
    use instrument_in_tube::scene::FrictionSpec;
    let mut sc = Scene::default_scene();
    sc.inputs.translation = Profile::Insertion {
        distance: 0.003,
        speed: 0.05,
        acceleration: 2.0,
        start_time: 0.0,
    };
    sc.inputs.duration = 0.6;
    let mut drift = Vec::new();
    for (law, atol_v) in [
        (FrictionSpec::Regularised, 1e-5),
        (FrictionSpec::Coulomb, 1e-5),
        (FrictionSpec::Coulomb, 1e-6),
    ] {
        sc.contact.friction = law;
        sc.solver.atol_velocity = Some(atol_v);
        let out = run(&sc, 0.1);
        let (a, b) = (&out[3], &out[6]);
        let dx = b.x_out - a.x_out;
        println!(
            "{law:?}, atol_velocity {atol_v:e} m/s: x_out {:.4} mm at 0.3 s, {:.4} mm at 0.6 s (drift {:.3} um); F_in {:.4} N, {:.4} N",
            1e3 * a.x_out,
            1e3 * b.x_out,
            1e6 * dx,
            a.f_in,
            b.f_in
        );
        drift.push(dx.abs());
    }
    assert!(drift[0] > 10e-6, "the regularised law creeps: {drift:?}");
    // Stuck points slide slower than the velocity tolerance: over the 0.3 s, less than
    // atol_velocity·0.3 s, and ten times less at a ten times tighter tolerance.
    assert!(
        drift[1] < 1e-5 * 0.3 && drift[1] < 0.1 * drift[0],
        "{drift:?}"
    );
    assert!(drift[2] < 0.2 * drift[1], "{drift:?}");
}

/// The chapter-4 scene with the proximal end `entry` metres before the arc (thesis: 0.05 m).
fn ch4_with_entry(entry: f64) -> Scene {
    use instrument_in_tube::geometry::SegmentSpec;
    let mut sc = scene("ch4_translation.json");
    let tube = sc.tube.as_mut().unwrap();
    tube.segments[0] = SegmentSpec::Line { length: entry };
    let arc_el = 0.3 * PI / 2.0 / 10.0;
    let n_entry = (entry / 0.05).round().max(1.0) as usize;
    let mut lengths = vec![entry / n_entry as f64; n_entry];
    lengths.extend(std::iter::repeat_n(arc_el, 10));
    lengths.push(0.05);
    sc.wire.length = lengths.iter().sum();
    sc.wire.element_lengths = Some(lengths);
    sc
}

#[test]
fn capstan_deviation_on_the_thesis_geometry_and_its_cause() {
    // On the thesis' own scene (50 mm entry) the deviation is reported, not tuned: Table 4.2 gives
    // 3.1–5.6 % (retraction) and 1.7–4.0 % (push-in).
    let (retract, push, dr, dp) = capstan_deviations(&scene("ch4_translation.json"));
    println!(
        "thesis geometry: retract {retract:.5} ({:+.2} %), push {push:.5} ({:+.2} %)",
        100.0 * dr,
        100.0 * dp
    );
    assert!(retract > 0.0 && push < 0.0);
    // A few per cent, the size the thesis reports, and below the ideal value.
    assert!(dr < 0.0 && dr > -0.10 && dp < 0.0 && dp > -0.10);
    // Where it comes from: the clamped proximal end sits on the tube axis, so the wire crosses the
    // clearance to reach the inner wall of the bend and enters the arc tilted by about δ/L_entry
    // (notes §3). Lengthening the entry reduces the tilt and the deviation.
    let mut last = 0.5 * (dr.abs() + dp.abs());
    for entry in [0.1, 0.2, 0.5] {
        let (_, _, dr, dp) = capstan_deviations(&ch4_with_entry(entry));
        println!(
            "entry {entry:.2} m: retract {:+.2} %, push {:+.2} %",
            100.0 * dr,
            100.0 * dp
        );
        let mean_abs = 0.5 * (dr.abs() + dp.abs());
        assert!(
            mean_abs < last,
            "deviation must shrink with the entry length"
        );
        last = mean_abs;
    }
}

#[test]
fn combined_rotation_reduces_axial_friction_as_eq_5_14() {
    // v_c/v_a = 2: ω = 2·v_a/r_o.
    let v_a = 0.005;
    let mut base = scene("ch5_combined.json");
    base.inputs.duration = 2.0;
    base.inputs.translation = Profile::ConstantSpeed {
        speed: v_a,
        reversal_period: 1.0,
        start_time: 0.0,
    };
    base.inputs.rotation = Profile::Zero {};
    let mut comb = base.clone();
    let omega = 2.0 * v_a / (base.wire.diameter / 2.0);
    comb.inputs.rotation = Profile::ConstantSpeed {
        speed: omega,
        reversal_period: 0.0,
        start_time: 0.0,
    };
    let window = |out: &[Outputs], t0: f64, t1: f64| -> f64 {
        let s: Vec<f64> = out
            .iter()
            .filter(|o| o.time >= t0 && o.time <= t1)
            .map(|o| (o.f_in / o.f_out).ln())
            .collect();
        s.iter().sum::<f64>() / s.len() as f64
    };
    let o_t = run(&base, 2e-3);
    let o_c = run(&comb, 2e-3);
    let expected = 1.0 / 5f64.sqrt();
    for (name, t0, t1) in [("push", 0.6, 0.98), ("retract", 1.6, 1.98)] {
        let lt = window(&o_t, t0, t1);
        let lc = window(&o_c, t0, t1);
        let zeta = lc / lt.abs();
        println!("{name}: ln ratio translation-only {lt:+.5}, combined {lc:+.5}, zeta {zeta:+.4} (Eq. 5.14: {expected:.4})");
        assert!((zeta.abs() - expected).abs() < 0.03, "zeta {zeta}");
    }
}

/// Largest |E(t) − E(0) − W(t)| over 1 s and the largest kinetic energy, for the frictionless,
/// undamped chapter-4 wire driven by x = A cos 2πft − A (A = 10 mm, 2 Hz: the velocity does not
/// jump at t = 0). W is the work of the prescribed motion, integrated with the same weights.
fn energy_drift(axially_rigid: bool, tol: f64) -> (f64, f64, u64) {
    let mut sc = scene("ch4_translation_unloaded.json");
    sc.contact.mu = 0.0;
    sc.tube.as_mut().unwrap().wall_damping = 0.0;
    sc.wire.axially_rigid = axially_rigid;
    sc.inputs.translation = Profile::CosineOffset {
        amplitude: 0.01,
        frequency: 2.0,
        start_time: 0.0,
    };
    sc.inputs.duration = 1.0;
    // The absolute tolerances follow rtol (rtol × 1 mm, rtol × 0.1 m/s).
    sc.solver.rtol = tol;
    let v = sc.validate().unwrap();
    let mut sim = Simulation::new(&v).unwrap();
    let nodes0 = sim.nodes().clone();
    let e0 = sim.model_mut().energy(0.0, &nodes0);
    let (mut worst, mut ke_max): (f64, f64) = (0.0, 0.0);
    for k in 1..=200 {
        let t = k as f64 * 0.005;
        sim.advance_to(t).unwrap();
        let nodes = sim.nodes().clone();
        let e = sim.model_mut().energy(t, &nodes);
        ke_max = ke_max.max(e.kinetic);
        worst = worst.max((e.total() - e0.total() - sim.proximal_work()).abs());
    }
    (worst, ke_max, sim.stats().steps)
}

#[test]
fn frictionless_undamped_sliding_conserves_energy() {
    let (worst, ke_max, steps) = energy_drift(false, 1e-5);
    println!("energy, elastic wire: max |E - E0 - W| = {worst:.3e} J, kinetic energy scale {ke_max:.3e} J, ratio {:.2e} ({steps} steps)", worst / ke_max);
    assert!(ke_max > 1e-6);
    assert!(worst < 1e-3 * ke_max);
}

#[test]
fn axially_rigid_wire_loses_energy_only_at_the_tolerance_level() {
    // The rigid wire is kept on its constraint manifold by a mass-orthogonal projection at the
    // start of each step, which removes the kinetic energy of the velocity drift: O(tolerance).
    let (w5, ke, _) = energy_drift(true, 1e-5);
    let (w6, _, _) = energy_drift(true, 1e-6);
    println!(
        "energy, rigid wire: ratio {:.2e} at rtol 1e-5, {:.2e} at rtol 1e-6",
        w5 / ke,
        w6 / ke
    );
    assert!(w6 < w5 && w6 < 3e-3 * ke);
}
