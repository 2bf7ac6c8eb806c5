//! Block-tridiagonal linear algebra for the Newton iterations of the implicit integrator.
//!
//! Beam elements couple neighbouring nodes only and the contact terms act at a node or within one
//! element, so with the unknowns ordered node by node the Newton Jacobian is block-tridiagonal
//! (6×6 blocks per node in 3-D, 7×7 with an axial constraint multiplier, 3×3 planar; notes §2
//! "Structure"). [`BlockTridiagonal`] stores such a matrix with fixed-size blocks and
//! [`BlockTridiagonalLu`] factorises it in O(n) by the block Thomas algorithm:
//!
//! * forward elimination of the Schur complements
//!   S₀ = D₀, Sᵢ = Dᵢ − Lᵢ Sᵢ₋₁⁻¹ Uᵢ₋₁ (Lᵢ = block (i, i−1), Dᵢ = block (i, i), Uᵢ = block (i, i+1)),
//!   each Sᵢ factorised by LU with partial pivoting inside the block;
//! * then, per right-hand side, a forward sweep yᵢ = Sᵢ⁻¹ (rᵢ − Lᵢ yᵢ₋₁) and a back substitution
//!   xᵢ = yᵢ − Wᵢ xᵢ₊₁ with Wᵢ = Sᵢ⁻¹ Uᵢ kept from the factorisation.
//!
//! There is no pivoting across blocks. That is stable for block diagonally dominant matrices and
//! for symmetric positive definite ones (the Newton matrix M/h² + C/h + K of the wire is close to
//! both for the step sizes used); saddle-point blocks such as `[[K, g], [gᵀ, 0]]` are handled by
//! the pivoting inside the block. [`BlockTridiagonalLu::pivot_ratio`] tells when a factorisation is
//! close to singular.
//!
//! Neither [`BlockTridiagonalLu::factor`] nor [`BlockTridiagonalLu::solve_in_place`] allocates:
//! all storage is made by [`BlockTridiagonalLu::new`], and the factorisation is redone in place
//! across Newton iterations and steps.

mod block_tridiagonal;
mod dense_lu;
mod lu;

pub use block_tridiagonal::BlockTridiagonal;
pub use lu::BlockTridiagonalLu;

/// (row, sign) of each column of `m` when every column is ±1 in exactly one row and zero
/// elsewhere (a basis of coordinate axes, as a plane of motion spanned by two of them gives);
/// None otherwise. With it a projection by `m` is a scatter of entries with signs.
pub fn unit_column_selection<const R: usize, const C: usize>(
    m: &nalgebra::SMatrix<f64, R, C>,
) -> Option<[(usize, f64); C]> {
    let mut sel = [(0, 0.0); C];
    for (col, slot) in sel.iter_mut().enumerate() {
        let mut nonzero = (0..R).filter(|&r| m[(r, col)] != 0.0);
        match (nonzero.next(), nonzero.next()) {
            (Some(r), None) if m[(r, col)].abs() == 1.0 => *slot = (r, m[(r, col)]),
            _ => return None,
        }
    }
    Some(sel)
}

/// Failure of a block-tridiagonal factorisation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinalgError {
    /// The Schur complement of a diagonal block is singular to working precision: a pivot of its
    /// LU factorisation is zero or negligible (≤ 32·B·ε) against its row (see
    /// [`BlockTridiagonalLu::factor`]).
    #[error("block {block}: singular pivot block (|pivot| {pivot:e})")]
    Singular {
        /// Block row whose Schur complement is singular.
        block: usize,
        /// The magnitude of the offending pivot.
        pivot: f64,
    },
    /// An entry of the matrix in this block row is NaN or infinite.
    #[error("non-finite entry in block row {block}")]
    NonFinite {
        /// Block row holding the entry.
        block: usize,
    },
}
