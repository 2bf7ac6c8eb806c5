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
//! **One deliberate change:** the bending modes are l₀ times the angle between the chord and the
//! triad instead of l₀ times its sine. At each end the pair of dot products (e_l·e_z, e_l·e_y) is
//! a vector of length sin γ, γ the chord's angle to the end's triad; it is scaled by asin(sin γ)/sin γ,
//! so that it keeps its direction and takes the length γ. Both are equal to first order, so in
//! the thesis' regime (l_e/R ≤ 0.15, chord angles ≤ 0.075 rad) they differ by less than 0.1 %;
//! but with the sine the end moment of a constant-curvature element is EI·sin(2α)/l₀ instead of
//! EI·2α/l₀, which makes an element subtending 22.5° (16 elements on a full circle) 2.7 % too
//! soft. With the angle the element is exact for constant curvature. The scale is taken on the
//! pair, not on each dot product (asin of each alone): that would make the bending energy depend
//! on the direction of the bend in the section, by a relative ≈ γ²·sin²(2β)/6 at the angle β,
//! so that spinning a bent wire about its own axis meets a spurious torque of period 90°. On the
//! chapter-4 rotation scene (12 elements in a 0.3 m bend) that torque was most of the error of the
//! lag θ_out − θ_in against finer meshes (docs/benchmarks.md, "Mesh convergence").
//!
//! The strain energy is ½(ε − ε⁰)ᵀK(ε − ε⁰) with the cubic (Euler–Bernoulli) stiffness K = diag(EA/l₀, GJ/l₀³, EI_y/l₀³·[[4, −2], [−2, 4]], EI_z/l₀³·[[4, −2], [−2, 4]]);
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
/// Inlined into its callers: the loads' f64 evaluation, on the hot path, fuses it with σ and
/// −Dᵀσ (out of line it cost the chapter-4 experiment 1.6 % more instructions, fmu-release).
#[inline(always)]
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

    // Bending: at each end the thesis' dot products (s_z, s_y) = (e_l·e_z, e_l·e_y) scaled by
    // a(q) = asin(√q)/√q, q = s_z² + s_y², so that the pair is the chord's angle to the triad in
    // the direction it points (see the module doc); dε = l₀·(a·ds + 2a'·s·(s·ds)).
    let (sp, sq) = ((el.dot(&ezp), el.dot(&eyp)), (el.dot(&ezq), el.dot(&eyq)));
    let (ap, ap_q) = chord_angle_scale(sp.0 * sp.0 + sp.1 * sp.1);
    let (aq, aq_q) = chord_angle_scale(sq.0 * sq.0 + sq.1 * sq.1);
    let two: T = c(2.0);
    let eps = SVector::<T, 6>::from([
        l - l0t,
        l0t * half * (ezp.dot(&eyq) - eyp.dot(&ezq)),
        -l0t * ap * sp.0,
        l0t * aq * sq.0,
        l0t * ap * sp.1,
        -l0t * aq * sq.1,
    ]);

    // ds_z^p = P·e_z^p·(δx_q − δx_p) + (e_z^p × e_l)·δθ_p, and so on.
    let ds = |e: &Vector3<T>, at_p: bool| -> [Vector3<T>; 4] {
        let pe = proj(e);
        let r = e.cross(&el);
        if at_p {
            [-pe, r, pe, z]
        } else {
            [-pe, z, pe, r]
        }
    };
    let mix = |a: T, a_q: T, s: (T, T), d0: &[Vector3<T>; 4], d1: &[Vector3<T>; 4]| {
        // the gradients of l₀·a(q)·s_z and l₀·a(q)·s_y
        let w00 = (a + two * a_q * s.0 * s.0) * l0t;
        let w01 = two * a_q * s.0 * s.1 * l0t;
        let w11 = (a + two * a_q * s.1 * s.1) * l0t;
        let row0: [Vector3<T>; 4] = std::array::from_fn(|j| d0[j] * w00 + d1[j] * w01);
        let row1: [Vector3<T>; 4] = std::array::from_fn(|j| d0[j] * w01 + d1[j] * w11);
        (row0, row1)
    };
    let (dzp, dyp) = (ds(&ezp, true), ds(&eyp, true));
    let (dzq, dyq) = (ds(&ezq, false), ds(&eyq, false));
    let (row3, row5) = mix(ap, ap_q, sp, &dzp, &dyp);
    let (row4, row6) = mix(aq, aq_q, sq, &dzq, &dyq);
    let d = [
        [-el, z, el, z],
        [
            z,
            (ezp.cross(&eyq) - eyp.cross(&ezq)) * (l0t * half),
            z,
            (eyq.cross(&ezp) - ezq.cross(&eyp)) * (l0t * half),
        ],
        row3.map(|v| -v),
        row4,
        row5,
        row6.map(|v| -v),
    ];
    Deformation { eps, d }
}

/// a(q) = asin(√q)/√q and its derivative a'(q) = da/dq, for q = sin²γ of the chord's angle γ
/// to an end's triad (so that a(q)·sin γ = γ); the Taylor series below q = 1e-4, where the closed
/// form of a' loses digits (a' → 1/6).
pub(super) fn chord_angle_scale<T: RealField + Copy>(q: T) -> (T, T) {
    if q < c(1e-4) {
        let a = T::one()
            + q * (c::<T>(1.0 / 6.0)
                + q * (c::<T>(3.0 / 40.0) + q * (c::<T>(5.0 / 112.0) + q * c::<T>(35.0 / 1152.0))));
        let a_q = c::<T>(1.0 / 6.0)
            + q * (c::<T>(3.0 / 20.0) + q * (c::<T>(15.0 / 112.0) + q * c::<T>(35.0 / 288.0)));
        (a, a_q)
    } else {
        let r = q.sqrt();
        let angle = r.asin();
        let a = angle / r;
        let a_q = (r / (T::one() - q).sqrt() - angle) / (c::<T>(2.0) * q * r);
        (a, a_q)
    }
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

    /// An element bent by the chord angle γ (equal at both ends) in the direction β of its
    /// section: the bending modes of each end have the length l₀·γ whatever β, so spinning a bent
    /// wire about its own axis costs no energy (with asin of each dot product alone the energy
    /// is 0.6 % lower at γ = 0.2 rad, β = 45°, than at β = 0, and the spin meets a torque).
    #[test]
    fn bending_modes_are_isotropic_about_the_wire_axis() {
        let l0 = 0.05;
        for gamma in [1e-3, 0.03, 0.2, 0.6] {
            for k in 0..12 {
                let beta = k as f64 * std::f64::consts::PI / 12.0;
                // bending axis b ⟂ e_x at angle β in the section; the chord is e_x, the triads
                // are turned by ∓γ about b at p and q.
                let b = Vector3::new(0.0, beta.cos(), beta.sin());
                let rp = exp_so3(&(b * -gamma));
                let rq = exp_so3(&(b * gamma));
                let xp = Vector3::zeros();
                let xq = Vector3::new(l0, 0.0, 0.0);
                let eps = deformation(l0, &xp, &rp, &xq, &rq).eps;
                let at_p = (eps[2] * eps[2] + eps[4] * eps[4]).sqrt();
                let at_q = (eps[3] * eps[3] + eps[5] * eps[5]).sqrt();
                assert_relative_eq!(at_p, l0 * gamma, max_relative = 1e-12);
                assert_relative_eq!(at_q, l0 * gamma, max_relative = 1e-12);
                assert!(eps[1].abs() < 1e-15 * l0, "torsion {}", eps[1]);
            }
        }
    }

    /// The scale a(q) = asin(√q)/√q and its slope on both sides of the series' switch at
    /// q = 1e-4, against the closed form and a central difference.
    #[test]
    fn chord_angle_scale_is_smooth_across_its_series() {
        let exact = |q: f64| q.sqrt().asin() / q.sqrt();
        let (a, a_q) = chord_angle_scale(1e-12);
        assert_relative_eq!(a, 1.0 + 1e-12 / 6.0, max_relative = 1e-15);
        assert_relative_eq!(a_q, 1.0 / 6.0, max_relative = 1e-11);
        for q in [1e-5, 0.99e-4, 1.01e-4, 1e-2, 0.3] {
            let (a, a_q) = chord_angle_scale(q);
            assert_relative_eq!(a, exact(q), max_relative = 1e-15);
            // five-point central difference
            let h = (0.05 * q).min(1e-3);
            let fd = (8.0 * (exact(q + h) - exact(q - h))
                - (exact(q + 2.0 * h) - exact(q - 2.0 * h)))
                / (12.0 * h);
            assert_relative_eq!(a_q, fd, max_relative = 1e-8);
        }
    }

    #[test]
    fn d_matches_finite_differences() {
        // chord angles of 0.1–0.3 rad (the closed form of a(q)) …
        let rp = exp_so3(&Vector3::new(0.1, 0.2, -0.3));
        let rq = exp_so3(&Vector3::new(0.15, 0.1, -0.25));
        d_matches_finite_differences_at(rp, rq, Vector3::new(0.049, 0.012, 0.003));
        // … and below 0.01 rad (its series)
        let rp = exp_so3(&Vector3::new(0.1, 0.003, -0.002));
        let rq = exp_so3(&Vector3::new(0.12, -0.004, 0.001));
        d_matches_finite_differences_at(rp, rq, Vector3::new(0.0499, 0.0101, 0.0001));
    }

    fn d_matches_finite_differences_at(rp: Matrix3<f64>, rq: Matrix3<f64>, xq: Vector3<f64>) {
        let p = props();
        let xp = Vector3::new(0.0, 0.01, 0.0);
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
