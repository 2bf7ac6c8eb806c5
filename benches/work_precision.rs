//! Work-precision benchmark of the engine, a `harness = false` bench:
//!
//! ```text
//! cargo bench --bench work_precision -- [--quick] [--budget SECONDS] [--out DIR] [FILTER …]
//! bash scripts/benchmark.sh [same options]    # the documented command: one core, then the plot
//! ```
//!
//! For the chapter-4 translation (3 s), the chapter-4 rotation (0.3 s at 10 Hz), the chapter-5
//! combined motion (6 s) and the chapter-2 insertion (95 s): the implicit integrator (TR-BDF2) at
//! rtol 1e-2 … 1e-7 and the explicit reference (Bogacki–Shampine) over the same range, each run's
//! relative RMS error in F_in, x_out and θ_out against a reference run (implicit, rtol 1e-9, same
//! mesh), and the discretisation error of that reference against a mesh four times finer; wall
//! and CPU time, steps, rejections, Newton iterations and failures, residual and Jacobian
//! evaluations, factorisations. Then the free-falling wire against the peer codes, the cost of an
//! FMU `fmi2DoStep` of 1 ms through the FMI API, and the cost against the mesh (10 … 160
//! elements). Every target line is computed from the runs.
//!
//! Output: the tables on stdout; `benchmarks.md` (the generated section between the markers of
//! `docs/benchmarks.md`, so the hand-written discussion around it survives) and `benchmarks.csv`.
//! The full run writes into `docs/`; `--quick` or a FILTER writes into `<target>/work_precision/`
//! unless `--out` says otherwise, so that a partial run never replaces the published numbers.
//!
//! FILTER selects sections by substring: `ch4_translation`, `ch4_rotation`, `ch5_combined`,
//! `ch2_insertion`, `free_wire`, `fmu`, `scaling`, `reductions` (e.g. `rotation`). Units: s, N, m, rad; errors
//! are relative (dimensionless).

#[path = "work_precision/cases.rs"]
mod cases;
#[path = "work_precision/fmu.rs"]
mod fmu;
#[path = "work_precision/metrics.rs"]
mod metrics;
#[path = "work_precision/profile.rs"]
mod profile;
#[path = "work_precision/reductions.rs"]
mod reductions;
#[path = "work_precision/report.rs"]
mod report;
#[path = "work_precision/runner.rs"]
mod runner;

use cases::{Case, Variant, CHECK_ATOL, REFERENCE_ATOL, REFERENCE_TOL, REFINE};
use instrument_in_tube::scene::{MethodSpec, Scene};
use metrics::{compare, TargetMetric};
use report::*;
use runner::{simulate, simulate_from_rest, Run, Status};
use std::path::{Path, PathBuf};
use std::time::Instant;

const USAGE: &str = "usage: cargo bench --bench work_precision -- [--quick] [--budget SECONDS] [--out DIR] [FILTER ...]";

/// The issue's converged tip of the free-falling wire, (x, z) [m].
const FREE_WIRE_GIVEN: (f64, f64) = (0.7145, -0.3402);

struct Options {
    quick: bool,
    /// CPU-time budget per run [s] (references get three times as much).
    budget: f64,
    filters: Vec<String>,
    out_dir: PathBuf,
}

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `<target>` of the running bench executable (`<target>/release/deps/work_precision-…`).
fn target_dir() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|p| Some(p.parent()?.parent()?.parent()?.to_path_buf()))
        .unwrap_or_else(|| manifest().join("target"))
}

fn parse_options() -> Result<Options, String> {
    let mut quick = false;
    let mut budget = None;
    let mut filters = Vec::new();
    let mut out_dir = None;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--budget" => {
                let v = it.next().ok_or("--budget needs a number of seconds")?;
                budget = Some(
                    v.parse::<f64>()
                        .ok()
                        .filter(|b| *b > 0.0)
                        .ok_or(format!("--budget {v}: not a positive number"))?,
                );
            }
            "--out" => out_dir = Some(PathBuf::from(it.next().ok_or("--out needs a directory")?)),
            // cargo bench passes --bench to harness = false targets.
            "--bench" => {}
            "-h" | "--help" => return Err(String::new()),
            _ if a.starts_with('-') => return Err(format!("unknown option {a}")),
            _ => filters.push(a),
        }
    }
    let partial = quick || !filters.is_empty();
    Ok(Options {
        quick,
        budget: budget.unwrap_or(if quick { 10.0 } else { 30.0 }),
        out_dir: out_dir.unwrap_or_else(|| {
            if partial {
                target_dir().join("work_precision")
            } else {
                manifest().join("docs")
            }
        }),
        filters,
    })
}

impl Options {
    fn selected(&self, key: &str) -> bool {
        self.filters.is_empty() || self.filters.iter().any(|f| key.contains(f.as_str()))
    }
}

/// `scene` with `method` at `rtol`. Absolute tolerances the scene leaves absent follow rtol as
/// the engine's defaults do ([`instrument_in_tube::scene::SolverSpec::atol_position_or_default`] and its velocity twin),
/// but no tighter than the reference's [`REFERENCE_ATOL`]: a sweep run more accurate than its
/// reference measures nothing.
fn with_solver(scene: &Scene, method: MethodSpec, rtol: f64) -> Scene {
    let mut s = scene.clone();
    s.solver.method = method;
    s.solver.rtol = rtol;
    if s.solver.atol_position.is_none() {
        s.solver.atol_position = Some(s.solver.atol_position_or_default().max(REFERENCE_ATOL.0));
    }
    if s.solver.atol_velocity.is_none() {
        s.solver.atol_velocity = Some(s.solver.atol_velocity_or_default().max(REFERENCE_ATOL.1));
    }
    s
}

/// `scene` with the implicit method at rtol [`REFERENCE_TOL`] and the absolute tolerances `atol`
/// (position [m], velocity [m/s]).
fn with_reference(scene: &Scene, atol: (f64, f64)) -> Scene {
    let mut s = with_solver(scene, MethodSpec::Implicit, REFERENCE_TOL);
    s.solver.atol_position = Some(atol.0);
    s.solver.atol_velocity = Some(atol.1);
    s
}

fn method_name(m: MethodSpec) -> &'static str {
    match m {
        MethodSpec::Implicit => "implicit",
        MethodSpec::Explicit => "explicit",
    }
}

/// Progress line on stderr.
fn progress(t0: &Instant, what: &str, run: &Run) {
    eprintln!(
        "[{:7.1} s] {what}: {} — {:.2} s wall, t = {} s, {} steps ({} rejected), {} Newton it.",
        t0.elapsed().as_secs_f64(),
        run.status.label(),
        run.wall,
        fmt_g(run.t_reached),
        run.stats.steps,
        run.stats.rejected,
        run.stats.newton_iterations
    );
}

fn run_variant(
    case: &Case,
    v: &Variant,
    base: &Scene,
    duration: f64,
    opts: &Options,
    t0: &Instant,
) -> VariantResult {
    let mut scene = base.clone();
    (v.apply)(&mut scene);
    let mut ref_scene = scene.clone();
    (v.reference)(&mut ref_scene);
    let dt = case.sample_dt;
    let label = |m: MethodSpec, tol: f64| {
        format!("{}/{} {} rtol {tol:.0e}", case.key, v.key, method_name(m))
    };
    let reference = simulate(
        &with_reference(&ref_scene, REFERENCE_ATOL),
        duration,
        dt,
        3.0 * opts.budget,
    );
    progress(
        t0,
        &format!("{} (reference)", label(MethodSpec::Implicit, REFERENCE_TOL)),
        &reference,
    );
    let mut rows = Vec::new();
    let sweep = |method: MethodSpec, tols: &[f64], rows: &mut Vec<RunRow>| {
        let mut over = false;
        for &tol in tols {
            let run = if over && method == MethodSpec::Explicit {
                Run::skipped(duration)
            } else {
                let r = simulate(&with_solver(&scene, method, tol), duration, dt, opts.budget);
                progress(t0, &label(method, tol), &r);
                r
            };
            over |= run.status == Status::OverBudget;
            let errors = compare(&run.samples, &reference.samples, case.target, None);
            rows.push(RunRow {
                variant: v.key.into(),
                method: method_name(method),
                role: Role::Sweep,
                rtol: tol,
                run,
                errors,
            });
        }
    };
    let implicit_tols: Vec<f64> = if opts.quick {
        vec![1e-2, 1e-4]
    } else {
        v.implicit_tols.to_vec()
    };
    let explicit_tols: Vec<f64> = if opts.quick && !v.explicit_tols.is_empty() {
        vec![1e-3]
    } else {
        v.explicit_tols.to_vec()
    };
    sweep(MethodSpec::Implicit, &implicit_tols, &mut rows);
    sweep(MethodSpec::Explicit, &explicit_tols, &mut rows);
    let mut discretisation = None;
    let mut extra = Vec::new();
    if v.fine_mesh {
        let check = simulate(
            &with_reference(&ref_scene, CHECK_ATOL),
            duration,
            dt,
            3.0 * opts.budget,
        );
        progress(
            t0,
            &format!(
                "{} (reference check)",
                label(MethodSpec::Implicit, REFERENCE_TOL)
            ),
            &check,
        );
        let fine = simulate(
            &cases::refined(&with_reference(&ref_scene, CHECK_ATOL), REFINE),
            duration,
            dt,
            3.0 * opts.budget,
        );
        progress(
            t0,
            &format!(
                "{} ({REFINE}× finer mesh)",
                label(MethodSpec::Implicit, REFERENCE_TOL)
            ),
            &fine,
        );
        discretisation = compare(&check.samples, &fine.samples, case.target, None);
        let check_errors = compare(&check.samples, &reference.samples, case.target, None);
        extra.push(RunRow {
            variant: v.key.into(),
            method: "implicit",
            role: Role::ReferenceCheck,
            rtol: REFERENCE_TOL,
            run: check,
            errors: check_errors,
        });
        extra.push(RunRow {
            variant: v.key.into(),
            method: "implicit",
            role: Role::FineMesh,
            rtol: REFERENCE_TOL,
            run: fine,
            errors: None,
        });
    }
    let mut all = vec![RunRow {
        variant: v.key.into(),
        method: "implicit",
        role: Role::Reference,
        rtol: REFERENCE_TOL,
        run: reference,
        errors: None,
    }];
    all.extend(rows);
    all.extend(extra);
    VariantResult {
        key: v.key.into(),
        note: v.note.into(),
        explicit_note: v.explicit_note.into(),
        rows: all,
        discretisation,
    }
}

fn load_scene(file: &str) -> Scene {
    let path = manifest().join(file);
    Scene::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run_scene(case: &Case, opts: &Options, t0: &Instant) -> SceneResult {
    let duration = if opts.quick {
        case.quick_duration
    } else {
        case.duration
    };
    let mut base = load_scene(case.file);
    base.inputs.duration = duration;
    let variants: Vec<VariantResult> = case
        .variants
        .iter()
        .map(|v| run_variant(case, v, &base, duration, opts, t0))
        .collect();
    // Physical figures of the shipped reference run beside the thesis'.
    let mut physics = Vec::new();
    let reference = variants
        .first()
        .and_then(|v| v.rows.iter().find(|r| r.role == Role::Reference));
    if let Some(r) = reference {
        match case.key {
            "ch4_translation" => {
                if let Some(b) = metrics::backlash(&r.run.samples, 1.0) {
                    physics.push((
                        "backlash of the tip at x_in = 0 (mean over the crossings after the first period)".into(),
                        format!("{:.2} mm", b * 1e3),
                        "0.6 mm (§4.3.1)".into(),
                    ));
                }
            }
            "ch4_rotation" | "ch4_rotation_converged" => {
                if let TargetMetric::LagAmplitude { period } = case.target {
                    if let Some(a) = metrics::lag_amplitude(&r.run.samples, period, r.run.t_reached)
                    {
                        physics.push((
                            format!("amplitude of θ_out − θ_in over the last {period} s period"),
                            format!("{:.3}°", a.to_degrees()),
                            "≈ ±0.2° (μ = 0) … ±0.4° (μ = 1), Fig. 4.14".into(),
                        ));
                    }
                    if let Some(a) =
                        metrics::lag_amplitude(&r.run.samples, period, period.min(r.run.t_reached))
                    {
                        physics.push((
                            "the same over the first period (start-up transient)".into(),
                            format!("{:.3}°", a.to_degrees()),
                            "transient \"clearly visible\" (§4.3.2)".into(),
                        ));
                    }
                    let fine = variants
                        .first()
                        .and_then(|v| v.rows.iter().find(|r| r.role == Role::FineMesh));
                    if let Some(f) = fine.filter(|f| f.run.t_reached > 0.0) {
                        if let Some(a) =
                            metrics::lag_amplitude(&f.run.samples, period, f.run.t_reached)
                        {
                            physics.push((
                                format!(
                                    "amplitude over the last period on the {REFINE}× finer mesh ({} elements, up to t = {} s)",
                                    f.run.elements,
                                    fmt_g(f.run.t_reached)
                                ),
                                format!("{:.3}°", a.to_degrees()),
                                "–".into(),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    // Where the time goes, on the shipped variant at rtol 1e-4.
    let shipped = with_solver(&base, MethodSpec::Implicit, 1e-4);
    let costs = profile::kernel_costs(&shipped)
        .map_err(|e| eprintln!("{}: kernel timing failed: {e}", case.key))
        .ok();
    let breakdown = costs.as_ref().and_then(|c| {
        let row = variants.first()?.rows.iter().find(|r| {
            r.role == Role::Sweep && r.method == "implicit" && (r.rtol - 1e-4).abs() < 1e-12
        })?;
        (row.run.cpu > 0.0).then(|| profile::breakdown(c, &row.run.stats, row.run.cpu))
    });
    SceneResult {
        key: case.key.into(),
        title: case.title.into(),
        thesis: case.thesis.into(),
        target_description: case.target.describe(),
        duration,
        sample_dt: case.sample_dt,
        variants,
        physics,
        costs,
        breakdown,
    }
}

fn tip_xz(run: &Run) -> Option<(f64, f64)> {
    (run.completed())
        .then(|| run.samples.last().map(|s| (s.tip[0], s.tip[2])))
        .flatten()
}

fn distance(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

/// Role of the free-wire rows with the elongation suppressed (`wire.axially_rigid`, as the thesis
/// does in chapter 4: a steel wire hanging under its own weight stretches by ρgL/E = 3e-7, 0.2 µm
/// at the tip) and the absolute tolerances [`RIGID_ATOL`] that a 1 mm target needs (the scenes'
/// 1e-7 m is 1e-4 of that target). The axial waves (50 kHz in 2 cm elements) then leave the
/// equations; with them, larger steps fail Newton as the elements turn (the elastic rows).
const RIGID_ROLE: &str = "sweep: axially rigid, atol 1e-5 m";
/// Absolute tolerances of the [`RIGID_ROLE`] rows, position [m] and velocity [m/s].
const RIGID_ATOL: (f64, f64) = (1e-5, 1e-3);

fn run_free_wire(opts: &Options, t0: &Instant) -> FreeWireResult {
    let base = load_scene("scenes/free_wire_gravity.json");
    let duration = base.inputs.duration;
    let dt = 0.01;
    let mesh = |n: usize, method: MethodSpec, tol: f64| {
        let mut s = with_solver(&base, method, tol);
        s.wire.elements = Some(n);
        s.wire.element_lengths = None;
        s
    };
    let (ref_n, ref_tol) = if opts.quick { (80, 1e-7) } else { (160, 1e-8) };
    let mut rows = Vec::new();
    let mut push = |method: MethodSpec, role: &'static str, n: usize, tol: f64, budget: f64| {
        let mut scene = mesh(n, method, tol);
        if role == "reference" {
            (scene.solver.atol_position, scene.solver.atol_velocity) =
                (Some(REFERENCE_ATOL.0), Some(REFERENCE_ATOL.1));
        }
        if role == RIGID_ROLE {
            scene.wire.axially_rigid = true;
            (scene.solver.atol_position, scene.solver.atol_velocity) =
                (Some(RIGID_ATOL.0), Some(RIGID_ATOL.1));
        }
        let run = simulate_from_rest(&scene, duration, dt, budget);
        progress(
            t0,
            &format!("free_wire n = {n} {} rtol {tol:.0e}", method_name(method)),
            &run,
        );
        let tip = tip_xz(&run);
        rows.push(FreeWireRow {
            method: method_name(method),
            rtol: tol,
            role,
            run,
            tip,
            err_given: tip.map(|t| distance(t, FREE_WIRE_GIVEN)),
            err_ours: None,
        });
    };
    push(
        MethodSpec::Implicit,
        "reference",
        ref_n,
        ref_tol,
        3.0 * opts.budget,
    );
    let meshes: &[usize] = if opts.quick {
        &[10, 40]
    } else {
        &[10, 20, 40, 80]
    };
    let tols: &[f64] = if opts.quick {
        &[1e-4]
    } else {
        &[1e-3, 1e-4, 1e-6]
    };
    for &n in meshes {
        for &tol in tols {
            push(MethodSpec::Implicit, "sweep", n, tol, opts.budget);
        }
    }
    push(MethodSpec::Explicit, "sweep", 40, 1e-4, opts.budget);
    let rigid_meshes: &[usize] = if opts.quick { &[50] } else { &[40, 50, 60, 80] };
    for &n in rigid_meshes {
        push(MethodSpec::Implicit, RIGID_ROLE, n, 1e-3, opts.budget);
    }
    let converged = rows[0].tip;
    for r in &mut rows {
        r.err_ours = match (r.tip, converged) {
            (Some(a), Some(b)) => Some(distance(a, b)),
            _ => None,
        };
    }
    FreeWireResult {
        rows,
        converged,
        converged_from: format!(
            "{ref_n} elements, rtol {ref_tol:.0e}, atol {:.0e} m",
            REFERENCE_ATOL.0
        ),
        given: FREE_WIRE_GIVEN,
    }
}

fn run_scaling(opts: &Options, t0: &Instant) -> (Vec<ScalingRow>, f64) {
    let duration = if opts.quick { 0.25 } else { 1.0 };
    let mut base = load_scene("scenes/ch4_translation.json");
    base.solver.rtol = 1e-4;
    let mut rows = Vec::new();
    for mode in ["auto", "dynamic"] {
        for n in [10, 20, 40, 80, 160] {
            let mut s = base.clone();
            s.wire.element_lengths = None;
            s.wire.elements = Some(n);
            if mode == "dynamic" {
                s.fidelity.quasi_static = instrument_in_tube::scene::Switch::Off;
            }
            let run = simulate(&s, duration, 1e-3, opts.budget);
            progress(t0, &format!("scaling {mode} n = {n}"), &run);
            rows.push(ScalingRow { run, mode });
        }
    }
    (rows, duration)
}

fn read_trim(path: &str) -> Option<String> {
    std::fs::read_to_string(path)
        .ok()
        .map(|s| s.trim().to_string())
}

fn command_output(cmd: &str, args: &[&str]) -> Option<String> {
    let out = std::process::Command::new(cmd).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn machine() -> Machine {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let cpu_model = cpuinfo
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map_or("unknown CPU".into(), |s| s.trim().to_string());
    let logical_cpus = cpuinfo
        .lines()
        .filter(|l| l.starts_with("processor"))
        .count();
    let allowed_cpus = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Cpus_allowed_list"))
                .and_then(|l| l.split(':').nth(1))
                .map(|v| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    let load = || {
        read_trim("/proc/loadavg")
            .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
            .unwrap_or_else(|| "unknown".into())
    };
    let manifest = manifest();
    let dir = manifest.to_string_lossy();
    Machine {
        cpu_model,
        logical_cpus,
        allowed_cpus,
        available_parallelism: std::thread::available_parallelism().map_or(0, |n| n.get()),
        load_start: load(),
        load_end: String::new(),
        rustc: command_output("rustc", &["-V"]).unwrap_or_else(|| "rustc version unknown".into()),
        commit: command_output("git", &["-C", &dir, "rev-parse", "--short", "HEAD"])
            .unwrap_or_else(|| "unknown".into()),
        date: command_output("date", &["-u", "+%Y-%m-%d %H:%M UTC"]).unwrap_or_default(),
    }
}

fn find_scene<'a>(r: &'a Report, key: &str) -> Option<&'a SceneResult> {
    r.scenes.iter().find(|s| s.key == key)
}

fn variant<'a>(s: &'a SceneResult, key: &str) -> Option<&'a VariantResult> {
    s.variants.iter().find(|v| v.key == key)
}

/// The fastest completed implicit sweep run of `v` whose target error is at most `max_err`.
fn fastest_within(v: &VariantResult, max_err: f64) -> Option<&RunRow> {
    v.rows
        .iter()
        .filter(|r| r.role == Role::Sweep && r.method == "implicit" && r.run.completed())
        .filter(|r| {
            r.errors
                .and_then(|e| e.target)
                .is_some_and(|e| e <= max_err)
        })
        .max_by(|a, b| {
            a.run
                .realtime_factor_cpu()
                .total_cmp(&b.run.realtime_factor_cpu())
        })
}

fn speed_target(
    r: &Report,
    scene: &str,
    what: &str,
    factor: f64,
    max_err: f64,
    metric: &str,
) -> Target {
    let target = format!("≥ {factor}× real time at ≤ {} % {metric}", max_err * 100.0);
    let Some(s) = find_scene(r, scene) else {
        return Target::not_run(what, target);
    };
    let v = variant(s, "shipped").expect("shipped variant");
    // The fastest qualifying run of any variant that runs the scene as shipped (possibly at
    // other absolute tolerances: `shipped_…`); the discretisation error is the shipped mesh's.
    let best = s
        .variants
        .iter()
        .filter(|x| x.key == "shipped" || x.key.starts_with("shipped_"))
        .filter_map(|x| fastest_within(x, max_err).map(|row| (x, row)))
        .max_by(|a, b| {
            a.1.run
                .realtime_factor_cpu()
                .total_cmp(&b.1.run.realtime_factor_cpu())
        });
    let disc = v
        .discretisation
        .and_then(|d| d.target)
        .map_or(String::new(), |d| {
            format!(
                "; discretisation error of the shipped mesh (vs {REFINE}× finer): {}",
                fmt_e(Some(d))
            )
        });
    match best {
        Some((var, row)) => {
            let rtf = row.run.realtime_factor_cpu();
            Target {
                what: what.into(),
                target,
                measured: format!(
                    "{}× real time in CPU time, {}× in wall time (variant `{}`, rtol {:.0e}: {} s CPU, {} s wall for {} s; error {}){disc}",
                    fmt_g(rtf),
                    fmt_g(row.run.realtime_factor()),
                    var.key,
                    row.rtol,
                    fmt_g(row.run.cpu),
                    fmt_g(row.run.wall),
                    row.run.t_reached,
                    fmt_e(row.errors.and_then(|e| e.target))
                ),
                met: Some(rtf >= factor),
            }
        }
        None => Target {
            what: what.into(),
            target,
            measured: format!(
                "no completed implicit run within {} %{disc}",
                max_err * 100.0
            ),
            met: Some(false),
        },
    }
}

/// The chapter-4 rotation against the mesh-converged reference: on `ch4_rotation_converged`
/// (36 elements, line contact), the fastest completed implicit sweep run whose lag amplitude is
/// within `max_err` of the fine-mesh run's (144 elements, rtol 1e-9), i.e. the time and the
/// discretisation error together.
fn converged_rotation_target(r: &Report, factor: f64, max_err: f64) -> Target {
    let what = "chapter-4 rotation against the mesh-converged reference";
    let target = format!(
        "≥ {factor}× real time at ≤ {} % error in the θ_out − θ_in amplitude against a mesh {REFINE}× finer",
        max_err * 100.0
    );
    let Some(v) = find_scene(r, "ch4_rotation_converged").and_then(|s| variant(s, "shipped"))
    else {
        return Target::not_run(what, target);
    };
    let fine = v
        .rows
        .iter()
        .find(|x| x.role == Role::FineMesh && x.run.completed());
    let Some(fine) = fine else {
        return Target {
            what: what.into(),
            target,
            measured: "the fine-mesh run did not complete".into(),
            met: None,
        };
    };
    let metric = TargetMetric::LagAmplitude { period: 0.1 };
    let runs: Vec<(&RunRow, f64)> = v
        .rows
        .iter()
        .filter(|x| x.role == Role::Sweep && x.method == "implicit" && x.run.completed())
        .filter_map(|x| {
            let e = compare(&x.run.samples, &fine.run.samples, metric, None)?.target?;
            Some((x, e))
        })
        .collect();
    let disc = v
        .discretisation
        .and_then(|d| d.target)
        .map_or(String::new(), |d| {
            format!(
                "; the reference (rtol 1e-9) itself is {} off the fine mesh",
                fmt_e(Some(d))
            )
        });
    let best = runs.iter().filter(|(_, e)| *e <= max_err).max_by(|a, b| {
        a.0.run
            .realtime_factor_cpu()
            .total_cmp(&b.0.run.realtime_factor_cpu())
    });
    match best {
        Some((row, e)) => {
            let rtf = row.run.realtime_factor_cpu();
            Target {
                what: what.into(),
                target,
                measured: format!(
                    "{}× real time in CPU time, {}× in wall time (36 elements, rtol {:.0e}: {} s CPU for {} s; error against the fine mesh {}){disc}",
                    fmt_g(rtf),
                    fmt_g(row.run.realtime_factor()),
                    row.rtol,
                    fmt_g(row.run.cpu),
                    row.run.t_reached,
                    fmt_e(Some(*e)),
                ),
                met: Some(rtf >= factor),
            }
        }
        None => Target {
            what: what.into(),
            target,
            measured: format!(
                "no completed implicit run within {} % of the fine mesh{disc}",
                max_err * 100.0
            ),
            met: Some(false),
        },
    }
}

/// Implicit against explicit at equal error on the rotation scene (`elastic` variant: the same
/// equations for both). For every explicit run, the error measure is the relative RMS error of
/// θ_out − θ_in over the window the explicit run completed; the implicit partner is the fastest
/// completed implicit run whose error over that same window is not larger. Speed-up = the
/// explicit run's (projected) wall time for the whole duration / the partner's wall time.
fn equal_error_target(r: &Report, factor: f64) -> Target {
    let what = "chapter-4 rotation: implicit vs explicit at equal error".to_string();
    let target = format!("implicit ≥ {factor}× faster");
    let none = |m: &str| Target {
        what: what.clone(),
        target: target.clone(),
        measured: m.into(),
        met: None,
    };
    let Some(s) = find_scene(r, "ch4_rotation") else {
        return none("not run");
    };
    let Some(v) = variant(s, "elastic") else {
        return none("no elastic variant");
    };
    let Some(reference) = v.rows.iter().find(|x| x.role == Role::Reference) else {
        return none("no reference");
    };
    let target_metric = TargetMetric::LagAmplitude { period: 0.1 };
    let mut best: Option<(f64, String)> = None;
    let mut unmatched = Vec::new();
    for ex in v
        .rows
        .iter()
        .filter(|x| x.method == "explicit" && x.errors.is_some())
    {
        let e = ex.errors.unwrap();
        let Some(ex_err) = e.lag else { continue };
        let window = e.window_end;
        let partner = v
            .rows
            .iter()
            .filter(|x| x.method == "implicit" && x.role == Role::Sweep && x.run.completed())
            .filter_map(|x| {
                let ei = compare(
                    &x.run.samples,
                    &reference.run.samples,
                    target_metric,
                    Some(window),
                )?
                .lag?;
                (ei <= ex_err).then_some((x, ei))
            })
            .min_by(|a, b| a.0.run.cpu.total_cmp(&b.0.run.cpu));
        match partner {
            Some((imp, ei)) => {
                let ratio = ex.run.projected_cpu() / imp.run.cpu;
                let text = format!(
                    "{}× in CPU time (explicit rtol {:.0e}: {} s CPU{} for {} s, error {} over 0–{} s; implicit rtol {:.0e}: {} s CPU, error {})",
                    fmt_g(ratio),
                    ex.rtol,
                    fmt_g(ex.run.projected_cpu()),
                    if ex.run.completed() { "" } else { " projected" },
                    s.duration,
                    fmt_e(Some(ex_err)),
                    fmt_g(window),
                    imp.rtol,
                    fmt_g(imp.run.cpu),
                    fmt_e(Some(ei))
                );
                if best.as_ref().is_none_or(|(b, _)| ratio < *b) {
                    best = Some((ratio, text));
                }
            }
            None => unmatched.push(format!(
                "rtol {:.0e} (error {})",
                ex.rtol,
                fmt_e(Some(ex_err))
            )),
        }
    }
    let tail = if unmatched.is_empty() {
        String::new()
    } else {
        format!(
            "; no implicit run as accurate as the explicit run(s) at {}",
            unmatched.join(", ")
        )
    };
    match best {
        Some((ratio, text)) => Target {
            what,
            target,
            measured: format!("smallest speed-up over the explicit runs: {text}{tail}"),
            met: Some(ratio >= factor),
        },
        None => none(&format!("no explicit run to compare{tail}")),
    }
}

fn targets(r: &Report) -> Vec<Target> {
    let mut t = vec![
        speed_target(
            r,
            "ch4_translation",
            "chapter-4 translation",
            100.0,
            0.01,
            "error in F_in (relative RMS)",
        ),
        speed_target(
            r,
            "ch4_rotation",
            "chapter-4 rotation on the thesis' 12 elements",
            10.0,
            0.01,
            "error in the θ_out − θ_in amplitude",
        ),
        converged_rotation_target(r, 10.0, 0.01),
        equal_error_target(r, 50.0),
        speed_target(
            r,
            "ch5_combined",
            "chapter-5 combined translation + rotation",
            20.0,
            0.01,
            "error in F_in (relative RMS)",
        ),
    ];
    t.push(fmu_step_row(r.fmu.as_deref()));
    if let Some(runs) = &r.fmu_coarse {
        t.push(fmu_coarse_row(runs));
    }
    // CPU time per simulated second; for a run stopped by the budget, projected from the part
    // that ran (flagged).
    let per_s = |n: usize| {
        r.scaling
            .iter()
            .find(|x| x.mode == "auto" && x.run.elements == n && x.run.t_reached > 0.0)
            .filter(|x| x.run.completed() || x.run.status == Status::OverBudget)
            .map(|x| {
                (
                    x.run.cpu / x.run.t_reached,
                    x.run.completed(),
                    x.run.t_reached,
                )
            })
    };
    t.push(match (per_s(10), per_s(160)) {
        (Some((a, a_ok, _)), Some((b, b_ok, b_t))) => Target {
            what: "cost against the mesh (chapter-4 translation)".into(),
            target: "10 → 160 elements: time per simulated second ≤ 20×".into(),
            measured: format!(
                "{}× ({} s → {} s of CPU time per simulated second{}{})",
                fmt_g(b / a),
                fmt_g(a),
                fmt_g(b),
                per_s(80).map_or(String::new(), |(c, _, _)| format!(
                    "; 10 → 80 elements: {}×",
                    fmt_g(c / a)
                )),
                if a_ok && b_ok {
                    String::new()
                } else {
                    format!(
                        "; 160 elements over budget: rate of its first {} s, projected",
                        fmt_g(b_t)
                    )
                }
            ),
            met: Some(b / a <= 20.0),
        },
        _ => Target {
            what: "cost against the mesh".into(),
            target: "≤ 20×".into(),
            measured: if r.scaling.is_empty() {
                "not run".into()
            } else {
                "a run did not complete".into()
            },
            met: if r.scaling.is_empty() {
                None
            } else {
                Some(false)
            },
        },
    });
    t.push(free_wire_target(
        r.free_wire.as_ref(),
        10.0,
        1e-3,
        "of (0.7145, −0.3402) m",
        |x| x.err_given,
    ));
    t.push(free_wire_target(
        r.free_wire.as_ref(),
        50.0,
        1e-4,
        "of our converged tip",
        |x| x.err_ours,
    ));
    t
}

/// The FMU's 1 ms `fmi2DoStep` row: judged on the run with the smallest CPU median among those
/// within 1 % F_in error.
fn fmu_step_row(runs: Option<&[Result<fmu::StepTiming, String>]>) -> Target {
    let what = "FMU fmi2DoStep of 1 ms, default scene, through the FMI API".to_string();
    let target = format!("{} at ≤ 1 % F_in error", fmu_step_target());
    let Some(runs) = runs else {
        return Target::not_run(what, target);
    };
    let best = runs
        .iter()
        .flatten()
        .filter(|f| f.f_in_error <= 0.01)
        .min_by(|a, b| a.cpu_median_us.total_cmp(&b.cpu_median_us));
    let default = runs.iter().flatten().find(|f| f.tolerance.is_none());
    let at_default = match (best, default) {
        (Some(b), Some(d)) if b.tolerance.is_some() => format!(
            "; at the scene's rtol 1e-4: median {:.0} µs, p99 {:.0} µs",
            d.cpu_median_us, d.cpu_p99_us
        ),
        _ => String::new(),
    };
    match best {
        Some(f) => Target {
            what,
            target,
            measured: format!(
                "{}: median {:.0} µs CPU (p90 {:.0}, p99 {:.0}, max {:.0} µs), F_in error {} %; wall: median {:.0} µs (p90 {:.0}, p99 {:.0}, max {:.0} µs){at_default}",
                report::tolerance_label(f.tolerance),
                f.cpu_median_us, f.cpu_p90_us, f.cpu_p99_us, f.cpu_max_us,
                fmt_g(100.0 * f.f_in_error),
                f.median_us, f.p90_us, f.p99_us, f.max_us
            ),
            met: Some(f.cpu_median_us <= FMU_STEP_MEDIAN_US && f.cpu_p99_us <= FMU_STEP_P99_US),
        },
        None => no_run_within_one_percent(what, target, runs),
    }
}

/// An FMU row none of whose runs is within 1 % F_in error: the first failure, if any.
fn no_run_within_one_percent<T>(
    what: String,
    target: String,
    runs: &[Result<T, String>],
) -> Target {
    Target {
        what,
        target,
        measured: runs
            .iter()
            .filter_map(|r| r.as_ref().err())
            .next()
            .map_or("no run within 1 % F_in error".into(), |e| {
                format!("failed: {e}")
            }),
        met: Some(false),
    }
}

/// The FMU's 10 ms row: judged on the fastest run within 1 % F_in error.
fn fmu_coarse_row(runs: &[Result<fmu::CoarseSteps, String>]) -> Target {
    let what = "FMU, default scene, dynamic, 10 ms communication steps".to_string();
    let target = "≥ 100× real time at ≤ 1 % F_in error".to_string();
    let best = runs
        .iter()
        .flatten()
        .filter(|c| c.f_in_error <= 0.01)
        .max_by(|a, b| a.realtime_cpu.total_cmp(&b.realtime_cpu));
    match best {
        Some(c) => Target {
            what,
            target,
            measured: format!(
                "{}× real time (CPU) at {}, F_in error {} % against a run at rtol {:e} on the same input path{}",
                fmt_g(c.realtime_cpu),
                report::tolerance_label(c.tolerance),
                fmt_g(100.0 * c.f_in_error),
                fmu::REFERENCE_TOLERANCES.0,
                runs.iter()
                    .flatten()
                    .find(|d| d.tolerance.is_none() && c.tolerance.is_some())
                    .map_or(String::new(), |d| format!(
                        "; at the scene's rtol 1e-4: {}×, {} %",
                        fmt_g(d.realtime_cpu),
                        fmt_g(100.0 * d.f_in_error)
                    ))
            ),
            met: Some(c.realtime_cpu >= 100.0),
        },
        None => no_run_within_one_percent(what, target, runs),
    }
}

/// The FMU's 1 ms `fmi2DoStep` target: CPU median and 99th percentile \[µs\].
const FMU_STEP_MEDIAN_US: f64 = 50.0;
const FMU_STEP_P99_US: f64 = 500.0;

/// The text of [`FMU_STEP_MEDIAN_US`] and [`FMU_STEP_P99_US`].
fn fmu_step_target() -> String {
    format!("median ≤ {FMU_STEP_MEDIAN_US} µs, p99 ≤ {FMU_STEP_P99_US} µs")
}

/// The free wire's target: the fastest completed sweep run whose tip (by `err`, [m]) is within
/// `tol` m of the point `against` names, at ≥ `factor`× real time.
fn free_wire_target(
    f: Option<&FreeWireResult>,
    factor: f64,
    tol: f64,
    against: &str,
    err: fn(&FreeWireRow) -> Option<f64>,
) -> Target {
    let what = "free steel wire under gravity, 1 s".to_string();
    let target = format!(
        "tip within {} mm {against} at ≥ {factor}× real time",
        tol * 1e3
    );
    let Some(f) = f else {
        return Target::not_run(what, target);
    };
    let best = f
        .rows
        .iter()
        .filter(|x| x.role.starts_with("sweep") && x.run.completed())
        .filter(|x| err(x).is_some_and(|e| e <= tol))
        .max_by(|a, b| {
            a.run
                .realtime_factor_cpu()
                .total_cmp(&b.run.realtime_factor_cpu())
        });
    let conv = f.converged.map_or(String::new(), |c| {
        format!(
            "; our converged tip ({:.4}, {:.4}) m is {:.2} mm from the issue's point",
            c.0,
            c.1,
            distance(c, f.given) * 1e3
        )
    });
    match best {
        Some(x) => Target {
            what,
            target,
            measured: format!(
                "{}× real time in CPU time ({}× wall) at {:.2} mm ({} elements, {} rtol {:.0e}, {}){conv}",
                fmt_g(x.run.realtime_factor_cpu()),
                fmt_g(x.run.realtime_factor()),
                err(x).unwrap_or(f64::NAN) * 1e3,
                x.run.elements,
                x.method,
                x.rtol,
                x.role.trim_start_matches("sweep").trim_start_matches(": ")
            ),
            met: Some(x.run.realtime_factor_cpu() >= factor),
        },
        None => Target {
            what,
            target,
            measured: format!("no run within {} mm{conv}", tol * 1e3),
            met: Some(false),
        },
    }
}

fn write_outputs(report: &Report, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let md_path = dir.join("benchmarks.md");
    let existing = std::fs::read_to_string(&md_path).ok();
    let md = splice(existing.as_deref(), &markdown(report));
    std::fs::write(&md_path, md).map_err(|e| format!("{}: {e}", md_path.display()))?;
    let csv_path = dir.join("benchmarks.csv");
    std::fs::write(&csv_path, csv(report)).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    eprintln!("wrote {} and {}", md_path.display(), csv_path.display());
    Ok(())
}

fn main() {
    let opts = or_usage(parse_options(), USAGE);
    let t0 = Instant::now();
    let mut report = Report {
        quick: opts.quick,
        budget: opts.budget,
        machine: machine(),
        scenes: Vec::new(),
        free_wire: None,
        fmu: None,
        fmu_coarse: None,
        scaling: Vec::new(),
        scaling_duration: 0.0,
        reductions: Vec::new(),
        targets: Vec::new(),
        total_wall: 0.0,
    };
    for case in cases::cases() {
        if opts.selected(case.key) {
            report.scenes.push(run_scene(&case, &opts, &t0));
        }
    }
    if opts.selected("free_wire") {
        report.free_wire = Some(run_free_wire(&opts, &t0));
    }
    if opts.selected("fmu") {
        let d = if opts.quick { 0.5 } else { 2.0 };
        let r = fmu::time_do_step(d, 1e-3, fmu::TOLERANCES);
        eprintln!(
            "[{:7.1} s] fmu doStep: {:?}",
            t0.elapsed().as_secs_f64(),
            r.iter()
                .map(|t| t
                    .as_ref()
                    .map(|t| (t.tolerance, t.cpu_median_us, t.f_in_error)))
                .collect::<Vec<_>>()
        );
        report.fmu = Some(r);
        let r = fmu::coarse_steps(d, 1e-2, fmu::TOLERANCES);
        eprintln!(
            "[{:7.1} s] fmu 10 ms steps: {:?}",
            t0.elapsed().as_secs_f64(),
            r.iter()
                .map(|c| c
                    .as_ref()
                    .map(|c| (c.tolerance, c.realtime_cpu, c.f_in_error)))
                .collect::<Vec<_>>()
        );
        report.fmu_coarse = Some(r);
    }
    if opts.selected("scaling") {
        let (rows, d) = run_scaling(&opts, &t0);
        report.scaling = rows;
        report.scaling_duration = d;
    }
    if opts.selected("reductions") {
        report.reductions =
            reductions::run_all(load_scene, opts.quick, opts.budget, |what, run| {
                progress(&t0, what, run)
            });
    }
    report.targets = targets(&report);
    report.total_wall = t0.elapsed().as_secs_f64();
    report.machine.load_end = read_trim("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default();
    println!("{}", markdown(&report));
    if let Err(e) = write_outputs(&report, &opts.out_dir) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
