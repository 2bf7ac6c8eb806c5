//! The beam element's tangents in closed form, in `f64` ([`element_tangents`]).
//!
//! **Role.** The Newton iteration matrix needs K = ∂f/∂(δx_p, δθ_p, δx_q, δθ_q) of the element
//! loads f = −Dᵀσ of [`beam`](super::beam) (δθ the spatial virtual rotation, R ← (I + \[δθ\]×)·R,
//! rates held) and, with Kelvin–Voigt damping, C = ∂f/∂(v_p, ω_p, v_q, ω_q). With H_k = ∂D_k/∂u
//! the derivative of mode k's gradient (12×12, row: the component of D_k, column: the increment;
//! not symmetric in the rotation blocks, as δθ is no coordinate; u = (δx_p, δθ_p, δx_q, δθ_q)) and ṙ the nodal rates:
//!
//! K = −Dᵀ·K_s·(D + β·R) − Σ_k σ_k·H_k,   R_k = (H_kᵀ·ṙ)ᵀ,   C = −β·Dᵀ·K_s·D,
//!
//! σ = K_s·(ε − ε⁰ + β·D·ṙ) \[N\], K_s the element's stiffness \[N/m\]. These are the same numbers
//! as the chain rule on dual numbers through [`element_loads`](super::beam::element_loads) (the
//! test below compares both to 1e-9) and cheaper: the dual evaluation carries 12 derivatives
//! through every operation of the load (docs/engine.md, "Time integration", has the counts). Σ_k w_k·H_k is assembled at once for any weights (`ElementGeometry`): with σ for K,
//! and mode by mode only with damping, for R.
//!
//! **The pieces** (e = e_l the chord direction, l its length, P = (I − e·eᵀ)/l so that
//! δe = P·(δx_q − δx_p), \[a\]× the cross-product matrix):
//! - a dot product s = e·e_a with a director e_a of node n: ∇s = (−P·e_a, e_a × e at θ_n, P·e_a);
//!   its H has ∂(P·v)/∂x_q = M_v = −((e·v)·P + e·(P·v)ᵀ + (P·v)·eᵀ)/l, ∂(P·e_a)/∂θ_n =
//!   −P·\[e_a\]×, ∂(e_a × e)/∂x_q = \[e_a\]×·P and ∂(e_a × e)/∂θ_n = e_a·eᵀ − (e·e_a)·I;
//! - a bending mode l₀·a(q)·s_c (q = s_z² + s_y² at one end, the scale of the module `beam`):
//!   H = l₀·(Σ_b W_cb·H_b + 2a'·(g_c·Gᵀ + G·g_cᵀ) + 4a''·s_c·G·Gᵀ + 2a'·s_c·Σ_b g_b·g_bᵀ), with
//!   g_b = ∇s_b, G = Σ_b s_b·g_b and W_cb = a·δ_cb + 2a'·s_c·s_b;
//! - the torsion (l₀/2)(e_z^p·e_y^q − e_y^p·e_z^q): its gradient a_θ at θ_p (−a_θ at θ_q) and
//!   the derivatives of a_θ in θ_p, θ_q from δ(u × w) = (δθ_u × u) × w + u × (δθ_w × w).
//!
//! Units: K in N/m, N, N·m per (m, rad) as the loads; C in N·s/m and the like.

use super::beam::{chord_angle_scale, deformation, ElementProps};
use crate::math::skew;
use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3};

/// A 12×12 two-node matrix, blocks in the order (x_p, θ_p, x_q, θ_q).
pub type Matrix12 = SMatrix<f64, 12, 12>;
type Vector12 = SVector<f64, 12>;

/// The tangents of one element's loads [f_p, m_p, f_q, m_q].
#[derive(Debug, Clone)]
pub struct ElementTangents {
    /// ∂f/∂(δx_p, δθ_p, δx_q, δθ_q), the rates held.
    pub k: Matrix12,
    /// ∂f/∂(v_p, ω_p, v_q, ω_q) (None without damping, where it is zero).
    pub c: Option<Matrix12>,
}

/// K and C of the element (see the module doc) at nodes (x_p, R_p), (x_q, R_q) with the nodal
/// rates (v_p, ω_p, v_q, ω_q).
pub fn element_tangents(
    props: &ElementProps,
    xp: &Vector3<f64>,
    rp: &Matrix3<f64>,
    xq: &Vector3<f64>,
    rq: &Matrix3<f64>,
    rates: &[Vector3<f64>; 4],
) -> ElementTangents {
    let def = deformation(props.l0, xp, rp, xq, rq);
    let geo = ElementGeometry::new(props.l0, xp, rp, xq, rq);
    let d = SMatrix::<f64, 6, 12>::from_fn(|k, col| def.d[k][col / 3][col % 3]);
    let beta = props.damping;
    let mut strain = def.eps - props.eps0;
    let mut dstrain = d;
    if beta > 0.0 {
        // the damping strain β·D·ṙ and its derivative β·ṙᵀ·H_k, mode by mode
        let rdot = Vector12::from_fn(|i, _| rates[i / 3][i % 3]);
        strain += d * rdot * beta;
        for k in 0..6 {
            let mut unit = [0.0; 6];
            unit[k] = 1.0;
            let row = geo.weighted_mode_hessian(&unit).tr_mul(&rdot).transpose() * beta;
            dstrain.set_row(k, &(dstrain.row(k) + row));
        }
    }
    let ks = stiffness_matrix(props);
    let sigma = ks * strain;
    let mut k = -(d.tr_mul(&(ks * dstrain)));
    k -= geo.weighted_mode_hessian(&sigma.into());
    let c = (beta > 0.0).then(|| -(d.tr_mul(&(ks * d))) * beta);
    ElementTangents { k, c }
}

/// K_s of [`ElementProps::stiffness_times`] as a matrix \[N/m\].
fn stiffness_matrix(props: &ElementProps) -> Matrix6<f64> {
    let mut ks = Matrix6::zeros();
    ks[(0, 0)] = props.k_axial;
    ks[(1, 1)] = props.k_torsion;
    for (i, kb) in [(2, props.k_bend_y), (4, props.k_bend_z)] {
        ks[(i, i)] = 4.0 * kb;
        ks[(i + 1, i + 1)] = 4.0 * kb;
        ks[(i, i + 1)] = -2.0 * kb;
        ks[(i + 1, i)] = -2.0 * kb;
    }
    ks
}

/// Adds `m` into block (row, col) of `h`, blocks of 3 in the order (x_p, θ_p, x_q, θ_q).
#[inline]
fn add_block(h: &mut Matrix12, row: usize, col: usize, m: &Matrix3<f64>) {
    let mut v = h.fixed_view_mut::<3, 3>(3 * row, 3 * col);
    v += m;
}

/// One end's bending: the dot products s = (s_z, s_y) = (e·e_z, e·e_y) with its directors,
/// their gradients, the scale a(q) and its derivatives, and the modes they make.
struct EndBending {
    /// Block of the end's rotation: 1 (θ_p) or 3 (θ_q).
    blk: usize,
    ez: Vector3<f64>,
    ey: Vector3<f64>,
    gz: Vector12,
    gy: Vector12,
    sz: f64,
    sy: f64,
    /// a, a', a'' at q = s_z² + s_y².
    a: [f64; 3],
    /// (mode, sign) of l₀·a·s_z and of l₀·a·s_y: ε_mode = sign·l₀·a·s_c.
    modes: [(usize, f64); 2],
}

/// What the H_k of the six modes are made of, computed once per element.
struct ElementGeometry {
    l0: f64,
    l: f64,
    e: Vector3<f64>,
    p: Matrix3<f64>,
    /// The torsion gradient's derivatives ∂a_θ/∂θ_p, ∂a_θ/∂θ_q.
    torsion: [Matrix3<f64>; 2],
    ends: [EndBending; 2],
}

impl ElementGeometry {
    fn new(
        l0: f64,
        xp: &Vector3<f64>,
        rp: &Matrix3<f64>,
        xq: &Vector3<f64>,
        rq: &Matrix3<f64>,
    ) -> Self {
        let dx = xq - xp;
        let l = dx.norm();
        let e = dx / l;
        let p = (Matrix3::identity() - e * e.transpose()) / l;
        let eyp: Vector3<f64> = rp.column(1).into();
        let ezp: Vector3<f64> = rp.column(2).into();
        let eyq: Vector3<f64> = rq.column(1).into();
        let ezq: Vector3<f64> = rq.column(2).into();
        // ε₂ = (l₀/2)(e_z^p·e_y^q − e_y^p·e_z^q): D₂ = (0, a_θ, 0, −a_θ).
        let half = 0.5 * l0;
        let id = Matrix3::identity();
        let at_p = (ezp * eyq.transpose() - eyp * ezq.transpose()
            + id * (ezq.dot(&eyp) - eyq.dot(&ezp)))
            * half;
        let at_q = (ezq * eyp.transpose() - eyq * ezp.transpose()
            + id * (ezp.dot(&eyq) - eyp.dot(&ezq)))
            * half;
        // At p, ε₃ = −l₀·a·s_z and ε₅ = l₀·a·s_y; at q, ε₄ = l₀·a·s_z and ε₆ = −l₀·a·s_y.
        let end = |blk: usize, ez: Vector3<f64>, ey: Vector3<f64>, modes| {
            let (sz, sy) = (e.dot(&ez), e.dot(&ey));
            let q = sz * sz + sy * sy;
            let (a, a1) = chord_angle_scale(q);
            EndBending {
                blk,
                ez,
                ey,
                gz: dot_product_gradient(&e, &p, &ez, blk),
                gy: dot_product_gradient(&e, &p, &ey, blk),
                sz,
                sy,
                a: [a, a1, chord_angle_curvature(q)],
                modes,
            }
        };
        ElementGeometry {
            l0,
            l,
            e,
            p,
            torsion: [at_p, at_q],
            ends: [
                end(1, ezp, eyp, [(2, -1.0), (4, 1.0)]),
                end(3, ezq, eyq, [(3, 1.0), (5, -1.0)]),
            ],
        }
    }

    /// Σ_k w_k·H_k. Every piece of H is linear in the weights, and the H of a dot product
    /// e·e_a is linear in e_a, so each end's bending adds one director H (of the weighted
    /// director v) and five rank-one terms.
    fn weighted_mode_hessian(&self, w: &[f64; 6]) -> Matrix12 {
        let mut h = Matrix12::zeros();
        // ε₁ = l − l₀: D₁ = (−e, 0, e, 0).
        if w[0] != 0.0 {
            let pw = self.p * w[0];
            add_block(&mut h, 0, 0, &pw);
            add_block(&mut h, 0, 2, &-pw);
            add_block(&mut h, 2, 0, &-pw);
            add_block(&mut h, 2, 2, &pw);
        }
        if w[1] != 0.0 {
            let (tp, tq) = (self.torsion[0] * w[1], self.torsion[1] * w[1]);
            add_block(&mut h, 1, 1, &tp);
            add_block(&mut h, 1, 3, &tq);
            add_block(&mut h, 3, 1, &-tp);
            add_block(&mut h, 3, 3, &-tq);
        }
        for end in &self.ends {
            let [(mz, sgn_z), (my, sgn_y)] = end.modes;
            let (oz, oy) = (w[mz] * sgn_z * self.l0, w[my] * sgn_y * self.l0);
            if oz == 0.0 && oy == 0.0 {
                continue;
            }
            let [a, a1, a2] = end.a;
            let (sz, sy) = (end.sz, end.sy);
            // μ_b = Σ_c ω_c·W_cb with W_cb = a·δ_cb + 2a'·s_c·s_b
            let s_hat = oz * sz + oy * sy;
            let mu_z = oz * a + 2.0 * a1 * s_hat * sz;
            let mu_y = oy * a + 2.0 * a1 * s_hat * sy;
            self.add_dot_product_hessian(&mut h, &(end.ez * mu_z + end.ey * mu_y), end.blk);
            let g = end.gz * sz + end.gy * sy;
            let g_hat = end.gz * oz + end.gy * oy;
            h.ger(2.0 * a1, &g_hat, &g, 1.0);
            h.ger(2.0 * a1, &g, &g_hat, 1.0);
            h.ger(4.0 * a2 * s_hat, &g, &g, 1.0);
            h.ger(2.0 * a1 * s_hat, &end.gz, &end.gz, 1.0);
            h.ger(2.0 * a1 * s_hat, &end.gy, &end.gy, 1.0);
        }
        h
    }

    /// Adds the H of s = e·v (v a director, or a weighted sum of the directors, of the node
    /// whose rotation is block `blk`); see the module doc.
    fn add_dot_product_hessian(&self, h: &mut Matrix12, v: &Vector3<f64>, blk: usize) {
        let (e, p) = (&self.e, &self.p);
        let pv = p * v;
        let m = -(p * e.dot(v) + e * pv.transpose() + pv * e.transpose()) / self.l;
        let sv = skew(v);
        let p_sv = p * sv;
        let sv_p = sv * p;
        let rot = v * e.transpose() - Matrix3::identity() * e.dot(v);
        add_block(h, 0, 0, &m);
        add_block(h, 0, 2, &-m);
        add_block(h, 2, 0, &-m);
        add_block(h, 2, 2, &m);
        add_block(h, 0, blk, &p_sv);
        add_block(h, 2, blk, &-p_sv);
        add_block(h, blk, 0, &-sv_p);
        add_block(h, blk, 2, &sv_p);
        add_block(h, blk, blk, &rot);
    }
}

/// ∇(e·e_a) = (−P·e_a, e_a × e at block `blk`, P·e_a), e_a a director of the node whose rotation
/// is block `blk` (1: θ_p, 3: θ_q).
fn dot_product_gradient(
    e: &Vector3<f64>,
    p: &Matrix3<f64>,
    ea: &Vector3<f64>,
    blk: usize,
) -> Vector12 {
    let pe = p * ea;
    let mut g = Vector12::zeros();
    g.fixed_rows_mut::<3>(0).copy_from(&-pe);
    g.fixed_rows_mut::<3>(3 * blk).copy_from(&ea.cross(e));
    g.fixed_rows_mut::<3>(6).copy_from(&pe);
    g
}

/// a''(q) = d²a/dq² of [`chord_angle_scale`]'s a(q) = asin(√q)/√q: its Taylor series below
/// q = 1e-2 (truncation below 4e-13 relative; the closed form cancels there, its terms growing as
/// q^(−5/2): at q = 1e-2 it is 3e-12 off) and the closed form 1/(4q(1 − q)^(3/2)) − 3/(4q²√(1 − q)) + 3·asin(√q)/(4q^(5/2))
/// above.
fn chord_angle_curvature(q: f64) -> f64 {
    if q < 1e-2 {
        3.0 / 20.0
            + q * (15.0 / 56.0
                + q * (35.0 / 96.0
                    + q * (315.0 / 704.0
                        + q * (3465.0 / 6656.0 + q * (3003.0 / 5120.0 + q * 45045.0 / 69632.0)))))
    } else {
        let r = q.sqrt();
        let s = (1.0 - q).sqrt();
        1.0 / (4.0 * q * (1.0 - q) * s) - 3.0 / (4.0 * q * q * s)
            + 3.0 * r.asin() / (4.0 * q * q * r)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::math::exp_so3;
    use crate::model::beam::element_loads;
    use approx::assert_relative_eq;
    use num_dual::{Derivative, DualSVec64};

    fn props(damping: f64, eps0: SVector<f64, 6>) -> ElementProps {
        let l0 = 0.05;
        ElementProps {
            l0,
            eps0,
            k_axial: 39.3e3 / l0,
            k_torsion: 4.85e-4 / l0.powi(3),
            k_bend_y: 6.14e-4 * 1.2 / l0.powi(3),
            k_bend_z: 6.14e-4 * 0.8 / l0.powi(3),
            damping,
        }
    }

    /// v with the dual seeds first..first + 3 (identity).
    pub(crate) fn seeded(v: &Vector3<f64>, first: usize) -> Vector3<DualSVec64<12>> {
        Vector3::from_fn(|a, _| {
            let mut d = SVector::<f64, 12>::zeros();
            d[first + a] = 1.0;
            DualSVec64::new(v[a], Derivative::some(d))
        })
    }

    /// (I + [δθ]×)·R with δθ the dual seeds first..first + 3.
    pub(crate) fn seeded_rot(r: &Matrix3<f64>, first: usize) -> Matrix3<DualSVec64<12>> {
        Matrix3::from_fn(|i, j| {
            let mut d = SVector::<f64, 12>::zeros();
            for s in 0..3 {
                let w = Vector3::ith(s, 1.0);
                d[first + s] = w.cross(&r.column(j).into_owned())[i];
            }
            DualSVec64::new(r[(i, j)], Derivative::some(d))
        })
    }

    /// The 12×12 derivative of four 3-vectors in the 12 seeds.
    pub(crate) fn jacobian(loads: &[Vector3<DualSVec64<12>>; 4]) -> Matrix12 {
        Matrix12::from_fn(|i, j| loads[i / 3][i % 3].eps.0.map_or(0.0, |g| g[j]))
    }

    /// The closed-form K and C against the chain rule on dual numbers through the loads, for
    /// chord angles on both sides of the series' switches, with damping and a pre-curved state.
    #[test]
    fn tangents_equal_the_dual_number_jacobian() {
        let cases = [
            // chord angles of 0.1–0.3 rad
            (
                Vector3::new(0.1, 0.2, -0.3),
                Vector3::new(0.15, 0.1, -0.25),
                Vector3::new(0.049, 0.012, 0.003),
            ),
            // below 0.01 rad
            (
                Vector3::new(0.1, 0.003, -0.002),
                Vector3::new(0.12, -0.004, 0.001),
                Vector3::new(0.0499, 0.0101, 0.0001),
            ),
            // a straight, twisted element along a general direction
            (
                Vector3::new(0.4, -1.1, 0.7),
                Vector3::new(0.45, -1.1, 0.7),
                exp_so3(&Vector3::new(0.4, -1.1, 0.7)) * Vector3::new(0.05, 0.0, 0.0),
            ),
        ];
        let rates = [
            Vector3::new(0.3, -0.2, 0.1),
            Vector3::new(2.0, 5.0, -3.0),
            Vector3::new(-0.1, 0.4, 0.2),
            Vector3::new(-4.0, 1.0, 6.0),
        ];
        let eps0 = SVector::<f64, 6>::from([1e-4, 2e-5, 1e-3, -2e-3, 5e-4, 3e-4]);
        for (damping, eps0) in [(0.0, SVector::zeros()), (1e-3, eps0)] {
            let pr = props(damping, eps0);
            for (psi_p, psi_q, xq) in cases {
                let (rp, rq) = (exp_so3(&psi_p), exp_so3(&psi_q));
                let xp = Vector3::new(0.0, 0.01, 0.0);
                let xq = xp + xq;
                let t = element_tangents(&pr, &xp, &rp, &xq, &rq, &rates);

                let lift = |v: &Vector3<f64>| v.map(DualSVec64::<12>::from_re);
                let rates_d = rates.each_ref().map(lift);
                let (loads, _) = element_loads(
                    &pr,
                    &seeded(&xp, 0),
                    &seeded_rot(&rp, 3),
                    &seeded(&xq, 6),
                    &seeded_rot(&rq, 9),
                    Some(&rates_d),
                );
                let k_dual = jacobian(&loads);
                let scale = k_dual.amax();
                assert!(scale > 0.0);
                for (a, b) in t.k.iter().zip(k_dual.iter()) {
                    assert_relative_eq!(*a, *b, epsilon = 1e-9 * scale);
                }

                let rates_seeded = [
                    seeded(&rates[0], 0),
                    seeded(&rates[1], 3),
                    seeded(&rates[2], 6),
                    seeded(&rates[3], 9),
                ];
                let (loads, _) = element_loads(
                    &pr,
                    &lift(&xp),
                    &rp.map(DualSVec64::from_re),
                    &lift(&xq),
                    &rq.map(DualSVec64::from_re),
                    Some(&rates_seeded),
                );
                let c_dual = jacobian(&loads);
                match t.c {
                    Some(c) => {
                        let scale = c_dual.amax();
                        assert!(scale > 0.0);
                        for (a, b) in c.iter().zip(c_dual.iter()) {
                            assert_relative_eq!(*a, *b, epsilon = 1e-9 * scale);
                        }
                    }
                    None => assert_eq!(c_dual.amax(), 0.0),
                }
            }
        }
    }

    /// a''(q) on both sides of the series' switch at q = 1e-2, against the closed form in exact
    /// arithmetic (sympy, 20 digits).
    #[test]
    fn chord_angle_curvature_matches_its_closed_form() {
        let exact = [
            (0.0, 0.15),
            (1e-6, 0.150_000_267_857_507_44),
            (1e-3, 0.150_268_222_174_154_83),
            (0.0099, 0.152_687_957_737_549_93),
            (0.0101, 0.152_743_014_769_393_54),
            (0.1, 0.180_937_639_963_733_66),
            (0.3, 0.281_590_596_680_798_1),
            (0.5, 0.503_735_078_872_584_6),
        ];
        for (q, a2) in exact {
            // the closed form cancels near the switch (3e-12 off at q = 1e-2)
            let tol = if q < 1e-2 { 1e-13 } else { 1e-10 };
            assert_relative_eq!(chord_angle_curvature(q), a2, max_relative = tol);
        }
    }
}
