//! The parameters of one bend's transfer block ([`BlockParams`]), derived from a validated scene
//! of a line-and-arc tube ([`from_bend`]) and checked by [`BlockParams::validate`].
//!
//! Symbols are the thesis': θ the wrap angle of the bend \[rad\] (the capstan's angle of Eq. 4.22),
//! R its radius \[m\], μ the friction coefficient, r_o the wire's outer radius \[m\], k the wall
//! stiffness per length \[N/m²\]. The compliances and presliding lengths are lumped: see the module
//! doc of [`super`] for the equations they enter.

use crate::geometry::SegmentSpec;
use crate::scene::ValidatedScene;
use serde::{Deserialize, Serialize};

/// The identified (dimensionless) corrections of a block's physical estimates; 1 and 0 leave the
/// estimate unchanged. `resources/transfer_block_table.json` holds them over a parameter grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Corrections {
    /// Factor on the axial compliance estimate C = θ/(R·k).
    pub compliance: f64,
    /// Factor on the axial presliding length estimate δ_a = [`PRESLIDING_LENGTH`].
    pub presliding: f64,
    /// Factor on the circumferential presliding estimate δ_c = μ·(r_a − r_o): the wire rolls up
    /// the wall until the tangential load reaches μ times the normal one.
    pub rolling: f64,
    /// Static ratio F_in/F_out at rest (the clamp and bending geometry of the initial equilibrium).
    pub static_ratio: f64,
    /// Factor on the capstan exponent μθ (the effective wrap angle in contact over θ).
    pub wrap: f64,
}

impl Default for Corrections {
    fn default() -> Self {
        Corrections {
            compliance: 1.0,
            presliding: 1.0,
            rolling: 1.0,
            static_ratio: 1.0,
            wrap: 1.0,
        }
    }
}

/// The axial presliding length the Maxwell-slip element starts from \[m\]: the full model's
/// friction is regularised (μ·F_n·tanh(c_v·v), Eq. 4.17) and has no presliding displacement of
/// its own along the wire, so a short length keeps the element close to that law; the
/// identification scales it.
pub const PRESLIDING_LENGTH: f64 = 1e-6;

/// Everything one bend's block needs, SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BlockParams {
    /// Bend radius R \[m\] > 0.
    pub bend_radius: f64,
    /// Wrap angle θ \[rad\], 0 < θ ≤ 2π.
    pub wrap_angle: f64,
    /// Coulomb coefficient μ ≥ 0.
    pub mu: f64,
    /// Wire outer radius r_o \[m\] > 0.
    pub wire_radius: f64,
    /// Axial compliance C \[m/N\] > 0: the wire's path through the bend shortens by C per newton
    /// of its mean tension (it is pressed across the clearance and into the wall, depth T/(R·k)),
    /// so the tip runs ahead of the input by C·(T̄ − T̄_0).
    pub axial_compliance: f64,
    /// Axial presliding length δ_a of the Maxwell-slip element \[m\] > 0.
    pub presliding_axial: f64,
    /// Circumferential presliding length δ_c \[m\] > 0 (travel of the wire surface, r_o·Δφ).
    pub presliding_circumferential: f64,
    /// Torsional stiffness k_t between the proximal end and the tip \[N·m/rad\] > 0.
    pub torsional_stiffness: f64,
    /// Friction not carried by tension: μ times the contact force of bending the wire into the
    /// bend \[N\] ≥ 0.
    pub bending_friction: f64,
    /// Static ratio F_in/F_out at rest, > 0.
    pub static_ratio: f64,
    /// Amplitude T_p of the anisotropy torque T_p·sin(2θ_out) \[N·m\] ≥ 0 (EI_y ≠ EI_z).
    pub anisotropy_torque: f64,
    /// Amplitude T_c of the pre-curvature torque T_c·sin(θ_out) \[N·m\] ≥ 0.
    pub precurvature_torque: f64,
}

impl BlockParams {
    /// Checks every field; the message states the constraint that fails.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("bend_radius", self.bend_radius, "m"),
            ("wire_radius", self.wire_radius, "m"),
            ("axial_compliance", self.axial_compliance, "m/N"),
            ("presliding_axial", self.presliding_axial, "m"),
            (
                "presliding_circumferential",
                self.presliding_circumferential,
                "m",
            ),
            ("torsional_stiffness", self.torsional_stiffness, "N.m/rad"),
            ("static_ratio", self.static_ratio, "1"),
        ];
        for (name, v, unit) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "transfer block: {name} = {v} {unit} must be finite and > 0"
                ));
            }
        }
        let non_negative = [
            ("mu", self.mu, "1"),
            ("bending_friction", self.bending_friction, "N"),
            ("anisotropy_torque", self.anisotropy_torque, "N.m"),
            ("precurvature_torque", self.precurvature_torque, "N.m"),
        ];
        for (name, v, unit) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "transfer block: {name} = {v} {unit} must be finite and >= 0"
                ));
            }
        }
        let tau = std::f64::consts::TAU;
        if !(self.wrap_angle > 0.0 && self.wrap_angle <= tau) {
            return Err(format!(
                "transfer block: wrap_angle = {} rad must be in (0, 2*pi]",
                self.wrap_angle
            ));
        }
        Ok(())
    }

    /// The stability index β = (2T_p + T_c)/k_t of the one-degree-of-freedom torsion picture
    /// (docs/VALIDATION.md, *Whipping*): the tip's equilibrium θ_in = θ_out + (T_p·sin 2θ_out +
    /// T_c·sin θ_out)/k_t can fold, and the tip whip, only when β > 1.
    pub fn stability_index(&self) -> f64 {
        (2.0 * self.anisotropy_torque + self.precurvature_torque) / self.torsional_stiffness
    }
}

/// One bend of a line-and-arc tube, as [`bends`] reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bend {
    /// Index of the arc in the tube's segments.
    pub segment: usize,
    /// R \[m\].
    pub radius: f64,
    /// θ \[rad\].
    pub angle: f64,
    /// Straight length before the arc, back to the previous arc or the proximal end \[m\].
    pub entry: f64,
}

/// The arcs of a tube of lines and arcs, in order; an error naming the first other segment.
pub fn bends(scene: &ValidatedScene) -> Result<Vec<Bend>, String> {
    let tube = scene
        .tube
        .as_ref()
        .ok_or("model transfer_block needs a tube: the scene has none")?;
    let mut out = Vec::new();
    let mut straight = -scene.wire.proximal_arclength.min(0.0);
    for (i, seg) in tube.centerline.segments().iter().enumerate() {
        match *seg {
            SegmentSpec::Line { length } => straight += length,
            SegmentSpec::Arc { radius, angle, .. } => {
                out.push(Bend {
                    segment: i,
                    radius,
                    angle,
                    entry: straight,
                });
                straight = 0.0;
            }
            _ => {
                return Err(format!(
                    "model transfer_block needs a tube of lines and arcs: segment {} is not one \
                     (approximate a curve by arcs)",
                    i + 1
                ))
            }
        }
    }
    if out.is_empty() {
        return Err("model transfer_block needs a tube with at least one arc".into());
    }
    Ok(out)
}

/// The block of one bend from the scene's wire, wall and friction, the straight
/// `torsion_length` \[m\] the twist winds up in before the bend, and the identified corrections.
pub fn from_bend(
    scene: &ValidatedScene,
    bend: &Bend,
    torsion_length: f64,
    c: &Corrections,
) -> BlockParams {
    let w = &scene.wire;
    let k = scene.tube.as_ref().map_or(0.0, |t| t.wall_stiffness);
    let (r, theta, mu) = (bend.radius, bend.angle, scene.contact.mu);
    // The tension presses the wire into the inner wall with T/R per length: an elastic depth
    // T/(R·k), whose change along the arc shortens the path by θ/(R·k) per newton.
    let axial_compliance = c.compliance * theta / (r * k.max(1e-9));
    let presliding_axial = c.presliding * PRESLIDING_LENGTH;
    // Turning, the wire rolls up the tube's wall (the tip moves sideways by r_o·φ, as the full
    // model shows) until the slope of the wall, ψ ≈ r_o·φ/(r_a − r_o), reaches the friction
    // angle μ: an elastic circumferential travel of μ·(r_a − r_o) before it slides.
    let clearance = scene
        .tube
        .as_ref()
        .map_or(0.0, |t| t.inner_radius - w.radius)
        .max(1e-6);
    let presliding_circumferential = c.rolling * (mu * clearance).max(PRESLIDING_LENGTH);
    // Bending the wire into the arc: under tension the contact-end forces √(EI·T)/R give back
    // the normal force the free spans take (the notes' §3, a second-order effect); what stays
    // is of the order of the bending moment's change EI/R over the arc, EI·θ/R² in total.
    let bending_friction = mu * w.ei * theta / (r * r);
    let l_arc = r * theta;
    let anisotropy_torque = w.anisotropy_p.abs() * w.ei * l_arc / (r * r);
    let precurvature_torque = w
        .precurvature_radius
        .map_or(0.0, |rc| w.ei * l_arc / (r * rc.abs()));
    BlockParams {
        bend_radius: r,
        wrap_angle: theta,
        mu: mu * c.wrap,
        wire_radius: w.radius,
        axial_compliance,
        presliding_axial,
        presliding_circumferential,
        // The twist winds up over the straight before the bend and half the arc
        // (L_eff ≈ 0.28 m on the thesis' tube, docs/VALIDATION.md).
        torsional_stiffness: w.gj / (torsion_length + 0.5 * l_arc).max(1e-6),
        bending_friction,
        static_ratio: c.static_ratio,
        anisotropy_torque,
        precurvature_torque,
    }
}
