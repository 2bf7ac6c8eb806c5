//! Block LU factorisation (block Thomas algorithm) of a [`BlockTridiagonal`] matrix.

use nalgebra::{SMatrix, SVector};

use super::block_tridiagonal::accumulate_row_max;
use super::dense_lu::{factor_in_place, solve_mat, solve_vec, solve_vec_transposed};
use super::{BlockTridiagonal, LinalgError};

/// The LU factorisation of a [`BlockTridiagonal`] matrix, reusable for many right-hand sides.
///
/// With Lᵢ, Dᵢ, Uᵢ the blocks (i, i−1), (i, i), (i, i+1) of A, the factorisation is A = L̂ Û where
/// L̂ is block lower bidiagonal with diagonal blocks Sᵢ (the Schur complements
/// S₀ = D₀, Sᵢ = Dᵢ − Lᵢ Wᵢ₋₁) and sub-diagonal blocks Lᵢ, and Û is block unit upper bidiagonal
/// with super-diagonal blocks Wᵢ = Sᵢ⁻¹ Uᵢ. Each Sᵢ is kept as its LU factors with row-scaled
/// partial pivoting inside the block. There is no pivoting across blocks (see the module docs).
///
/// Allocate once with [`BlockTridiagonalLu::new`] and refactor in place with
/// [`BlockTridiagonalLu::factor`]: neither `factor` nor the solves allocate.
#[derive(Debug, Clone)]
pub struct BlockTridiagonalLu<const B: usize> {
    /// Packed LU factors of Sᵢ.
    lu: Vec<SMatrix<f64, B, B>>,
    /// Row exchanges of the LU of Sᵢ.
    perm: Vec<[usize; B]>,
    /// `w[i]` = Wᵢ = Sᵢ⁻¹ Uᵢ, i = 0..n−1.
    w: Vec<SMatrix<f64, B, B>>,
    /// `lower[i − 1]` = Lᵢ (copied from the matrix so that the solves need only `self`).
    lower: Vec<SMatrix<f64, B, B>>,
    /// Smallest and largest |u_kk| / (scale of its row) over all blocks.
    min_scaled_pivot: f64,
    max_scaled_pivot: f64,
    /// Smallest and largest |u_kk| over all blocks.
    min_pivot: f64,
    max_pivot: f64,
    /// ‖A‖₁ of the last factorised matrix.
    norm1: f64,
    /// Whether the last call to `factor` succeeded.
    factored: bool,
    /// Work vectors of the condition estimate.
    work_x: Vec<f64>,
    work_z: Vec<f64>,
}

impl<const B: usize> BlockTridiagonalLu<B> {
    /// Storage for the factorisation of an `n_blocks`-block matrix (not yet factorised).
    pub fn new(n_blocks: usize) -> Self {
        let off = n_blocks.saturating_sub(1);
        BlockTridiagonalLu {
            lu: vec![SMatrix::zeros(); n_blocks],
            perm: vec![[0; B]; n_blocks],
            w: vec![SMatrix::zeros(); off],
            lower: vec![SMatrix::zeros(); off],
            min_scaled_pivot: f64::NAN,
            max_scaled_pivot: f64::NAN,
            min_pivot: f64::NAN,
            max_pivot: f64::NAN,
            norm1: f64::NAN,
            factored: false,
            work_x: vec![0.0; n_blocks * B],
            work_z: vec![0.0; n_blocks * B],
        }
    }

    /// Number of block rows of the matrices this factorisation is for.
    pub fn n_blocks(&self) -> usize {
        self.lu.len()
    }

    /// Appends the factorisation (factors, pivots, pivot statistics) to `out`, so that a saved
    /// state can solve with exactly the same numbers after [`BlockTridiagonalLu::read_f64s`].
    pub fn write_f64s(&self, out: &mut Vec<f64>) {
        for m in self.lu.iter().chain(&self.w).chain(&self.lower) {
            out.extend_from_slice(m.as_slice());
        }
        for p in &self.perm {
            out.extend(p.iter().map(|&k| k as f64));
        }
        out.extend([
            self.min_scaled_pivot,
            self.max_scaled_pivot,
            self.min_pivot,
            self.max_pivot,
            self.norm1,
            if self.factored { 1.0 } else { 0.0 },
        ]);
    }

    /// Inverse of [`BlockTridiagonalLu::write_f64s`] for `n_blocks` blocks; None when `data`
    /// runs out or a pivot index is out of range.
    pub fn read_f64s(n_blocks: usize, data: &mut impl Iterator<Item = f64>) -> Option<Self> {
        let mut f = Self::new(n_blocks);
        for m in
            f.lu.iter_mut()
                .chain(f.w.iter_mut())
                .chain(f.lower.iter_mut())
        {
            for z in m.as_mut_slice() {
                *z = data.next()?;
            }
        }
        for p in f.perm.iter_mut() {
            for k in p.iter_mut() {
                let v = data.next()?;
                if !(v >= 0.0 && v < B as f64 && v.fract() == 0.0) {
                    return None;
                }
                *k = v as usize;
            }
        }
        f.min_scaled_pivot = data.next()?;
        f.max_scaled_pivot = data.next()?;
        f.min_pivot = data.next()?;
        f.max_pivot = data.next()?;
        f.norm1 = data.next()?;
        f.factored = data.next()? != 0.0;
        Some(f)
    }

    /// Dimension `n_blocks · B`.
    pub fn dim(&self) -> usize {
        self.n_blocks() * B
    }

    /// Whether the last [`factor`](Self::factor) succeeded (the solves need a successful one).
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// Factorises `a` into `self`, without allocating.
    ///
    /// Errors:
    /// * [`LinalgError::NonFinite`] if an entry of block row i of `a` (or of its Schur complement
    ///   Sᵢ, which could overflow) is NaN or infinite;
    /// * [`LinalgError::Singular`] if a pivot of the LU of Sᵢ is zero or |pivot| ≤ 32·B·ε·sₖ, with
    ///   sₖ the largest |entry| in the pivot's row of `a` or of Sᵢ (singular to working precision:
    ///   a condition number above about 10¹³).
    ///
    /// After an error `self` is not usable for solving until a later `factor` succeeds.
    /// Panics if `a.n_blocks() != self.n_blocks()`.
    pub fn factor(&mut self, a: &BlockTridiagonal<B>) -> Result<(), LinalgError> {
        let n = self.n_blocks();
        assert_eq!(
            a.n_blocks(),
            n,
            "BlockTridiagonalLu::factor: matrix has {} blocks, factorisation {n}",
            a.n_blocks()
        );
        self.factored = false;
        self.min_scaled_pivot = f64::INFINITY;
        self.max_scaled_pivot = 0.0;
        self.min_pivot = f64::INFINITY;
        self.max_pivot = 0.0;
        for i in 0..n {
            let mut scale = a.row_scales(i).ok_or(LinalgError::NonFinite { block: i })?;
            // Schur complement Sᵢ = Dᵢ − Lᵢ Wᵢ₋₁.
            let s = &mut self.lu[i];
            s.copy_from(a.diag(i));
            if i > 0 {
                let l = a.lower(i);
                self.lower[i - 1].copy_from(l);
                s.gemm(-1.0, l, &self.w[i - 1], 1.0);
            }
            if !accumulate_row_max(s, &mut scale) {
                return Err(LinalgError::NonFinite { block: i });
            }
            let piv = factor_in_place(s, &mut self.perm[i], &mut scale)
                .map_err(|pivot| LinalgError::Singular { block: i, pivot })?;
            self.min_scaled_pivot = self.min_scaled_pivot.min(piv.min_scaled);
            self.max_scaled_pivot = self.max_scaled_pivot.max(piv.max_scaled);
            self.min_pivot = self.min_pivot.min(piv.min_abs);
            self.max_pivot = self.max_pivot.max(piv.max_abs);
            // Wᵢ = Sᵢ⁻¹ Uᵢ.
            if i + 1 < n {
                let w = &mut self.w[i];
                w.copy_from(a.upper(i));
                solve_mat(&self.lu[i], &self.perm[i], w);
                if !all_finite(w) {
                    return Err(LinalgError::NonFinite { block: i });
                }
            }
        }
        self.norm1 = norm1(a);
        self.factored = true;
        Ok(())
    }

    /// Solves A x = rhs in place (`rhs` becomes x). Panics if `rhs.len() != self.dim()` or if the
    /// last [`factor`](Self::factor) did not succeed.
    pub fn solve_in_place(&self, rhs: &mut [f64]) {
        assert!(
            self.factored,
            "BlockTridiagonalLu::solve_in_place: not factorised"
        );
        self.solve_unchecked(rhs);
    }

    /// Solves Aᵀ x = rhs in place (`rhs` becomes x). Panics like
    /// [`solve_in_place`](Self::solve_in_place).
    pub fn solve_transpose_in_place(&self, rhs: &mut [f64]) {
        assert!(
            self.factored,
            "BlockTridiagonalLu::solve_transpose_in_place: not factorised"
        );
        self.solve_transpose_unchecked(rhs);
    }

    /// Diagnostic of near-singularity: the smallest pivot relative to the largest, each pivot first
    /// divided by the scale of its row (the largest |entry| of that row of A or of its Schur
    /// complement), so that the wide spread of row scales between translational and rotational
    /// unknowns does not count. In (0, 1] for a successful factorisation (1 for a diagonal matrix);
    /// values below about 1e-10 mean the matrix is nearly singular (the factorisation refuses
    /// pivots below 32·B·ε of their row). NaN before the first successful
    /// factorisation. A cheap indicator, not a bound: see [`rcond_estimate`](Self::rcond_estimate).
    pub fn pivot_ratio(&self) -> f64 {
        if !self.factored {
            return f64::NAN;
        }
        if self.n_blocks() == 0 || B == 0 {
            return 1.0;
        }
        self.min_scaled_pivot / self.max_scaled_pivot
    }

    /// Smallest and largest |pivot| (unscaled) of the last successful factorisation.
    pub fn pivot_range(&self) -> (f64, f64) {
        (self.min_pivot, self.max_pivot)
    }

    /// Estimate of the reciprocal condition number 1 / (‖A‖₁ ‖A⁻¹‖₁) of the last factorised
    /// matrix, by Hager's method with Higham's refinements (the estimator of LAPACK's `xGECON`):
    /// a handful of solves with A and Aᵀ, O(n) and without allocation. The estimate of ‖A⁻¹‖₁ is a
    /// lower bound, so the returned value is an upper bound of the true reciprocal condition
    /// number, usually within a factor of a few. NaN if not factorised; 1 for an empty matrix.
    pub fn rcond_estimate(&mut self) -> f64 {
        if !self.factored {
            return f64::NAN;
        }
        let dim = self.dim();
        if dim == 0 {
            return 1.0;
        }
        if self.norm1 == 0.0 {
            return 0.0;
        }
        let inv_norm = self.estimate_inverse_norm1();
        if inv_norm == 0.0 {
            return f64::INFINITY;
        }
        1.0 / (self.norm1 * inv_norm)
    }

    /// Lower bound of ‖A⁻¹‖₁ (Hager 1984; Higham 1988, Algorithm 4.1).
    fn estimate_inverse_norm1(&mut self) -> f64 {
        let dim = self.dim();
        let mut x = std::mem::take(&mut self.work_x);
        let mut z = std::mem::take(&mut self.work_z);
        /// The current probe vector: uniform 1/N, or a unit vector.
        #[derive(Clone, Copy, PartialEq)]
        enum Probe {
            Uniform,
            Unit(usize),
        }
        let mut probe = Probe::Uniform;
        let mut est = 0.0f64;
        for iter in 0..5 {
            match probe {
                Probe::Uniform => x.fill(1.0 / dim as f64),
                Probe::Unit(j) => {
                    x.fill(0.0);
                    x[j] = 1.0;
                }
            }
            self.solve_unchecked(&mut x);
            let new_est: f64 = x.iter().map(|v| v.abs()).sum();
            if iter > 0 && new_est <= est {
                break;
            }
            est = new_est;
            for (zi, &xi) in z.iter_mut().zip(x.iter()) {
                *zi = if xi >= 0.0 { 1.0 } else { -1.0 };
            }
            self.solve_transpose_unchecked(&mut z);
            let (j, zj) = z
                .iter()
                .enumerate()
                .fold((0, -1.0f64), |(bj, bv), (k, &v)| {
                    if v.abs() > bv {
                        (k, v.abs())
                    } else {
                        (bj, bv)
                    }
                });
            let zx = match probe {
                Probe::Uniform => z.iter().sum::<f64>() / dim as f64,
                Probe::Unit(k) => z[k],
            };
            if iter > 0 && zj <= zx {
                break;
            }
            if probe == Probe::Unit(j) {
                break;
            }
            probe = Probe::Unit(j);
        }
        // Higham's extra probe with alternating signs guards against special structure.
        if dim > 1 {
            for (k, xk) in x.iter_mut().enumerate() {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                *xk = sign * (1.0 + k as f64 / (dim - 1) as f64);
            }
            self.solve_unchecked(&mut x);
            let alt = 2.0 * x.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * dim as f64);
            est = est.max(alt);
        }
        self.work_x = x;
        self.work_z = z;
        est
    }

    fn solve_unchecked(&self, rhs: &mut [f64]) {
        let n = self.n_blocks();
        assert_eq!(
            rhs.len(),
            n * B,
            "solve: right-hand side has the wrong length"
        );
        if n == 0 {
            return;
        }
        // Forward sweep: yᵢ = Sᵢ⁻¹ (rᵢ − Lᵢ yᵢ₋₁).
        let mut prev = SVector::<f64, B>::zeros();
        for i in 0..n {
            let chunk = &mut rhs[i * B..(i + 1) * B];
            let mut yi = SVector::<f64, B>::from_column_slice(chunk);
            if i > 0 {
                yi.gemv(-1.0, &self.lower[i - 1], &prev, 1.0);
            }
            solve_vec(&self.lu[i], &self.perm[i], &mut yi);
            chunk.copy_from_slice(yi.as_slice());
            prev = yi;
        }
        // Back substitution: xᵢ = yᵢ − Wᵢ xᵢ₊₁ (prev holds x_{n−1} = y_{n−1}).
        for i in (0..n - 1).rev() {
            let chunk = &mut rhs[i * B..(i + 1) * B];
            let mut xi = SVector::<f64, B>::from_column_slice(chunk);
            xi.gemv(-1.0, &self.w[i], &prev, 1.0);
            chunk.copy_from_slice(xi.as_slice());
            prev = xi;
        }
    }

    fn solve_transpose_unchecked(&self, rhs: &mut [f64]) {
        let n = self.n_blocks();
        assert_eq!(
            rhs.len(),
            n * B,
            "solve: right-hand side has the wrong length"
        );
        if n == 0 {
            return;
        }
        // Aᵀ = Ûᵀ L̂ᵀ. Ûᵀ z = b: zᵢ = bᵢ − Wᵢ₋₁ᵀ zᵢ₋₁.
        let mut prev = SVector::<f64, B>::zeros();
        for i in 0..n {
            let chunk = &mut rhs[i * B..(i + 1) * B];
            let mut zi = SVector::<f64, B>::from_column_slice(chunk);
            if i > 0 {
                zi.gemv_tr(-1.0, &self.w[i - 1], &prev, 1.0);
            }
            chunk.copy_from_slice(zi.as_slice());
            prev = zi;
        }
        // L̂ᵀ x = z: xᵢ = Sᵢ⁻ᵀ (zᵢ − Lᵢ₊₁ᵀ xᵢ₊₁).
        for i in (0..n).rev() {
            let chunk = &mut rhs[i * B..(i + 1) * B];
            let mut xi = SVector::<f64, B>::from_column_slice(chunk);
            if i + 1 < n {
                xi.gemv_tr(-1.0, &self.lower[i], &prev, 1.0);
            }
            solve_vec_transposed(&self.lu[i], &self.perm[i], &mut xi);
            chunk.copy_from_slice(xi.as_slice());
            prev = xi;
        }
    }
}

/// ‖A‖₁: the largest column sum of |entries|.
fn norm1<const B: usize>(a: &BlockTridiagonal<B>) -> f64 {
    let n = a.n_blocks();
    let mut best = 0.0f64;
    for j in 0..n {
        let mut col = [0.0f64; B];
        let mut add = |m: &SMatrix<f64, B, B>| {
            for (c, s) in col.iter_mut().enumerate() {
                *s += m.column(c).iter().map(|v| v.abs()).sum::<f64>();
            }
        };
        add(a.diag(j));
        if j > 0 {
            add(a.upper(j - 1));
        }
        if j + 1 < n {
            add(a.lower(j + 1));
        }
        best = col.iter().fold(best, |b, &v| b.max(v));
    }
    best
}

/// Whether every entry is finite.
fn all_finite<const B: usize>(m: &SMatrix<f64, B, B>) -> bool {
    m.as_slice().iter().all(|v| v.is_finite())
}
