//! The spatial flexible beam element of SPACAR (thesis Eq. 4.2, Fig. 4.2).
//!
//! **Why this element.** It is the element the thesis used, so results can be compared mode by
//! mode. Each element has two nodes p, q with a position x and a rotation matrix R whose columns are
//! the material directors (e_x along the wire, e_y and e_z the principal axes of the section). Its six
//! deformation modes are invariant under any rigid motion (they are built from dot products of the
//! chord direction e_l and the directors only), so a rigid translation and rotation of any size
//! gives zero strain and zero force. The element is co-rotational in effect: the deformation within
//! an element is small (l_e/R_min ≤ 0.15 rad), the motion of the wire as a whole is arbitrary.
//!
//! Deformation modes \[m\] (Eq. 4.2): ε₁ = l − l₀ (elongation), ε₂ = l₀(e_z^p·e_y^q − e_y^p·e_z^q)/2
//! (torsion), ε₃ = −l₀ e_l·e_z^p, ε₄ = l₀ e_l·e_z^q (bending about y), ε₅ = l₀ e_l·e_y^p,
//! ε₆ = −l₀ e_l·e_y^q (bending about z).
//!
//! **One deliberate change:** for the bending modes we take l₀·asin(·) of those dot products, i.e.
//! l₀ times the angle between the chord and the triad instead of l₀ times its sine. Both are equal
//! to first order, so in the thesis' regime (l_e/R ≤ 0.15, chord angles ≤ 0.075 rad) they differ by
//! less than 0.1 %; but with the sine the end moment of a constant-curvature element is
//! EI·sin(2α)/l₀ instead of EI·2α/l₀, which makes an element subtending 22.5° (16 elements on a
//! full circle) 2.7 % too soft. With the angle the element is exact for constant curvature. The strain energy is ½(ε − ε⁰)ᵀK(ε − ε⁰) with the cubic
//! (Euler–Bernoulli) stiffness K = diag(EA/l₀, GJ/l₀³, EI_y/l₀³·[[4, −2], [−2, 4]], EI_z/l₀³·[[4, −2], [−2, 4]]);
//! ε⁰ is the stress-free (pre-curved) state. With ε₃ = l₀φ_p and ε₄ = l₀φ_q this is the classical
//! 2EI/l·(2φ_p² − 2φ_pφ_q + 2φ_q²) energy with φ the end rotations relative to the chord.
//!
//! Generalised nodal loads are conjugate to (δx_p, δθ_p, δx_q, δθ_q) with δθ the spatial virtual
//! rotation (δe = δθ × e): f = −Dᵀσ, σ = K(ε − ε⁰) + β·K·ε̇ (optional Kelvin–Voigt damping), with
//! D = ∂ε/∂(x, θ) written out below. The tangent (the derivative of f with respect to the nodal
//! increments) is obtained by evaluating the same code on dual numbers.

use crate::math::c;
use nalgebra::{Matrix3, RealField, SVector, Vector3};

/// Constant data of one element.
#[derive(Debug, Clone)]
pub struct ElementProps {
    /// Reference length l₀ \[m\].
    pub l0: f64,
    /// Stress-free deformation ε⁰ \[m\] (zero unless the wire is pre-curved).
    pub eps0: SVector<f64, 6>,
    /// EA/l₀ [N/m].
    pub k_axial: f64,
    /// GJ/l₀³ [N/m].
    pub k_torsion: f64,
    /// EI_y/l₀³ [N/m].
    pub k_bend_y: f64,
    /// EI_z/l₀³ [N/m].
    pub k_bend_z: f64,
    /// Kelvin–Voigt time constant β \[s\].
    pub damping: f64,
}

impl ElementProps {
    /// σ = K·e for a deformation (or rate) vector e.
    #[inline]
    pub fn stiffness_times<T: RealField + Copy>(&self, e: &SVector<T, 6>) -> SVector<T, 6> {
        let ky: T = c(self.k_bend_y);
        let kz: T = c(self.k_bend_z);
        let four: T = c(4.0);
        let two: T = c(2.0);
        SVector::<T, 6>::from([
            e[0] * c(self.k_axial),
            e[1] * c(self.k_torsion),
            ky * (four * e[2] - two * e[3]),
            ky * (four * e[3] - two * e[2]),
            kz * (four * e[4] - two * e[5]),
            kz * (four * e[5] - two * e[4]),
        ])
    }

    /// End moments [N·m] from the generalised stresses: M = σ·l₀ for the bending and torsion modes.
    pub fn end_moments(&self, sigma: &SVector<f64, 6>) -> (f64, [f64; 4]) {
        (
            sigma[1] * self.l0,
            [
                sigma[2] * self.l0,
                sigma[3] * self.l0,
                sigma[4] * self.l0,
                sigma[5] * self.l0,
            ],
        )
    }
}

/// Deformations ε and their gradient D (6 rows of four 3-vectors: ∂/∂x_p, ∂/∂θ_p, ∂/∂x_q, ∂/∂θ_q).
pub struct Deformation<T: RealField + Copy> {
    pub eps: SVector<T, 6>,
    pub d: [[Vector3<T>; 4]; 6],
}

/// ε(x) and D(x) of Eq. 4.2 (bending modes as angles, see the module doc) for nodes p, q.
pub fn deformation<T: RealField + Copy>(
    l0: f64,
    xp: &Vector3<T>,
    rp: &Matrix3<T>,
    xq: &Vector3<T>,
    rq: &Matrix3<T>,
) -> Deformation<T> {
    let l0t: T = c(l0);
    let half: T = c(0.5);
    let dx = xq - xp;
    let l = dx.norm();
    let el = dx / l;
    // δe_l = P·(δx_q − δx_p), P = (I − e_l e_lᵀ)/l
    let proj = |v: &Vector3<T>| (v - el * el.dot(v)) / l;
    let eyp: Vector3<T> = rp.column(1).into();
    let ezp: Vector3<T> = rp.column(2).into();
    let eyq: Vector3<T> = rq.column(1).into();
    let ezq: Vector3<T> = rq.column(2).into();
    let z = Vector3::<T>::zeros();

    // Bending: l₀ times the angle between the chord and the triad (asin of the thesis' dot
    // products); dε/d(·) = l₀/√(1 − s²)·ds/d(·).
    let s3 = el.dot(&ezp);
    let s4 = el.dot(&ezq);
    let s5 = el.dot(&eyp);
    let s6 = el.dot(&eyq);
    let one = T::one();
    let g = |s: T| l0t / (one - s * s).sqrt();
    let (g3, g4, g5, g6) = (g(s3), g(s4), g(s5), g(s6));
    let eps = SVector::<T, 6>::from([
        l - l0t,
        l0t * half * (ezp.dot(&eyq) - eyp.dot(&ezq)),
        -l0t * s3.asin(),
        l0t * s4.asin(),
        l0t * s5.asin(),
        -l0t * s6.asin(),
    ]);

    let p_ezp = proj(&ezp) * g3;
    let p_ezq = proj(&ezq) * g4;
    let p_eyp = proj(&eyp) * g5;
    let p_eyq = proj(&eyq) * g6;
    let d = [
        [-el, z, el, z],
        [
            z,
            (ezp.cross(&eyq) - eyp.cross(&ezq)) * (l0t * half),
            z,
            (eyq.cross(&ezp) - ezq.cross(&eyp)) * (l0t * half),
        ],
        [p_ezp, ezp.cross(&el) * (-g3), -p_ezp, z],
        [-p_ezq, z, p_ezq, ezq.cross(&el) * g4],
        [-p_eyp, eyp.cross(&el) * g5, p_eyp, z],
        [p_eyq, z, -p_eyq, eyq.cross(&el) * (-g6)],
    ];
    Deformation { eps, d }
}

/// Generalised loads on the element's nodes [f_p, m_p, f_q, m_q] (N, N·m) and the stresses σ \[N\].
/// `rates` are the nodal velocities (v_p, ω_p, v_q, ω_q) for the damping term (ignored if β = 0).
pub fn element_loads<T: RealField + Copy>(
    props: &ElementProps,
    xp: &Vector3<T>,
    rp: &Matrix3<T>,
    xq: &Vector3<T>,
    rq: &Matrix3<T>,
    rates: Option<&[Vector3<T>; 4]>,
) -> ([Vector3<T>; 4], SVector<T, 6>) {
    let def = deformation(props.l0, xp, rp, xq, rq);
    let eps0 = props.eps0.map(c::<T>);
    let mut strain = def.eps - eps0;
    if let (Some(r), true) = (rates, props.damping > 0.0) {
        let beta: T = c(props.damping);
        for (k, row) in def.d.iter().enumerate() {
            let rate = row
                .iter()
                .zip(r.iter())
                .fold(T::zero(), |acc, (dk, rj)| acc + dk.dot(rj));
            strain[k] += beta * rate;
        }
    }
    let sigma = props.stiffness_times(&strain);
    let mut loads = [Vector3::<T>::zeros(); 4];
    for (row, &s) in def.d.iter().zip(sigma.iter()) {
        for (load, dk) in loads.iter_mut().zip(row.iter()) {
            *load -= dk * s;
        }
    }
    (loads, sigma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::exp_so3;
    use approx::assert_relative_eq;

    fn props() -> ElementProps {
        let l0 = 0.05;
        ElementProps {
            l0,
            eps0: SVector::zeros(),
            k_axial: 39.3e3 / l0,
            k_torsion: 4.85e-4 / l0.powi(3),
            k_bend_y: 6.14e-4 * 1.2 / l0.powi(3),
            k_bend_z: 6.14e-4 * 0.8 / l0.powi(3),
            damping: 0.0,
        }
    }

    #[test]
    fn rigid_motion_gives_zero_deformation() {
        let p = props();
        let r = exp_so3(&Vector3::new(2.1, -0.4, 1.3));
        let t = Vector3::new(0.3, -5.0, 2.0);
        let xp = t;
        let xq = t + r * Vector3::new(p.l0, 0.0, 0.0);
        let (loads, sigma) = element_loads(&p, &xp, &r, &xq, &r, None);
        assert!(sigma.norm() < 1e-9, "{sigma}");
        for f in loads {
            assert!(f.norm() < 1e-8);
        }
    }

    #[test]
    fn d_matches_finite_differences() {
        let p = props();
        let rp = exp_so3(&Vector3::new(0.1, 0.2, -0.3));
        let rq = exp_so3(&Vector3::new(0.15, 0.1, -0.25));
        let xp = Vector3::new(0.0, 0.01, 0.0);
        let xq = Vector3::new(0.049, 0.012, 0.003);
        let d = deformation(p.l0, &xp, &rp, &xq, &rq);
        let h = 1e-7;
        for j in 0..4 {
            for a in 0..3 {
                let mut e = Vector3::zeros();
                e[a] = h;
                let (mut xp1, mut rp1, mut xq1, mut rq1) = (xp, rp, xq, rq);
                let (mut xp2, mut rp2, mut xq2, mut rq2) = (xp, rp, xq, rq);
                match j {
                    0 => {
                        xp1 += e;
                        xp2 -= e
                    }
                    1 => {
                        rp1 = exp_so3(&e) * rp;
                        rp2 = exp_so3(&-e) * rp
                    }
                    2 => {
                        xq1 += e;
                        xq2 -= e
                    }
                    _ => {
                        rq1 = exp_so3(&e) * rq;
                        rq2 = exp_so3(&-e) * rq
                    }
                }
                let e1 = deformation(p.l0, &xp1, &rp1, &xq1, &rq1).eps;
                let e2 = deformation(p.l0, &xp2, &rp2, &xq2, &rq2).eps;
                for k in 0..6 {
                    let fd = (e1[k] - e2[k]) / (2.0 * h);
                    assert_relative_eq!(d.d[k][j][a], fd, epsilon = 1e-7);
                }
            }
        }
    }
}
