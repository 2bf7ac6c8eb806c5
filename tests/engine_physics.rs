//! Physics checks of the engine required by the engine issue: exact tangents, objectivity,
//! cantilever and full-circle benchmarks, energy conservation, capstan and combined motion.
//! Each test prints the measured number it asserts on (run with `--nocapture` to see them).

use instrument_in_tube::engine::{static_equilibrium_with, Simulation, StaticOptions};
use instrument_in_tube::inputs::Profile;
use instrument_in_tube::integrator::{MechanicalSystem, NodeStates, TangentPart};
use instrument_in_tube::linalg::BlockTridiagonal;
use instrument_in_tube::math::exp_so3;
use instrument_in_tube::model::beam::{element_loads, ElementProps};
use instrument_in_tube::model::WireModel;
use instrument_in_tube::scene::{ContactPointsSpec, MassLumping, Scene, ValidatedScene};
use nalgebra::{SVector, Vector3};
use std::path::Path;

fn scene(name: &str) -> Scene {
    Scene::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .expect("scene parses")
}

fn valid(s: &Scene) -> ValidatedScene {
    s.validate().expect("scene validates")
}

/// Free-wire scene (no tube) along +X, clamped at the origin.
fn free_wire(elements: usize, length: f64, mass_per_length: f64) -> Scene {
    let json = format!(
        r#"{{ "wire": {{ "diameter": 0.5e-3, "length": {length}, "EA": 39.3e3, "EI": 6.14e-4, "GJ": 4.85e-4,
              "mass_per_length": {mass_per_length}, "elements": {elements} }} }}"#
    );
    Scene::from_json_str(&json).expect("free wire scene")
}

fn loads_of(model: &mut WireModel, t: f64, s: &NodeStates) -> Vec<f64> {
    let n = s.len();
    let mut f = vec![Vector3::zeros(); n];
    let mut tau = vec![Vector3::zeros(); n];
    model.loads(t, s, &mut f, &mut tau).expect("loads");
    let mut out = Vec::with_capacity(6 * n);
    for i in 0..n {
        out.extend(f[i].iter());
        out.extend(tau[i].iter());
    }
    out
}

fn perturbed(s: &NodeStates, node: usize, dof: usize, h: f64) -> NodeStates {
    let mut p = s.clone();
    let mut e = Vector3::zeros();
    e[dof % 3] = h;
    match dof / 3 {
        0 => p.x[node] += e,
        1 => p.r[node] = exp_so3(&e) * p.r[node],
        2 => p.v[node] += e,
        _ => p.w[node] += e,
    }
    p
}

#[test]
fn tangents_match_finite_differences_on_a_curved_contacting_rotating_sliding_wire() {
    check_tangents(ContactPointsSpec::NodesAndMidpoints, false);
}

/// The line contact's Gauss points (Hermite interpolation of position, rates and virtual work)
/// have exact tangents too.
#[test]
fn line_contact_tangents_match_finite_differences() {
    check_tangents(ContactPointsSpec::Line, false);
}

/// With the friction's normal force and frame lagged (the line-search stage solver), the
/// tangents are those of the lagged loads: the friction depends on the rates only.
#[test]
fn lagged_friction_tangents_match_finite_differences() {
    check_tangents(ContactPointsSpec::NodesAndMidpoints, true);
    check_tangents(ContactPointsSpec::Line, true);
}

/// The slow and the fast part of the tangents (what the integrator keeps and what it refreshes
/// after a shortened Newton step) sum to the full tangents, and the fast part is the contact's
/// velocity Jacobian alone: no stiffness, and a non-zero friction damping on this sliding wire.
fn check_tangent_parts(
    model: &mut WireModel,
    t: f64,
    s: &NodeStates,
    kd: &nalgebra::DMatrix<f64>,
    cd: &nalgebra::DMatrix<f64>,
) {
    let n = s.len();
    let mut part = |p: TangentPart| {
        let mut k = BlockTridiagonal::<6>::zeros(n);
        let mut c = BlockTridiagonal::<6>::zeros(n);
        assert!(model.tangent_part(t, s, p, &mut k, &mut c).unwrap());
        (k.to_dense(), c.to_dense())
    };
    let (ks, cs) = part(TangentPart::Slow);
    let (kf, cf) = part(TangentPart::Fast);
    let rel = |a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>| {
        (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
    };
    let (ek, ec) = (rel(&(&ks + &kf), kd), rel(&(&cs + &cf), cd));
    println!(
        "tangent parts: |K_slow + K_fast − K| {ek:.1e}, |C_slow + C_fast − C| {ec:.1e} (relative)"
    );
    assert!(ek < 1e-12 && ec < 1e-12, "parts do not sum to the tangents");
    assert_eq!(kf.amax(), 0.0, "the fast part has no stiffness");
    assert!(
        cf.amax() > 1e-3 * cd.amax(),
        "the friction damping is in the fast part"
    );
}

fn check_tangents(points: ContactPointsSpec, lagged: bool) {
    let (mut sim, t, s) = rotating_at_12_ms(points);
    let n = s.len();
    let model = sim.model_mut();
    // The configuration is curved, in contact, sliding and rotating.
    let report = model.report(t, &s).unwrap();
    assert!(
        report.contact.count >= 10,
        "contacts {}",
        report.contact.count
    );
    assert!(s.v.iter().any(|v| v.norm() > 1e-2) && s.w.iter().any(|w| w.norm() > 1.0));
    if lagged {
        // Lag the normal forces of this configuration; the perturbed evaluations keep them.
        assert_eq!(model.lag_friction(), f64::INFINITY);
        assert!(
            model.lag_friction() == 0.0,
            "a second lag at the same state changes nothing"
        );
    }
    let mut k = BlockTridiagonal::<6>::zeros(n);
    let mut c = BlockTridiagonal::<6>::zeros(n);
    model.tangents(t, &s, &mut k, &mut c).unwrap();
    let (kd, cd) = (k.to_dense(), c.to_dense());
    check_tangent_parts(model, t, &s, &kd, &cd);
    let mut worst: f64 = 0.0;
    for node in 0..n {
        for dof in 0..12 {
            let hs: f64 = std::env::var("FD_SCALE")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(1.0);
            let h = hs
                * match dof / 3 {
                    // Large enough that round-off in the ~10 N axial forces stays below 1e-7 relative,
                    // small enough that the Richardson-extrapolated truncation error is negligible.
                    0 => 3e-8,
                    1 => 3e-6,
                    2 => 3e-7,
                    _ => 3e-5,
                };
            // Richardson-extrapolated central difference (fourth order).
            let d = |hh: f64, model: &mut WireModel| -> Vec<f64> {
                let fp = loads_of(model, t, &perturbed(&s, node, dof, hh));
                let fm = loads_of(model, t, &perturbed(&s, node, dof, -hh));
                fp.iter()
                    .zip(fm.iter())
                    .map(|(a, b)| (a - b) / (2.0 * hh))
                    .collect()
            };
            let d1 = d(h, model);
            let d2 = d(2.0 * h, model);
            let fd: Vec<f64> = d1
                .iter()
                .zip(d2.iter())
                .map(|(a, b)| (4.0 * a - b) / 3.0)
                .collect();
            let col = 6 * node + dof % 6;
            let exact: Vec<f64> = (0..6 * n)
                .map(|r| if dof < 6 { kd[(r, col)] } else { cd[(r, col)] })
                .collect();
            let scale = exact
                .iter()
                .chain(fd.iter())
                .fold(0.0f64, |m, x| m.max(x.abs()));
            if scale == 0.0 {
                continue;
            }
            let err = exact
                .iter()
                .zip(fd.iter())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / scale;
            worst = worst.max(err);
            if std::env::var("FD_SCALE").is_ok() && err > 1e-7 {
                let (r, _) = exact.iter().zip(fd.iter()).enumerate().fold(
                    (0, 0.0),
                    |(bi, bm), (i, (a, b))| {
                        if (a - b).abs() > bm {
                            (i, (a - b).abs())
                        } else {
                            (bi, bm)
                        }
                    },
                );
                println!("node {node} dof {dof}: err {err:.2e} row {r} exact {:.9e} fd {:.9e} scale {scale:.3e}", exact[r], fd[r]);
                continue;
            }
            assert!(err < 1e-6, "node {node} dof {dof}: relative error {err:e}");
        }
    }
    model.release_friction_lag();
    println!(
        "tangent vs finite differences ({points:?}, lagged {lagged}): worst column relative error {worst:.2e}"
    );
}

/// The point rule of the thesis and the line contact along the elements.
const BOTH_CONTACT_RULES: [ContactPointsSpec; 2] = [
    ContactPointsSpec::NodesAndMidpoints,
    ContactPointsSpec::Line,
];

/// Largest |a_i − b_i|.
fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// The default scene with μ = 0.5 and a 5 Hz rotation of 1 rad on top of its translation, with
/// the given contact points, at its static equilibrium: sliding contacts in two directions.
fn rotating_in_contact(points: ContactPointsSpec) -> Simulation {
    let mut sc = scene("ch4_translation.json");
    sc.tube.as_mut().expect("tube").contact_points = points;
    sc.contact.mu = 0.5;
    sc.inputs.rotation = Profile::Sine {
        amplitude: 1.0,
        frequency: 5.0,
        start_time: 0.0,
    };
    Simulation::new(&valid(&sc)).expect("equilibrium")
}

/// [`rotating_in_contact`] advanced to 12 ms (curved, in contact, sliding and rotating), with its
/// time and nodes there.
fn rotating_at_12_ms(points: ContactPointsSpec) -> (Simulation, f64, NodeStates) {
    let mut sim = rotating_in_contact(points);
    sim.advance_to(0.012).expect("advance");
    let (t, s) = (sim.time(), sim.nodes().clone());
    (sim, t, s)
}

/// Loads (f, τ per node) and quadrature rates of one `loads` call, as bits.
fn load_bits(model: &mut WireModel, t: f64, s: &NodeStates) -> Vec<u64> {
    let n = s.len();
    let mut f = vec![Vector3::zeros(); n];
    let mut tau = vec![Vector3::zeros(); n];
    let p = model.loads(t, s, &mut f, &mut tau).expect("loads");
    let mut out: Vec<u64> = p.iter().map(|z| z.to_bits()).collect();
    for i in 0..n {
        out.extend(f[i].iter().chain(tau[i].iter()).map(|z| z.to_bits()));
    }
    out
}

/// The outputs' evaluation at a communication point is taken over by the next step's first
/// evaluation when its inputs match bit for bit (`ReportedEvaluation` in
/// src/model/assembly.rs): it must give a fresh evaluation's loads, power and hints, leave the
/// hints as they were until it is taken over (a snapshot in between holds them), and an
/// evaluation at another state must evaluate afresh.
#[test]
fn the_next_evaluation_takes_over_the_report_only_at_the_same_state() {
    for points in BOTH_CONTACT_RULES {
        let (mut sim, t, s) = rotating_at_12_ms(points);
        let mut other = s.clone();
        other.x[4].y += 1e-7;
        let model = sim.model_mut();
        model.release_friction_lag();
        let hints = model.hints().to_vec();
        let fresh = load_bits(model, t, &s);
        let fresh_hints = model.hints().to_vec();
        model.set_hints(&hints);
        let fresh_other = load_bits(model, t, &other);

        model.set_hints(&hints);
        assert!(model.report(t, &s).unwrap().contact.count >= 10);
        assert_eq!(model.hints(), &hints[..], "the report moved the hints");
        let before = model.evaluation_count();
        let taken = load_bits(model, t, &s);
        assert_eq!(
            model.evaluation_count(),
            before,
            "the report was not taken over"
        );
        assert_eq!(taken, fresh, "{points:?}: the taken-over loads differ");
        assert_eq!(model.hints(), &fresh_hints[..]);

        model.set_hints(&hints);
        model.report(t, &s).unwrap();
        let before = model.evaluation_count();
        let moved = load_bits(model, t, &other);
        assert_eq!(
            model.evaluation_count(),
            before + 1,
            "taken over at another state"
        );
        assert_eq!(moved, fresh_other);
        assert_ne!(moved, fresh);

        // Restoring hints (a snapshot) forgets the report.
        model.set_hints(&hints);
        model.report(t, &s).unwrap();
        model.set_hints(&hints);
        let before = model.evaluation_count();
        assert_eq!(load_bits(model, t, &s), fresh);
        assert_eq!(model.evaluation_count(), before + 1);
    }
}

/// The implicit stages take the friction's lag at the predictor without evaluating the loads
/// again (src/integrator/tr_bdf2.rs): that holds only if the lagged law, at the configuration
/// whose normal forces and frames it holds, gives the thesis law's loads.
#[test]
fn lagged_friction_at_its_own_lag_gives_the_thesis_loads() {
    for points in BOTH_CONTACT_RULES {
        let (mut sim, t, s) = rotating_at_12_ms(points);
        let model = sim.model_mut();
        model.release_friction_lag();
        let thesis = loads_of(model, t, &s);
        assert!(model.report(t, &s).unwrap().contact.count >= 10);
        model.lag_friction();
        let lagged = loads_of(model, t, &s);
        model.release_friction_lag();
        let scale = thesis.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let worst = largest_difference(&thesis, &lagged);
        println!(
            "{points:?}: |lagged − thesis| {:.1e} of {scale:.2e}",
            worst / scale
        );
        assert!(
            worst <= 1e-12 * scale,
            "{points:?}: lagged loads differ by {worst:.3e} (scale {scale:.3e})"
        );
    }
}

/// The stage solver moves the friction's lag to each new iterate without evaluating the loads
/// again (`relag_friction`, src/integrator/tr_bdf2.rs): the loads evaluated at a state under an
/// older lag, plus the change it reports, must be the thesis law's loads at that state.
#[test]
fn moving_the_lag_corrects_the_loads_to_the_thesis_law() {
    for points in BOTH_CONTACT_RULES {
        let mut sim = rotating_in_contact(points);
        sim.advance_to(0.010).expect("advance");
        let (t_a, s_a) = (sim.time(), sim.nodes().clone());
        sim.advance_to(0.012).expect("advance");
        let (t_b, s_b) = (sim.time(), sim.nodes().clone());
        let n = s_b.len();
        let model = sim.model_mut();
        model.release_friction_lag();
        let thesis = loads_of(model, t_b, &s_b);
        // Lag at state a, evaluate at state b (as a line search does), then move the lag.
        loads_of(model, t_a, &s_a);
        model.lag_friction();
        let stale = loads_of(model, t_b, &s_b);
        let mut df = vec![Vector3::zeros(); n];
        let mut dtau = vec![Vector3::zeros(); n];
        model.relag_friction(&mut df, &mut dtau);
        let moved = loads_of(model, t_b, &s_b);
        model.release_friction_lag();
        let delta: Vec<f64> = (0..n)
            .flat_map(|i| {
                df[i]
                    .iter()
                    .chain(dtau[i].iter())
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        let scale = thesis.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let gap = |a: &[f64], b: &[f64]| largest_difference(a, b) / scale;
        let corrected: Vec<f64> = stale.iter().zip(&delta).map(|(a, d)| a + d).collect();
        let (lag_effect, err, err_moved) = (
            gap(&stale, &thesis),
            gap(&corrected, &thesis),
            gap(&moved, &thesis),
        );
        println!(
            "{points:?}: old lag {lag_effect:.1e}, corrected {err:.1e}, evaluated under the moved lag {err_moved:.1e} (of {scale:.2e})"
        );
        assert!(
            lag_effect > 1e-6,
            "{points:?}: the old lag made no difference"
        );
        assert!(err <= 1e-12, "{points:?}: corrected loads off by {err:.3e}");
        assert!(
            err_moved <= 1e-12,
            "{points:?}: moved lag off by {err_moved:.3e}"
        );
    }
}

#[test]
fn rigid_motion_of_an_unstrained_wire_gives_zero_internal_forces() {
    let l0: f64 = 0.05;
    for precurved in [false, true] {
        let rc: f64 = 0.3;
        let alpha = if precurved { l0 / (2.0 * rc) } else { 0.0 };
        let e = l0 * alpha;
        let props = ElementProps {
            l0,
            eps0: SVector::<f64, 6>::from([0.0, 0.0, 0.0, 0.0, e, e]),
            k_axial: 39.3e3 / l0,
            k_torsion: 4.85e-4 / l0.powi(3),
            k_bend_y: 1.3 * 6.14e-4 / l0.powi(3),
            k_bend_z: 0.7 * 6.14e-4 / l0.powi(3),
            damping: 1e-3,
        };
        // Stress-free element: chord at angle α from the node triads (an arc of radius R_c toward +y).
        let xp0 = Vector3::zeros();
        let xq0 = Vector3::new(l0 * alpha.cos(), l0 * alpha.sin(), 0.0);
        let rp0 = nalgebra::Matrix3::identity();
        let rq0 = exp_so3(&Vector3::new(0.0, 0.0, 2.0 * alpha));
        // Large rigid rotation and translation, with the matching rigid velocity field.
        let rot = exp_so3(&Vector3::new(2.0, -1.5, 0.7));
        let shift = Vector3::new(3.0, -7.0, 0.4);
        let omega = Vector3::new(4.0, 1.0, -2.0);
        let v0 = Vector3::new(0.3, 0.1, -0.2);
        let (xp, xq) = (rot * xp0 + shift, rot * xq0 + shift);
        let rates = [
            v0 + omega.cross(&(xp - shift)),
            omega,
            v0 + omega.cross(&(xq - shift)),
            omega,
        ];
        let (loads, sigma) =
            element_loads(&props, &xp, &(rot * rp0), &xq, &(rot * rq0), Some(&rates));
        let fmax = loads.iter().fold(0.0f64, |m, f| m.max(f.norm()));
        println!(
            "precurved {precurved}: |sigma| {:.2e} N, max nodal load {fmax:.2e}",
            sigma.norm()
        );
        assert!(
            sigma.norm() < 1e-7 && fmax < 1e-7,
            "sigma {sigma}, loads {fmax}"
        );
    }
}

#[test]
fn cantilever_tip_deflection_matches_beam_theory_with_8_elements() {
    let length = 0.5;
    // A nearly weightless wire: 0.5 m of the real one would sag by 0.19 m under its own weight.
    let rho_a = 1e-6;
    let mut sc = free_wire(8, length, rho_a);
    let g = 9.81;
    let tip_mass = 1e-6;
    sc.gravity = [0.0, 0.0, -g];
    sc.tip.mass = tip_mass;
    let v = valid(&sc);
    let sim = Simulation::new(&v).expect("equilibrium");
    let tip = sim.nodes().x.last().unwrap();
    let ei = 6.14e-4;
    let (p, q) = (tip_mass * g, rho_a * g);
    let expected = p * length.powi(3) / (3.0 * ei) + q * length.powi(4) / (8.0 * ei);
    let rel = (-tip.z - expected).abs() / expected;
    println!(
        "cantilever: tip deflection {:.6e} m, beam theory {expected:.6e} m, error {:.3} %",
        -tip.z,
        100.0 * rel
    );
    assert!(rel < 5e-3);
}

#[test]
fn end_moment_rolls_the_wire_into_a_full_circle() {
    let length = 0.5;
    let ei = 6.14e-4;
    for elements in [16, 32] {
        let sc = free_wire(elements, length, 1.532e-3);
        let v = valid(&sc);
        let mut model = WireModel::from_scene(&v);
        let mut nodes = model.initial_states();
        let opts = StaticOptions {
            max_move: 0.02,
            max_turn: 0.3,
            max_iterations: 2000,
        };
        let m_full = 2.0 * std::f64::consts::PI * ei / length;
        for step in 1..=20 {
            model.set_tip_load(
                Vector3::zeros(),
                Vector3::new(0.0, 0.0, m_full * step as f64 / 20.0),
            );
            static_equilibrium_with(&mut model, &mut nodes, &opts).expect("static solve");
        }
        let gap = nodes.x.last().unwrap().norm();
        println!(
            "full circle with {elements} elements: tip at {:.3} % of L from the root",
            100.0 * gap / length
        );
        assert!(gap < 0.01 * length);
    }
}

#[test]
fn tip_rotation_is_unwrapped_over_many_turns() {
    // A free, straight wire turned at its clamp by 10 rev/s for 0.5 s follows rigidly: the
    // unwrapped tip rotation counts the 5 turns (wrapped angles would stay within ±π).
    let mut sc = free_wire(10, 0.3, 1.532e-3);
    sc.inputs.rotation = Profile::ConstantSpeed {
        speed: 20.0 * std::f64::consts::PI,
        reversal_period: 0.0,
        start_time: 0.0,
    };
    let v = valid(&sc);
    let mut sim = Simulation::new(&v).unwrap();
    sim.advance_to(0.5).unwrap();
    let o = sim.outputs().unwrap();
    println!(
        "theta_in {:.4} rad, theta_out {:.4} rad",
        o.theta_in, o.theta_out
    );
    assert!((o.theta_in - 10.0 * std::f64::consts::PI).abs() < 1e-9);
    assert!(
        (o.theta_out - o.theta_in).abs() < 0.01 * o.theta_in,
        "theta_out {}",
        o.theta_out
    );
}

#[test]
fn free_wire_dropped_from_rest_lands_near_the_converged_tip() {
    // The peer benchmark (docs/benchmarks.md): 0.8 m steel wire, 40 elements, clamped horizontal, released
    // at rest (solver.initial_state = laid_out) under gravity for 1 s. Converged tip (model notes):
    // (0.7145, −0.3402) m; 40 elements are second-order accurate to about 1.5 mm.
    let s = scene("free_wire_gravity.json");
    let v = valid(&s);
    assert!(!v.solver.start_in_equilibrium);
    let mut sim = Simulation::new(&v).expect("starts from the laid-out wire");
    let o0 = sim.outputs().unwrap();
    assert!(
        (o0.tip[0] - 0.8).abs() < 1e-12 && o0.tip[2].abs() < 1e-12,
        "not laid out straight"
    );
    sim.advance_to(1.0).expect("integrates");
    let o = sim.outputs().unwrap();
    let err = ((o.tip[0] - 0.7145).powi(2) + (o.tip[2] + 0.3402).powi(2)).sqrt();
    println!(
        "free wire, 40 elements: tip ({:.5}, {:.5}) m, {:.2} mm from the converged point",
        o.tip[0],
        o.tip[2],
        1e3 * err
    );
    assert!(err < 2e-3, "tip {:?} is {err} m off", o.tip);
}

#[test]
fn static_equilibrium_converges_in_non_planar_tubes() {
    // Found by the stress test: a wire laid along a centerline bent in two planes (0.05 m line, two
    // 1 rad arcs of R = 0.3 m toward +Y then +Z, 0.1 m line) has an indefinite stiffness at the
    // start, and plain damped Newton walked away (singular pivot / no monotone step). The
    // Levenberg shift of the static solver brings it to rest.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/stress_cases");
    for name in [
        "static_eq_nonplanar_elastic.json",
        "static_eq_nonplanar_rigid_spring.json",
        "static_eq_nonplanar_tight.json",
    ] {
        let s = Scene::from_file(&dir.join(name)).expect("scene parses");
        let mut sim = Simulation::new(&valid(&s))
            .unwrap_or_else(|e| panic!("{name}: static equilibrium failed: {e}"));
        // At rest in equilibrium: the first millisecond with zero input barely moves the tip.
        let tip0 = sim.outputs().unwrap().tip;
        sim.advance_to(1e-3).expect("integrates");
        let moved = (sim.outputs().unwrap().tip - tip0).norm();
        println!("{name}: tip moves {moved:.2e} m in the first ms at rest");
        assert!(moved < 1e-6, "{name}: not at rest, the tip moved {moved} m");
    }
}

#[test]
fn static_equilibrium_stops_at_the_rounding_floor_with_a_shift_on() {
    // Found by the transfer block's identification (fit point 4): the default scene with a bend of
    // R = 0.391 m, θ = 1.014 rad, μ = 0.254 reached its equilibrium to 3e-17 m in 20 iterations,
    // but its line search kept finding rounding noise, the Levenberg shift never returned to 0
    // and the convergence test (plain Newton) was never taken: "not converged after 500
    // iterations". At the rounding floor the plain Newton correction now decides.
    use instrument_in_tube::fmi::instance::{Instance, ModelState};
    use instrument_in_tube::fmi::variables as vars;
    let mut inst = Instance::new("static".into(), None);
    inst.model_state = ModelState::InitializationMode;
    for (vr, v) in [
        (vars::VR_BEND_RADIUS, 0.39080368289537515),
        (vars::VR_BEND_ANGLE, 1.0140307131539155),
        (vars::VR_TUBE_INNER_RADIUS, 0.0020687936781082676),
        (vars::VR_E, 220282935400.11603),
        (vars::VR_MU, 0.2536378103261612),
        (vars::VR_SPRING_EXTENSION, 0.05241255624447541),
    ] {
        inst.set_real(vr, v).unwrap();
    }
    inst.initialize()
        .unwrap_or_else(|e| panic!("static equilibrium failed: {e:?}"));
    // At rest in equilibrium F_in is F_out through the bend (no friction at rest).
    let f_in = inst.get_real(vars::VR_F_IN).unwrap();
    let f_out = inst.get_real(vars::VR_F_OUT).unwrap();
    println!("F_in {f_in} N, F_out {f_out} N");
    assert!(f_in.is_finite() && f_out > 0.0 && (f_in / f_out - 1.0).abs() < 0.01);
}

#[test]
fn static_equilibrium_with_the_tip_beyond_an_exit_that_bends_back() {
    // Found by the stress test (seed 78): a 1.01 m nitinol wire in a tube of two arcs and two
    // Béziers whose tip lies 2.2 cm beyond the exit. The nodes beyond the exit had their
    // perpendicular feet on the tube's earlier arcs, 0.3 m away, and were pulled there by wall
    // forces of tens of newtons; the static solver stalled where a foot jumped between two
    // such arcs. Beyond the exit a point has no foot (Centerline::project): the wire starts.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/stress_cases");
    let s = Scene::from_file(&dir.join("static_eq_tip_beyond_a_bent_back_exit.json"))
        .expect("scene parses");
    let v = valid(&s);
    let tube_length = v.tube.as_ref().unwrap().centerline.length();
    let tip_s = v.wire.proximal_arclength + v.wire.length;
    assert!(
        tip_s > tube_length + 0.02,
        "tip at s = {tip_s} m, exit {tube_length} m"
    );
    let mut sim = Simulation::new(&v).unwrap_or_else(|e| panic!("static equilibrium failed: {e}"));
    let tip0 = sim.outputs().unwrap().tip;
    sim.advance_to(1e-3).expect("integrates");
    let moved = (sim.outputs().unwrap().tip - tip0).norm();
    println!("tip beyond the exit: the tip moves {moved:.2e} m in the first ms at rest");
    assert!(moved < 1e-6, "not at rest, the tip moved {moved} m");
}

#[test]
fn static_equilibrium_with_the_wire_leaving_the_exit_sideways() {
    // Found by the stress test (seed 254): the last of six 0.149 m elements leaves the exit
    // sideways, and its tip node settles beside the exit, centimetres outside the bore. Its wall
    // potential U(x_n) was large there and, scaled by the mouth's weight of its base point's
    // arc length alone, steep and non-smooth where that base point moved: the static solver's
    // line searches stopped after 1e-8 of their direction, 500 iterations without convergence,
    // with sharp ends as with rounded ones. The mouth's rim (ContactLaw::mouth_weight) counts a
    // point pressed e into the wall as e less deep, so beside the exit it feels no wall.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/stress_cases");
    let s = Scene::from_file(&dir.join("static_eq_wire_leaves_the_exit_sideways.json"))
        .expect("scene parses");
    let mut sim =
        Simulation::new(&valid(&s)).unwrap_or_else(|e| panic!("static equilibrium failed: {e}"));
    let tip0 = sim.outputs().unwrap().tip;
    sim.advance_to(1e-3).expect("integrates");
    let moved = (sim.outputs().unwrap().tip - tip0).norm();
    println!("wire leaving the exit sideways: the tip moves {moved:.2e} m in the first ms at rest");
    assert!(moved < 1e-6, "not at rest, the tip moved {moved} m");
}

/// The line-search stage solver (lagged friction, exact line search on the incremental
/// potential) solves the same equations as the trust-region solver: on the chapter-5 combined
/// motion through the start of the rotation (1.75 s) the two runs agree on F_in and M_in to the
/// tolerance's order, and the line search needs fewer retried steps for Newton failures.
#[test]
fn line_search_stage_solver_agrees_with_the_trust_region_solver_and_fails_less() {
    use instrument_in_tube::scene::StageSolverSpec;
    let run = |solver: StageSolverSpec| {
        let mut sc = scene("ch5_combined.json");
        sc.solver.stage_solver = solver;
        let mut sim = Simulation::new(&valid(&sc)).expect("equilibrium");
        let mut rows = Vec::new();
        for k in 1..=110 {
            sim.advance_to(1.7 + 0.002 * k as f64).expect("advance");
            let o = sim.outputs().expect("outputs");
            rows.push((o.f_in, o.m_in));
        }
        (rows, sim.stats().newton_failures)
    };
    let (a, fail_tr) = run(StageSolverSpec::TrustRegion);
    let (b, fail_ls) = run(StageSolverSpec::LineSearch);
    let rel = |pick: &dyn Fn(&(f64, f64)) -> f64| {
        let num: f64 = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (pick(x) - pick(y)).powi(2))
            .sum();
        let den: f64 = a.iter().map(|x| pick(x).powi(2)).sum();
        (num / den).sqrt()
    };
    let (e_f, e_m) = (rel(&|r| r.0), rel(&|r| r.1));
    println!(
        "ch5 1.7-1.92 s: F_in rel. RMS {e_f:.2e}, M_in {e_m:.2e}; Newton failures: trust region \
         {fail_tr}, line search {fail_ls}"
    );
    assert!(e_f < 2e-3 && e_m < 2e-2, "F_in {e_f:e}, M_in {e_m:e}");
    assert!(fail_ls < fail_tr, "{fail_ls} vs {fail_tr}");
}

/// Guards the HRZ lumping (`wire.mass_lumping`, default `hrz`): each element adds ρA·l₀³/78 about
/// both bending axes at each of its end nodes, nothing about the wire's axis and nothing to the
/// translational mass; `nodal` keeps the section's inertia alone. On the rotation scene's 47 mm
/// elements of a 0.5 mm wire the added inertia is three orders of magnitude above the section's.
#[test]
fn hrz_lumping_adds_the_centerline_rotary_inertia_about_the_bending_axes_only() {
    let hrz = scene("ch4_rotation.json");
    assert_eq!(hrz.wire.mass_lumping, MassLumping::Hrz, "the default");
    let mut nodal = hrz.clone();
    nodal.wire.mass_lumping = MassLumping::Nodal;
    let (vh, vn) = (valid(&hrz), valid(&nodal));
    let (mh, mn) = (WireModel::from_scene(&vh), WireModel::from_scene(&vn));
    let l = &vh.wire.element_lengths;
    let n_el = l.len();
    for i in 0..n_el {
        // Free node i is node i + 1: the distal end of element i and, but for the tip, the
        // proximal end of element i + 1.
        let ends = l[i].powi(3) + if i + 1 < n_el { l[i + 1].powi(3) } else { 0.0 };
        let extra = vh.wire.rho_a * ends / 78.0;
        let (jh, jn) = (mh.inertia(i), mn.inertia(i));
        assert_eq!(mh.mass(i), mn.mass(i), "node {i}: translational mass");
        assert_eq!(jh.x, jn.x, "node {i}: inertia about the wire's axis");
        for (h, n) in [(jh.y, jn.y), (jh.z, jn.z)] {
            approx::assert_relative_eq!(h - n, extra, max_relative = 1e-12);
            assert!(
                h > 1000.0 * n,
                "node {i}: {h:e} against the section's {n:e}"
            );
        }
    }
}

/// The planar model's tangents are the 3-D model's, restricted to the in-plane degrees of
/// freedom: K_planar = P·K_3D·P with P = diag(b·bᵀ) per node (b the plane's basis), for both
/// contact rules, with and without the lagged friction, on a wire sliding in contact.
#[test]
fn planar_tangents_are_the_3d_tangents_restricted_to_the_plane() {
    for points in BOTH_CONTACT_RULES {
        for lagged in [false, true] {
            let mut sc = scene("ch4_translation.json");
            sc.tube.as_mut().expect("tube").contact_points = points;
            sc.contact.mu = 0.5;
            let v = valid(&sc);
            let plane = v.fidelity.planar.expect("the scene is planar");
            let mut sim = Simulation::new(&v).expect("equilibrium");
            sim.advance_to(0.05).expect("advance");
            let (t, s) = (sim.time(), sim.nodes().clone());
            let n = s.len();
            let model = sim.model_mut();
            let report = model.report(t, &s).unwrap();
            assert!(
                report.contact.count >= 5,
                "contacts {}",
                report.contact.count
            );
            assert!(s.v.iter().any(|v| v.norm() > 1e-3), "the wire slides");
            if lagged {
                model.lag_friction();
            }
            let dense = |model: &mut WireModel| {
                let mut k = BlockTridiagonal::<6>::zeros(n);
                let mut c = BlockTridiagonal::<6>::zeros(n);
                model.tangents(t, &s, &mut k, &mut c).unwrap();
                (k.to_dense(), c.to_dense())
            };
            let (kp, cp) = dense(model);
            model.set_plane_of_motion(None);
            let (k3, c3) = dense(model);
            model.set_plane_of_motion(Some(plane));
            model.release_friction_lag();
            let b = plane.in_plane_basis();
            let mut p = nalgebra::DMatrix::<f64>::zeros(6 * n, 6 * n);
            for i in 0..n {
                p.view_mut((6 * i, 6 * i), (6, 6))
                    .copy_from(&(b * b.transpose()));
            }
            let rel = |a: &nalgebra::DMatrix<f64>, full: &nalgebra::DMatrix<f64>| {
                let r = &p * full * &p;
                (a - &r).amax() / r.amax().max(f64::MIN_POSITIVE)
            };
            let (ek, ec) = (rel(&kp, &k3), rel(&cp, &c3));
            println!(
                "{points:?}, lagged {lagged}: |K_planar − P·K·P| {ek:.1e}, |C_planar − P·C·P| {ec:.1e} (relative)"
            );
            assert!(cp.amax() > 0.0 && kp.amax() > 0.0);
            assert!(ek < 1e-12 && ec < 1e-12, "{points:?}, lagged {lagged}");
        }
    }
}
