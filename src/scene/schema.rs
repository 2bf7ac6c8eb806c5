//! The scene file as it is written: plain serde structs, SI units, defaults filled in by serde.
//!
//! Every struct rejects unknown fields. Optional values that have a fixed default carry it here (so a
//! parsed [`Scene`] already shows the defaults); values whose default depends on other fields (the
//! mesh, the stiffness set) stay `Option` and are resolved by [`Scene::validate`].
//! See `docs/scene.md` for the reference of every field.

use super::error::SceneError;
use crate::geometry::SegmentSpec;
use crate::inputs::Profile;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A complete scene: the wire, the tube it slides in, the contact law, the distal load, the
/// force-sensing platform, gravity, the integrator and (for stand-alone runs) the prescribed motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short identifier (free text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// What the scene reproduces (free text, e.g. the thesis figure/table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The instrument. Required.
    pub wire: WireSpec,
    /// The rigid tube; absent = a free wire clamped at its proximal end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tube: Option<TubeSpec>,
    /// Friction law (Eq. 4.17).
    #[serde(default)]
    pub contact: ContactSpec,
    /// Distal spring, mass and inertia.
    #[serde(default)]
    pub tip: TipSpec,
    /// Six-load-cell platform (Eq. 3.2).
    #[serde(default)]
    pub platform: PlatformSpec,
    /// Gravity \[m/s²\] in the tube frame.
    #[serde(default)]
    pub gravity: [f64; 3],
    /// Time integration.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Model reductions a run may use ("skip what a scene doesn't need"). Default: all `auto`.
    #[serde(default)]
    pub fidelity: FidelitySpec,
    /// Prescribed proximal motion for stand-alone runs.
    #[serde(default)]
    pub inputs: InputsSpec,
}

/// The wire: geometry, one complete set of stiffness/mass properties, and the mesh.
///
/// Stiffness and mass come from exactly one of
/// * material constants `E`, `G`, `density` (solid round section of `diameter`), or
/// * direct section properties `EA`, `EI`, `GJ`, `mass_per_length` (and optionally
///   `rotational_inertia_per_length`).
///
/// The mesh comes from at most one of `elements` and `element_lengths`; without either it is chosen
/// from `max_length_ratio` (default 0.15, thesis §4.2.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireSpec {
    /// Outer diameter \[m\] > 0. Required.
    pub diameter: f64,
    /// Total length \[m\] > 0. Required.
    pub length: f64,
    /// Young's modulus E \[Pa\] (material set).
    #[serde(rename = "E", default, skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Shear modulus G \[Pa\] (material set).
    #[serde(rename = "G", default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus: Option<f64>,
    /// Density ρ \[kg/m³\] (material set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Axial stiffness EA \[N\] (direct set).
    #[serde(rename = "EA", default, skip_serializing_if = "Option::is_none")]
    pub ea: Option<f64>,
    /// Mean bending stiffness EI \[N·m²\] (direct set).
    #[serde(rename = "EI", default, skip_serializing_if = "Option::is_none")]
    pub ei: Option<f64>,
    /// Torsional stiffness GJ \[N·m²\] (direct set).
    #[serde(rename = "GJ", default, skip_serializing_if = "Option::is_none")]
    pub gj: Option<f64>,
    /// Mass per unit length ρA \[kg/m\] (direct set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_per_length: Option<f64>,
    /// Transverse rotational inertia per unit length ρI \[kg·m²/m\] (direct set, optional;
    /// default `mass_per_length · r_o² / 4`, a solid round section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotational_inertia_per_length: Option<f64>,
    /// Bending anisotropy p: EI_y = (1+p)·EI, EI_z = (1−p)·EI, |p| < 1 (§4.3.2).
    #[serde(default)]
    pub anisotropy_p: f64,
    /// Radius of the stress-free pre-curvature \[m\] > 0; absent = straight wire.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precurvature_radius: Option<f64>,
    /// Arc length \[m\] of the proximal end along the (extended) centerline at t = 0; negative = on
    /// the −X axis before the tube entry.
    #[serde(default)]
    pub proximal_arclength: f64,
    /// Number of equal elements ≥ 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
    /// Explicit element lengths \[m\], proximal to distal; they must sum to `length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub element_lengths: Option<Vec<f64>>,
    /// Largest allowed l_e / R_min, in (0, 1]. Used to choose the mesh when neither `elements`
    /// nor `element_lengths` is given (default 0.15), checked against them when it is given too.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_length_ratio: Option<f64>,
    /// Suppress elongation (thesis chapter 4).
    #[serde(default)]
    pub axially_rigid: bool,
    /// Kelvin–Voigt damping time constant β \[s\] ≥ 0.
    #[serde(default)]
    pub structural_damping: f64,
    /// How each element's mass is put on its two nodes (default `hrz`).
    #[serde(default)]
    pub mass_lumping: MassLumping,
}

/// How the mass of each element is lumped on its two end nodes.
///
/// Both put ρA·l₀/2 of translational mass and ρ·[J, I, I]·l₀/2 of section inertia at each end of
/// an element. They differ in the bending rotary inertia that the element's centerline mass gives
/// its end nodes: SPACAR, the thesis' code, distributes the mass along the cubic centerline
/// (thesis §4.2), and the consistent mass of that cubic has rotational terms of order ρA·l₀³
/// about the two bending axes, three orders of magnitude above the section's ρI·l₀ on a thin
/// wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassLumping {
    /// Hinton–Rock–Zienkiewicz lumping of the cubic element's consistent mass: its diagonal,
    /// scaled so that the translational part is the element's mass. That adds ρA·l₀³/78 of
    /// rotary inertia about both bending axes at each end of an element (none about the wire's
    /// axis), and converges to the same continuum as [`MassLumping::Nodal`], which drops it.
    #[default]
    Hrz,
    /// Half the element's mass and section inertia at each end, nothing more: the node's bending
    /// rotary inertia is the section's alone.
    Nodal,
}

/// Where the contact law is evaluated (see [`super::ContactPoints`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPointsSpec {
    /// Nodes and element midpoints, Simpson rule; k in N/m², c_w in N·s/m² (chapter 4).
    #[default]
    NodesAndMidpoints,
    /// Nodes only; k in N/m, c_w in N·s/m (chapter 2).
    Nodes,
    /// Line contact: Gauss–Legendre points along every element on the interpolated centerline
    /// (`tube.quadrature_points` per element); k in N/m², c_w in N·s/m², as
    /// `nodes_and_midpoints`.
    Line,
}

/// The rigid tube.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeSpec {
    /// r_a \[m\] > 0, where the transition zone starts. Required.
    pub inner_radius: f64,
    /// r_b − r_a \[m\] > 0, width of the transition zone. Required.
    pub transition: f64,
    /// Wall stiffness k > 0: N/m² (`nodes_and_midpoints`) or N/m (`nodes`). Required.
    pub wall_stiffness: f64,
    /// Wall damping c_w ≥ 0: N·s/m² or N·s/m, as `wall_stiffness`. Default 0.
    #[serde(default)]
    pub wall_damping: f64,
    /// Contact evaluation points. Default `nodes_and_midpoints`.
    #[serde(default)]
    pub contact_points: ContactPointsSpec,
    /// Gauss points per element of the `line` contact, 1..=6. Default 4; only with `line`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadrature_points: Option<usize>,
    /// Length ℓ_m \[m\] ≥ 0 of the rounded mouth at each tube end: the contact load of a point at
    /// arc length s is scaled by smoothstep(δ/ℓ_m), δ = s near the entry and L − s near the exit
    /// less the point's depth in the wall (x_n − a, a 45° chamfer: a point beside a tube end,
    /// outside the bore, feels no wall), so that a point crossing an end feels a load that grows
    /// continuously (C¹) instead of jumping. 0: sharp ends. Default: `inner_radius`.
    #[serde(default)]
    pub mouth_length: Option<f64>,
    /// Centerline, starting at the origin with tangent +X. Required, non-empty.
    pub segments: Vec<SegmentSpec>,
}

/// Friction law of Eq. 4.17.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactSpec {
    /// Coulomb coefficient μ ≥ 0. Default 0.
    pub mu: f64,
    /// Velocity coefficient c_v > 0 \[s/m\] of the `regularised` law. Default 1e3. Not used by
    /// `coulomb`.
    pub c_v: f64,
    /// Which friction law. Default `regularised`.
    pub friction: FrictionSpec,
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            mu: 0.0,
            c_v: 1e3,
            friction: FrictionSpec::Regularised,
        }
    }
}

/// The friction law (see [`crate::scene::Friction`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionSpec {
    /// The thesis law, F_t = μF_n·tanh(c_v‖v_t‖) (Eq. 4.17), with the scene's c_v.
    #[default]
    Regularised,
    /// Coulomb friction resolved to the integrator's velocity tolerance: the same law with
    /// c_v = 3/`solver.atol_velocity` (see [`crate::scene::coulomb_c_v`]), so that a point slides
    /// with μF_n (to 0.5 %) as soon as it slides faster than the tolerance and sticks below it;
    /// exact Coulomb as the tolerance goes to 0. Needs the implicit method with the
    /// `line_search` stage solver and a dynamic run.
    Coulomb,
}

/// Distal load and attachments.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TipSpec {
    /// Linear spring along the exit tangent; absent = free tip.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring: Option<TipSpringSpec>,
    /// Lumped tip mass \[kg\] ≥ 0.
    pub mass: f64,
    /// Lumped principal inertia \[J_x, J_y, J_z\] \[kg·m²\] ≥ 0, x along the wire.
    pub inertia: [f64; 3],
}

/// Tip spring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipSpringSpec {
    /// k_sp \[N/m\] > 0. Required.
    pub stiffness: f64,
    /// Extension at t = 0 \[m\] (positive pulls the tip outward). Default 0.
    #[serde(default)]
    pub initial_extension: f64,
}

/// Force-sensing platform of Eq. 3.2 (dimensions a, b of Fig. 3.5; the thesis gives no values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlatformSpec {
    /// a \[m\] ≠ 0. Default 0.1.
    pub a: f64,
    /// b \[m\] ≠ 0. Default 0.1.
    pub b: f64,
    /// Platform origin in the tube frame \[m\]. Default \[0, 0, 0\].
    pub origin: [f64; 3],
}

impl Default for PlatformSpec {
    fn default() -> Self {
        PlatformSpec {
            a: 0.1,
            b: 0.1,
            origin: [0.0; 3],
        }
    }
}

/// Integration method (see [`super::Method`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodSpec {
    /// TR-BDF2.
    #[default]
    Implicit,
    /// Bogacki–Shampine RK3(2).
    Explicit,
}

/// One reduction switch: `auto` lets the engine decide (see each field), `on`/`off` override.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Switch {
    #[default]
    Auto,
    On,
    Off,
}

/// Which reductions of the full model a run may use. Each is exact or error-controlled; `off`
/// everywhere is the reference configuration of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FidelitySpec {
    /// Contact broad phase: skip the closest-point search of sites that are certainly out of
    /// contact. Exact. `auto` = on.
    pub broad_phase: Switch,
    /// Keep the Newton iteration matrix across steps while Newton converges well (refresh on slow
    /// convergence or a rejected step). `off` refreshes it at every step. `auto` = on.
    pub jacobian_reuse: Switch,
    /// Planar model: three degrees of freedom per node (two in-plane translations, the rotation
    /// about the plane normal) when the tube, the wire, the tip and gravity keep the motion in
    /// one plane. `auto` = on when they do (it drops to 3-D for good as soon as the proximal
    /// rotation or a tip load leaves the plane); `on` on a scene that is not planar is an error.
    pub planar: Switch,
    /// Quasi-static mode: no inertia, the wire in equilibrium at every instant with velocity-
    /// dependent friction and damping. `auto` = on when the input frequencies are far below the
    /// lowest natural frequency (criterion in docs/quasi_static.md).
    pub quasi_static: Switch,
}

/// The nominal length \[m\] of the absolute position tolerance: an absent
/// `solver.atol_position` is rtol × this, so that one tolerance (the scene's rtol, or the FMI
/// master's `fmi2SetupExperiment` tolerance) sets the whole error test, as an FMI tolerance is
/// read against a variable's nominal value. 1 mm is the scale of the tube's clearance; at the
/// default rtol 1e-4 it gives 0.1 µm.
pub const ATOL_POSITION_PER_RTOL: f64 = 1e-3;

/// The nominal speed \[m/s\] of the absolute velocity tolerance (see [`ATOL_POSITION_PER_RTOL`]):
/// an absent `solver.atol_velocity` is rtol × this, 1e-5 m/s at the default rtol.
pub const ATOL_VELOCITY_PER_RTOL: f64 = 0.1;

/// The smallest absolute position tolerance \[m\] an absent `solver.atol_position` follows rtol
/// down to (that of rtol 1e-6). Some masters pass a tolerance near the round-off
/// (FMI++ 2.1 does); an absolute test of 1e-12 m would make a 2 s run of the default scene take
/// minutes. Tighter absolute tolerances must be given explicitly.
pub const ATOL_POSITION_FLOOR: f64 = 1e-9;

/// The smallest absolute velocity tolerance \[m/s\] an absent `solver.atol_velocity` follows
/// rtol down to (that of rtol 1e-6; see [`ATOL_POSITION_FLOOR`]).
pub const ATOL_VELOCITY_FLOOR: f64 = 1e-7;

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSpec {
    /// Default `implicit`.
    pub method: MethodSpec,
    /// Relative tolerance, 0 < rtol < 1. Default 1e-4.
    pub rtol: f64,
    /// Absolute position tolerance \[m\] > 0. Default (absent) rtol ×
    /// [`ATOL_POSITION_PER_RTOL`], at least [`ATOL_POSITION_FLOOR`]: 1e-7 m at the default rtol.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol_position: Option<f64>,
    /// Absolute velocity tolerance \[m/s\] > 0. Default (absent) rtol ×
    /// [`ATOL_VELOCITY_PER_RTOL`], at least [`ATOL_VELOCITY_FLOOR`]: 1e-5 m/s at the default rtol.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol_velocity: Option<f64>,
    /// First trial step \[s\]. Default 1e-5.
    pub initial_step: f64,
    /// Smallest step \[s\]. Default 1e-12.
    pub min_step: f64,
    /// Largest step \[s\]. Default 1e-2.
    pub max_step: f64,
    /// Newton iterations per stage ≥ 1. Default (absent) [`DEFAULT_MAX_NEWTON_ITERATIONS`].
    ///
    /// [`DEFAULT_MAX_NEWTON_ITERATIONS`]: crate::scene::DEFAULT_MAX_NEWTON_ITERATIONS
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_newton_iterations: Option<usize>,
    /// Step budget ≥ 1. Default 10 000 000.
    pub max_steps: usize,
    /// State at t = 0. Default `static_equilibrium`.
    pub initial_state: InitialStateSpec,
    /// How the implicit stages are solved. Default `line_search`.
    pub stage_solver: StageSolverSpec,
}

/// How the implicit method solves its stages (see [`crate::scene::StageSolver`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StageSolverSpec {
    /// Newton on the friction law as it is, with a trust region on the sliding velocity and
    /// backtracking.
    TrustRegion,
    /// Newton with an exact line search on the stage's incremental potential, the friction's
    /// normal force lagged and updated by outer iterations (the default).
    #[default]
    LineSearch,
}

/// How a run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialStateSpec {
    /// The laid-out wire brought to rest in static equilibrium with the tube, gravity and the tip
    /// spring (velocities zero).
    #[default]
    StaticEquilibrium,
    /// The wire as laid out (straight along the entry axis, or along the centerline inside a
    /// tube), at rest, not in equilibrium: a drop test, or a release from a given shape.
    LaidOut,
}

impl SolverSpec {
    /// The absolute position tolerance \[m\] this spec asks for: `atol_position`, or rtol ×
    /// [`ATOL_POSITION_PER_RTOL`] but at least [`ATOL_POSITION_FLOOR`] when it is absent.
    pub fn atol_position_or_default(&self) -> f64 {
        self.atol_position
            .unwrap_or((self.rtol * ATOL_POSITION_PER_RTOL).max(ATOL_POSITION_FLOOR))
    }

    /// The absolute velocity tolerance \[m/s\] this spec asks for: `atol_velocity`, or rtol ×
    /// [`ATOL_VELOCITY_PER_RTOL`] but at least [`ATOL_VELOCITY_FLOOR`] when it is absent.
    pub fn atol_velocity_or_default(&self) -> f64 {
        self.atol_velocity
            .unwrap_or((self.rtol * ATOL_VELOCITY_PER_RTOL).max(ATOL_VELOCITY_FLOOR))
    }
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            method: MethodSpec::Implicit,
            rtol: 1e-4,
            atol_position: None,
            atol_velocity: None,
            initial_step: 1e-5,
            min_step: 1e-12,
            max_step: 1e-2,
            max_newton_iterations: None,
            max_steps: 10_000_000,
            initial_state: InitialStateSpec::StaticEquilibrium,
            stage_solver: StageSolverSpec::LineSearch,
        }
    }
}

/// Prescribed proximal motion and run length (stand-alone runs; the FMU takes inputs from the master).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InputsSpec {
    /// x_in(t) \[m\] along +X. Default zero.
    pub translation: Profile,
    /// θ_in(t) \[rad\] about the entry axis. Default zero.
    pub rotation: Profile,
    /// Simulated time \[s\] > 0. Default 1.
    pub duration: f64,
    /// Output sampling interval \[s\] > 0. Default 1e-3.
    pub output_interval: f64,
}

impl Default for InputsSpec {
    fn default() -> Self {
        InputsSpec {
            translation: Profile::Zero {},
            rotation: Profile::Zero {},
            duration: 1.0,
            output_interval: 1e-3,
        }
    }
}

/// The product's default scene: `scenes/ch4_translation.json` (thesis §4.3.1, Table 4.1).
pub const DEFAULT_SCENE_JSON: &str = include_str!("../../scenes/ch4_translation.json");

impl Scene {
    /// Parse a scene from JSON text. Errors name the source `<string>` with line and column.
    pub fn from_json_str(json: &str) -> Result<Scene, SceneError> {
        Self::from_json_str_named(json, "<string>")
    }

    /// Parse a scene from JSON text; parse errors are reported as `source_name:line:column: …`.
    pub fn from_json_str_named(json: &str, source_name: &str) -> Result<Scene, SceneError> {
        serde_json::from_str(json).map_err(|e| SceneError::from_json(source_name, &e))
    }

    /// Read and parse a scene file (not yet validated: call [`Scene::validate`]).
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: name.clone(),
            source,
        })?;
        Self::from_json_str_named(&text, &name)
    }

    /// The product's default scene ([`DEFAULT_SCENE_JSON`], thesis §4.3.1 with the tip spring).
    pub fn default_scene() -> Scene {
        Self::from_json_str_named(DEFAULT_SCENE_JSON, "scenes/ch4_translation.json")
            .expect("the shipped default scene parses")
    }
}
