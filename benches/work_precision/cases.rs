//! The benchmark's scenes and, per scene, its list of **variants** (the hook of the reductions table:
//! each fidelity reduction — planar model, quasi-static mode, broad phase, Jacobian reuse — is one
//! more [`Variant`] whose `apply` edits the scene; the harness runs every variant's tolerance
//! sweep against that variant's own reference and prints it as more rows).
//!
//! Durations and sampling intervals are in seconds. Tolerances are the integrator's `rtol`; the
//! absolute tolerances stay at the scene's values (1e-7 m, 1e-5 m/s: the schema defaults).

use super::metrics::TargetMetric;
use instrument_in_tube::scene::{Scene, StageSolverSpec, Switch};

/// Relative tolerances of the implicit sweep (1e-2 … 1e-7).
pub const IMPLICIT_TOLS: &[f64] = &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
/// A shorter implicit sweep for the secondary variants.
pub const IMPLICIT_TOLS_SHORT: &[f64] = &[1e-2, 1e-4, 1e-6];
/// Relative tolerances of the explicit sweep.
pub const EXPLICIT_TOLS: &[f64] = &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
/// Relative tolerance of the reference runs.
pub const REFERENCE_TOL: f64 = 1e-9;
/// Absolute tolerances of the reference runs, position [m] and velocity [m/s]: 10× tighter than
/// the scenes' 1e-7 m, 1e-5 m/s (at the scenes' values an rtol-1e-9 run differs from a tighter
/// one by 1e-5 in F_in on the translation scene and 0.3 % in θ_out − θ_in on the rotation scene:
/// the position tolerance, not rtol, sets the floor).
pub const REFERENCE_ATOL: (f64, f64) = (1e-8, 1e-6);
/// Absolute tolerances of the reference check and of the fine-mesh run: the scenes' own. The
/// check (rtol 1e-9 at these) against the reference shows how far the absolute tolerance alone
/// keeps the sweep from the reference; the fine mesh is compared with the check, at the same
/// tolerances, for the discretisation error.
pub const CHECK_ATOL: (f64, f64) = (1e-7, 1e-5);
/// Refinement factor of the discretisation check.
pub const REFINE: usize = 4;

/// One way of running a scene (the scene as shipped, or with a model change).
pub struct Variant {
    pub key: &'static str,
    /// What the variant changes, for the report.
    pub note: &'static str,
    pub apply: fn(&mut Scene),
    pub implicit_tols: &'static [f64],
    /// Empty: the explicit method cannot run this variant (`explicit_note` says why).
    pub explicit_tols: &'static [f64],
    pub explicit_note: &'static str,
    /// Also run the reference on a mesh [`REFINE`] times finer (discretisation error).
    pub fine_mesh: bool,
    /// Edits of the reference runs (reference, check, fine mesh) on top of `apply`: the variant
    /// runs as the engine chooses (`fidelity` auto), its reference is the full model, so that
    /// the errors include what a reduction (the quasi-static mode) changes.
    pub reference: fn(&mut Scene),
}

/// A benchmark scene.
pub struct Case {
    pub key: &'static str,
    pub file: &'static str,
    pub title: &'static str,
    /// Simulated time of the full benchmark [s].
    pub duration: f64,
    /// Simulated time in `--quick` mode [s].
    pub quick_duration: f64,
    /// Output grid on which every run is sampled and compared [s].
    pub sample_dt: f64,
    pub target: TargetMetric,
    pub variants: Vec<Variant>,
    /// What the thesis reports about this simulation's cost and accuracy.
    pub thesis: &'static str,
    /// Part of the mesh-convergence table (`benches/mesh_convergence.rs`). False for a scene that
    /// is another case's mesh refined: the table already covers it, and its ×8 would be out of
    /// reach. (Read by the mesh-convergence bench only.)
    #[allow(dead_code)]
    pub mesh_study: bool,
}

fn as_shipped(_: &mut Scene) {}

/// The scene as shipped, axially rigid (so implicit only), with the full tolerance sweep and the
/// fine-mesh check.
fn shipped_axially_rigid(note: &'static str) -> Variant {
    Variant {
        key: "shipped",
        note,
        apply: as_shipped,
        implicit_tols: IMPLICIT_TOLS,
        explicit_tols: &[],
        explicit_note: "explicit: not applicable (an axially rigid wire needs the implicit method)",
        fine_mesh: true,
        reference: full_model,
    }
}

/// As shipped, with the line-search stage solver (lagged friction, exact line search on the
/// stage's incremental potential; docs/engine.md).
fn line_search(s: &mut Scene) {
    s.solver.stage_solver = StageSolverSpec::LineSearch;
}

/// The full model: dynamic (no quasi-static mode) and 3-D (no planar model).
pub fn full_model(s: &mut Scene) {
    s.fidelity.quasi_static = Switch::Off;
    s.fidelity.planar = Switch::Off;
}

/// As shipped with the absolute tolerances a 1 % force target needs (1e-5 m, 1e-3 m/s: the
/// quasi-static step is set by the absolute position test, h²·ẍ_in/2 ≤ atol, so rtol alone
/// does not move it).
fn loose_atol(s: &mut Scene) {
    s.solver.atol_position = Some(1e-5);
    s.solver.atol_velocity = Some(1e-3);
}

/// The dynamic model (fidelity `quasi_static` off).
fn dynamic(s: &mut Scene) {
    s.fidelity.quasi_static = Switch::Off;
}

/// Elastic and dynamic: the explicit method integrates the dynamics only.
fn elastic_dynamic(s: &mut Scene) {
    elastic(s);
    dynamic(s);
}

/// Elongation allowed (EA = E·A of the scene's material): the explicit reference method
/// integrates unconstrained ODEs only, so this is the model both methods can run.
fn elastic(s: &mut Scene) {
    s.wire.axially_rigid = false;
}

/// What the thesis says of its rotation runs.
const ROTATION_THESIS: &str = "\"The simulations for rotational input were computationally very heavy and were taking hours and even days in some cases\" (§6.2.1); 10 Hz was chosen because \"the simulation is faster\" (§4.3.2). Lag θ_out − θ_in (Fig. 4.14): of the order of ±0.2° at μ = 0 and ±0.4° at μ = 1 (μ = 0.2 in between, not stated)";

pub fn cases() -> Vec<Case> {
    vec![
        Case {
            key: "ch4_translation",
            file: "scenes/ch4_translation.json",
            title: "Chapter 4 translation with the tip spring (§4.3.1, Table 4.1; the default scene)",
            duration: 3.0,
            quick_duration: 0.5,
            sample_dt: 0.01,
            target: TargetMetric::FinRms,
            variants: vec![
                shipped_axially_rigid("as shipped: axially rigid wire (thesis §4.3); fidelity auto runs it quasi-statically on the planar model (1 Hz input against f₁ = 228 Hz); errors against the full dynamic 3-D model"),
                Variant {
                    key: "shipped_atol",
                    note: "as shipped (quasi-static, planar) at atol 1e-5 m, 1e-3 m/s instead of the scene's 1e-7 m, 1e-5 m/s; errors against the full dynamic 3-D model",
                    apply: loose_atol,
                    implicit_tols: IMPLICIT_TOLS_SHORT,
                    explicit_tols: &[],
                    explicit_note: "explicit: not applicable (an axially rigid wire needs the implicit method)",
                    fine_mesh: false,
                    reference: full_model,
                },
                Variant {
                    key: "dynamic",
                    note: "as shipped with fidelity.quasi_static off: the dynamic model (planar)",
                    apply: dynamic,
                    implicit_tols: IMPLICIT_TOLS_SHORT,
                    explicit_tols: &[],
                    explicit_note: "explicit: not applicable (an axially rigid wire needs the implicit method)",
                    fine_mesh: false,
                    reference: full_model,
                },
                Variant {
                    key: "elastic",
                    note: "elongation allowed (EA = 39.3 kN), dynamic, so that the explicit method can run it",
                    apply: elastic_dynamic,
                    implicit_tols: IMPLICIT_TOLS_SHORT,
                    explicit_tols: EXPLICIT_TOLS,
                    explicit_note: "",
                    fine_mesh: false,
                    reference: full_model,
                },
            ],
            thesis: "SPACAR, explicit RK3 with variable step at a relative error bound of 1e-4 (§4.2.1: \"a larger value leads to instability\"); no run times reported. Backlash at x_in = 0: 0.6 mm with the spring (§4.3.1)",
            mesh_study: true,
        },
        Case {
            key: "ch4_rotation",
            file: "scenes/ch4_rotation.json",
            title: "Chapter 4 rotation, θ_in = (π/2)·sin(2π·10 Hz·t), μ = 0.2, free tip (§4.3.2, Eq. 4.23)",
            duration: 0.3,
            quick_duration: 0.05,
            sample_dt: 1e-3,
            target: TargetMetric::LagAmplitude { period: 0.1 },
            variants: vec![
                shipped_axially_rigid("as shipped: axially rigid wire"),
                Variant {
                    key: "line_search",
                    note: "as shipped with solver.stage_solver = line_search; its reference uses it too",
                    apply: line_search,
                    implicit_tols: IMPLICIT_TOLS_SHORT,
                    explicit_tols: &[],
                    explicit_note: "explicit: not applicable (an axially rigid wire needs the implicit method)",
                    fine_mesh: false,
                    reference: full_model,
                },
                Variant {
                    key: "elastic",
                    note: "elongation allowed (EA = 39.3 kN), so that the explicit method can run it",
                    apply: elastic,
                    implicit_tols: IMPLICIT_TOLS_SHORT,
                    explicit_tols: EXPLICIT_TOLS,
                    explicit_note: "",
                    fine_mesh: false,
                    reference: full_model,
                },
            ],
            thesis: ROTATION_THESIS,
            mesh_study: true,
        },
        Case {
            key: "ch4_rotation_converged",
            file: "scenes/ch4_rotation_converged.json",
            title: "Chapter 4 rotation on the converged mesh (`ch4_rotation` refined ×3, line contact)",
            duration: 0.3,
            quick_duration: 0.05,
            sample_dt: 1e-3,
            target: TargetMetric::LagAmplitude { period: 0.1 },
            variants: vec![shipped_axially_rigid(
                "as shipped: axially rigid wire, 36 elements, line contact with 4 Gauss points per element; the target is judged against the fine mesh (144 elements)",
            )],
            thesis: ROTATION_THESIS,
            mesh_study: false,
        },
        Case {
            key: "ch5_combined",
            file: "scenes/ch5_combined.json",
            title: "Chapter 5 combined translation + rotation (§5.2.2, Tables 5.1–5.2)",
            duration: 6.0,
            quick_duration: 2.0,
            sample_dt: 0.01,
            target: TargetMetric::FinRms,
            variants: vec![Variant {
                key: "shipped",
                note: "as shipped (elastic wire, EA = 100.5 kN)",
                apply: as_shipped,
                implicit_tols: IMPLICIT_TOLS,
                explicit_tols: EXPLICIT_TOLS,
                explicit_note: "",
                fine_mesh: true,
                reference: full_model,
            },
            Variant {
                key: "line_search",
                note: "as shipped with solver.stage_solver = line_search; its reference uses it too",
                apply: line_search,
                implicit_tols: IMPLICIT_TOLS_SHORT,
                explicit_tols: &[],
                explicit_note: "explicit: as the shipped variant's",
                fine_mesh: false,
                reference: full_model,
            }],
            thesis: "no run times or integrator settings reported for chapter 5",
            mesh_study: true,
        },
        Case {
            key: "ch2_insertion",
            file: "scenes/ch2_insertion_arc.json",
            title: "Chapter 2 insertion into the R = 0.5 m arc, full run (§2.3.1, Figs. 2.8–2.10)",
            duration: 95.0,
            quick_duration: 10.0,
            sample_dt: 0.1,
            // Not F_in: frictionless, F_in is a few mN of transients from point contacts engaging at
            // the nodes; an rtol-1e-9 run at atol 1e-7 m and one at 1e-8 m differ by 50 % in it
            // (RMS), while x_out agrees to 2e-4.
            target: TargetMetric::XoutRms,
            variants: vec![Variant {
                key: "shipped",
                note: "as shipped (elastic wire, point contacts at the nodes)",
                apply: as_shipped,
                implicit_tols: IMPLICIT_TOLS,
                explicit_tols: EXPLICIT_TOLS,
                explicit_note: "",
                fine_mesh: true,
                reference: full_model,
            }],
            thesis: "SPACAR, Shampine–Gordon multistep at an error tolerance of 5e-7, initial step 1e-3 s (§2.2.1); 10 elements chosen from a 6–20 element convergence study (§2.3.1); no run times reported",
            mesh_study: true,
        },
    ]
}

/// `scene` with every element split into `factor` equal parts.
pub fn refined(scene: &Scene, factor: usize) -> Scene {
    let mut s = scene.clone();
    if let Some(lengths) = &scene.wire.element_lengths {
        s.wire.element_lengths = Some(
            lengths
                .iter()
                .flat_map(|l| std::iter::repeat_n(l / factor as f64, factor))
                .collect(),
        );
    } else if let Some(n) = scene.wire.elements {
        s.wire.elements = Some(n * factor);
    } else {
        // The mesh is chosen by the length ratio: refine the ratio.
        let ratio = scene
            .wire
            .max_length_ratio
            .unwrap_or(instrument_in_tube::scene::DEFAULT_MAX_LENGTH_RATIO);
        s.wire.max_length_ratio = Some(ratio / factor as f64);
    }
    s
}
