//! Cost of one `fmi2DoStep` through the FMI 2.0 API, as a master calls it: the crate's exported
//! `fmi2*` functions called in-process (the same code as `binaries/linux64/InstrumentInTube.so`,
//! built with the bench profile, whose settings are those of the `fmu-release` profile the shipped
//! binary is built with), as `tests/fmi_boundary.rs` does.
//!
//! Default scene (no `scene_file`), x_in = 20 mm·sin(2π·1 Hz·t) set before every step with
//! `input_interpolation = extrapolate` (fmpy sets no input derivatives), 1 ms communication steps; each `fmi2DoStep` call is timed on its own, in wall time (`Instant`) and in
//! the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`, which excludes waiting for the CPU on a shared
//! machine); F_in is read back after it (not timed). Units: µs per call, s of simulated time.
//!
//! [`coarse_steps`]: the same scene in 10 ms communication steps with the input derivatives set,
//! its speed and its F_in error against a run at a tight tolerance on the same input path.
//!
//! Both run at several tolerances passed as a master does, through `fmi2SetupExperiment` (it
//! sets rtol; the absolute tolerances follow it), each with its F_in error against a tight run.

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
    /// The tolerance passed to `fmi2SetupExperiment` (None: the scene's rtol 1e-4).
    pub tolerance: Option<f64>,
    /// F_in error (relative RMS over the communication points) against the same input path at
    /// [`REFERENCE_TOLERANCES`].
    pub f_in_error: f64,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// How a run drives the FMU.
#[derive(Debug, Clone, Copy)]
struct Drive<'a> {
    duration: f64,
    h: f64,
    /// A scene file (an absolute path); None: the default scene.
    scene_file: Option<&'a str>,
    /// The tolerance `fmi2SetupExperiment` passes (it sets rtol, and the absolute tolerances
    /// follow it); None: no tolerance defined (the scene's own).
    tolerance: Option<f64>,
    /// Set the sine's first and second derivatives with every value
    /// (`fmi2SetRealInputDerivatives`, input_interpolation `hold`), so that the input path is the
    /// same piecewise quadratic whatever the FMU's tolerance; otherwise `extrapolate` the values.
    derivatives: bool,
}

/// What a run gives back: per-call wall and CPU times [µs], F_in after each step [N].
struct Record {
    init_wall: f64,
    wall_us: Vec<f64>,
    cpu_us: Vec<f64>,
    f_in: Vec<f64>,
}

/// Runs the default scene as `d` says, through the FMI API.
fn drive(d: Drive<'_>) -> Result<Record, String> {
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
    let omega = 2.0 * std::f64::consts::PI;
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
            fmi2SetupExperiment(
                c,
                i32::from(d.tolerance.is_some()),
                d.tolerance.unwrap_or(0.0),
                0.0,
                1,
                d.duration,
            ),
            "fmi2SetupExperiment",
        )?;
        if !d.derivatives {
            // A sine sampled without derivatives: `extrapolate` makes it a smooth ramp (under the
            // default `hold` it is a staircase the wire follows in stick-slip jumps).
            let (vr, v) = (
                vars::VR_INPUT_INTERPOLATION,
                vars::INTERPOLATION_EXTRAPOLATE,
            );
            ok(fmi2SetInteger(c, &vr, 1, &v), "fmi2SetInteger")?;
        }
        if let Some(file) = d.scene_file {
            let file = CString::new(file).map_err(|e| e.to_string())?;
            let (vr, p) = (vars::VR_SCENE_FILE, file.as_ptr());
            ok(fmi2SetString(c, &vr, 1, &p), "fmi2SetString(scene_file)")?;
        }
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode",
        )?;
        ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")?;
        let init_wall = t_init.elapsed().as_secs_f64();
        let steps = (d.duration / d.h).round() as usize;
        let mut rec = Record {
            init_wall,
            wall_us: Vec::with_capacity(steps),
            cpu_us: Vec::with_capacity(steps),
            f_in: Vec::with_capacity(steps),
        };
        for k in 0..steps {
            let t = k as f64 * d.h;
            let x = 0.02 * (omega * t).sin();
            let vr = vars::VR_X_IN;
            ok(fmi2SetReal(c, &vr, 1, &x), "fmi2SetReal")?;
            if d.derivatives {
                let vrs = [vr, vr];
                let order = [1, 2];
                let der = [
                    0.02 * omega * (omega * t).cos(),
                    -0.02 * omega * omega * (omega * t).sin(),
                ];
                ok(
                    fmi2SetRealInputDerivatives(c, vrs.as_ptr(), 2, order.as_ptr(), der.as_ptr()),
                    "fmi2SetRealInputDerivatives",
                )?;
            }
            let c0 = thread_cpu_seconds();
            let t0 = Instant::now();
            let s = fmi2DoStep(c, t, d.h, 1);
            rec.wall_us.push(t0.elapsed().as_secs_f64() * 1e6);
            rec.cpu_us.push((thread_cpu_seconds() - c0) * 1e6);
            ok(s, &format!("fmi2DoStep at t = {t}"))?;
            let vr = vars::VR_F_IN;
            let mut f_in = 0.0;
            ok(fmi2GetReal(c, &vr, 1, &mut f_in), "fmi2GetReal")?;
            rec.f_in.push(f_in);
        }
        ok(fmi2Terminate(c), "fmi2Terminate")?;
        fmi2FreeInstance(c);
        Ok(rec)
    }
}

/// Runs `duration` seconds of the default scene in steps of `h` through the FMI API at each of
/// `tolerances` (each run's F_in against one run at [`REFERENCE_TOLERANCES`] on the same
/// extrapolated input path).
pub fn time_do_step(
    duration: f64,
    h: f64,
    tolerances: &[Option<f64>],
) -> Vec<Result<StepTiming, String>> {
    at_tolerances(
        duration,
        h,
        false,
        tolerances,
        |tolerance, rec, reference| {
            let f_in_error = relative_rms(&rec.f_in, &reference.f_in);
            let (mut times, mut cpu) = (rec.wall_us, rec.cpu_us);
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let (mean_us, cpu_mean_us) = (mean(&times), mean(&cpu));
            times.sort_by(f64::total_cmp);
            cpu.sort_by(f64::total_cmp);
            StepTiming {
                steps: times.len(),
                h,
                duration,
                init_wall: rec.init_wall,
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
                f_in_end: rec.f_in.last().copied().unwrap_or(0.0),
                tolerance,
                f_in_error,
            }
        },
    )
}

/// The default scene driven for `duration` s in steps of `h` (`derivatives` as [`Drive`] has
/// it) once at [`REFERENCE_TOLERANCES`] and once at each of `tolerances`; `each` makes a row of
/// a run and the reference run.
fn at_tolerances<T>(
    duration: f64,
    h: f64,
    derivatives: bool,
    tolerances: &[Option<f64>],
    each: impl Fn(Option<f64>, Record, &Record) -> T,
) -> Vec<Result<T, String>> {
    let run = |tolerance, scene_file: Option<&str>| {
        drive(Drive {
            duration,
            h,
            scene_file,
            tolerance,
            derivatives,
        })
    };
    let reference = reference_scene().and_then(|path| run(None, Some(&path)));
    tolerances
        .iter()
        .map(|&tolerance| {
            let rec = run(tolerance, None)?;
            let reference = reference.as_ref().map_err(|e| format!("reference: {e}"))?;
            Ok(each(tolerance, rec, reference))
        })
        .collect()
}

/// RMS of a − r over RMS of r.
fn relative_rms(a: &[f64], r: &[f64]) -> f64 {
    let sq = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>();
    let num = sq(&mut a.iter().zip(r).map(|(x, y)| x - y));
    let den = sq(&mut r.iter().copied());
    (num / den).sqrt()
}

/// The default scene at [`REFERENCE_TOLERANCES`], written to a file in the temporary directory;
/// its path.
fn reference_scene() -> Result<String, String> {
    let mut scene = instrument_in_tube::scene::Scene::default_scene();
    let (rtol, atol_x, atol_v) = REFERENCE_TOLERANCES;
    scene.solver.rtol = rtol;
    scene.solver.atol_position = Some(atol_x);
    scene.solver.atol_velocity = Some(atol_v);
    let path = std::env::temp_dir().join("work_precision_fmu_reference_scene.json");
    let json = serde_json::to_string(&scene).map_err(|e| e.to_string())?;
    std::fs::write(&path, json).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path.to_string_lossy().into_owned())
}

/// The tolerances the FMU runs are timed at, as a master passes them to `fmi2SetupExperiment`:
/// none (the scene's rtol 1e-4, the modelDescription's default experiment), 1e-3 and 1e-2. The
/// targets are judged on the fastest run within their error bound.
pub const TOLERANCES: &[Option<f64>] = &[None, Some(1e-3), Some(1e-2)];

/// The tolerances (rtol, atol_position [m], atol_velocity [m/s]) of the converged run
/// [`coarse_steps`] compares against (the default scene's are 1e-4, 1e-7, 1e-5).
pub const REFERENCE_TOLERANCES: (f64, f64, f64) = (1e-8, 1e-10, 1e-8);

/// The default scene with coarse communication steps: speed and F_in error.
#[derive(Debug, Clone)]
pub struct CoarseSteps {
    pub h: f64,
    pub duration: f64,
    /// The tolerance passed to `fmi2SetupExperiment` (None: the scene's rtol 1e-4).
    pub tolerance: Option<f64>,
    /// CPU time of all `fmi2DoStep` calls [s].
    pub cpu: f64,
    /// Simulated time over that CPU time.
    pub realtime_cpu: f64,
    /// RMS of F_in − F_in(reference) over RMS of F_in(reference), at every communication point.
    pub f_in_error: f64,
    /// CPU time of the reference run's `fmi2DoStep` calls [s].
    pub reference_cpu: f64,
}

/// `duration` seconds of the default scene in communication steps of `h` at each of
/// `tolerances`, dynamic (as `quasi_static = auto` runs without a declared input bandwidth), the
/// sine's derivatives set with every value; its F_in against the same run at [`REFERENCE_TOLERANCES`] (the default
/// scene with those tolerances, from a scene file in the temporary directory), which sees the
/// same piecewise-quadratic input path, so that the difference is the integration error alone.
pub fn coarse_steps(
    duration: f64,
    h: f64,
    tolerances: &[Option<f64>],
) -> Vec<Result<CoarseSteps, String>> {
    at_tolerances(duration, h, true, tolerances, |tolerance, a, r| {
        let cpu = a.cpu_us.iter().sum::<f64>() * 1e-6;
        CoarseSteps {
            h,
            duration,
            tolerance,
            cpu,
            realtime_cpu: duration / cpu,
            f_in_error: relative_rms(&a.f_in, &r.f_in),
            reference_cpu: r.cpu_us.iter().sum::<f64>() * 1e-6,
        }
    })
}
