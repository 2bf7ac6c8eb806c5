//! The Newton convergence monitor shared by the implicit steppers ([`super::tr_bdf2`],
//! [`super::quasi_static`]). Norms are weighted RMS norms of the correction in units of the error
//! tolerance (dimensionless); the rate is the ratio of successive norms.

/// True when iteration `it` (1-based) with correction `norm` has converged: the norm is below
/// `tol` ([`crate::scene::SolverParams::newton_tolerance`]), or (from the second iteration on,
/// contracting at rate ρ = norm/prev < 0.9) the estimated remaining error ρ·norm/(1 − ρ) is.
pub(crate) fn converged(it: usize, norm: f64, prev_norm: f64, tol: f64) -> bool {
    let rate = norm / prev_norm;
    norm < tol || (it > 1 && rate < 0.9 && norm * rate / (1.0 - rate) < tol)
}

/// What to do after an iteration that did not converge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Progress {
    /// Go on with the same tangents.
    Continue,
    /// Slow or diverging with stale tangents: refresh them at the current iterate and go on.
    Refresh,
    /// Slow or diverging with tangents already refreshed: give up (the step is retried smaller).
    Fail,
}

/// The verdict on iteration `it` at contraction rate `rate`; `refreshed`: the tangents were
/// already refreshed during this solve. Slow is ρ > 0.9, or ρ > 0.5 from the third iteration on
/// with tangents that were not refreshed yet.
pub(crate) fn progress(it: usize, rate: f64, refreshed: bool) -> Progress {
    if it > 1 && rate > 0.9 || (it >= 3 && rate > 0.5 && !refreshed) {
        if refreshed {
            Progress::Fail
        } else {
            Progress::Refresh
        }
    } else {
        Progress::Continue
    }
}
