//! The Newton convergence monitor shared by the implicit steppers ([`super::tr_bdf2`],
//! [`super::quasi_static`]). Norms are weighted RMS norms of the correction in units of the error
//! tolerance (dimensionless); the rate is the ratio of successive norms. Also the line search
//! both steppers follow each Newton direction with ([`line_search`]).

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

/// The exact line search of the implicit steppers' Newton iterations on their potential, along
/// a direction d from an iterate y with slope g0 = g(0) there: `slope_at(s)` moves the iterate
/// to y + s·d, evaluates it and returns the potential's slope g(s) there (None: the point cannot
/// be evaluated). The full step is taken when g0 ≥ 0 (not a descent direction: stale or
/// non-symmetric tangents, left to the rate test) or when it does not overshoot the minimum
/// (g(1) ≤ ½|g0|); otherwise the root of g in (0, 1) is bracketed and found by the Illinois
/// method (regula falsi, halving the weight of an end kept twice) to |g| ≤ 0.3·|g0|, in at most
/// `max_evaluations` more evaluations, each trial kept at least 10 % of the bracket from either
/// end: regula falsi on a slope that is steep beyond the minimum (the friction's, saturating past
/// a reversal of the sliding) otherwise creeps up from the low end in small steps, and each step
/// is a load evaluation; a point that cannot be evaluated counts as beyond the
/// minimum. Returns the s the iterate was left at, its last evaluation being there; None when no
/// point along d could be evaluated.
pub(crate) fn line_search(
    g0: f64,
    max_evaluations: usize,
    mut slope_at: impl FnMut(f64) -> Option<f64>,
) -> Option<f64> {
    let g1 = slope_at(1.0);
    if let Some(g) = g1 {
        if g0 >= 0.0 || g <= 0.5 * g0.abs() {
            return Some(1.0);
        }
    }
    // Bracket [lo, hi] with g(lo) < 0 < g(hi).
    let (mut lo, mut g_lo) = (0.0, g0);
    let (mut hi, mut g_hi) = (1.0, g1.unwrap_or(f64::NAN));
    let (mut s_now, mut last, mut side) = (1.0, g1, 0i8);
    for _ in 0..max_evaluations {
        let s = if g_hi.is_finite() {
            (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        } else {
            0.5 * (lo + hi)
        };
        let s = s.clamp(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo));
        s_now = s;
        last = slope_at(s);
        match last {
            Some(g) if g.abs() <= 0.3 * g0.abs() => return Some(s),
            Some(g) if g < 0.0 => {
                (lo, g_lo) = (s, g);
                if side == -1 && g_hi.is_finite() {
                    g_hi *= 0.5;
                }
                side = -1;
            }
            _ => {
                (hi, g_hi) = (s, last.unwrap_or(f64::NAN));
                if side == 1 {
                    g_lo *= 0.5;
                }
                side = 1;
            }
        }
    }
    if last.is_some() {
        return Some(s_now);
    }
    // The last trial could not be evaluated: back to the best point below the minimum.
    if lo == 0.0 {
        return None;
    }
    slope_at(lo).map(|_| lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slope of the potential ½(s − m)² + c·ln cosh(k(s − m)) along d, minimum at s = m.
    fn slope(m: f64, s: f64) -> f64 {
        (s - m) + 3.0 * (50.0 * (s - m)).tanh()
    }

    #[test]
    fn line_search_takes_the_full_step_without_overshoot() {
        assert_eq!(
            line_search(slope(2.0, 0.0), 8, |s| Some(slope(2.0, s))),
            Some(1.0)
        );
    }

    #[test]
    fn line_search_stops_near_the_minimum_when_the_full_step_overshoots() {
        let s = line_search(slope(0.3, 0.0), 8, |s| Some(slope(0.3, s))).unwrap();
        assert!(slope(0.3, s).abs() <= 0.3 * slope(0.3, 0.0).abs(), "s {s}");
        assert!((s - 0.3).abs() < 0.01, "s {s}");
    }

    /// A slope steep beyond the minimum (at s = m, g(1) hundreds of times |g(0)|), as the
    /// friction's is past a reversal of the sliding.
    fn steep_slope(m: f64, s: f64) -> f64 {
        -1.0 + (10.0 * s).exp_m1() / (10.0 * m).exp_m1()
    }

    #[test]
    fn line_search_does_not_creep_along_a_slope_steep_beyond_the_minimum() {
        for (m, max_evaluations) in [(0.2, 3), (0.45, 7)] {
            let mut evaluations = 0;
            let s = line_search(steep_slope(m, 0.0), 8, |s| {
                evaluations += 1;
                Some(steep_slope(m, s))
            })
            .unwrap();
            assert!(
                steep_slope(m, s).abs() <= 0.3,
                "m {m}: s {s}, slope {}",
                steep_slope(m, s)
            );
            // With trials only 1 % of the bracket from its ends, both searches used up their
            // 8 trials and ended short of the tolerance (s = 0.08 and 0.37).
            assert!(
                evaluations <= max_evaluations,
                "m {m}: {evaluations} evaluations"
            );
        }
    }

    #[test]
    fn line_search_treats_points_it_cannot_evaluate_as_beyond_the_minimum() {
        let s = line_search(slope(0.3, 0.0), 8, |s| (s < 0.5).then(|| slope(0.3, s))).unwrap();
        assert!((s - 0.3).abs() < 0.01, "s {s}");
        assert_eq!(line_search(-1.0, 8, |_| None), None);
    }
}
