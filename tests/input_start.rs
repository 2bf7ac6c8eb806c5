//! How a run starts when the master's input already moves at the start time (the start-up of
//! `src/fmi/input_motion.rs`): the default scene driven by x_in = 20 mm·sin(2π·1 Hz·t) from t = 0,
//! where the wire starts at rest and the input does not. F_in [N] after the first 1 ms step and at
//! 20 ms, with and without input derivatives, against a 0.1 ms-step reference.

use instrument_in_tube::fmi::instance::{Instance, ModelState};
use instrument_in_tube::fmi::variables as vars;
use std::f64::consts::PI;

const A: f64 = 0.02;
const W: f64 = 2.0 * PI;

/// F_in at every communication point of a run of `n` steps of `h` [s]; with `derivatives` the
/// master passes ẋ and ẍ of the sine (fmi2SetRealInputDerivatives).
fn run(h: f64, n: usize, derivatives: bool) -> Vec<f64> {
    let mut inst = Instance::new("start".into(), None);
    inst.model_state = ModelState::InitializationMode;
    inst.initialize().expect("initialization");
    inst.model_state = ModelState::StepComplete;
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            inst.set_real(vars::VR_X_IN, A * (W * t).sin()).unwrap();
            if derivatives {
                inst.set_input_derivative(vars::VR_X_IN, 1, A * W * (W * t).cos())
                    .unwrap();
                inst.set_input_derivative(vars::VR_X_IN, 2, -A * W * W * (W * t).sin())
                    .unwrap();
            }
            inst.do_step(t, h).expect("step");
            inst.get_real(vars::VR_F_IN).unwrap()
        })
        .collect()
}

#[test]
fn a_moving_input_at_the_start_is_joined_smoothly_and_independently_of_the_step() {
    // 20 ms: 200 reference steps of 0.1 ms, 20 steps of 1 ms.
    let reference = run(1e-4, 200, true);
    let reference_fd = run(1e-4, 200, false);
    let with = run(1e-3, 20, true);
    let without = run(1e-3, 20, false);
    let at = |r: &[f64], k_ms: usize, per_ms: usize| r[k_ms * per_ms - 1];
    let err = |r: &[f64], k: usize| (at(r, k, 1) - at(&reference, k, 10)).abs();
    let err_fd = |r: &[f64], k: usize| (at(r, k, 1) - at(&reference_fd, k, 10)).abs();
    let (first_with, first_without) = (err(&with, 1), err(&without, 1));
    let (late_with, late_without) = (err(&with, 20), err(&without, 20));
    eprintln!(
        "F_in error against the 0.1 ms reference with derivatives [N]: first step {first_with:.2e} \
         (derivatives) / {first_without:.2e} (none); 20 ms {late_with:.2e} / {late_without:.2e}; \
         against the 0.1 ms reference without derivatives: first step {:.2e}, 20 ms {:.2e}; \
         the two references differ by {:.2e} at 20 ms",
        err_fd(&without, 1),
        err_fd(&without, 20),
        (at(&reference, 20, 10) - at(&reference_fd, 20, 10)).abs()
    );
    // With derivatives the master's velocity is known at t = 0: the 1 ms run follows the
    // reference's path from the first step (before the start-up convention: 0.155 N off after
    // the first step, the wire accelerated to Aω within one step).
    assert!(
        first_with < 1e-3,
        "first step with derivatives: {first_with} N"
    );
    assert!(late_with < 1e-3, "20 ms with derivatives: {late_with} N");
    // Without derivatives only one value is known in the first step, so the path holds there
    // (the wire has not moved at 1 ms; F_in is the static value); by 20 ms the run has joined.
    assert!(
        late_without < 1e-3,
        "20 ms without derivatives: {late_without} N"
    );
    // The derivative path is no worse than the other once started.
    let worst = |r: &[f64]| (5..=20).map(|k| err(r, k)).fold(0.0, f64::max);
    assert!(first_with <= first_without && late_with <= late_without);
    assert!(
        worst(&with) <= worst(&without),
        "5..20 ms: {} N with derivatives, {} N without",
        worst(&with),
        worst(&without)
    );
}
