//! "Skip what a scene doesn't need": every switchable reduction of `fidelity`
//! on and off on a scene where it applies, at the scene's own tolerances. Each pair differs in
//! that one switch only (the others stay as the scene has them); the table gives both runs' CPU
//! time, steps and tangent evaluations, the speed-up, and how far the two runs' outputs are apart
//! (relative RMS of F_in, x_out, θ_out of the reduced run against the full one).
//!
//! Durations and sampling intervals in s.

use super::metrics::{compare, Errors, TargetMetric};
use super::runner::{simulate, Run};
use instrument_in_tube::scene::{Scene, Switch};

/// One reduction on one scene.
pub struct ReductionCase {
    /// The `fidelity` field.
    pub reduction: &'static str,
    pub file: &'static str,
    pub duration: f64,
    pub quick_duration: f64,
    pub sample_dt: f64,
    /// Scene edits common to both runs (e.g. keep another reduction out of the comparison).
    pub prepare: fn(&mut Scene),
    /// Sets the switch: `true` = on.
    pub switch: fn(&mut Scene, bool),
    pub note: &'static str,
}

/// Both runs of a [`ReductionCase`].
pub struct ReductionRow {
    pub reduction: &'static str,
    pub file: &'static str,
    pub note: &'static str,
    pub on: Run,
    pub off: Run,
    /// The reduced run against the full one.
    pub difference: Option<Errors>,
}

fn nothing(_: &mut Scene) {}

/// The dynamic model in both runs (the planar comparison is of the dynamic model).
fn dynamic(s: &mut Scene) {
    s.fidelity.quasi_static = Switch::Off;
}

fn on_off(on: bool) -> Switch {
    if on {
        Switch::On
    } else {
        Switch::Off
    }
}

fn planar(s: &mut Scene, on: bool) {
    s.fidelity.planar = on_off(on);
}
fn quasi_static(s: &mut Scene, on: bool) {
    s.fidelity.quasi_static = on_off(on);
}
fn broad_phase(s: &mut Scene, on: bool) {
    s.fidelity.broad_phase = on_off(on);
}
fn jacobian_reuse(s: &mut Scene, on: bool) {
    s.fidelity.jacobian_reuse = on_off(on);
}

pub fn cases() -> Vec<ReductionCase> {
    vec![
        ReductionCase {
            reduction: "planar",
            file: "scenes/ch4_translation.json",
            duration: 3.0,
            quick_duration: 0.5,
            sample_dt: 0.01,
            prepare: dynamic,
            switch: planar,
            note: "90° arc in the XY plane, translation only: 3 DOF per node instead of 6",
        },
        ReductionCase {
            reduction: "planar",
            file: "scenes/ch2_insertion_arc.json",
            duration: 95.0,
            quick_duration: 10.0,
            sample_dt: 0.1,
            prepare: dynamic,
            switch: planar,
            note: "chapter-2 insertion, nodal contact, elastic wire",
        },
        ReductionCase {
            reduction: "planar",
            file: "scenes/free_wire_gravity.json",
            duration: 1.0,
            quick_duration: 0.2,
            sample_dt: 0.01,
            prepare: dynamic,
            switch: planar,
            note: "free wire falling in the XZ plane",
        },
        ReductionCase {
            reduction: "quasi_static",
            file: "scenes/ch5_experiment_table53.json",
            duration: 3.0,
            quick_duration: 1.0,
            sample_dt: 0.01,
            prepare: nothing,
            switch: quasi_static,
            note: "chapter-5 experiment of Table 5.3 at its real speed (1 mm/s, π/2 rad/s)",
        },
        ReductionCase {
            reduction: "quasi_static",
            file: "scenes/ch4_translation.json",
            duration: 3.0,
            quick_duration: 0.5,
            sample_dt: 0.01,
            prepare: nothing,
            switch: quasi_static,
            note: "the default scene: 1 Hz input, f₁ = 228 Hz",
        },
        ReductionCase {
            reduction: "broad_phase",
            file: "scenes/ch2_fine_manipulation_bezier.json",
            duration: 2.0,
            quick_duration: 0.5,
            sample_dt: 0.01,
            prepare: nothing,
            switch: broad_phase,
            note: "Bézier tube: the costliest closest-point search",
        },
        ReductionCase {
            reduction: "broad_phase",
            file: "scenes/ch4_translation.json",
            duration: 3.0,
            quick_duration: 0.5,
            sample_dt: 0.01,
            prepare: nothing,
            switch: broad_phase,
            note: "arc: analytic closest point",
        },
        ReductionCase {
            reduction: "jacobian_reuse",
            file: "scenes/ch4_translation.json",
            duration: 3.0,
            quick_duration: 0.5,
            sample_dt: 0.01,
            prepare: nothing,
            switch: jacobian_reuse,
            note: "off: fresh tangents at every step",
        },
        ReductionCase {
            reduction: "jacobian_reuse",
            file: "scenes/ch4_rotation.json",
            duration: 0.1,
            quick_duration: 0.02,
            sample_dt: 1e-3,
            prepare: nothing,
            switch: jacobian_reuse,
            note: "off: fresh tangents at every step",
        },
    ]
}

/// Runs every case whose scene file exists, `quick` with the short durations; `budget` is the
/// CPU-time budget of each run [s].
pub fn run_all(
    load: impl Fn(&str) -> Scene,
    quick: bool,
    budget: f64,
    progress: impl Fn(&str, &Run),
) -> Vec<ReductionRow> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut rows = Vec::new();
    for c in cases() {
        if !root.join(c.file).exists() {
            continue;
        }
        let mut base = load(c.file);
        (c.prepare)(&mut base);
        let duration = if quick { c.quick_duration } else { c.duration };
        let mut on = base.clone();
        (c.switch)(&mut on, true);
        let mut off = base;
        (c.switch)(&mut off, false);
        let run_on = simulate(&on, duration, c.sample_dt, budget);
        progress(&format!("{} on, {}", c.reduction, c.file), &run_on);
        let run_off = simulate(&off, duration, c.sample_dt, budget);
        progress(&format!("{} off, {}", c.reduction, c.file), &run_off);
        let difference = compare(
            &run_on.samples,
            &run_off.samples,
            TargetMetric::FinRms,
            None,
        );
        rows.push(ReductionRow {
            reduction: c.reduction,
            file: c.file,
            note: c.note,
            on: run_on,
            off: run_off,
            difference,
        });
    }
    rows
}

/// The markdown section of the reductions table.
pub fn markdown(out: &mut String, rows: &[ReductionRow]) {
    use super::report::{fmt_e, fmt_g};
    use std::fmt::Write;
    let _ = writeln!(out, "### Reductions on and off\n");
    let _ = writeln!(
        out,
        "Each pair differs in one `fidelity` switch (`on` / `off`); both at the scene's tolerances. Speed-up = CPU time off / CPU time on. Difference = relative RMS of the reduced run's output against the full run's over the sample grid (\"–\": the signal is not excited). Not switchable, because they cost nothing when absent: friction terms when μ = 0, tip-spring / tip-mass / tip-inertia terms when the scene has none, damping terms when c_w = 0 and β = 0.\n"
    );
    let _ = writeln!(
        out,
        "| reduction | scene | simulated [s] | CPU on [s] | CPU off [s] | speed-up | steps on / off | Jacobian ev. on / off | status on / off | diff. F_in | diff. x_out | diff. θ_out | what |"
    );
    let _ = writeln!(
        out,
        "|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|"
    );
    for r in rows {
        let d = r.difference.unwrap_or_default();
        // A run over its budget counts with its projected CPU time.
        let speedup = r.off.projected_cpu() / r.on.projected_cpu();
        let _ = writeln!(
            out,
            "| `{}` | `{}` | {} | {} | {} | {} | {} / {} | {} / {} | {} / {} | {} | {} | {} | {} |",
            r.reduction,
            r.file.trim_start_matches("scenes/"),
            fmt_g(r.on.t_reached),
            fmt_g(r.on.cpu),
            fmt_g(r.off.cpu),
            match (r.on.completed(), r.off.completed()) {
                (true, true) => format!("{}×", fmt_g(speedup)),
                (true, false) if speedup.is_finite() =>
                    format!("{}× (off projected)", fmt_g(speedup)),
                _ => "–".into(),
            },
            r.on.stats.steps,
            r.off.stats.steps,
            r.on.stats.tangent_evaluations,
            r.off.stats.tangent_evaluations,
            r.on.status.label(),
            r.off.status.label(),
            fmt_e(d.f_in),
            fmt_e(d.x_out),
            fmt_e(d.theta_out),
            r.note
        );
    }
    let _ = writeln!(out);
}
