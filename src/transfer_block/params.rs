//! The parameters of one bend's transfer block ([`BlockParams`]), derived from a validated scene
//! of a line-and-arc tube ([`from_bend`]) and checked by [`BlockParams::validate`].
//!
//! Symbols are the thesis': θ the wrap angle of the bend \[rad\] (the capstan's angle of Eq. 4.22),
//! R its radius \[m\], μ the friction coefficient, r_o the wire's outer radius \[m\], k the wall
//! stiffness per length \[N/m²\]. The compliances and presliding lengths are lumped: see the module
//! doc of [`super`] for the equations they enter.

use crate::geometry::{Centerline, SegmentSpec};
use crate::scene::{Friction, ValidatedScene};
use nalgebra::Vector3;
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

/// The axial presliding length the Maxwell-slip element starts from \[m\]: the elastic travel
/// along the wire before the element slides, in series with the full model's regularised
/// friction (μ·F_n·tanh(c_v·v), Eq. 4.17), which the element follows as it creeps. 30 µm is
/// chosen on the default scene (translation F_in against the full model: 1.62 % RMS at 1 µm,
/// 0.90 % at 20 µm, 0.97 % at 30 µm, 1.34 % at 50 µm, docs/transfer_block.md); the table's
/// `presliding` factor scales it (1 at every point: not identified).
pub const PRESLIDING_LENGTH: f64 = 30e-6;

fn coulomb() -> f64 {
    f64::INFINITY
}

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
    /// The friction regularisation c_v \[s/m\] > 0 of the full model's μ·N·tanh(c_v·v) (Eq. 4.17):
    /// the elements creep at v = atanh(|σ|)/c_v; f64::INFINITY for Coulomb friction.
    #[serde(default = "coulomb")]
    pub friction_regularisation: f64,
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
        if self.friction_regularisation.is_nan() || self.friction_regularisation <= 0.0 {
            return Err(format!(
                "transfer block: friction_regularisation = {} s/m must be > 0",
                self.friction_regularisation
            ));
        }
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

/// One bend of a tube (an arc, or an arc approximating a piece of a curve), as [`bends`] reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bend {
    /// Index of the arc (or of the curve it approximates) in the tube's segments.
    pub segment: usize,
    /// R \[m\].
    pub radius: f64,
    /// θ \[rad\].
    pub angle: f64,
    /// Straight length before the arc, back to the previous arc or the proximal end \[m\].
    pub entry: f64,
    /// The bend the identification table is read at, (R \[m\], θ \[rad\]): the arc itself, or for
    /// an arc of a curve the curve's part between inflections it belongs to (its length over its
    /// turning angle, and that angle), the whole bend the table's single arcs stand for.
    pub table_bend: (f64, f64),
}

/// The arcs of a tube, in order: its arcs, and each Bézier segment approximated by arcs
/// ([`curve_arcs`]); an error if the scene has no tube or the tube no bend.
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
                    table_bend: (radius, angle),
                });
                straight = 0.0;
            }
            SegmentSpec::Bezier { .. } => {
                for piece in curve_arcs(&tube.centerline, i) {
                    match piece {
                        CurvePiece::Straight(length) => straight += length,
                        CurvePiece::Arc {
                            length,
                            angle,
                            part,
                        } => {
                            out.push(Bend {
                                segment: i,
                                radius: length / angle,
                                angle,
                                entry: straight,
                                table_bend: (part.0 / part.1, part.1),
                            });
                            straight = 0.0;
                        }
                    }
                }
            }
        }
    }
    if out.is_empty() {
        return Err("model transfer_block needs a tube with at least one arc".into());
    }
    Ok(out)
}

/// The largest turning angle of one arc of a curve's approximation \[rad\] (see [`curve_arcs`]).
pub const CURVE_ARC_TURN: f64 = std::f64::consts::FRAC_PI_8;

/// Sample intervals over a curved segment in [`curve_arcs`].
const CURVE_SAMPLES: usize = 1024;

/// A piece of a curve's approximation by arcs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CurvePiece {
    /// A part that does not turn (within 1e-9 rad), of this length \[m\].
    Straight(f64),
    /// An arc of the piece's length \[m\] and turning angle \[rad\], in the part between
    /// inflections of `part` = (length \[m\], turning angle \[rad\]).
    Arc {
        length: f64,
        angle: f64,
        part: (f64, f64),
    },
}

/// Segment `i` of `centerline` (a Bézier curve) as arcs, proximal to distal. The rule: the curve
/// is cut at its inflections (where the curvature vector reverses), each part between them into
/// the fewest pieces of equal turning angle not above [`CURVE_ARC_TURN`]; each piece is an arc
/// of the piece's arc length L and turning angle θ (the angle between its end tangents), radius
/// R = L/θ. The wrap angle (Σθ, the capstan's), the length and each piece's mean curvature are
/// the curve's; the curvature's variation is resolved to pieces of π/8 (on the Bézier tube of
/// chapter 2, 8 arcs; F_in against the full model changes by less than 0.1 % RMS from 8 to 16,
/// docs/transfer_block.md).
pub fn curve_arcs(centerline: &Centerline, i: usize) -> Vec<CurvePiece> {
    let (s0, s1) = centerline.segment_range(i);
    let h = (s1 - s0) / CURVE_SAMPLES as f64;
    // The sample intervals (length, turning) of each part between inflections.
    let mut parts: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    let mut kappa_prev: Option<Vector3<f64>> = None;
    let mut t_prev = centerline.tangent(s0);
    for k in 0..CURVE_SAMPLES {
        let (sa, sb) = (s0 + h * k as f64, s0 + h * (k + 1) as f64);
        let t = centerline.tangent(sb);
        let turn = t_prev.dot(&t).clamp(-1.0, 1.0).acos();
        let kappa = centerline.curvature_vector(0.5 * (sa + sb));
        if kappa_prev.is_some_and(|p| p.dot(&kappa) < 0.0) {
            parts.push(Vec::new());
        }
        if kappa.norm() > 0.0 {
            kappa_prev = Some(kappa);
        }
        parts.last_mut().expect("one part at least").push((h, turn));
        t_prev = t;
    }
    let mut out = Vec::new();
    for part in &parts {
        let total: f64 = part.iter().map(|p| p.1).sum();
        let length: f64 = part.iter().map(|p| p.0).sum();
        if total < 1e-9 {
            out.push(CurvePiece::Straight(length));
            continue;
        }
        // (the sampled turning of a π/2 part may exceed π/2 by rounding)
        let m = (total / CURVE_ARC_TURN - 1e-6).ceil().max(1.0);
        let share = total / m;
        // Walk the intervals, closing a piece each time its turning reaches the share (the
        // interval's length split in proportion to its turning).
        let (mut len, mut turned) = (0.0, 0.0);
        let mut closed = 0.0;
        for &(ds, dturn) in part {
            let (mut ds, mut dturn) = (ds, dturn);
            while closed + 1.0 < m && turned + dturn >= share {
                let f = if dturn > 0.0 {
                    (share - turned) / dturn
                } else {
                    1.0
                };
                out.push(CurvePiece::Arc {
                    length: len + f * ds,
                    angle: share,
                    part: (length, total),
                });
                closed += 1.0;
                ds *= 1.0 - f;
                dturn -= share - turned;
                len = 0.0;
                turned = 0.0;
            }
            len += ds;
            turned += dturn;
        }
        out.push(CurvePiece::Arc {
            length: len,
            angle: turned,
            part: (length, total),
        });
    }
    out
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
        // `contact.friction: "coulomb"`: the block's exact Coulomb return (the full model
        // resolves the same law to its velocity tolerance).
        friction_regularisation: match scene.contact.friction {
            Friction::Regularised => scene.contact.c_v,
            Friction::Coulomb => f64::INFINITY,
        },
        bending_friction,
        static_ratio: c.static_ratio,
        anisotropy_torque,
        precurvature_torque,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_8, PI};

    #[test]
    fn the_s_curve_of_chapter_2_becomes_arcs_of_its_wrap_angle_and_length() {
        // Eq. 2.10's S-curve after a 0.05 m line: π/2 one way, π/2 back, 0.845 m long.
        let cl = crate::geometry::tests::thesis();
        let pieces = curve_arcs(&cl, 1);
        assert_eq!(pieces.len(), 8);
        let (mut length, mut turn) = (0.0, 0.0);
        for p in &pieces {
            let CurvePiece::Arc {
                length: l, angle, ..
            } = *p
            else {
                panic!("{p:?}")
            };
            assert!((angle - FRAC_PI_8).abs() < 1e-3, "{angle}");
            length += l;
            turn += angle;
        }
        let (s0, s1) = cl.segment_range(1);
        assert!((length - (s1 - s0)).abs() < 1e-9, "{length}");
        assert!((turn - PI).abs() < 1e-3, "{turn}");
        // The tightest pieces lie at the curvature's peaks (R = 0.111 m there), the widest at the
        // ends and the inflection.
        let r: Vec<f64> = pieces
            .iter()
            .map(|p| match *p {
                CurvePiece::Arc { length, angle, .. } => length / angle,
                CurvePiece::Straight(_) => unreachable!(),
            })
            .collect();
        let r_min = r.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(r_min > 0.111 && r_min < 0.13, "{r:?}");
        assert!(r[0] > 2.0 * r_min && r[3] > 2.0 * r_min, "{r:?}");
    }
}
