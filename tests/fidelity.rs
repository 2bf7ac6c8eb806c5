//! The model reductions of `fidelity` ("skip what a scene doesn't need"): each switched on and
//! off on the same scene, asserting that the reduced run reproduces the full one (bit for bit
//! where the reduction is exact) and does less work where it claims to.

use instrument_in_tube::engine::Simulation;
use instrument_in_tube::outputs::COLUMNS;
use instrument_in_tube::scene::{Scene, Switch};
use std::path::Path;

/// The outputs the work-precision benchmark measures (tip motion and proximal force).
const MEASURED: [&str; 3] = ["x_out", "theta_out", "F_in"];

/// Largest |a − b| of the [`MEASURED`] columns over the run, relative to that column's largest
/// |value| (a column that stays below 1e-9 is skipped), and which column.
fn worst_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, usize) {
    let mut out = (0.0, 0);
    for (col, _) in COLUMNS
        .iter()
        .enumerate()
        .filter(|(_, (n, _))| MEASURED.contains(n))
    {
        let scale = a.iter().map(|r| r[col].abs()).fold(0.0, f64::max);
        if scale < 1e-9 {
            continue;
        }
        let d = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x[col] - y[col]).abs())
            .fold(0.0, f64::max)
            / scale;
        if d > out.0 {
            out = (d, col);
        }
    }
    out
}

fn scene(name: &str) -> Scene {
    Scene::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .expect("scene parses")
}

/// Runs `s` for `duration` seconds with its own inputs, sampling every output each `dt`.
fn run(
    s: &Scene,
    duration: f64,
    dt: f64,
) -> (
    Vec<Vec<f64>>,
    instrument_in_tube::integrator::IntegratorStats,
) {
    let v = s.validate().expect("scene validates");
    let mut sim = Simulation::new(&v).expect("simulation starts");
    let mut rows = Vec::new();
    let n = (duration / dt).round() as usize;
    for k in 1..=n {
        sim.advance_to(k as f64 * dt).expect("integrates");
        rows.push(sim.outputs().expect("finite outputs").values().to_vec());
    }
    (rows, sim.stats())
}

#[test]
fn fidelity_defaults_to_auto_and_auto_turns_the_exact_reductions_on() {
    let s = scene("ch4_translation.json");
    assert_eq!(s.fidelity.broad_phase, Switch::Auto);
    assert_eq!(s.fidelity.jacobian_reuse, Switch::Auto);
    let v = s.validate().unwrap();
    assert!(v.fidelity.broad_phase && v.fidelity.jacobian_reuse);
    let mut off = s.clone();
    off.fidelity.broad_phase = Switch::Off;
    off.fidelity.jacobian_reuse = Switch::Off;
    let v = off.validate().unwrap();
    assert!(!v.fidelity.broad_phase && !v.fidelity.jacobian_reuse);
    let err = Scene::from_json_str(r#"{ "wire": { "diameter": 5e-4, "length": 0.5, "E": 2e11, "G": 8e10, "density": 7800 }, "fidelity": { "planer": "on" } }"#)
        .unwrap_err();
    assert!(err.to_string().contains("unknown field `planer`"), "{err}");
}

#[test]
fn broad_phase_reproduces_the_full_search_on_a_bezier_tube() {
    // The chapter-2 Bézier tube: the closest-point search is the costliest there.
    let mut on = scene("ch2_fine_manipulation_bezier.json");
    on.fidelity.broad_phase = Switch::On;
    on.solver.rtol = 1e-6;
    let mut off = on.clone();
    off.fidelity.broad_phase = Switch::Off;
    // The same full search with the tolerance changed by one part in a million: how far a
    // round-off-sized change travels in this stick-slip run (its sensitivity).
    let mut nudged = off.clone();
    nudged.solver.rtol = 1.000001e-6;
    let (a, sa) = run(&on, 0.5, 0.01);
    let (b, sb) = run(&off, 0.5, 0.01);
    let (c, _) = run(&nudged, 0.5, 0.01);
    // Skipped sites carry no load either way; what differs is the warm start of the Bézier
    // closest-point Newton when a site is searched again: round-off, which the run then
    // carries on like any other perturbation of that size.
    let (worst, col) = worst_difference(&a, &b);
    let (sensitivity, _) = worst_difference(&c, &b);
    println!(
        "broad phase on/off: {} / {} steps, largest output difference {worst:.2e} of its column's range ({}); a 1e-6 change of rtol: {sensitivity:.2e}",
        sa.steps, sb.steps, COLUMNS[col].0
    );
    assert!(
        worst < 5.0 * sensitivity.max(1e-8),
        "broad phase changed {} by {worst:e}, more than round-off does ({sensitivity:e})",
        COLUMNS[col].0
    );
}

#[test]
fn jacobian_reuse_off_refreshes_every_step_and_agrees_within_the_tolerance() {
    let mut on = scene("ch4_translation.json");
    on.inputs.duration = 0.5;
    let mut off = on.clone();
    off.fidelity.jacobian_reuse = Switch::Off;
    let (a, sa) = run(&on, 0.5, 0.01);
    let (b, sb) = run(&off, 0.5, 0.01);
    // Off: fresh tangents at the start of every step (also of every retried step).
    assert!(
        sb.tangent_evaluations >= sb.steps && sa.tangent_evaluations < sa.steps,
        "reuse on: {} tangent evaluations in {} steps; off: {} in {}",
        sa.tangent_evaluations,
        sa.steps,
        sb.tangent_evaluations,
        sb.steps
    );
    let (worst, col) = worst_difference(&a, &b);
    println!(
        "jacobian reuse on: {} tangents / {} steps; off: {} / {}; largest output difference {worst:.2e} of its column's range ({})",
        sa.tangent_evaluations, sa.steps, sb.tangent_evaluations, sb.steps, COLUMNS[col].0
    );
    assert!(worst < 1e-3, "{} differs by {worst:e}", COLUMNS[col].0);
}
