//! Distance constraints between consecutive nodes of a chain: |x_{k+1} − x_k| = l_k, one per free
//! node (constraint k ties free node k to free node k − 1, or to the prescribed base node for
//! k = 0). This is how the wire is made axially rigid (the thesis suppresses elongation, §4.3).
//!
//! In the Newton matrices the unknowns are ordered in blocks of 7 per free node: (a, α, λ) with
//! λ_k \[N\] the tension of link k. The constraint force on the wire is −Gᵀλ, G = ∂c/∂x with
//! c_k = |x_k − x_{k−1}| − l_k; its derivative brings the geometric stiffness λ_k·H_k,
//! H = (I − e eᵀ)/l, of each tensioned link.

use crate::linalg::BlockTridiagonal;
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Geometry of one link: unit direction e (from the proximal to the distal node), length l and
/// constraint value c = l − l₀.
#[derive(Debug, Clone, Copy, Default)]
pub struct Link {
    pub e: Vector3<f64>,
    pub l: f64,
    pub c: f64,
}

/// Links of the chain base → free node 0 → … → free node n−1.
pub fn links(base: &Vector3<f64>, xs: &[Vector3<f64>], lengths: &[f64], out: &mut [Link]) {
    for k in 0..xs.len() {
        let p = if k == 0 { base } else { &xs[k - 1] };
        let d = xs[k] - p;
        let l = d.norm();
        out[k] = Link {
            e: d / l,
            l,
            c: l - lengths[k],
        };
    }
}

/// Links of a chain whose nodes moved by `dxs` (and the base by `base_dx`) from a configuration
/// with link vectors `chain_n` (x_k − x_{k−1} there), with c the change of each link's length
/// from that configuration, computed from the increments alone: c = (2d·Δ + |Δ|²)/(|d + Δ| + |d|)
/// with Δ = dx_k − dx_{k−1}. Its round-off is relative to the increment, not to the positions: an
/// implicit stage divides c by (hd)², and over a step of 1e-9 s the absolute rounding of a link
/// length (1e-17 m) would be a force of newtons on an axially rigid wire.
pub fn links_moved(
    chain_n: &[Vector3<f64>],
    base_dx: &Vector3<f64>,
    dxs: &[Vector3<f64>],
    out: &mut [Link],
) {
    for k in 0..dxs.len() {
        let p = if k == 0 { base_dx } else { &dxs[k - 1] };
        let delta = dxs[k] - p;
        let d0 = chain_n[k];
        let d = d0 + delta;
        let l = d.norm();
        out[k] = Link {
            e: d / l,
            l,
            c: (2.0 * d0.dot(&delta) + delta.norm_squared()) / (l + d0.norm()),
        };
    }
}

/// The link vectors x_k − x_{k−1} (x_{−1} the base) of a configuration, for [`links_moved`].
pub fn link_vectors(base: &Vector3<f64>, xs: &[Vector3<f64>], out: &mut [Vector3<f64>]) {
    for k in 0..xs.len() {
        out[k] = xs[k] - if k == 0 { base } else { &xs[k - 1] };
    }
}

/// c̈ − G·a, the part of the constraint acceleration that does not depend on the free nodes'
/// accelerations: |Δv_⊥|²/l, minus e·a_base for the first link.
pub fn velocity_term(
    k: usize,
    link: &Link,
    base_v: &Vector3<f64>,
    base_a: &Vector3<f64>,
    vs: &[Vector3<f64>],
) -> f64 {
    let vp = if k == 0 { *base_v } else { vs[k - 1] };
    let dv = vs[k] - vp;
    let perp = dv - link.e * link.e.dot(&dv);
    let mut g = perp.norm_squared() / link.l;
    if k == 0 {
        g -= link.e.dot(base_a);
    }
    g
}

/// Adds to a 7-block matrix: Gᵀ in the λ columns of the node rows, G in the constraint rows, and
/// `geo_scale`·λ_k·H_k on the position blocks. With `lengths` = None (unconstrained), puts 1 on
/// every λ diagonal so the 7th unknown is a dummy.
pub fn add_blocks(
    a: &mut BlockTridiagonal<7>,
    links: Option<&[Link]>,
    lambda: &[f64],
    geo_scale: f64,
) {
    let n = a.n_blocks();
    let Some(links) = links else {
        for i in 0..n {
            a.diag_mut(i)[(6, 6)] = 1.0;
        }
        return;
    };
    // Only the blocks' non-zero entries are added (the geometric stiffness in the translations'
    // 3×3 and the link direction in row and column 6), not whole 7×7 blocks.
    let add_h = |m: &mut SMatrix<f64, 7, 7>, h: &Matrix3<f64>, sign: f64| {
        for c in 0..3 {
            for r in 0..3 {
                m[(r, c)] += sign * h[(r, c)];
            }
        }
    };
    for k in 0..n {
        let e = links[k].e;
        let h: Matrix3<f64> =
            (Matrix3::identity() - e * e.transpose()) * (geo_scale * lambda[k] / links[k].l);
        // Node k is the distal end of link k.
        let d = a.diag_mut(k);
        add_h(d, &h, 1.0);
        for r in 0..3 {
            d[(r, 6)] += e[r];
            d[(6, r)] += e[r];
        }
        if k >= 1 {
            // Node k − 1 is the proximal end of link k.
            add_h(a.diag_mut(k - 1), &h, 1.0);
            let up = a.upper_mut(k - 1); // block (k − 1, k)
            add_h(up, &h, -1.0);
            for r in 0..3 {
                up[(r, 6)] += -e[r];
            }
            let lo = a.lower_mut(k); // block (k, k − 1)
            add_h(lo, &h, -1.0);
            for r in 0..3 {
                lo[(6, r)] += -e[r];
            }
        }
    }
}

/// Constraint forces −Gᵀλ on the free nodes, added to `f`.
pub fn add_forces(links: &[Link], lambda: &[f64], f: &mut [Vector3<f64>]) {
    for k in 0..links.len() {
        let fk = links[k].e * lambda[k];
        f[k] -= fk;
        if k >= 1 {
            f[k - 1] += fk;
        }
    }
}

/// Solves the constrained lumped-mass system [M Gᵀ; G 0]·[a; λ] = [f; g] of a chain in O(n),
/// where M = diag(m_k·I₃) is the translational mass of the free nodes (`inv_mass` gives 1/m_k)
/// and G the links' Jacobian (row k: e_k at node k, −e_k at node k − 1).
///
/// Through the Schur complement: λ solves (G·M⁻¹·Gᵀ)·λ = G·M⁻¹·f − g, a symmetric positive
/// definite tridiagonal system (diagonal 1/m_k + 1/m_{k−1}, off-diagonal −e_k·e_{k+1}/m_k; the
/// base is prescribed, so link 0 has only 1/m_0), solved by Thomas' algorithm; then
/// a = M⁻¹·(f − Gᵀ·λ). `f` holds f on entry and a on return; `work` needs n entries. The same
/// answer as factorising the 7×7-block system, in a few multiplications per node. Returns false
/// when a pivot is not positive and finite (a degenerate chain).
pub fn solve_lumped(
    links: &[Link],
    inv_mass: impl Fn(usize) -> f64,
    f: &mut [Vector3<f64>],
    g: &[f64],
    lambda: &mut [f64],
    work: &mut [f64],
) -> bool {
    let n = links.len();
    // y = M⁻¹ f, and the right-hand side G·y − g into λ.
    for (k, fk) in f.iter_mut().enumerate().take(n) {
        *fk *= inv_mass(k);
    }
    for k in 0..n {
        let gy = if k == 0 {
            links[0].e.dot(&f[0])
        } else {
            links[k].e.dot(&(f[k] - f[k - 1]))
        };
        lambda[k] = gy - g[k];
    }
    // Thomas' algorithm: work holds the eliminated super-diagonal c'_k.
    let mut prev_c = 0.0;
    for k in 0..n {
        let diag = inv_mass(k) + if k == 0 { 0.0 } else { inv_mass(k - 1) };
        // Sub-diagonal entry of row k (= super-diagonal of row k − 1, symmetric).
        let sub = if k == 0 {
            0.0
        } else {
            -links[k - 1].e.dot(&links[k].e) * inv_mass(k - 1)
        };
        let pivot = diag - sub * prev_c;
        if !(pivot > 0.0 && pivot.is_finite()) {
            return false;
        }
        let sup = if k + 1 < n {
            -links[k].e.dot(&links[k + 1].e) * inv_mass(k)
        } else {
            0.0
        };
        let rhs_prev = if k == 0 { 0.0 } else { lambda[k - 1] };
        lambda[k] = (lambda[k] - sub * rhs_prev) / pivot;
        prev_c = sup / pivot;
        work[k] = prev_c;
    }
    for k in (0..n.saturating_sub(1)).rev() {
        lambda[k] -= work[k] * lambda[k + 1];
    }
    // a = y − M⁻¹·Gᵀλ, (Gᵀλ)_k = e_k·λ_k − e_{k+1}·λ_{k+1}.
    for k in 0..n {
        let mut gl = links[k].e * lambda[k];
        if k + 1 < n {
            gl -= links[k + 1].e * lambda[k + 1];
        }
        f[k] -= gl * inv_mass(k);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// `solve_lumped` against a dense LU of the assembled [M Gᵀ; G 0] of a bent chain.
    #[test]
    fn lumped_kkt_solve_matches_the_dense_system() {
        let n = 6;
        let base = Vector3::new(0.0, 0.0, 0.0);
        let xs: Vec<Vector3<f64>> = (0..n)
            .map(|k| {
                let s = (k + 1) as f64;
                Vector3::new(0.1 * s, 0.02 * s * s, 0.01 * (s * 1.3).sin())
            })
            .collect();
        let lengths: Vec<f64> = (0..n)
            .map(|k| {
                let p = if k == 0 { base } else { xs[k - 1] };
                (xs[k] - p).norm() * 0.999
            })
            .collect();
        let mut ls = vec![Link::default(); n];
        links(&base, &xs, &lengths, &mut ls);
        let mass: Vec<f64> = (0..n).map(|k| 1e-3 * (1.0 + 0.3 * k as f64)).collect();
        let f: Vec<Vector3<f64>> = (0..n)
            .map(|k| Vector3::new(0.3 - 0.1 * k as f64, 0.2 * (k as f64).cos(), -0.05))
            .collect();
        let g: Vec<f64> = (0..n).map(|k| 0.01 * (k as f64 - 2.0)).collect();

        // Dense: unknowns (a_0 … a_{n−1}, λ_0 … λ_{n−1}).
        let dim = 4 * n;
        let mut a = DMatrix::<f64>::zeros(dim, dim);
        let mut b = DVector::<f64>::zeros(dim);
        for k in 0..n {
            for r in 0..3 {
                a[(3 * k + r, 3 * k + r)] = mass[k];
                b[3 * k + r] = f[k][r];
                let e = ls[k].e[r];
                // Gᵀ: λ_k acts with e_k on node k and with −e_k on node k − 1.
                a[(3 * k + r, 3 * n + k)] = e;
                a[(3 * n + k, 3 * k + r)] = e;
                if k >= 1 {
                    a[(3 * (k - 1) + r, 3 * n + k)] = -e;
                    a[(3 * n + k, 3 * (k - 1) + r)] = -e;
                }
            }
            b[3 * n + k] = g[k];
        }
        let x = a.lu().solve(&b).expect("regular KKT system");

        let mut acc = f.clone();
        let mut lambda = vec![0.0; n];
        let mut work = vec![0.0; n];
        assert!(solve_lumped(
            &ls,
            |k| 1.0 / mass[k],
            &mut acc,
            &g,
            &mut lambda,
            &mut work
        ));
        let scale = x.amax();
        for k in 0..n {
            for r in 0..3 {
                approx::assert_relative_eq!(acc[k][r], x[3 * k + r], epsilon = 1e-12 * scale);
            }
            approx::assert_relative_eq!(lambda[k], x[3 * n + k], epsilon = 1e-12 * scale);
        }
    }
}
