//! The validated scene: every field checked, every derived property computed, SI units throughout.
//! This is what the model assembly consumes; it is built only by [`Scene::validate`](super::Scene::validate).

use super::schema::{MassLumping, Switch};
use crate::geometry::Centerline;
use crate::inputs::Profile;
use nalgebra::Vector3;

/// Cross-section and material of the wire, per unit length where it says so.
#[derive(Debug, Clone)]
pub struct WireParams {
    /// Outer radius r_o \[m\].
    pub radius: f64,
    /// Total length \[m\].
    pub length: f64,
    /// Axial stiffness EA \[N\].
    pub ea: f64,
    /// Bending stiffness about the section's y axis, EI_y = (1+p)·EI [N·m²] (§4.3.2).
    pub ei_y: f64,
    /// Bending stiffness about the section's z axis, EI_z = (1−p)·EI [N·m²].
    pub ei_z: f64,
    /// Mean bending stiffness EI [N·m²] (used for stresses and reporting).
    pub ei: f64,
    /// Torsional stiffness GJ [N·m²].
    pub gj: f64,
    /// Mass per unit length ρA [kg/m].
    pub rho_a: f64,
    /// Rotational inertia per unit length about a transverse axis, ρI [kg·m²/m] (Table 2.2's value).
    pub rho_i: f64,
    /// Polar rotational inertia per unit length, ρJ = 2ρI for a round section [kg·m²/m].
    pub rho_j: f64,
    /// Anisotropy p of Eq. 4.3.2, |p| < 1.
    pub anisotropy_p: f64,
    /// Radius of the stress-free pre-curvature \[m\], if any. The wire is curved about its section
    /// z axis in the plane spanned by its tangent and section y axis at t = 0.
    pub precurvature_radius: Option<f64>,
    /// Arc length \[m\] along the (extended) centerline where the proximal end sits at t = 0 (may be
    /// negative: before the tube entry on the −X axis).
    pub proximal_arclength: f64,
    /// Lengths l_0 of the elements, proximal to distal \[m\]; they sum to `length`.
    pub element_lengths: Vec<f64>,
    /// Suppress elongation (the thesis' choice in chapter 4, §4.3).
    pub axially_rigid: bool,
    /// Stiffness-proportional (Kelvin–Voigt) damping time constant β \[s\]: σ_d = β·K·ε̇. 0 = none.
    pub structural_damping: f64,
    /// How each element's mass is put on its nodes.
    pub mass_lumping: MassLumping,
}

/// Where the contact law is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactPoints {
    /// Nodes and element midpoints, integrated over each element with the three-point (Simpson)
    /// rule (§4.2.3); `wall_stiffness` is per unit length [N/m²], `wall_damping` [N·s/m²].
    NodesAndMidpoints,
    /// Point contacts at the nodes only (chapter 2, §2.2.3); `wall_stiffness` [N/m], `wall_damping` [N·s/m].
    Nodes,
    /// Line contact: the wall potential, damping and friction integrated along each element on
    /// the cubic Hermite centerline with `points_per_element` Gauss–Legendre points; per unit
    /// length like [`ContactPoints::NodesAndMidpoints`].
    Line { points_per_element: usize },
}

/// The rigid tube (the endoscope's access channel).
#[derive(Debug, Clone)]
pub struct TubeParams {
    pub centerline: Centerline,
    /// r_a \[m\]: the transition zone starts when the wire surface reaches it.
    pub inner_radius: f64,
    /// r_b − r_a \[m\] > 0.
    pub transition: f64,
    /// k: N/m² for [`ContactPoints::NodesAndMidpoints`], N/m for [`ContactPoints::Nodes`].
    pub wall_stiffness: f64,
    /// c_w: N·s/m² or N·s/m, as `wall_stiffness`.
    pub wall_damping: f64,
    pub contact_points: ContactPoints,
    /// ℓ_m \[m\] ≥ 0: length of the smoothed mouth at each end (0: sharp ends).
    pub mouth_length: f64,
}

/// Friction law of Eq. 4.17.
#[derive(Debug, Clone, Copy)]
pub struct ContactParams {
    /// Coulomb coefficient μ ≥ 0.
    pub mu: f64,
    /// Velocity coefficient c_v > 0 [s/m] the law uses: the scene's with
    /// [`Friction::Regularised`], [`coulomb_c_v`] with [`Friction::Coulomb`].
    pub c_v: f64,
    pub friction: Friction,
}

/// Which friction law the contact uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Friction {
    /// The thesis law of Eq. 4.17 with the scene's c_v.
    Regularised,
    /// Coulomb friction to the velocity tolerance: Eq. 4.17 with c_v = [`coulomb_c_v`] of the
    /// solver's velocity tolerance, already in [`ContactParams::c_v`]. Only with the implicit
    /// method, its `line_search` stage solver and a dynamic run.
    Coulomb,
}

/// tanh(3) = 0.99505: with c_v = this/v_tol, the regularised law gives μF_n to 0.5 % at every
/// sliding speed above v_tol.
pub const COULOMB_TANH_ARGUMENT: f64 = 3.0;

/// The c_v [s/m] of `contact.friction: "coulomb"` for the velocity tolerance `atol_velocity`
/// \[m/s\]: 3/`atol_velocity` ([`COULOMB_TANH_ARGUMENT`]).
///
/// Why the tolerance and not the step (SAP's choice, a stick velocity of σ·h times the
/// acceleration full friction gives a point's mass): both were built and measured. With h the
/// step, the law changes with every step the error control tries, and the control fights it
/// (the default scene, 0.05 s dynamic: 45 483 steps and 49 799 rejections against 252 and 40 with
/// the thesis law); with h fixed at the largest step, the thin wire's contact points are so light
/// that the stick velocity is 0.03 m/s at 10 ms, no Coulomb law. A sliding speed the integrator
/// resolves is the scale it can honour.
pub fn coulomb_c_v(atol_velocity: f64) -> f64 {
    COULOMB_TANH_ARGUMENT / atol_velocity
}

/// A linear spring at the tip pulling along the exit tangent of the tube.
#[derive(Debug, Clone, Copy)]
pub struct TipSpring {
    /// k_sp [N/m] > 0.
    pub stiffness: f64,
    /// Extension at t = 0 \[m\] (force k_sp·extension pulls the tip outward).
    pub initial_extension: f64,
}

/// Distal load and attachments.
#[derive(Debug, Clone, Copy, Default)]
pub struct TipParams {
    pub spring: Option<TipSpring>,
    /// Lumped mass at the tip node \[kg\] ≥ 0.
    pub mass: f64,
    /// Lumped principal inertia [J_x, J_y, J_z] in the tip node's material frame (x along the wire)
    /// [kg·m²] ≥ 0 (Tables 4.4, 5.2).
    pub inertia: [f64; 3],
}

/// The six-load-cell force-sensing platform of Eq. 3.2.
#[derive(Debug, Clone, Copy)]
pub struct PlatformParams {
    /// a \[m\] ≠ 0 (Fig. 3.5).
    pub a: f64,
    /// b \[m\] ≠ 0 (Fig. 3.5).
    pub b: f64,
    /// Platform origin O in the tube frame \[m\]; the platform axes are the tube-frame axes.
    pub origin: Vector3<f64>,
}

/// Time-integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// TR-BDF2 (L-stable, stiffly accurate ESDIRK with an embedded third-order error estimate).
    Implicit,
    /// Bogacki–Shampine RK3(2), the thesis-like explicit reference (§4.2.1 used explicit RK3).
    Explicit,
}

/// Integrator settings.
#[derive(Debug, Clone, Copy)]
pub struct SolverParams {
    pub method: Method,
    /// Relative tolerance of the local error test.
    pub rtol: f64,
    /// Absolute tolerance for positions \[m\] (rotations use `atol_position / radius`... see integrator docs).
    pub atol_position: f64,
    /// Absolute tolerance for velocities [m/s].
    pub atol_velocity: f64,
    /// First trial step \[s\].
    pub initial_step: f64,
    /// Smallest step before the integrator gives up \[s\].
    pub min_step: f64,
    /// Largest step \[s\].
    pub max_step: f64,
    /// Newton iterations per stage before the step is retried smaller.
    pub max_newton_iterations: usize,
    /// Steps per call to the engine before it reports a hard failure (guards runaway runs).
    pub max_steps: usize,
    /// True: start from the static equilibrium; false: from the laid-out wire at rest.
    pub start_in_equilibrium: bool,
    /// How the implicit method solves its stages.
    pub stage_solver: StageSolver,
    /// Correction norm (in error-scale units, dimensionless) below which a stage's Newton
    /// iteration has converged: [`DEFAULT_NEWTON_TOLERANCE`], times
    /// [`COULOMB_NEWTON_TOLERANCE_FACTOR`] with `contact.friction: "coulomb"`.
    pub newton_tolerance: f64,
}

/// The Newton tolerance of [`SolverParams::newton_tolerance`] (Hairer–Wanner's κ·tol).
pub const DEFAULT_NEWTON_TOLERANCE: f64 = 0.05;

/// With `contact.friction: "coulomb"` the stages converge to 1 % of
/// [`DEFAULT_NEWTON_TOLERANCE`]: the steep law turns a velocity error δv into a friction error
/// μF_n·c_v·δv, and a point that sticks (sliding at a fraction of the velocity tolerance) needs
/// its velocity to a fraction of that. Measured on the block on an incline
/// (tests/coulomb_friction.rs): at the default tolerance the friction holding it was 95 % off the
/// load and the block wandered by 1e-4 m; at 10 % of it, 2 % off; at 1 %, exact, and in 105 steps
/// instead of 688.
pub const COULOMB_NEWTON_TOLERANCE_FACTOR: f64 = 0.01;

/// Newton iterations per stage when the scene gives none (`solver.max_newton_iterations`). Every
/// Newton step is followed by a line search on the stage's potential, so more iterations cannot
/// diverge; the failures left at 8 were stages still converging. Measured with `wire_sim` at rtol
/// 1e-2 / 1e-3 / 1e-4 (docs/engine.md): 8 → 16 took the Newton failures of the chapter-2 arc
/// insertion from 119 / 15 / 10 to 0 / 0 / 0, of the free wire from 2 / 5 / 1 to 0, of the
/// quasi-static chapter-4 translation from 0 / 3 / 7 to 0 / 0 / 1, at the same number of Newton
/// iterations in all to 3 %. The Coulomb law (`contact.friction: "coulomb"`) had taken 16 on its
/// own before: 8 → 16 cut the default scene's failures from 245 to 53 there, and 24 gave 53.
pub const DEFAULT_MAX_NEWTON_ITERATIONS: usize = 16;

/// How the implicit method (TR-BDF2) solves each stage's nonlinear equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StageSolver {
    /// Newton on the thesis' friction law as it is (normal force of the iterate), globalised by
    /// a trust region on the sliding velocity and Deuflhard's natural monotonicity test.
    #[default]
    TrustRegion,
    /// The stage as the minimisation of an incremental potential: the friction's normal force and
    /// contact frame lagged (updated by outer iterations until they move by less than rtol), and
    /// an exact line search along each Newton direction.
    LineSearch,
}

/// The reductions a run uses, resolved from [`crate::scene::FidelitySpec`] (`auto` decided).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FidelityParams {
    /// Contact broad phase (exact).
    pub broad_phase: bool,
    /// Newton iteration matrix reused across steps.
    pub jacobian_reuse: bool,
    /// The plane the motion stays in when the planar model is used (None: 3-D model).
    pub planar: Option<PlaneOfMotion>,
    /// Quasi-static mode as the scene asks for it; `auto` is decided by the engine, which knows
    /// the model's lowest natural frequency.
    pub quasi_static: Switch,
}

/// The plane of a planar run: it contains the entry axis X; `e1` = X and `e2` = `normal` × `e1`
/// span it (both exact unit vectors when the normal is a coordinate axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneOfMotion {
    pub normal: Vector3<f64>,
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
}

impl PlaneOfMotion {
    /// A node's three planar degrees of freedom in its six (δx, δθ): the columns (e1, 0),
    /// (e2, 0) and (0, normal).
    pub fn in_plane_basis(&self) -> nalgebra::SMatrix<f64, 6, 3> {
        let mut b = nalgebra::SMatrix::<f64, 6, 3>::zeros();
        for a in 0..3 {
            b[(a, 0)] = self.e1[a];
            b[(a, 1)] = self.e2[a];
            b[(3 + a, 2)] = self.normal[a];
        }
        b
    }

    /// The projectors onto a node's out-of-plane degrees of freedom: the translation along the
    /// normal (n·nᵀ) and the rotations about e1 and e2 (e1·e1ᵀ + e2·e2ᵀ).
    pub fn out_of_plane_projectors(&self) -> (nalgebra::Matrix3<f64>, nalgebra::Matrix3<f64>) {
        (
            self.normal * self.normal.transpose(),
            self.e1 * self.e1.transpose() + self.e2 * self.e2.transpose(),
        )
    }
}

/// Stand-alone run description (CLI); the FMU ignores it and takes inputs from the master.
#[derive(Debug, Clone)]
pub struct InputSpec {
    pub translation: Profile,
    pub rotation: Profile,
    /// Simulated time \[s\] > 0.
    pub duration: f64,
    /// Output sampling interval \[s\] > 0.
    pub output_interval: f64,
}

/// A scene that passed validation.
#[derive(Debug, Clone)]
pub struct ValidatedScene {
    pub wire: WireParams,
    /// `None`: a free wire clamped at its proximal end (no contact).
    pub tube: Option<TubeParams>,
    pub contact: ContactParams,
    pub tip: TipParams,
    pub platform: PlatformParams,
    /// Gravity [m/s²] in the tube frame.
    pub gravity: Vector3<f64>,
    pub solver: SolverParams,
    pub fidelity: FidelityParams,
    pub inputs: InputSpec,
}
