//! What an input means within a communication step (`src/fmi/input_motion.rs`), on the default
//! scene through the instance API as a master drives it:
//! - a held input stays held: the outputs do not depend on the communication step (1 ms to 0.3 s)
//!   when the inputs are constant;
//! - input derivatives are followed: a sine with its derivatives gives the same outputs at 0.1 ms,
//!   1 ms, 10 ms and 50 ms steps, also at the start, where the input already moves and the wire
//!   does not;
//! - no force spike from a short step: steps of 1e-9 s … 0.3 s inserted into a held input, and of
//!   1e-9 s … 10 ms into a sine with derivatives, keep F_in within the envelope of the 1 ms run.
//!   (Longer steps of a sine are what the master asks for: a quadratic extrapolated over 0.3 s,
//!   then a jump back to the sine. A sine sampled without derivatives under `hold` is a staircase
//!   the wire follows in stick–slip steps; its force ripple is the master's input, not the step's.)

use instrument_in_tube::fmi::instance::{Instance, ModelState};
use instrument_in_tube::fmi::variables as vars;
use std::f64::consts::PI;

const A: f64 = 0.02;
const W: f64 = 2.0 * PI;

#[derive(Clone, Copy, PartialEq)]
enum Input {
    /// x_in = 3 mm from the start on.
    Held,
    /// 20 mm·sin(2π·1 Hz·t), with or without its derivatives.
    Sine { derivatives: bool },
}

fn instance() -> Instance {
    let mut inst = Instance::new("input".into(), None);
    inst.model_state = ModelState::InitializationMode;
    inst.initialize().expect("initialization");
    inst.model_state = ModelState::StepComplete;
    inst
}

/// One step from `t` of `h` with the input's value (and derivatives) at t; returns (x_out, F_in).
fn step(inst: &mut Instance, input: Input, t: f64, h: f64) -> (f64, f64) {
    match input {
        Input::Held => inst.set_real(vars::VR_X_IN, 0.003).unwrap(),
        Input::Sine { derivatives } => {
            inst.set_real(vars::VR_X_IN, A * (W * t).sin()).unwrap();
            if derivatives {
                inst.set_input_derivative(vars::VR_X_IN, 1, A * W * (W * t).cos())
                    .unwrap();
                inst.set_input_derivative(vars::VR_X_IN, 2, -A * W * W * (W * t).sin())
                    .unwrap();
            }
        }
    }
    inst.do_step(t, h)
        .unwrap_or_else(|e| panic!("step {t} + {h}: {e:?}"));
    (
        inst.get_real(vars::VR_X_OUT).unwrap(),
        inst.get_real(vars::VR_F_IN).unwrap(),
    )
}

/// (x_out, F_in) at the multiples of `every` up to `end`, stepping by `h` (h divides `every`).
fn run(input: Input, h: f64, every: f64, end: f64) -> Vec<(f64, f64)> {
    let mut inst = instance();
    let per = (every / h).round() as usize;
    let n = (end / h).round() as usize;
    let mut out = Vec::new();
    for k in 0..n {
        let r = step(&mut inst, input, k as f64 * h, h);
        if (k + 1) % per == 0 {
            out.push(r);
        }
    }
    out
}

#[test]
fn a_held_input_gives_outputs_independent_of_the_step() {
    let reference = run(Input::Held, 1e-3, 0.3, 0.6);
    for h in [1e-2, 0.1, 0.3] {
        let r = run(Input::Held, h, 0.3, 0.6);
        for (k, (a, b)) in r.iter().zip(&reference).enumerate() {
            let (dx, df) = ((a.0 - b.0).abs(), (a.1 - b.1).abs());
            eprintln!(
                "held 3 mm, {h} s steps, t = {} s: x_out {:.6} mm ({:.1e} mm off 1 ms steps), \
                 F_in {:.5} N ({df:.1e} N off)",
                0.3 * (k + 1) as f64,
                1e3 * a.0,
                1e3 * dx,
                a.1
            );
            assert!(dx < 2e-6, "x_out {dx} m off with {h} s steps");
            assert!(df < 2e-3, "F_in {df} N off with {h} s steps");
        }
    }
}

#[test]
fn input_derivatives_are_followed_whatever_the_step() {
    // 0.1 s, every 10 ms: the start (the wire at rest, the input moving at Aω) and the rise.
    let reference = run(Input::Sine { derivatives: true }, 1e-4, 1e-2, 0.1);
    let mut worst = 0.0f64;
    for h in [1e-3, 1e-2] {
        let r = run(Input::Sine { derivatives: true }, h, 1e-2, 0.1);
        for (a, b) in r.iter().zip(&reference) {
            worst = worst.max((a.1 - b.1).abs());
            assert!((a.0 - b.0).abs() < 1e-5, "x_out with {h} s steps");
        }
    }
    let coarse = run(Input::Sine { derivatives: true }, 5e-2, 5e-2, 0.1);
    for (k, a) in coarse.iter().enumerate() {
        let b = reference[5 * (k + 1) - 1];
        worst = worst.max((a.1 - b.1).abs());
    }
    eprintln!("sine with derivatives, 1/10/50 ms against 0.1 ms steps: F_in within {worst:.2e} N");
    assert!(worst < 0.05, "F_in {worst} N off the 0.1 ms run");
}

#[test]
fn no_step_from_1e_9_s_to_0_3_s_makes_a_force_spike() {
    let all = [1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 0.1, 0.3];
    for (input, hs) in [
        (Input::Held, &all[..]),
        (Input::Sine { derivatives: true }, &all[..5]),
    ] {
        // The envelope of F_in over 0.7 s with 1 ms steps.
        let reference = run(input, 1e-3, 1e-3, 0.7);
        let (lo, hi) = reference
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, u), r| (l.min(r.1), u.max(r.1)));
        let margin = 0.05 * (hi - lo).max(hi.abs());
        for &h in hs {
            let mut inst = instance();
            let mut t = 0.0;
            // 0.2 s of 1 ms steps, three steps of h, then 1 ms steps again for 0.1 s.
            let mut worst = 0.0f64;
            let schedule = (0..200)
                .map(|_| 1e-3)
                .chain((0..3).map(|_| h))
                .chain((0..100).map(|_| 1e-3));
            for dt in schedule {
                let (_, f) = step(&mut inst, input, t, dt);
                t += dt;
                let out = (lo - margin - f).max(f - hi - margin).max(0.0);
                worst = worst.max(out);
            }
            assert!(
                worst == 0.0,
                "h = {h} s: F_in left [{lo}, {hi}] N by {worst} N"
            );
        }
        eprintln!("F_in stays within [{lo:.4}, {hi:.4}] N ± {margin:.4} N for every h");
    }
}
