//! Storage of a block-tridiagonal matrix with fixed-size square blocks.

use nalgebra::storage::Storage;
use nalgebra::{Const, DMatrix, Matrix, SMatrix, SVector};

/// A square block-tridiagonal matrix of `n_blocks` × `n_blocks` blocks of size `B` × `B`
/// (dimension `n_blocks · B`).
///
/// Block row i holds `lower(i)` = block (i, i−1) for i ≥ 1, `diag(i)` = block (i, i) and
/// `upper(i)` = block (i, i+1) for i + 1 < n. Unknown k of node i is row/column `i·B + k`.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockTridiagonal<const B: usize> {
    /// `lower[i − 1]` = block (i, i−1), i = 1..n.
    lower: Vec<SMatrix<f64, B, B>>,
    /// `diag[i]` = block (i, i).
    diag: Vec<SMatrix<f64, B, B>>,
    /// `upper[i]` = block (i, i+1), i = 0..n−1.
    upper: Vec<SMatrix<f64, B, B>>,
}

impl<const B: usize> BlockTridiagonal<B> {
    /// The zero matrix of `n_blocks` block rows.
    pub fn zeros(n_blocks: usize) -> Self {
        let off = n_blocks.saturating_sub(1);
        BlockTridiagonal {
            lower: vec![SMatrix::zeros(); off],
            diag: vec![SMatrix::zeros(); n_blocks],
            upper: vec![SMatrix::zeros(); off],
        }
    }

    /// Number of block rows (= block columns).
    pub fn n_blocks(&self) -> usize {
        self.diag.len()
    }

    /// Appends every entry (lower, diagonal, upper blocks, each column-major) to `out`.
    pub fn write_f64s(&self, out: &mut Vec<f64>) {
        for m in self.lower.iter().chain(&self.diag).chain(&self.upper) {
            out.extend_from_slice(m.as_slice());
        }
    }

    /// Inverse of [`BlockTridiagonal::write_f64s`] for `n_blocks` block rows; None when `data`
    /// runs out.
    pub fn read_f64s(n_blocks: usize, data: &mut impl Iterator<Item = f64>) -> Option<Self> {
        let mut m = Self::zeros(n_blocks);
        for b in m
            .lower
            .iter_mut()
            .chain(m.diag.iter_mut())
            .chain(m.upper.iter_mut())
        {
            for z in b.as_mut_slice() {
                *z = data.next()?;
            }
        }
        Some(m)
    }

    /// Dimension of the matrix, `n_blocks · B`.
    pub fn dim(&self) -> usize {
        self.n_blocks() * B
    }

    /// Sets every entry to zero (keeps the storage), e.g. before assembling the next Jacobian.
    pub fn set_zero(&mut self) {
        for m in self
            .lower
            .iter_mut()
            .chain(self.diag.iter_mut())
            .chain(self.upper.iter_mut())
        {
            // The slice's fill, not the matrix's element iterator: a plain store loop.
            m.as_mut_slice().fill(0.0);
        }
    }

    /// Block (i, i).
    pub fn diag(&self, i: usize) -> &SMatrix<f64, B, B> {
        &self.diag[i]
    }

    /// Block (i, i), mutable.
    pub fn diag_mut(&mut self, i: usize) -> &mut SMatrix<f64, B, B> {
        &mut self.diag[i]
    }

    /// Block (i, i−1), for 1 ≤ i < n. Panics otherwise.
    pub fn lower(&self, i: usize) -> &SMatrix<f64, B, B> {
        self.check_lower(i);
        &self.lower[i - 1]
    }

    /// Block (i, i−1), mutable, for 1 ≤ i < n. Panics otherwise.
    pub fn lower_mut(&mut self, i: usize) -> &mut SMatrix<f64, B, B> {
        self.check_lower(i);
        &mut self.lower[i - 1]
    }

    /// Block (i, i+1), for i + 1 < n. Panics otherwise.
    pub fn upper(&self, i: usize) -> &SMatrix<f64, B, B> {
        self.check_upper(i);
        &self.upper[i]
    }

    /// Block (i, i+1), mutable, for i + 1 < n. Panics otherwise.
    pub fn upper_mut(&mut self, i: usize) -> &mut SMatrix<f64, B, B> {
        self.check_upper(i);
        &mut self.upper[i]
    }

    /// Adds `m` (a matrix or a view into a larger one) into block (i, j) (the usual
    /// finite-element assembly step).
    ///
    /// Panics if |i − j| > 1 (outside the tridiagonal band, in every build profile: an entry
    /// there would otherwise be lost silently) or if a block index is out of range.
    pub fn add_block<S: Storage<f64, Const<B>, Const<B>>>(
        &mut self,
        i: usize,
        j: usize,
        m: &Matrix<f64, Const<B>, Const<B>, S>,
    ) {
        let block = if j == i {
            &mut self.diag[i]
        } else if j + 1 == i {
            self.lower_mut(i)
        } else if j == i + 1 {
            self.upper_mut(i)
        } else {
            panic!("block ({i}, {j}) is outside the tridiagonal band");
        };
        *block += m;
    }

    /// Sets every block to zero and writes `scale`·`k` into the leading M×M corner of each block
    /// (e.g. −K of the 6 nodal unknowns into the 7-blocks that carry a link tension as well).
    /// Panics unless both have the same number of block rows and M ≤ B.
    pub fn set_leading<const M: usize>(&mut self, k: &BlockTridiagonal<M>, scale: f64) {
        assert_eq!(self.n_blocks(), k.n_blocks(), "block counts differ");
        assert!(M <= B, "a {M}-block does not fit into a {B}-block");
        self.set_zero();
        let n = self.n_blocks();
        for i in 0..n {
            self.diag[i]
                .fixed_view_mut::<M, M>(0, 0)
                .copy_from(&(k.diag(i) * scale));
            if i + 1 < n {
                self.upper_mut(i)
                    .fixed_view_mut::<M, M>(0, 0)
                    .copy_from(&(k.upper(i) * scale));
                self.lower_mut(i + 1)
                    .fixed_view_mut::<M, M>(0, 0)
                    .copy_from(&(k.lower(i + 1) * scale));
            }
        }
    }

    /// Adds `other` entry by entry. Panics unless both have the same number of block rows.
    pub fn add_assign(&mut self, other: &Self) {
        assert_eq!(self.n_blocks(), other.n_blocks(), "block counts differ");
        for (a, b) in self
            .lower
            .iter_mut()
            .chain(self.diag.iter_mut())
            .chain(self.upper.iter_mut())
            .zip(other.lower.iter().chain(&other.diag).chain(&other.upper))
        {
            *a += b;
        }
    }

    /// y = A x. Panics unless `x.len() == y.len() == self.dim()`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n_blocks();
        assert_eq!(x.len(), self.dim(), "mul_vec: x has the wrong length");
        assert_eq!(y.len(), self.dim(), "mul_vec: y has the wrong length");
        let block = |i: usize| SVector::<f64, B>::from_column_slice(&x[i * B..(i + 1) * B]);
        for i in 0..n {
            let mut yi = self.diag[i] * block(i);
            if i > 0 {
                yi.gemv(1.0, &self.lower[i - 1], &block(i - 1), 1.0);
            }
            if i + 1 < n {
                yi.gemv(1.0, &self.upper[i], &block(i + 1), 1.0);
            }
            y[i * B..(i + 1) * B].copy_from_slice(yi.as_slice());
        }
    }

    /// The matrix as a dense `dim × dim` matrix (for tests and debugging).
    pub fn to_dense(&self) -> DMatrix<f64> {
        let n = self.n_blocks();
        let mut d = DMatrix::zeros(self.dim(), self.dim());
        for i in 0..n {
            d.fixed_view_mut::<B, B>(i * B, i * B)
                .copy_from(&self.diag[i]);
            if i > 0 {
                d.fixed_view_mut::<B, B>(i * B, (i - 1) * B)
                    .copy_from(&self.lower[i - 1]);
            }
            if i + 1 < n {
                d.fixed_view_mut::<B, B>(i * B, (i + 1) * B)
                    .copy_from(&self.upper[i]);
            }
        }
        d
    }

    /// Max-norm scale of each row of block row i (largest |entry| over the three blocks), or
    /// `None` if an entry is not finite.
    pub(crate) fn row_scales(&self, i: usize) -> Option<[f64; B]> {
        let n = self.n_blocks();
        let mut scale = [0.0f64; B];
        let mut finite = accumulate_row_max(&self.diag[i], &mut scale);
        if i > 0 {
            finite &= accumulate_row_max(&self.lower[i - 1], &mut scale);
        }
        if i + 1 < n {
            finite &= accumulate_row_max(&self.upper[i], &mut scale);
        }
        finite.then_some(scale)
    }

    fn check_lower(&self, i: usize) {
        assert!(
            i >= 1 && i < self.n_blocks(),
            "lower block ({i}, {}) does not exist in a {}-block matrix",
            i.wrapping_sub(1) as isize,
            self.n_blocks()
        );
    }

    fn check_upper(&self, i: usize) {
        assert!(
            i + 1 < self.n_blocks(),
            "upper block ({i}, {}) does not exist in a {}-block matrix",
            i + 1,
            self.n_blocks()
        );
    }
}

/// `scale[r] = max(scale[r], max_c |m[r, c]|)`; returns whether every entry of `m` is finite.
/// Branch-free so that it vectorises (this runs once per block row in every factorisation).
pub(crate) fn accumulate_row_max<const B: usize>(
    m: &SMatrix<f64, B, B>,
    scale: &mut [f64; B],
) -> bool {
    // v·0 is ±0 for a finite v and NaN for ±∞ or NaN, so `probe` stays 0 iff all are finite
    // (one accumulator per row, like `scale`, so that the loop has no serial dependency).
    let mut probe = [0.0f64; B];
    for c in 0..B {
        for r in 0..B {
            let v = m[(r, c)];
            probe[r] += v * 0.0;
            scale[r] = scale[r].max(v.abs());
        }
    }
    probe.iter().all(|&p| p == 0.0)
}
