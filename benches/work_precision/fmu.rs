//! Cost of one `fmi2DoStep` through the FMI 2.0 API, as a master calls it: the crate's exported
//! `fmi2*` functions called in-process (the same code as `binaries/linux64/InstrumentInTube.so`,
//! built with the same release profile), as `tests/fmi_boundary.rs` does.
//!
//! Default scene (no `scene_file`), x_in = 20 mm·sin(2π·1 Hz·t) set before every step with
//! `input_interpolation = extrapolate` (fmpy sets no input derivatives), 1 ms communication steps; each `fmi2DoStep` call is timed on its own, in wall time (`Instant`) and in
//! the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`, which excludes waiting for the CPU on a shared
//! machine); F_in is read back after it (not timed). Units: µs per call, s of simulated time.

use super::runner::thread_cpu_seconds;
use fmi_sys::fmi2::*;
use instrument_in_tube::fmi::model_description::GUID;
use instrument_in_tube::fmi::variables as vars;
use instrument_in_tube::fmi::*;
use std::ffi::CString;
use std::ptr::null_mut;
use std::time::Instant;

/// Timing of a run of communication steps.
#[derive(Debug, Clone)]
pub struct StepTiming {
    pub steps: usize,
    pub h: f64,
    pub duration: f64,
    /// Wall time of `fmi2Instantiate` … `fmi2ExitInitializationMode` [s].
    pub init_wall: f64,
    /// Wall time per call [µs].
    pub median_us: f64,
    pub p90_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub mean_us: f64,
    /// CPU time of the calling thread per call [µs] (waiting for the CPU excluded).
    pub cpu_median_us: f64,
    pub cpu_p90_us: f64,
    pub cpu_p99_us: f64,
    pub cpu_max_us: f64,
    pub cpu_mean_us: f64,
    /// F_in at the end [N] (a sanity value: a few newtons with the spring).
    pub f_in_end: f64,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// Runs `duration` seconds of the default scene in steps of `h` through the FMI API.
pub fn time_do_step(duration: f64, h: f64) -> Result<StepTiming, String> {
    let callbacks = Box::leak(Box::new(fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }));
    let name = CString::new("work_precision").unwrap();
    let guid = CString::new(GUID).unwrap();
    let resources = CString::new(format!("file://{}/scenes/", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let ok = |s: fmi2Status, what: &str| {
        if s == fmi2Status_fmi2OK {
            Ok(())
        } else {
            Err(format!("{what} returned status {s}"))
        }
    };
    let t_init = Instant::now();
    // SAFETY: the arguments are valid C strings and a callback table that lives for the process;
    // the component is used only between instantiate and free.
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            resources.as_ptr(),
            callbacks,
            0,
            0,
        );
        if c.is_null() {
            return Err("fmi2Instantiate returned NULL".into());
        }
        ok(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, duration),
            "fmi2SetupExperiment",
        )?;
        // A sine sampled without derivatives: `extrapolate` makes it a smooth ramp (under the
        // default `hold` it is a staircase the wire follows in stick-slip jumps).
        let (vr, v) = (
            vars::VR_INPUT_INTERPOLATION,
            vars::INTERPOLATION_EXTRAPOLATE,
        );
        ok(fmi2SetInteger(c, &vr, 1, &v), "fmi2SetInteger")?;
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode",
        )?;
        ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")?;
        let init_wall = t_init.elapsed().as_secs_f64();
        let steps = (duration / h).round() as usize;
        let mut times = Vec::with_capacity(steps);
        let mut cpu = Vec::with_capacity(steps);
        let mut f_in = 0.0;
        for k in 0..steps {
            let t = k as f64 * h;
            let x = 0.02 * (2.0 * std::f64::consts::PI * t).sin();
            let vr = vars::VR_X_IN;
            ok(fmi2SetReal(c, &vr, 1, &x), "fmi2SetReal")?;
            let c0 = thread_cpu_seconds();
            let t0 = Instant::now();
            let s = fmi2DoStep(c, t, h, 1);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            cpu.push((thread_cpu_seconds() - c0) * 1e6);
            ok(s, &format!("fmi2DoStep at t = {t}"))?;
            let vr = vars::VR_F_IN;
            ok(fmi2GetReal(c, &vr, 1, &mut f_in), "fmi2GetReal")?;
        }
        ok(fmi2Terminate(c), "fmi2Terminate")?;
        fmi2FreeInstance(c);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (mean_us, cpu_mean_us) = (mean(&times), mean(&cpu));
        times.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        Ok(StepTiming {
            steps,
            h,
            duration,
            init_wall,
            median_us: percentile(&times, 0.5),
            p90_us: percentile(&times, 0.9),
            p99_us: percentile(&times, 0.99),
            max_us: *times.last().unwrap(),
            mean_us,
            cpu_median_us: percentile(&cpu, 0.5),
            cpu_p90_us: percentile(&cpu, 0.9),
            cpu_p99_us: percentile(&cpu, 0.99),
            cpu_max_us: *cpu.last().unwrap(),
            cpu_mean_us,
            f_in_end: f_in,
        })
    }
}
