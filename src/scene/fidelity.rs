//! Resolving the scene's `fidelity` switches ([`FidelitySpec`]) into the reductions a run uses
//! ([`FidelityParams`]).
//!
//! * `broad_phase`, `jacobian_reuse`: exact or error-controlled, so `auto` = on.
//! * `planar`: the plane of motion is decided here from the scene alone (tube, wire, tip,
//!   gravity; [`plane_of_motion`]). Whether the inputs stay in it is checked while the run goes
//!   on (the FMU's inputs are not known in advance): the model drops to 3-D for good at the
//!   first proximal rotation or out-of-plane tip load.
//! * `quasi_static`: passed on; `auto` is decided by the engine from the model's lowest natural
//!   frequency, except with `contact.friction: "coulomb"`, whose steep law the quasi-static
//!   stepper cannot solve: there `auto` = off (see `resolve_coulomb` in `validate.rs`).

use super::error::SceneError;
use super::schema::{FidelitySpec, Switch};
use super::validated::{FidelityParams, Friction, PlaneOfMotion, ValidatedScene};
use nalgebra::Vector3;

/// Tolerance of the planarity tests: |g·n| relative to |g|, alignment of the section axes.
const PLANE_TOLERANCE: f64 = 1e-12;

/// The reductions of `spec` for the (otherwise validated) `scene`.
pub(super) fn resolve(
    spec: &FidelitySpec,
    scene: &ValidatedScene,
) -> Result<FidelityParams, SceneError> {
    let on = |s: Switch| s != Switch::Off;
    let planar = match spec.planar {
        Switch::Off => None,
        Switch::Auto => plane_of_motion(scene).ok(),
        Switch::On => Some(plane_of_motion(scene).map_err(|why| {
            SceneError::invalid(
                "fidelity.planar",
                format!("fidelity.planar is \"on\" but the scene is not planar: {why}"),
            )
        })?),
    };
    Ok(FidelityParams {
        broad_phase: on(spec.broad_phase),
        jacobian_reuse: on(spec.jacobian_reuse),
        planar,
        quasi_static: match (spec.quasi_static, scene.contact.friction) {
            (Switch::Auto, Friction::Coulomb) => Switch::Off,
            (s, _) => s,
        },
    })
}

/// The plane a wire laid out along the entry axis X stays in under the scene's tube, wire, tip
/// and gravity, or why there is none. Conditions:
/// - the tube's centerline lies in one plane (which contains X); a straight tube or no tube
///   leaves the plane free: it is the one containing X and gravity, else the XY plane;
/// - gravity lies in the plane;
/// - a pre-curved wire curves in its laid-out XY plane (section z axis = Z), so the plane is XY;
/// - an anisotropic section (p ≠ 0) or a tip inertia with J_y ≠ J_z needs the section axes along
///   the plane normal; the laid-out triads turn about the normal from the identity, so the normal
///   must be Y or Z.
pub fn plane_of_motion(scene: &ValidatedScene) -> Result<PlaneOfMotion, String> {
    let x = Vector3::x();
    let g = scene.gravity;
    let g_off_axis = g - x * g.x;
    let free_normal = || {
        if g_off_axis.norm() > PLANE_TOLERANCE * g.norm().max(1.0) {
            x.cross(&g_off_axis).normalize()
        } else {
            Vector3::z()
        }
    };
    let normal = match &scene.tube {
        Some(t) if t.centerline.min_radius_of_curvature().is_finite() => t
            .centerline
            .plane_normal()
            .ok_or_else(|| "the tube's centerline is not planar".to_string())?,
        _ => {
            if scene.wire.precurvature_radius.is_some() {
                Vector3::z()
            } else {
                free_normal()
            }
        }
    };
    let normal = snap_to_axis(&normal);
    if g.dot(&normal).abs() > PLANE_TOLERANCE * g.norm().max(1.0) {
        return Err(format!(
            "gravity ({}, {}, {}) m/s² has a component out of the plane with normal ({}, {}, {})",
            g.x, g.y, g.z, normal.x, normal.y, normal.z
        ));
    }
    if scene.wire.precurvature_radius.is_some() && (normal.z.abs() - 1.0).abs() > PLANE_TOLERANCE {
        return Err(
            "the wire's pre-curvature lies in the XY plane, the motion's plane does not"
                .to_string(),
        );
    }
    let along_section_axis = (normal.z.abs() - 1.0).abs() < PLANE_TOLERANCE
        || (normal.y.abs() - 1.0).abs() < PLANE_TOLERANCE;
    if !along_section_axis {
        if scene.wire.anisotropy_p != 0.0 {
            return Err(
                "an anisotropic section (p ≠ 0) needs a plane of motion with normal Y or Z".into(),
            );
        }
        let j = scene.tip.inertia;
        if j[1] != j[2] {
            return Err(
                "a tip inertia with J_y ≠ J_z needs a plane of motion with normal Y or Z".into(),
            );
        }
    }
    let e1 = x;
    let e2 = normal.cross(&e1);
    Ok(PlaneOfMotion { normal, e1, e2 })
}

/// A unit normal within round-off of a coordinate axis becomes that axis exactly (so that the
/// projections onto the plane are exact).
fn snap_to_axis(n: &Vector3<f64>) -> Vector3<f64> {
    for k in 0..3 {
        if (n[k].abs() - 1.0).abs() < PLANE_TOLERANCE {
            let mut a = Vector3::zeros();
            a[k] = n[k].signum();
            return a;
        }
    }
    n.normalize()
}
