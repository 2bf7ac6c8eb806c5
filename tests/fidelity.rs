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
    // The absolute tolerances of the default rtol: the nudges below move rtol alone.
    (on.solver.atol_position, on.solver.atol_velocity) = (Some(1e-7), Some(1e-5));
    let mut off = on.clone();
    off.fidelity.broad_phase = Switch::Off;
    let (a, sa) = run(&on, 0.5, 0.01);
    let (b, sb) = run(&off, 0.5, 0.01);
    // The same full search with the tolerance changed by a few parts in a million: how far a
    // round-off-sized change travels in this stick-slip run (its sensitivity), the largest of
    // three such changes, since one alone can happen to travel little.
    let sensitivity = [1.000001, 0.999999, 1.000003]
        .iter()
        .map(|f| {
            let mut nudged = off.clone();
            nudged.solver.rtol = f * 1e-6;
            worst_difference(&run(&nudged, 0.5, 0.01).0, &b).0
        })
        .fold(0.0, f64::max);
    // Skipped sites carry no load either way; what differs is the warm start of the Bézier
    // closest-point Newton when a site is searched again: round-off, which the run then
    // carries on like any other perturbation of that size.
    let (worst, col) = worst_difference(&a, &b);
    println!(
        "broad phase on/off: {} / {} steps, largest output difference {worst:.2e} of its column's range ({}); rtol changed by 1e-6 to 3e-6: up to {sensitivity:.2e}",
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

/// Largest |a − b| over every output column and sample, relative to that column's largest |value|
/// in `b` (plus 1e-12 absolute, for columns that stay at round-off, e.g. out-of-plane forces),
/// and which column.
fn worst_difference_all(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, usize) {
    let mut out = (0.0, 0);
    for col in 0..COLUMNS.len() {
        let scale = b.iter().map(|r| r[col].abs()).fold(0.0, f64::max);
        let d = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x[col] - y[col]).abs() / (scale + 1e-12))
            .fold(0.0, f64::max);
        if d > out.0 {
            out = (d, col);
        }
    }
    out
}

#[test]
fn planar_model_equals_the_3d_model_on_planar_scenes() {
    // The 90° arc with the tip spring (rigid wire), the chapter-2 arc insertion (nodal contact,
    // elastic wire), the chapter-2 Bézier tube and the free wire falling in the XZ plane.
    for (name, duration) in [
        ("ch4_translation.json", 1.0),
        ("ch2_insertion_arc.json", 20.0),
        ("ch2_fine_manipulation_bezier.json", 0.5),
        ("free_wire_gravity.json", 1.0),
    ] {
        let mut planar = scene(name);
        // The dynamic model in both runs (the quasi-static reduction is tested on its own).
        planar.fidelity.quasi_static = Switch::Off;
        let v = planar.validate().unwrap();
        let plane = v
            .fidelity
            .planar
            .unwrap_or_else(|| panic!("{name}: auto is planar"));
        let mut full = planar.clone();
        full.fidelity.planar = Switch::Off;
        assert!(full.validate().unwrap().fidelity.planar.is_none());
        let dt = duration / 100.0;
        let (a, sa) = run(&planar, duration, dt);
        let (b, sb) = run(&full, duration, dt);
        let (worst, col) = worst_difference_all(&a, &b);
        println!(
            "{name}: plane normal {:?}; planar {} steps, 3-D {} steps; largest output difference {worst:.2e} of its column's range ({})",
            plane.normal.as_slice(),
            sa.steps,
            sb.steps,
            COLUMNS[col].0
        );
        assert!(
            worst <= 1e-6,
            "{name}: planar and 3-D differ in {} by {worst:e} (relative)",
            COLUMNS[col].0
        );
    }
}

#[test]
fn planar_model_drops_to_3d_when_the_rotation_starts() {
    // Chapter 5: translation from t = 0, the rotation from t = 1.75 s (Eq. 5.15).
    let mut planar = scene("ch5_combined.json");
    planar.fidelity.planar = Switch::On;
    planar.fidelity.quasi_static = Switch::Off;
    let v = planar.validate().unwrap();
    let mut sim = Simulation::new(&v).unwrap();
    sim.advance_to(1.7).unwrap();
    assert!(
        sim.model().plane_of_motion().is_some(),
        "planar before the rotation"
    );
    sim.advance_to(1.8).unwrap();
    assert!(
        sim.model().plane_of_motion().is_none(),
        "3-D once it rotates"
    );
    let mut full = planar.clone();
    full.fidelity.planar = Switch::Off;
    let (a, _) = run(&planar, 2.5, 0.025);
    let (b, _) = run(&full, 2.5, 0.025);
    // While planar (t ≤ 1.75 s, the first 70 samples): the same as the 3-D model.
    let split = 70;
    let (worst, col) = worst_difference_all(&a[..split], &b[..split]);
    // The switch at 1.75 s (the first chunk with a rotation) forgets the planar tangents; the
    // 3-D run that forgets its own there does the same work from the same state, up to the
    // round-off out of the plane of its first 1.75 s.
    let v3 = full.validate().unwrap();
    let mut sim3 = Simulation::new(&v3).unwrap();
    let mut c = Vec::new();
    for k in 1..=100 {
        sim3.advance_to(k as f64 * 0.025).unwrap();
        if k == split {
            sim3.forget_tangents();
        }
        c.push(sim3.outputs().unwrap().values().to_vec());
    }
    let (after, col_after) = worst_difference(&a[split..], &c[split..]);
    // Against the 3-D run that keeps its tangents, the difference is of the Newton tolerance's
    // size, like the same run with its tolerance changed by a part in a million.
    let (kept, _) = worst_difference(&a[split..], &b[split..]);
    let mut nudged = full.clone();
    nudged.solver.rtol *= 1.000001;
    let (d, _) = run(&nudged, 2.5, 0.025);
    let (sensitivity, _) = worst_difference(&d[split..], &b[split..]);
    println!(
        "ch5_combined, planar until 1.75 s then 3-D: up to 1.75 s largest output difference from 3-D throughout {worst:.2e} ({}); after it {after:.2e} ({}) from the 3-D run that forgets its tangents at 1.75 s, {kept:.2e} from the one that keeps them (a 1e-6 change of rtol: {sensitivity:.2e})",
        COLUMNS[col].0, COLUMNS[col_after].0
    );
    assert!(worst <= 1e-6, "{} differs by {worst:e}", COLUMNS[col].0);
    assert!(
        after <= 1e-9,
        "after the switch {} differs by {after:e} from the 3-D run with the same tangents",
        COLUMNS[col_after].0
    );
    assert!(kept < 1e-4, "{kept:e} from the 3-D run");
}

#[test]
fn planar_model_is_refused_where_the_motion_leaves_the_plane() {
    let base =
        r#""wire": { "diameter": 5e-4, "length": 0.3, "E": 2e11, "G": 8e10, "density": 7800 }"#;
    let parse = |extra: &str| Scene::from_json_str(&format!("{{ {base}, {extra} }}")).unwrap();
    // A tube bending in Y, then in Z: not planar; auto takes the 3-D model, on is an error.
    let bends = r#""tube": { "inner_radius": 1e-3, "transition": 2e-4, "wall_stiffness": 1e4, "wall_damping": 1.0, "segments": [ { "type": "line", "length": 0.1 }, { "type": "arc", "radius": 0.2, "angle": 0.5, "bend_direction": [0, 1, 0] }, { "type": "arc", "radius": 0.2, "angle": 0.5, "bend_direction": [0, 0, 1] } ] }"#;
    let v = parse(bends).validate();
    assert!(v
        .as_ref()
        .map_err(|e| e.to_string())
        .unwrap()
        .fidelity
        .planar
        .is_none());
    let err = parse(&format!(r#"{bends}, "fidelity": {{ "planar": "on" }}"#))
        .validate()
        .unwrap_err();
    assert!(
        err.to_string().contains("fidelity.planar") && err.to_string().contains("not planar"),
        "{err}"
    );
    // A planar tube in XY with gravity along Z: gravity leaves the plane.
    let arc = r#""tube": { "inner_radius": 1e-3, "transition": 2e-4, "wall_stiffness": 1e4, "wall_damping": 1.0, "segments": [ { "type": "line", "length": 0.1 }, { "type": "arc", "radius": 0.2, "angle": 0.5, "bend_direction": [0, 1, 0] } ] }"#;
    let v = parse(&format!(r#"{arc}, "gravity": [0, 0, -9.81]"#))
        .validate()
        .unwrap();
    assert!(v.fidelity.planar.is_none());
    let v = parse(&format!(r#"{arc}, "gravity": [0, -9.81, 0]"#))
        .validate()
        .unwrap();
    assert_eq!(
        v.fidelity.planar.unwrap().normal.as_slice(),
        &[0.0, 0.0, 1.0]
    );
    // No tube, gravity along −Z: the wire falls in the XZ plane.
    let v = parse(r#""gravity": [0, 0, -9.81]"#).validate().unwrap();
    assert_eq!(
        v.fidelity.planar.unwrap().normal.as_slice(),
        &[0.0, 1.0, 0.0]
    );
    // An out-of-plane tip load (an FMU input) drops the model to 3-D.
    let v = parse(arc).validate().unwrap();
    let mut sim = Simulation::new(&v).unwrap();
    sim.model_mut().set_tip_load(
        nalgebra::Vector3::new(0.1, 0.2, 0.0),
        nalgebra::Vector3::zeros(),
    );
    assert!(
        sim.model().plane_of_motion().is_some(),
        "in-plane tip force"
    );
    sim.model_mut().set_tip_load(
        nalgebra::Vector3::new(0.0, 0.0, 0.01),
        nalgebra::Vector3::zeros(),
    );
    assert!(
        sim.model().plane_of_motion().is_none(),
        "force along the normal"
    );
}
