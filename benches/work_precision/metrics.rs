//! Error metrics of a run against a reference run sampled on the same output grid.
//!
//! The norm is the **relative RMS error** over the common samples,
//! e(y) = √(mean((y − y_ref)²)) / √(mean(y_ref²)), dimensionless. RMS rather than max: near a
//! motion reversal the regularised friction makes F_in change by several newtons within a
//! millisecond, so a pointwise (max) error there measures a time shift of the reversal at one
//! sample rather than the accuracy of the trajectory; the RMS weighs the whole run. The max-norm
//! error of F_in, max|ΔF_in| / max|F_in,ref|, is recorded beside it in the CSV.
//!
//! A signal whose reference RMS is below a floor (θ_out in pure translation, x_out in pure
//! rotation) is "not excited" and gets no relative error (None).
//!
//! The rotation scene's target metric is the amplitude of the lag θ_out − θ_in [rad] over the
//! last input period of the window: A = (max − min)/2, error |A − A_ref| / A_ref.

use super::runner::Sample;

/// Reference RMS below which a force is "not excited" [N].
pub const FLOOR_FORCE: f64 = 1e-4;
/// Reference RMS below which a displacement is "not excited" [m].
pub const FLOOR_DISPLACEMENT: f64 = 1e-6;
/// Reference RMS below which an angle is "not excited" [rad].
pub const FLOOR_ANGLE: f64 = 1e-4;

/// What the scene's target line measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TargetMetric {
    /// Relative RMS error of F_in.
    FinRms,
    /// Relative RMS error of x_out.
    XoutRms,
    /// Relative error of the amplitude of θ_out − θ_in over the last input period [s] of the window.
    LagAmplitude { period: f64 },
}

impl TargetMetric {
    pub fn describe(&self) -> String {
        match self {
            TargetMetric::FinRms => "relative RMS error of F_in".into(),
            TargetMetric::XoutRms => "relative RMS error of x_out".into(),
            TargetMetric::LagAmplitude { period } => format!(
                "relative error of the amplitude of θ_out − θ_in over the last {period} s input period"
            ),
        }
    }
}

/// Errors of one run against a reference.
#[derive(Debug, Clone, Copy, Default)]
pub struct Errors {
    pub f_in: Option<f64>,
    pub f_in_max: Option<f64>,
    pub x_out: Option<f64>,
    pub theta_out: Option<f64>,
    /// Relative RMS error of the lag θ_out − θ_in.
    pub lag: Option<f64>,
    pub target: Option<f64>,
    /// End of the compared window [s] (shorter than the duration when a run stopped early).
    pub window_end: f64,
}

fn rel_rms(a: &[f64], b: &[f64], floor: f64) -> Option<f64> {
    if a.is_empty() || a.len() != b.len() {
        return None;
    }
    let m = a.len() as f64;
    let num = (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / m).sqrt();
    let den = (b.iter().map(|y| y * y).sum::<f64>() / m).sqrt();
    (den >= floor).then_some(num / den)
}

fn rel_max(a: &[f64], b: &[f64], floor: f64) -> Option<f64> {
    if a.is_empty() || a.len() != b.len() {
        return None;
    }
    let num = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let den = b.iter().map(|y| y.abs()).fold(0.0, f64::max);
    (den >= floor).then_some(num / den)
}

/// Amplitude (max − min)/2 of `y` over the samples with t ≥ t_from.
fn amplitude(t: &[f64], y: &[f64], t_from: f64) -> Option<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (ti, yi) in t.iter().zip(y) {
        if *ti >= t_from - 1e-12 {
            lo = lo.min(*yi);
            hi = hi.max(*yi);
        }
    }
    (hi > lo).then_some(0.5 * (hi - lo))
}

/// Amplitude of θ_out − θ_in over the last `period` of the samples up to `window_end` [rad].
pub fn lag_amplitude(samples: &[Sample], period: f64, window_end: f64) -> Option<f64> {
    let s: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t <= window_end + 1e-12)
        .collect();
    let t: Vec<f64> = s.iter().map(|s| s.t).collect();
    let lag: Vec<f64> = s.iter().map(|s| s.theta_out - s.theta_in).collect();
    amplitude(&t, &lag, (window_end - period).max(0.0))
}

/// Compares `run` with `reference` on their common samples, up to `window_end` (default: the
/// end of the shorter of the two). None if the grids differ or there is nothing to compare.
pub fn compare(
    run: &[Sample],
    reference: &[Sample],
    target: TargetMetric,
    window_end: Option<f64>,
) -> Option<Errors> {
    let n_common = run.len().min(reference.len());
    let end = window_end
        .unwrap_or(f64::INFINITY)
        .min(run.get(n_common.checked_sub(1)?)?.t);
    let n = run[..n_common]
        .iter()
        .take_while(|s| s.t <= end + 1e-12)
        .count();
    if n < 2 {
        return None;
    }
    let (a, b) = (&run[..n], &reference[..n]);
    if a.iter().zip(b).any(|(x, y)| (x.t - y.t).abs() > 1e-9) {
        return None;
    }
    let col = |s: &[Sample], f: fn(&Sample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    let fa = col(a, |s| s.f_in);
    let fb = col(b, |s| s.f_in);
    let lag = |s: &Sample| s.theta_out - s.theta_in;
    let mut e = Errors {
        f_in: rel_rms(&fa, &fb, FLOOR_FORCE),
        f_in_max: rel_max(&fa, &fb, FLOOR_FORCE),
        x_out: rel_rms(
            &col(a, |s| s.x_out),
            &col(b, |s| s.x_out),
            FLOOR_DISPLACEMENT,
        ),
        theta_out: rel_rms(
            &col(a, |s| s.theta_out),
            &col(b, |s| s.theta_out),
            FLOOR_ANGLE,
        ),
        lag: rel_rms(&col(a, lag), &col(b, lag), FLOOR_ANGLE * 1e-2),
        target: None,
        window_end: end,
    };
    e.target = match target {
        TargetMetric::FinRms => e.f_in,
        TargetMetric::XoutRms => e.x_out,
        TargetMetric::LagAmplitude { period } => {
            match (lag_amplitude(a, period, end), lag_amplitude(b, period, end)) {
                (Some(x), Some(y)) if y > 0.0 => Some((x - y).abs() / y),
                _ => None,
            }
        }
    };
    Some(e)
}

/// Backlash of the tip at x_in = 0 [m]: the mean |Δx_out| between consecutive samples nearest
/// to the zero crossings of x_in = A sin(2π f t) (pushing vs retracting), skipping the first
/// period (transient). None without at least two crossings.
pub fn backlash(samples: &[Sample], frequency: f64) -> Option<f64> {
    let half = 0.5 / frequency;
    let mut xs = Vec::new();
    let mut k = 2;
    loop {
        let tc = k as f64 * half;
        let s = samples
            .iter()
            .min_by(|a, b| (a.t - tc).abs().total_cmp(&(b.t - tc).abs()))?;
        if (s.t - tc).abs() > 1e-9 {
            break;
        }
        xs.push(s.x_out);
        k += 1;
    }
    if xs.len() < 2 {
        return None;
    }
    let d: Vec<f64> = xs.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    Some(d.iter().sum::<f64>() / d.len() as f64)
}
