//! [`Scene::validate`]: check every field, resolve the defaults that depend on other fields, compute
//! the derived section properties and build the centerline.

use super::error::SceneError;
use super::schema::{
    ContactPointsSpec, ContactSpec, FrictionSpec, InitialStateSpec, InputsSpec, MethodSpec,
    PlatformSpec, Scene, SolverSpec, StageSolverSpec, Switch, TipSpec, TubeSpec, WireSpec,
};
use super::validated::{
    coulomb_c_v, ContactParams, ContactPoints, FidelityParams, Friction, InputSpec, Method,
    PlatformParams, SolverParams, StageSolver, TipParams, TipSpring, TubeParams, ValidatedScene,
    WireParams, COULOMB_NEWTON_TOLERANCE_FACTOR, DEFAULT_MAX_NEWTON_ITERATIONS,
    DEFAULT_NEWTON_TOLERANCE,
};
use crate::geometry::{Centerline, GeometryError, SegmentSpec};
use crate::inputs::Profile;
use nalgebra::Vector3;
use std::f64::consts::PI;

type Result<T> = std::result::Result<T, SceneError>;

/// Default l_e / R_min when the scene gives no mesh (thesis §4.2.1: "smaller than 0.15 gives a
/// sufficiently accurate result").
pub const DEFAULT_MAX_LENGTH_RATIO: f64 = 0.15;
/// Element count used with the default mesh rule when the tube is absent or straight.
pub const DEFAULT_STRAIGHT_ELEMENTS: usize = 10;
/// Upper bound on the element count (guards against a runaway mesh from a tiny ratio or radius).
pub const MAX_ELEMENTS: usize = 100_000;
/// Tolerance on the sum of `element_lengths` against `length` \[m\].
pub const ELEMENT_LENGTH_SUM_TOLERANCE: f64 = 1e-9;

impl Scene {
    /// Check every field and build the [`ValidatedScene`] the model consumes.
    ///
    /// Fields are checked in file order (wire, tube, mesh, contact, tip, platform, gravity, solver,
    /// inputs) and the first violation is returned as [`SceneError::Invalid`] naming its field path.
    pub fn validate(&self) -> Result<ValidatedScene> {
        let section = validate_section(&self.wire)?;
        let tube = self
            .tube
            .as_ref()
            .map(|t| validate_tube(t, section.radius))
            .transpose()?;
        let r_min = tube
            .as_ref()
            .map(|t| t.centerline.min_radius_of_curvature())
            .filter(|r| r.is_finite());
        let element_lengths = validate_mesh(&self.wire, r_min)?;
        if let Some(t) = &self.tube {
            // The proximal end is driven along and about +X: it must sit where the centerline
            // is the +X axis, i.e. before the entry or on a first straight segment.
            let straight = match t.segments.first() {
                Some(SegmentSpec::Line { length }) => *length,
                _ => 0.0,
            };
            if section.proximal_arclength > straight {
                return Err(SceneError::invalid(
                    "wire.proximal_arclength",
                    format!(
                        "wire.proximal_arclength must lie before the tube entry or on its first \
                         straight segment (s <= {straight} m), where the centerline is the +X axis \
                         the proximal end is driven along (got {} m)",
                        section.proximal_arclength
                    ),
                ));
            }
        }
        let wire = WireParams {
            radius: section.radius,
            length: section.length,
            ea: section.ea,
            ei_y: (1.0 + section.anisotropy_p) * section.ei,
            ei_z: (1.0 - section.anisotropy_p) * section.ei,
            ei: section.ei,
            gj: section.gj,
            rho_a: section.rho_a,
            rho_i: section.rho_i,
            rho_j: section.rho_j,
            anisotropy_p: section.anisotropy_p,
            precurvature_radius: section.precurvature_radius,
            proximal_arclength: section.proximal_arclength,
            element_lengths,
            axially_rigid: self.wire.axially_rigid,
            structural_damping: section.structural_damping,
            mass_lumping: self.wire.mass_lumping,
        };
        let mut scene = ValidatedScene {
            wire,
            tube,
            contact: validate_contact(&self.contact)?,
            tip: validate_tip(&self.tip)?,
            platform: validate_platform(&self.platform)?,
            gravity: vec3("gravity", &self.gravity)?,
            solver: validate_solver(&self.solver)?,
            fidelity: FidelityParams {
                broad_phase: true,
                jacobian_reuse: true,
                planar: None,
                quasi_static: Switch::Auto,
            },
            inputs: validate_inputs(&self.inputs)?,
        };
        scene.fidelity = super::fidelity::resolve(&self.fidelity, &scene)?;
        resolve_coulomb(&mut scene)?;
        Ok(scene)
    }
}

// ---------------------------------------------------------------------------------------------
// Scalar checks. Each returns the value so that checks read as assignments.

fn not_finite(field: &str, v: f64) -> SceneError {
    SceneError::invalid(field, format!("{field} must be finite (got {v})"))
}

/// Finite and > 0.
fn positive(field: &str, v: f64) -> Result<f64> {
    if !v.is_finite() {
        return Err(not_finite(field, v));
    }
    if v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::invalid(
            field,
            format!("{field} must be > 0 (got {v})"),
        ))
    }
}

/// Finite and ≥ 0.
fn non_negative(field: &str, v: f64) -> Result<f64> {
    if !v.is_finite() {
        return Err(not_finite(field, v));
    }
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(SceneError::invalid(
            field,
            format!("{field} must be >= 0 (got {v})"),
        ))
    }
}

/// Finite (any sign).
fn finite(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(not_finite(field, v))
    }
}

/// Finite and ≠ 0.
fn non_zero(field: &str, v: f64) -> Result<f64> {
    let v = finite(field, v)?;
    if v != 0.0 {
        Ok(v)
    } else {
        Err(SceneError::invalid(
            field,
            format!("{field} must be non-zero (got {v})"),
        ))
    }
}

/// Every component finite.
fn vec3(field: &str, v: &[f64; 3]) -> Result<Vector3<f64>> {
    for (i, c) in v.iter().enumerate() {
        if !c.is_finite() {
            return Err(SceneError::invalid(
                format!("{field}[{i}]"),
                format!("{field}[{i}] must be finite (got {c})"),
            ));
        }
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A length in millimetres for messages: `2.1 mm`, `2.0 mm`, `0.25 mm`.
fn mm(v: f64) -> String {
    let x = v * 1e3;
    // Round to 9 significant digits to hide binary noise (0.0021 · 1e3 = 2.1000000000000001).
    let rounded: f64 = format!("{x:.8e}").parse().unwrap_or(x);
    let mut s = format!("{rounded}");
    if !s.contains(['.', 'e', 'N', 'i']) {
        s.push_str(".0");
    }
    format!("{s} mm")
}

// ---------------------------------------------------------------------------------------------
// Wire.

/// Section properties resolved from the wire spec (before the mesh).
struct Section {
    radius: f64,
    length: f64,
    ea: f64,
    ei: f64,
    gj: f64,
    rho_a: f64,
    rho_i: f64,
    rho_j: f64,
    anisotropy_p: f64,
    precurvature_radius: Option<f64>,
    proximal_arclength: f64,
    structural_damping: f64,
}

fn validate_section(w: &WireSpec) -> Result<Section> {
    let diameter = positive("wire.diameter", w.diameter)?;
    let length = positive("wire.length", w.length)?;
    let r = diameter / 2.0;
    let area = PI * r * r;
    let i = PI * r.powi(4) / 4.0;
    let j = 2.0 * i;

    let material = [
        ("wire.E", w.youngs_modulus),
        ("wire.G", w.shear_modulus),
        ("wire.density", w.density),
    ];
    let direct = [
        ("wire.EA", w.ea),
        ("wire.EI", w.ei),
        ("wire.GJ", w.gj),
        ("wire.mass_per_length", w.mass_per_length),
        (
            "wire.rotational_inertia_per_length",
            w.rotational_inertia_per_length,
        ),
    ];
    let any_material = material.iter().any(|(_, v)| v.is_some());
    let any_direct = direct.iter().any(|(_, v)| v.is_some());

    let (ea, ei, gj, rho_a, rho_i) = match (any_material, any_direct) {
        (true, true) => {
            let (f, _) = direct
                .iter()
                .find(|(_, v)| v.is_some())
                .expect("any_direct");
            return Err(SceneError::invalid(
                *f,
                format!(
                    "{f} cannot be combined with material properties (wire.E, wire.G, \
                     wire.density): give either the material set or the direct set \
                     (wire.EA, wire.EI, wire.GJ, wire.mass_per_length), not both"
                ),
            ));
        }
        (false, false) => {
            return Err(SceneError::invalid(
                "wire",
                "wire needs a complete set of stiffness and mass properties: either material \
                 properties (E, G, density) or direct properties (EA, EI, GJ, mass_per_length)",
            ));
        }
        (true, false) => {
            let mut vals = [0.0; 3];
            for (k, (f, v)) in material.iter().enumerate() {
                let v = v.ok_or_else(|| {
                    SceneError::invalid(
                        *f,
                        format!(
                            "{f} is required: the material set needs all of wire.E, wire.G and \
                             wire.density"
                        ),
                    )
                })?;
                vals[k] = positive(f, v)?;
            }
            let [e, g, rho] = vals;
            (e * area, e * i, g * j, rho * area, rho * i)
        }
        (false, true) => {
            let mut vals = [0.0; 4];
            for (k, (f, v)) in direct[..4].iter().enumerate() {
                let v = v.ok_or_else(|| {
                    SceneError::invalid(
                        *f,
                        format!(
                            "{f} is required: the direct set needs all of wire.EA, wire.EI, \
                             wire.GJ and wire.mass_per_length"
                        ),
                    )
                })?;
                vals[k] = positive(f, v)?;
            }
            let [ea, ei, gj, rho_a] = vals;
            let rho_i = match w.rotational_inertia_per_length {
                Some(v) => positive("wire.rotational_inertia_per_length", v)?,
                None => rho_a * r * r / 4.0,
            };
            (ea, ei, gj, rho_a, rho_i)
        }
    };

    let p = finite("wire.anisotropy_p", w.anisotropy_p)?;
    if p.abs() >= 1.0 {
        return Err(SceneError::invalid(
            "wire.anisotropy_p",
            format!(
                "wire.anisotropy_p must satisfy |p| < 1 so that EI_y = (1+p)EI and \
                 EI_z = (1-p)EI stay positive (got {p})"
            ),
        ));
    }
    let precurvature_radius = w
        .precurvature_radius
        .map(|v| positive("wire.precurvature_radius", v))
        .transpose()?;
    let proximal_arclength = finite("wire.proximal_arclength", w.proximal_arclength)?;
    let structural_damping = non_negative("wire.structural_damping", w.structural_damping)?;

    Ok(Section {
        radius: r,
        length,
        ea,
        ei,
        gj,
        rho_a,
        rho_i,
        rho_j: 2.0 * rho_i,
        anisotropy_p: p,
        precurvature_radius,
        proximal_arclength,
        structural_damping,
    })
}

/// Resolve the element lengths. `r_min` is the tube's minimum radius of curvature, `None` when
/// there is no tube or it is straight.
fn validate_mesh(w: &WireSpec, r_min: Option<f64>) -> Result<Vec<f64>> {
    let length = w.length;
    let ratio = w
        .max_length_ratio
        .map(|v| {
            let v = finite("wire.max_length_ratio", v)?;
            if v > 0.0 && v <= 1.0 {
                Ok(v)
            } else {
                Err(SceneError::invalid(
                    "wire.max_length_ratio",
                    format!("wire.max_length_ratio must be in (0, 1] (got {v})"),
                ))
            }
        })
        .transpose()?;

    let (lengths, field) = match (w.elements, &w.element_lengths) {
        (Some(_), Some(_)) => {
            return Err(SceneError::invalid(
                "wire.element_lengths",
                "wire.element_lengths cannot be combined with wire.elements: give one of them",
            ));
        }
        (Some(n), None) => {
            if n < 1 {
                return Err(SceneError::invalid(
                    "wire.elements",
                    format!("wire.elements must be >= 1 (got {n})"),
                ));
            }
            check_count("wire.elements", n)?;
            (vec![length / n as f64; n], "wire.elements")
        }
        (None, Some(list)) => {
            if list.is_empty() {
                return Err(SceneError::invalid(
                    "wire.element_lengths",
                    "wire.element_lengths must not be empty",
                ));
            }
            check_count("wire.element_lengths", list.len())?;
            for (k, &l) in list.iter().enumerate() {
                positive(&format!("wire.element_lengths[{k}]"), l)?;
            }
            let sum: f64 = list.iter().sum();
            if (sum - length).abs() > ELEMENT_LENGTH_SUM_TOLERANCE {
                return Err(SceneError::invalid(
                    "wire.element_lengths",
                    format!(
                        "wire.element_lengths must sum to wire.length = {length} m within \
                         {ELEMENT_LENGTH_SUM_TOLERANCE:e} m (sum {sum} m, difference {:e} m)",
                        sum - length
                    ),
                ));
            }
            (list.clone(), "wire.element_lengths")
        }
        (None, None) => {
            let n = match r_min {
                None => DEFAULT_STRAIGHT_ELEMENTS,
                Some(r) => {
                    let ratio = ratio.unwrap_or(DEFAULT_MAX_LENGTH_RATIO);
                    let x = length / (ratio * r);
                    if !(x.is_finite() && x <= MAX_ELEMENTS as f64) {
                        return Err(SceneError::invalid(
                            "wire.max_length_ratio",
                            format!(
                                "wire.max_length_ratio {ratio} with R_min = {r} m asks for \
                                 {x:.0} elements, more than the limit of {MAX_ELEMENTS}"
                            ),
                        ));
                    }
                    // The small offset keeps an exact quotient (10.000000000000002) from rounding up.
                    ((x - 1e-9).ceil() as usize).max(2)
                }
            };
            return Ok(vec![length / n as f64; n]);
        }
    };

    // An explicit mesh with an explicit ratio: check it.
    if let (Some(ratio), Some(r)) = (ratio, r_min) {
        let l_max = lengths.iter().cloned().fold(0.0, f64::max);
        let actual = l_max / r;
        if actual > ratio * (1.0 + 1e-12) {
            return Err(SceneError::invalid(
                field,
                format!(
                    "{field} gives a longest element of {l_max} m, l_e/R_min = {actual:.4} with \
                     R_min = {r} m, more than wire.max_length_ratio = {ratio}"
                ),
            ));
        }
    }
    Ok(lengths)
}

fn check_count(field: &str, n: usize) -> Result<()> {
    if n > MAX_ELEMENTS {
        Err(SceneError::invalid(
            field,
            format!("{field} asks for {n} elements, more than the limit of {MAX_ELEMENTS}"),
        ))
    } else {
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Tube.

/// The field path of a centerline error: `tube.segments[i]`, or `tube.segments` when the error
/// concerns the whole chain.
fn geometry_error_field(err: &GeometryError) -> String {
    match err.segment_index() {
        Some(i) => format!("tube.segments[{i}]"),
        None => "tube.segments".to_owned(),
    }
}

fn validate_tube(t: &TubeSpec, wire_radius: f64) -> Result<TubeParams> {
    let r_a = positive("tube.inner_radius", t.inner_radius)?;
    let transition = positive("tube.transition", t.transition)?;
    let k = positive("tube.wall_stiffness", t.wall_stiffness)?;
    let c_w = non_negative("tube.wall_damping", t.wall_damping)?;
    let mouth_length = match t.mouth_length {
        Some(l) => non_negative("tube.mouth_length", l)?,
        None => r_a,
    };
    if wire_radius >= r_a {
        return Err(SceneError::invalid(
            "wire.diameter",
            format!(
                "wire.diameter {}: wire radius {} must be smaller than tube.inner_radius {}",
                mm(2.0 * wire_radius),
                mm(wire_radius),
                mm(r_a)
            ),
        ));
    }
    if t.segments.is_empty() {
        return Err(SceneError::invalid(
            "tube.segments",
            "tube.segments must not be empty (give at least one line, arc or bezier)",
        ));
    }
    let centerline = Centerline::new(&t.segments).map_err(|e| {
        let field = geometry_error_field(&e);
        let text = e.to_string();
        let message = if text.starts_with(&field) {
            text
        } else {
            format!("{field}: {text}")
        };
        SceneError::invalid(field, message)
    })?;
    let contact_points = match (t.contact_points, t.quadrature_points) {
        (ContactPointsSpec::Line, n) => {
            let n = n.unwrap_or(4);
            if !(1..=6).contains(&n) {
                return Err(SceneError::invalid(
                    "tube.quadrature_points",
                    format!("tube.quadrature_points must be in 1..=6 (got {n})"),
                ));
            }
            ContactPoints::Line {
                points_per_element: n,
            }
        }
        (_, Some(_)) => {
            return Err(SceneError::invalid(
                "tube.quadrature_points",
                "tube.quadrature_points applies only to tube.contact_points = \"line\"",
            ));
        }
        (ContactPointsSpec::NodesAndMidpoints, None) => ContactPoints::NodesAndMidpoints,
        (ContactPointsSpec::Nodes, None) => ContactPoints::Nodes,
    };
    let r_b = r_a + transition;
    if 2.0 * mouth_length >= centerline.length() {
        return Err(SceneError::invalid(
            "tube.mouth_length",
            format!(
                "tube.mouth_length {}: the two mouths (2 × {}) must be shorter than the tube ({})",
                mm(mouth_length),
                mm(mouth_length),
                mm(centerline.length())
            ),
        ));
    }
    for k_seg in 0..t.segments.len() {
        let r = centerline.segment_min_radius(k_seg);
        if r.is_nan() || r <= r_b {
            let field = format!("tube.segments[{k_seg}]");
            return Err(SceneError::invalid(
                field.clone(),
                format!(
                    "{field} has a minimum radius of curvature of {}, which must exceed the outer \
                     contact radius r_b = tube.inner_radius + tube.transition = {} (otherwise \
                     the closest point on the centerline is not unique)",
                    mm(r),
                    mm(r_b)
                ),
            ));
        }
    }
    Ok(TubeParams {
        centerline,
        inner_radius: r_a,
        transition,
        wall_stiffness: k,
        wall_damping: c_w,
        mouth_length,
        contact_points,
    })
}

// ---------------------------------------------------------------------------------------------
// The rest.

/// The scene's law with its own c_v; [`resolve_coulomb`] sets the Coulomb law's.
fn validate_contact(c: &ContactSpec) -> Result<ContactParams> {
    Ok(ContactParams {
        mu: non_negative("contact.mu", c.mu)?,
        c_v: positive("contact.c_v", c.c_v)?,
        friction: match c.friction {
            FrictionSpec::Regularised => Friction::Regularised,
            FrictionSpec::Coulomb => Friction::Coulomb,
        },
    })
}

/// `contact.friction: "coulomb"` makes the friction law as steep as the velocity tolerance
/// allows (c_v = 3e5 s/m at the default 1e-5 m/s). Only the line-search stages, which minimise a
/// convex potential with the friction lagged, take that in their stride: the explicit method
/// would need steps below m/(μF_n·c_v), the trust region would cut every Newton step to
/// |δv_t| ≲ 3/c_v, and the quasi-static stepper (the thesis law as it is, no inertia) collapses
/// its step at the first reversal (measured on the long-entry capstan scene).
///
/// Everything the Coulomb law sets, in one place: that check, c_v = [`coulomb_c_v`] of the
/// validated velocity tolerance and the tighter Newton tolerance
/// ([`COULOMB_NEWTON_TOLERANCE_FACTOR`]).
fn resolve_coulomb(scene: &mut ValidatedScene) -> Result<()> {
    if scene.contact.friction != Friction::Coulomb {
        return Ok(());
    }
    let conflict = if scene.solver.method == Method::Explicit {
        Some("solver.method \"explicit\"")
    } else if scene.solver.stage_solver == StageSolver::TrustRegion {
        Some("solver.stage_solver \"trust_region\"")
    } else if scene.fidelity.quasi_static == Switch::On {
        Some("fidelity.quasi_static \"on\"")
    } else {
        None
    };
    match conflict {
        Some(what) => Err(SceneError::invalid(
            "contact.friction",
            format!(
                "contact.friction \"coulomb\" cannot run with {what}: it needs solver.method \"implicit\" with solver.stage_solver \"line_search\" and a dynamic run (fidelity.quasi_static \"auto\" or \"off\"), the only stepper that solves a friction law as steep as c_v = 3/solver.atol_velocity"
            ),
        )),
        None => {
            scene.contact.c_v = coulomb_c_v(scene.solver.atol_velocity);
            scene.solver.newton_tolerance *= COULOMB_NEWTON_TOLERANCE_FACTOR;
            Ok(())
        }
    }
}

fn validate_tip(t: &TipSpec) -> Result<TipParams> {
    let spring = t
        .spring
        .map(|s| {
            Ok::<_, SceneError>(TipSpring {
                stiffness: positive("tip.spring.stiffness", s.stiffness)?,
                initial_extension: finite("tip.spring.initial_extension", s.initial_extension)?,
            })
        })
        .transpose()?;
    let mass = non_negative("tip.mass", t.mass)?;
    let mut inertia = [0.0; 3];
    for (k, &v) in t.inertia.iter().enumerate() {
        inertia[k] = non_negative(&format!("tip.inertia[{k}]"), v)?;
    }
    Ok(TipParams {
        spring,
        mass,
        inertia,
    })
}

fn validate_platform(p: &PlatformSpec) -> Result<PlatformParams> {
    let a = non_zero("platform.a", p.a).map_err(|e| singular_platform(e, "platform.a", p.a))?;
    let b = non_zero("platform.b", p.b).map_err(|e| singular_platform(e, "platform.b", p.b))?;
    Ok(PlatformParams {
        a,
        b,
        origin: vec3("platform.origin", &p.origin)?,
    })
}

/// Explain why a zero platform dimension is rejected.
fn singular_platform(e: SceneError, field: &str, v: f64) -> SceneError {
    if v == 0.0 {
        SceneError::invalid(
            field,
            format!(
                "{field} must be non-zero (got {v}): the load-cell matrix A of Eq. 3.2 would be \
                 singular"
            ),
        )
    } else {
        e
    }
}

fn validate_solver(s: &SolverSpec) -> Result<SolverParams> {
    let rtol = finite("solver.rtol", s.rtol)?;
    if !(rtol > 0.0 && rtol < 1.0) {
        return Err(SceneError::invalid(
            "solver.rtol",
            format!("solver.rtol must satisfy 0 < rtol < 1 (got {rtol})"),
        ));
    }
    let atol_position = positive("solver.atol_position", s.atol_position_or_default())?;
    let atol_velocity = positive("solver.atol_velocity", s.atol_velocity_or_default())?;
    let min_step = positive("solver.min_step", s.min_step)?;
    let initial_step = positive("solver.initial_step", s.initial_step)?;
    let max_step = positive("solver.max_step", s.max_step)?;
    if min_step > initial_step {
        return Err(SceneError::invalid(
            "solver.min_step",
            format!(
                "solver.min_step must be <= solver.initial_step (got min_step {min_step} s > \
                 initial_step {initial_step} s)"
            ),
        ));
    }
    if initial_step > max_step {
        return Err(SceneError::invalid(
            "solver.initial_step",
            format!(
                "solver.initial_step must be <= solver.max_step (got initial_step \
                 {initial_step} s > max_step {max_step} s)"
            ),
        ));
    }
    let max_newton_iterations = s
        .max_newton_iterations
        .unwrap_or(DEFAULT_MAX_NEWTON_ITERATIONS);
    if max_newton_iterations < 1 {
        return Err(SceneError::invalid(
            "solver.max_newton_iterations",
            format!("solver.max_newton_iterations must be >= 1 (got {max_newton_iterations})"),
        ));
    }
    if s.max_steps < 1 {
        return Err(SceneError::invalid(
            "solver.max_steps",
            format!("solver.max_steps must be >= 1 (got {})", s.max_steps),
        ));
    }
    Ok(SolverParams {
        method: match s.method {
            MethodSpec::Implicit => Method::Implicit,
            MethodSpec::Explicit => Method::Explicit,
        },
        rtol,
        atol_position,
        atol_velocity,
        initial_step,
        min_step,
        max_step,
        max_newton_iterations,
        stage_solver: match s.stage_solver {
            StageSolverSpec::TrustRegion => StageSolver::TrustRegion,
            StageSolverSpec::LineSearch => StageSolver::LineSearch,
        },
        max_steps: s.max_steps,
        start_in_equilibrium: s.initial_state == InitialStateSpec::StaticEquilibrium,
        newton_tolerance: DEFAULT_NEWTON_TOLERANCE,
    })
}

fn validate_inputs(i: &InputsSpec) -> Result<InputSpec> {
    validate_profile("inputs.translation", &i.translation)?;
    validate_profile("inputs.rotation", &i.rotation)?;
    Ok(InputSpec {
        translation: i.translation.clone(),
        rotation: i.rotation.clone(),
        duration: positive("inputs.duration", i.duration)?,
        output_interval: positive("inputs.output_interval", i.output_interval)?,
    })
}

/// Check the parameters of one profile; `path` is its field path (e.g. `inputs.rotation`).
pub(crate) fn validate_profile(path: &str, p: &Profile) -> Result<()> {
    let f = |name: &str| format!("{path}.{name}");
    match p {
        Profile::Zero {} => {}
        Profile::Sine {
            amplitude,
            frequency,
            start_time,
        }
        | Profile::CosineOffset {
            amplitude,
            frequency,
            start_time,
        } => {
            finite(&f("amplitude"), *amplitude)?;
            positive(&f("frequency"), *frequency)?;
            finite(&f("start_time"), *start_time)?;
        }
        Profile::ConstantSpeed {
            speed,
            reversal_period,
            start_time,
        } => {
            finite(&f("speed"), *speed)?;
            non_negative(&f("reversal_period"), *reversal_period)?;
            finite(&f("start_time"), *start_time)?;
        }
        Profile::Insertion {
            distance,
            speed,
            acceleration,
            start_time,
        } => {
            non_negative(&f("distance"), *distance)?;
            positive(&f("speed"), *speed)?;
            positive(&f("acceleration"), *acceleration)?;
            finite(&f("start_time"), *start_time)?;
        }
        Profile::Sum { terms } => {
            for (k, term) in terms.iter().enumerate() {
                validate_profile(&format!("{path}.terms[{k}]"), term)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::mm;

    #[test]
    fn millimetres_read_well() {
        assert_eq!(mm(0.0021), "2.1 mm");
        assert_eq!(mm(0.002), "2.0 mm");
        assert_eq!(mm(0.00025), "0.25 mm");
        assert_eq!(mm(0.0025), "2.5 mm");
    }
}
