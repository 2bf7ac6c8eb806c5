//! The transfer block (`model = transfer_block`, `src/transfer_block/`) through the instance API
//! as a master drives it: against the full model on the default scene (translation, rotation and
//! combined inputs), its FMU state (get/set and serialized, bit for bit), and its errors.

use instrument_in_tube::fmi::instance::{Failure, Instance, InstanceState, ModelState};
use instrument_in_tube::fmi::variables as vars;
use std::f64::consts::PI;

/// An initialised instance of `model` (1 full, 2 transfer_block) on `scene` ("" the default)
/// with the Enumeration and Real parameters given.
fn instance(
    model: i32,
    scene: &str,
    ints: &[(u32, i32)],
    reals: &[(u32, f64)],
) -> Result<Instance, Failure> {
    let mut inst = Instance::new("tb".into(), Some(resources()));
    inst.model_state = ModelState::InitializationMode;
    inst.set_integer(vars::VR_MODEL, model)?;
    inst.set_string(vars::VR_SCENE_FILE, scene)?;
    for &(vr, v) in ints {
        inst.set_integer(vr, v)?;
    }
    for &(vr, v) in reals {
        inst.set_real(vr, v)?;
    }
    inst.initialize()?;
    inst.model_state = ModelState::StepComplete;
    Ok(inst)
}

/// The repository's scenes as the FMU's resources (the transfer block's table is compiled in
/// when the folder has none).
fn resources() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// The inputs at t and their first two derivatives: (x, ẋ, ẍ), (θ, θ̇, θ̈).
type Input = fn(f64) -> ([f64; 3], [f64; 3]);

fn sine_translation(t: f64) -> ([f64; 3], [f64; 3]) {
    let (a, w) = (0.02, 2.0 * PI);
    (
        [
            a * (w * t).sin(),
            a * w * (w * t).cos(),
            -a * w * w * (w * t).sin(),
        ],
        [0.0; 3],
    )
}

fn sine_rotation(t: f64) -> ([f64; 3], [f64; 3]) {
    let (a, w) = (PI / 2.0, 2.0 * PI * 2.0);
    (
        [0.0; 3],
        [
            a * (w * t).sin(),
            a * w * (w * t).cos(),
            -a * w * w * (w * t).sin(),
        ],
    )
}

/// 5 mm/s pushing, reversing at 0.5 s, with 2 rev/s of rotation: v_c/v_a = r_o·ω/v_a = 0.63 on the
/// Ø0.5 mm wire.
fn combined(t: f64) -> ([f64; 3], [f64; 3]) {
    let v = 5e-3;
    let x = if t < 0.5 { v * t } else { v * (1.0 - t) };
    let xd = if t < 0.5 { v } else { -v };
    ([x, xd, 0.0], [2.0 * PI * 2.0 * t, 2.0 * PI * 2.0, 0.0])
}

/// Steps of `h` to `end`, returning (t, x_out, F_in, M_in, θ_out, F_out) after each.
fn run(inst: &mut Instance, input: Input, h: f64, end: f64) -> Vec<[f64; 6]> {
    run_from(inst, input, 0.0, h, end)
}

/// [`run`] from the communication point `t0` on, for `duration`.
fn run_from(inst: &mut Instance, input: Input, t0: f64, h: f64, duration: f64) -> Vec<[f64; 6]> {
    let n = (duration / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    let mut t = t0;
    for _ in 0..n {
        let (x, th) = input(t);
        for (vr, v) in [(vars::VR_X_IN, x), (vars::VR_THETA_IN, th)] {
            inst.set_real(vr, v[0]).unwrap();
            inst.set_input_derivative(vr, 1, v[1]).unwrap();
            inst.set_input_derivative(vr, 2, v[2]).unwrap();
        }
        inst.do_step(t, h)
            .unwrap_or_else(|e| panic!("step at {t}: {e:?}"));
        t = inst.time;
        let g = |vr| inst.get_real(vr).unwrap();
        out.push([
            t,
            g(vars::VR_X_OUT),
            g(vars::VR_F_IN),
            g(vars::VR_M_IN),
            g(vars::VR_THETA_OUT),
            g(vars::VR_F_OUT),
        ]);
    }
    out
}

/// RMS of (a − b) over t > t_min in column `c`, and the RMS of b there.
fn rms(a: &[[f64; 6]], b: &[[f64; 6]], c: usize, t_min: f64) -> (f64, f64) {
    let (mut e, mut s, mut n) = (0.0, 0.0, 0.0);
    for (p, q) in a.iter().zip(b).filter(|(p, _)| p[0] > t_min) {
        e += (p[c] - q[c]).powi(2);
        s += q[c].powi(2);
        n += 1.0;
    }
    ((e / n).sqrt(), (s / n).sqrt())
}

fn max_diff(a: &[[f64; 6]], b: &[[f64; 6]], c: usize, t_min: f64) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(p, _)| p[0] > t_min)
        .map(|(p, q)| (p[c] - q[c]).abs())
        .fold(0.0, f64::max)
}

const QUASI_STATIC_ON: (u32, i32) = (vars::VR_QUASI_STATIC, vars::FIDELITY_ON);

/// Both models on `scene` ("" the default) under `input` with 1 ms steps to `end`: the full
/// model's run (quasi-static), the block's, and the number of blocks in its chain.
fn both_models(scene: &str, input: Input, end: f64) -> (Vec<[f64; 6]>, Vec<[f64; 6]>, usize) {
    let mut full = instance(1, scene, &[QUASI_STATIC_ON], &[]).unwrap();
    let mut block = instance(2, scene, &[], &[]).unwrap();
    let blocks = block.block.as_ref().unwrap().chain.blocks.len();
    (
        run(&mut full, input, 1e-3, end),
        run(&mut block, input, 1e-3, end),
        blocks,
    )
}

#[test]
fn translation_matches_the_full_model_on_the_default_scene() {
    let (f, b, _) = both_models("", sine_translation, 2.0);
    let (e, s) = rms(&b, &f, 2, 0.5);
    let dx = max_diff(&b, &f, 1, 0.5);
    if std::env::var_os("TB_DUMP").is_some() {
        for k in (1000..2000).step_by(20) {
            eprintln!(
                "t {:.3} x full {:.3} block {:.3} F full {:.4} block {:.4}",
                f[k][0],
                f[k][1] * 1e3,
                b[k][1] * 1e3,
                f[k][2],
                b[k][2]
            );
        }
    }
    let (ex, _) = rms(&b, &f, 1, 0.5);
    eprintln!(
        "translation: F_in RMS {:.2} %, x_out RMS {:.3} mm, max {:.3} mm",
        100.0 * e / s,
        ex * 1e3,
        dx * 1e3
    );
    // The targets: F_in ≤ 3 % RMS (measured 0.95 %), x_out within 0.1 mm (0.059 mm at
    // most, at the reversals).
    assert!(e / s < 0.03, "F_in RMS {} %", 100.0 * e / s);
    assert!(ex < 1e-4, "x_out RMS {ex} m");
    assert!(dx < 1e-4, "x_out max {dx} m");
}

#[test]
fn rotation_matches_the_full_model_on_the_default_scene() {
    let (f, b, _) = both_models("", sine_rotation, 1.0);
    let (e, s) = rms(&b, &f, 3, 0.25);
    let dth = max_diff(&b, &f, 4, 0.25);
    for k in (250..1000)
        .step_by(25)
        .filter(|_| std::env::var_os("TB_DUMP").is_some())
    {
        eprintln!(
            "t {:.3} M full {:.3e} block {:.3e} th full {:.4} block {:.4} F full {:.3} block {:.3}",
            f[k][0], f[k][3], b[k][3], f[k][4], b[k][4], f[k][2], b[k][2]
        );
    }
    eprintln!(
        "rotation: M_in RMS {:.2} %, theta_out max {:.4} rad",
        100.0 * e / s,
        dth
    );
    // The target M_in ≤ 5 %: measured 1.97 % (the elements creep with the regularised
    // friction, docs/transfer_block.md).
    assert!(e / s < 0.03, "M_in RMS {} %", 100.0 * e / s);
    assert!(dth < 0.01, "theta_out {dth} rad");
}

#[test]
fn combined_motion_matches_the_full_models_zeta() {
    let (f, b, _) = both_models("", combined, 1.0);
    let mu_theta = 0.2 * PI / 2.0;
    // ζ (Eq. 5.11, + retracting) averaged over the second half of each stroke.
    let zeta = |r: &[[f64; 6]], from: f64, to: f64| {
        let v: Vec<f64> = r
            .iter()
            .filter(|p| p[0] > from && p[0] <= to)
            .map(|p| (p[2] / p[5]).ln() / mu_theta)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    for (from, to) in [(0.25, 0.5), (0.75, 1.0)] {
        let (zf, zb) = (zeta(&f, from, to), zeta(&b, from, to));
        eprintln!("combined {from}-{to} s: zeta full {zf:.4}, block {zb:.4}");
        assert!((zf - zb).abs() < 0.03, "zeta {zb} against {zf}");
    }
    let (e, s) = rms(&b, &f, 2, 0.25);
    eprintln!("combined: F_in RMS {:.2} %", 100.0 * e / s);
}

#[test]
fn the_fmu_state_continues_bit_for_bit_also_serialized_into_a_fresh_instance() {
    let mut a = instance(2, "", &[], &[]).unwrap();
    run(&mut a, combined, 1e-3, 0.3);
    let saved = a.save();
    let bytes = saved.to_bytes();
    let t0 = a.time;
    let first = run_from(&mut a, combined, t0, 1e-3, 0.1);
    a.restore(&saved).unwrap();
    let again = run_from(&mut a, combined, t0, 1e-3, 0.1);
    assert_eq!(first, again);
    let mut fresh = Instance::new("fresh".into(), Some(resources()));
    fresh
        .restore(&InstanceState::from_bytes(&bytes).unwrap())
        .unwrap();
    assert_eq!(fresh.get_integer(vars::VR_MODEL).unwrap(), 2);
    assert_eq!(run_from(&mut fresh, combined, t0, 1e-3, 0.1), first);
    // A full model's state into a block instance rebuilds the full model there.
    let full = instance(1, "", &[QUASI_STATIC_ON], &[]).unwrap();
    let st = full.save();
    a.restore(&st).unwrap();
    assert!(a.sim.is_some() && a.block.is_none());
}

#[test]
fn bad_values_and_scenes_are_errors_with_the_reason() {
    let mut inst = Instance::new("tb".into(), None);
    inst.model_state = ModelState::InitializationMode;
    let e = inst.set_integer(vars::VR_MODEL, 3).unwrap_err();
    assert_eq!(
        e.message(),
        "model = 3 is not an item of Model: 1 (full), 2 (transfer_block)"
    );
    // The scene checks are the full model's.
    let e = instance(2, "", &[], &[(vars::VR_MU, -0.1)]).err().unwrap();
    let f = instance(1, "", &[], &[(vars::VR_MU, -0.1)]).err().unwrap();
    assert_eq!(e, f);
    // Without a tube there is no bend.
    let e = instance(2, "free_wire_gravity.json", &[], &[])
        .err()
        .unwrap();
    assert!(e.message().contains("needs a tube"), "{}", e.message());
}

#[test]
fn the_whip_flag_rises_where_the_full_model_whips() {
    // Pre-curvature R_c = 0.3 m: β ≈ 2, the full model snaps under 2 rev/s (docs/VALIDATION.md);
    // R_c = 1.2 m: β ≈ 0.45, no whipping.
    let spin = |t: f64| ([0.0; 3], [2.0 * PI * 2.0 * t, 2.0 * PI * 2.0, 0.0]);
    for (rc, whips) in [(0.3, true), (1.2, false)] {
        let mut b = instance(2, "", &[], &[(vars::VR_PRECURVATURE_RADIUS, rc)]).unwrap();
        let beta = b.get_real(vars::VR_STABILITY_INDEX).unwrap();
        run(&mut b, spin, 1e-3, 0.5);
        let flag = b.get_integer(vars::VR_WHIP_FLAG).unwrap();
        eprintln!("R_c = {rc} m: beta = {beta:.3}, whip_flag = {flag}");
        assert_eq!(flag == 1, whips, "R_c = {rc} m, beta = {beta}");
        assert_eq!(beta > 1.0, whips);
    }
}

/// F_in relative RMS and x_out RMS \[m\] of the block against the full model on `scene` under the
/// 20 mm 1 Hz sine, t > 0.5 s, checking the chain has `blocks` blocks.
fn chain_against_the_full_model(scene: &str, blocks: usize) -> (f64, f64) {
    let (f, b, n) = both_models(scene, sine_translation, 2.0);
    assert_eq!(n, blocks);
    let (e, s) = rms(&b, &f, 2, 0.5);
    let (ex, _) = rms(&b, &f, 1, 0.5);
    for k in (1000..2000)
        .step_by(50)
        .filter(|_| std::env::var_os("TB_DUMP").is_some())
    {
        eprintln!(
            "t {:.3} x_out full {:.3} block {:.3} mm, F_in full {:.4} block {:.4}, F_out full {:.4} block {:.4} N",
            f[k][0], f[k][1] * 1e3, b[k][1] * 1e3, f[k][2], b[k][2], f[k][5], b[k][5]
        );
    }
    eprintln!(
        "{scene}: {n} blocks, F_in RMS {:.2} %, x_out RMS {:.3} mm, F_out at rest {:.3} N \
         (full {:.3} N)",
        100.0 * e / s,
        ex * 1e3,
        b[0][5],
        f[0][5]
    );
    (e / s, ex)
}

#[test]
fn a_chain_of_two_blocks_matches_the_full_model_on_a_two_bend_3d_tube() {
    // scenes/two_bend_3d.json: 90° toward +Y, then 90° toward +Z; the tension passes from block
    // to block (ln(F_in/F_out) = ±μ(θ_1 + θ_2) in sliding).
    let (rel, ex) = chain_against_the_full_model("two_bend_3d.json", 2);
    // The target for chained blocks: F_in ≤ 5 % RMS (measured 3.50 %).
    assert!(rel < 0.05, "F_in RMS {} %", 100.0 * rel);
    assert!(ex < 2e-4, "x_out RMS {ex} m");
}

#[test]
fn the_bezier_tube_of_chapter_2_as_a_chain_of_arcs_matches_the_full_model() {
    // scenes/ch2_bezier_tube_block.json: the S-curve of Eq. 2.10 (π/2 one way, π/2 back), cut at
    // its inflection and into pieces of π/8: eight arcs (params::curve_arcs).
    let (rel, ex) = chain_against_the_full_model("ch2_bezier_tube_block.json", 8);
    // The target for chained blocks: F_in ≤ 5 % RMS (measured 4.31 %; x_out 0.216 mm).
    assert!(rel < 0.05, "F_in RMS {} %", 100.0 * rel);
    assert!(ex < 3e-4, "x_out RMS {ex} m");
}
