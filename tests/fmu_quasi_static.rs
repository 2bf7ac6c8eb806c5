//! The quasi-static mode through the FMU's parameters: the default scene rotated by
//! θ_in = (π/2)·sin(2π·2 Hz·t) at 10 ms communication steps (with input derivatives, so that both
//! runs follow the same path whatever the step), once with
//! `quasi_static = off` (dynamic, TR-BDF2) and once with `quasi_static = on`, and with `auto` and
//! a declared `input_bandwidth`. The comparison covers the first `DURATION` of the rotation:
//! 50 ms, a tenth of its period (the rise to 59 % of the amplitude). Measured: theta_out 0.040 %
//! RMS, M_in 0.25 % RMS. The CPU times of both runs are printed (process CPU time,
//! `CLOCK_PROCESS_CPUTIME_ID`), not asserted: speed lives in the benchmarks
//! (docs/benchmarks.md). The whole period is the `#[ignore]`d test below.

use instrument_in_tube::fmi::instance::{Instance, ModelState};
use instrument_in_tube::fmi::variables as vars;
use std::f64::consts::PI;

const AMPLITUDE: f64 = PI / 2.0;
const FREQUENCY: f64 = 2.0;
const STEP: f64 = 1e-2;
const DURATION: f64 = 0.05;

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0);
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

struct Run {
    theta_out: Vec<f64>,
    m_in: Vec<f64>,
    cpu: f64,
    quasi_static: bool,
}

/// The rotation with `quasi_static` = `switch` (and `input_bandwidth` = `bandwidth` if > 0).
fn rotation(switch: i32, bandwidth: f64, duration: f64) -> Run {
    let mut inst = Instance::new("qs".into(), None);
    inst.model_state = ModelState::InitializationMode;
    inst.set_integer(vars::VR_QUASI_STATIC, switch).unwrap();
    if bandwidth > 0.0 {
        inst.set_real(vars::VR_INPUT_BANDWIDTH, bandwidth).unwrap();
    }
    inst.initialize().expect("initialization");
    inst.model_state = ModelState::StepComplete;
    let w = 2.0 * PI * FREQUENCY;
    let n = (duration / STEP).round() as usize;
    let (mut theta_out, mut m_in) = (Vec::new(), Vec::new());
    let started = cpu_seconds();
    for k in 0..n {
        let t = k as f64 * STEP;
        inst.set_real(vars::VR_THETA_IN, AMPLITUDE * (w * t).sin())
            .unwrap();
        inst.set_input_derivative(vars::VR_THETA_IN, 1, AMPLITUDE * w * (w * t).cos())
            .unwrap();
        inst.set_input_derivative(vars::VR_THETA_IN, 2, -AMPLITUDE * w * w * (w * t).sin())
            .unwrap();
        inst.do_step(t, STEP).expect("step");
        theta_out.push(inst.get_real(vars::VR_THETA_OUT).unwrap());
        m_in.push(inst.get_real(vars::VR_M_IN).unwrap());
    }
    Run {
        theta_out,
        m_in,
        cpu: cpu_seconds() - started,
        quasi_static: inst.sim.as_ref().unwrap().quasi_static(),
    }
}

/// max |a − b| / max |b| and √mean (a − b)² / √mean b².
fn deviation(a: &[f64], b: &[f64]) -> (f64, f64) {
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let max = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (max / peak, (num / den).sqrt())
}

fn compare(duration: f64) {
    let dynamic = rotation(vars::FIDELITY_OFF, 0.0, duration);
    let qs = rotation(vars::FIDELITY_ON, 0.0, duration);
    assert!(!dynamic.quasi_static && qs.quasi_static);
    let (theta_max, theta_rms) = deviation(&qs.theta_out, &dynamic.theta_out);
    let (m_max, m_rms) = deviation(&qs.m_in, &dynamic.m_in);
    let speedup = dynamic.cpu / qs.cpu;
    eprintln!(
        "rotation (π/2) sin(2π·2 Hz·t), default scene, {duration} s at {STEP} s steps: theta_out \
         max {:.3} % / RMS {:.3} %, M_in max {:.3} % / RMS {:.3} % of the dynamic run; CPU \
         dynamic {:.2} s, quasi-static {:.4} s: {speedup:.0}x",
        100.0 * theta_max,
        100.0 * theta_rms,
        100.0 * m_max,
        100.0 * m_rms,
        dynamic.cpu,
        qs.cpu
    );
    assert!(theta_rms < 0.01, "theta_out RMS {theta_rms}");
    assert!(m_rms < 0.01, "M_in RMS {m_rms}");
}

#[test]
fn quasi_static_rotation_is_within_1_percent_of_dynamic() {
    compare(DURATION);
}

#[test]
#[ignore = "the dynamic run of a full period takes minutes"]
fn quasi_static_rotation_full_period() {
    compare(1.0 / FREQUENCY);
}

#[test]
fn auto_with_a_declared_bandwidth_picks_quasi_static_below_f1_over_10() {
    // Default scene: f1 = 228 Hz, so 2 Hz is quasi-static and 50 Hz is not; undeclared: dynamic.
    assert!(rotation(vars::FIDELITY_AUTO, 2.0, 0.01).quasi_static);
    assert!(!rotation(vars::FIDELITY_AUTO, 50.0, 0.01).quasi_static);
    assert!(!rotation(vars::FIDELITY_AUTO, 0.0, 0.01).quasi_static);
}
