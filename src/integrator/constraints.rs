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
    for k in 0..n {
        let e = links[k].e;
        let h: Matrix3<f64> =
            (Matrix3::identity() - e * e.transpose()) * (geo_scale * lambda[k] / links[k].l);
        // Node k is the distal end of link k.
        let mut d = SMatrix::<f64, 7, 7>::zeros();
        for r in 0..3 {
            d[(r, 6)] = e[r];
            d[(6, r)] = e[r];
        }
        d.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
        a.add_block(k, k, &d);
        if k >= 1 {
            // Node k − 1 is the proximal end of link k.
            let mut dp = SMatrix::<f64, 7, 7>::zeros();
            dp.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
            a.add_block(k - 1, k - 1, &dp);
            let mut up = SMatrix::<f64, 7, 7>::zeros(); // block (k − 1, k)
            let mut lo = SMatrix::<f64, 7, 7>::zeros(); // block (k, k − 1)
            for r in 0..3 {
                up[(r, 6)] = -e[r];
                lo[(6, r)] = -e[r];
            }
            up.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-h));
            lo.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-h));
            a.add_block(k - 1, k, &up);
            a.add_block(k, k - 1, &lo);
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
