//! The chain of bend blocks and its step: the state ([`ChainState`]), the quasi-static solve of
//! the tip's axial position x_out \[m\] and twist θ_out \[rad\] for given proximal inputs, and the
//! FMU outputs. The equations are in the module doc of [`super`].

use super::params::BlockParams;
use serde::{Deserialize, Serialize};

/// The tip load along the exit tangent: F_out = k_sp·(e_0 − x_out) with a spring (pulling the tip
/// outward, so pushing the tip out unloads it), `constant` without one \[N\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipLoad {
    /// k_sp \[N/m\] ≥ 0.
    pub stiffness: f64,
    /// F_out at x_out = 0 \[N\].
    pub preload: f64,
}

impl TipLoad {
    /// F_out at tip displacement `x` \[N\].
    pub fn force(&self, x: f64) -> f64 {
        self.preload - self.stiffness * x
    }
}

/// What changes from step to step; everything else is in the [`Chain`]'s parameters.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainState {
    /// x_in, θ_in at the end of the last step \[m, rad\].
    pub x_in: f64,
    pub theta_in: f64,
    /// x_out, θ_out \[m, rad\].
    pub x_out: f64,
    pub theta_out: f64,
    /// v_out, ω_out over the last sub-step \[m/s, rad/s\].
    pub v_out: f64,
    pub omega_out: f64,
    /// The friction state (σ_a, σ_c), |σ| ≤ 1, of each Maxwell-slip element, proximal to distal
    /// ([`ELEMENTS_PER_BEND`] per bend).
    pub sigma: Vec<[f64; 2]>,
    /// Energy dissipated by friction since t = 0 \[J\].
    pub friction_energy: f64,
    /// Latched: the tip's torsional equilibrium has folded (the full model would whip).
    pub whipped: bool,
}

impl Clone for ChainState {
    fn clone(&self) -> Self {
        ChainState {
            sigma: self.sigma.clone(),
            ..*self
        }
    }

    /// Copies into the friction states' storage (no allocation where it is long enough).
    fn clone_from(&mut self, source: &Self) {
        let sigma = std::mem::take(&mut self.sigma);
        *self = ChainState { sigma, ..*source };
        self.sigma.clone_from(&source.sigma);
    }
}

impl ChainState {
    /// Every Real of the state (for the finiteness check of a deserialized FMU state).
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        [
            self.x_in,
            self.theta_in,
            self.x_out,
            self.theta_out,
            self.v_out,
            self.omega_out,
            self.friction_energy,
        ]
        .into_iter()
        .chain(self.sigma.iter().flatten().copied())
    }

    /// Err(why) when a friction state is outside the unit disc (|σ| ≤ 1).
    pub fn check(&self) -> Result<(), String> {
        for (i, s) in self.sigma.iter().enumerate() {
            let n = s[0].hypot(s[1]);
            if n.is_nan() || n > 1.0 + 1e-12 {
                return Err(format!(
                    "transfer block state: element {} has |sigma| = {} > 1",
                    i + 1,
                    s[0].hypot(s[1])
                ));
            }
        }
        Ok(())
    }
}

/// Forces of a solved configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// F_in, tension positive \[N\].
    pub f_in: f64,
    /// M_in \[N·m\].
    pub m_in: f64,
    /// F_out \[N\].
    pub f_out: f64,
}

/// A tube of bends as a chain of blocks, proximal to distal. The wire between the bends is rigid
/// (axially and in torsion): all bends slide by the tip's slip, the tension passes from block to
/// block (each bend's capstan applied to the tension leaving it), the twist is the tip's.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub blocks: Vec<BlockParams>,
    pub tip: TipLoad,
    /// Torsional stiffness of the chain, 1/k_t = Σ 1/k_t,i \[N·m/rad\].
    pub torsional_stiffness: f64,
    /// The Maxwell-slip elements along the arcs, proximal to distal.
    elements: Vec<Element>,
    /// Σ C_i·T̄_i at rest (σ = 0) \[m\].
    path_ref: f64,
    /// Σ T_p and Σ T_c over the bends \[N·m\] (the whipping torques' amplitudes).
    anisotropy_torque: f64,
    precurvature_torque: f64,
    /// The largest ∂σ_trial/∂x_out \[1/m\] and ∂σ_trial/∂θ_out \[1/rad\] over the elements: the
    /// residuals' weights in the Newton iteration's norm.
    residual_weight: [f64; 2],
}

/// Maxwell-slip elements along each arc: a reversal starts at the proximal end and runs toward
/// the tip, so the proximal elements turn their friction before the distal ones.
pub const ELEMENTS_PER_BEND: usize = 4;

/// One element: a share of its bend's arc, where it sits in the chain's compliance, and the
/// constants of its capstan, torque and creep, computed once when the chain is made.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Element {
    /// The index of its bend in the chain.
    bend: usize,
    /// w ∈ (0, 1): the element slides by (1 − w)·Δx_in + w·Δx_out, w the compliance of the chain
    /// between the proximal end and the element's middle over the chain's total.
    weight: f64,
    /// Its share of the static ratio, g^share.
    ratio: f64,
    /// Its wrap angle ε·θ \[rad\] and capstan exponent μ·ε·θ.
    wrap: f64,
    mu_wrap: f64,
    /// The capstan factor e^a and the mean-tension factor (e^a − 1)/a with its derivative, at
    /// σ_a = +1 (a = −μεθ) and σ_a = −1 (a = +μεθ): a sliding element has |σ_a| = 1 exactly.
    sliding: [Capstan; 2],
    /// Its bending friction ε·F_b \[N\] and that over μ (the normal force it adds) \[N\].
    bending_friction: f64,
    bending_normal: f64,
    /// μ·r_o \[m\].
    mu_radius: f64,
    /// μ², for the wall's tilt cos ψ = 1/√(1 + μ²·σ_c²) (see [`Element::pass`]).
    mu_squared: f64,
    /// Its share of the axial compliance, ε·C \[m/N\].
    compliance: f64,
    /// r_o \[m\], the presliding lengths (δ_a, δ_c) \[m\], and c_v·δ_i \[s\] (the creep's a_i =
    /// Δt/(c_v·δ_i)).
    wire_radius: f64,
    presliding: [f64; 2],
    /// ∂σ_trial/∂x_out = w/δ_a and ∂σ_trial/∂θ_out = r_o/δ_c.
    trial_slope: [f64; 2],
    /// 1/(c_v·δ_i) \[1/s\] (the creep's a_i = Δt/(c_v·δ_i); 0 for Coulomb friction).
    creep_rate: [f64; 2],
}

/// e^a, (e^a − 1)/a and its derivative in a.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Capstan {
    exp: f64,
    growth: f64,
    growth_slope: f64,
}

impl Capstan {
    fn of(a: f64) -> Capstan {
        if a.abs() < 1e-3 {
            // The same series, short (turning without sliding along: σ_a ≈ 0): the first terms
            // left out are below 2e-18 here.
            return Capstan {
                exp: 1.0
                    + a * (1.0 + a / 2.0 * (1.0 + a / 3.0 * (1.0 + a / 4.0 * (1.0 + a / 5.0)))),
                growth: 1.0 + a / 2.0 * (1.0 + a / 3.0 * (1.0 + a / 4.0 * (1.0 + a / 5.0))),
                growth_slope: 0.5
                    + a * (1.0 / 3.0 + a * (1.0 / 8.0 + a * (1.0 / 30.0 + a / 144.0))),
            };
        }
        if a.abs() < CAPSTAN_SERIES {
            // By the series of (e^a − 1)/a = Σ a^k/(k+1)! and of its derivative, without `exp`
            // and without the difference's loss of digits: the first terms left out are below
            // 2e-18 relative here (|a| = μ·εθ·|σ_a| is below 0.2 on the identification's range).
            let (mut growth, mut slope) = (0.0, 0.0);
            for k in (0..SERIES_TERMS).rev() {
                growth = growth * a + INV_FACTORIAL[k + 1];
                if k > 0 {
                    slope = slope * a + k as f64 * INV_FACTORIAL[k + 1];
                }
            }
            return Capstan {
                exp: 1.0 + a * growth,
                growth,
                growth_slope: slope,
            };
        }
        let exp = a.exp();
        let growth = (exp - 1.0) / a;
        Capstan {
            exp,
            growth,
            growth_slope: (exp - growth) / a,
        }
    }
}

/// Below this |a| the capstan factors come from their series ([`Capstan::of`]).
const CAPSTAN_SERIES: f64 = 0.25;
/// Terms of those series: the first left out, 0.25^14/15!, is below 3e-21.
const SERIES_TERMS: usize = 14;
/// 1/n! for n = 0..=15.
const INV_FACTORIAL: [f64; 16] = {
    let mut t = [1.0; 16];
    let mut n = 1;
    while n < 16 {
        t[n] = t[n - 1] / n as f64;
        n += 1;
    }
    t
};

/// Largest sub-step of the quasi-static solve \[s\]: a longer communication step is divided.
pub const MAX_SUBSTEP: f64 = 1e-3;
/// The Newton iteration's tolerance, and what it accepts where the line search stalls at rounding
/// level: on the change of the elements' friction states (dimensionless) that the residuals' tip
/// errors would make, |r_x|·max w/δ_a and |r_φ|·max r_o/δ_c (see [`Chain::residual_weight`]).
/// On the default scene 3e-6 is 9e-11 m and 1.8e-6 rad (M_in within 2e-4 of its own size).
const TOLERANCE: f64 = 3e-6;
const ACCEPTABLE: f64 = 1e-5;
/// A step with the kept Jacobian must reduce the residual's norm at least by this factor, or the
/// Jacobian is taken afresh (Newton from a good start gains orders of magnitude per step).
const CHORD_CONTRACTION: f64 = 0.1;
/// Newton iterations per solve before the increment is halved.
const MAX_ITERATIONS: usize = 40;
/// Halvings of an increment before the solve looks for the branch a fold jumps to.
const MAX_HALVINGS: usize = 12;
/// Tip angles tried beyond the current one for that branch, and their spacing \[rad\].
const SNAP_GUESSES: usize = 32;
const SNAP_SPACING: f64 = 0.2;
/// tanh x rounds to 1 in f64 from x ≈ 19.06 on: above this the creep return takes tanh x = 1
/// without calling it (the same value).
const TANH_IS_ONE: f64 = 19.1;

/// Below this the creep return's tanh is the [7/6] Padé approximant of the continued fraction
/// x/(1 + x²/(3 + x²/(5 + …))) (its truncation error below 1e-17 here, no library call); from
/// it on 1 − 2/(e^{2x} + 1), one `exp` (the library's tanh calls `expm1`, several times the
/// cost), with the subtraction losing at most a bit and a half (2/(e^{2x} + 1) < 0.62 here).
const TANH_BY_EXP: f64 = 0.4;

/// tanh x (x ≥ 0 in every call), and 1 where it rounds to 1.
fn tanh(x: f64) -> f64 {
    if x >= TANH_IS_ONE {
        1.0
    } else if x >= TANH_BY_EXP {
        1.0 - 2.0 / ((2.0 * x).exp() + 1.0)
    } else {
        let x2 = x * x;
        x * (135135.0 + x2 * (17325.0 + x2 * (378.0 + x2)))
            / (135135.0 + x2 * (62370.0 + x2 * (3150.0 + 28.0 * x2)))
    }
}

/// The scratch of the step: the friction states at the current and at the trial point of the
/// Newton iteration, the state a step starts from (so that a failed step is undone by not taking
/// it), and F_in of the last solved point. Owned by the caller, so a step allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    current: Vec<[f64; 2]>,
    trial: Vec<[f64; 2]>,
    root_current: Vec<f64>,
    root_trial: Vec<f64>,
    next: Option<ChainState>,
    pub(super) f_in: f64,
}

/// One increment of a solve: from the state `st` to the inputs (x_in \[m\], θ_in \[rad\]) over
/// `dt` \[s\].
#[derive(Debug, Clone, Copy)]
struct Increment<'a> {
    st: &'a ChainState,
    x_in: f64,
    th_in: f64,
    dt: f64,
}

/// The residuals at a tip (x, φ), their Jacobian, and what the chain transmits there.
#[derive(Debug, Clone, Copy)]
struct Evaluation {
    r: [f64; 2],
    /// ∂r_i/∂(x, φ)_j; only from `Chain::evaluate::<true>` (without the derivatives it holds
    /// the constant terms alone and is not used).
    jacobian: [[f64; 2]; 2],
    /// F_in \[N\] and Σ M_f,i·σ_c,i \[N·m\].
    f_in: f64,
    torque: f64,
}

/// The tension running from the tip back through the elements, with its derivatives in the tip's
/// (x, φ): T, the torque Σ μ·r_o·N·σ_c and the path Σ ε·C·T̄.
#[derive(Debug, Clone, Copy)]
struct Running {
    t: f64,
    dt: [f64; 2],
    torque: f64,
    dtorque: [f64; 2],
    path: f64,
    dpath: [f64; 2],
}

impl Running {
    /// At the tip: tension `t` \[N\] with its derivatives `dt` in the tip's (x, φ), nothing summed.
    fn at_tip(t: f64, dt: [f64; 2]) -> Running {
        Running {
            t,
            dt,
            torque: 0.0,
            dtorque: [0.0; 2],
            path: 0.0,
            dpath: [0.0; 2],
        }
    }
}

impl Element {
    /// The element from the tip back (see [`Chain::transmit`]), with σ's derivatives `ds`
    /// (ds\[k\]\[j\] = ∂σ_k/∂(x, φ)_j) carried into the running sums.
    ///
    /// The wall's tilt: rolled up the wall by ψ, the wire takes the circumferential friction
    /// μ·N·σ_c beside the normal force N, and the two together balance the tension's pull
    /// T/R per length, so tan ψ = μ·σ_c and N = (T/R)·cos ψ = (T/R)/√(1 + μ²·σ_c²): every
    /// friction force of the element (the capstan's, the bending friction's, the torque's) is
    /// μ·N·σ with that N (μ the block's, with the wrap factor). In translation (σ_c = 0) cos ψ
    /// is 1; sliding with v_c = v_a at μ = 0.3, 0.978 (docs/transfer_block.md, *Held-out
    /// accuracy*).
    #[inline]
    #[allow(clippy::needless_range_loop)]
    fn pass<const DERIVATIVES: bool>(&self, s: [f64; 2], ds: [[f64; 2]; 2], run: &mut Running) {
        // cos ψ and its derivative in σ_c; σ_a·cos ψ, the axial friction's share.
        let (tilt, dtilt) = if s[1] == 0.0 {
            (1.0, 0.0)
        } else {
            let c = 1.0 / (1.0 + self.mu_squared * s[1] * s[1]).sqrt();
            (c, -self.mu_squared * s[1] * c * c * c)
        };
        let sa = s[0] * tilt;
        let cap = if sa == 1.0 {
            self.sliding[0]
        } else if sa == -1.0 {
            self.sliding[1]
        } else {
            Capstan::of(-self.mu_wrap * sa)
        };
        let g = self.ratio;
        let f_b = self.bending_friction;
        let t = run.t;
        let mean = g * t * cap.growth - 0.5 * f_b * sa;
        let t_prox = g * t * cap.exp - f_b * sa;
        let normal = (mean.max(0.0) * self.wrap + self.bending_normal) * tilt;
        run.torque += self.mu_radius * normal * s[1];
        run.path += self.compliance * mean;
        if !DERIVATIVES {
            run.t = t_prox;
            return;
        }
        for j in 0..2 {
            // a = −μεθ·σ_a·cos ψ.
            let dsa = ds[0][j] * tilt + s[0] * dtilt * ds[1][j];
            let da = -self.mu_wrap * dsa;
            let dmean = g * (run.dt[j] * cap.growth + t * cap.growth_slope * da) - 0.5 * f_b * dsa;
            let dt_prox = g * (run.dt[j] * cap.exp + t * cap.exp * da) - f_b * dsa;
            let dnormal = if mean > 0.0 {
                dmean * self.wrap * tilt
            } else {
                0.0
            } + (mean.max(0.0) * self.wrap + self.bending_normal) * dtilt * ds[1][j];
            run.dtorque[j] += self.mu_radius * (dnormal * s[1] + normal * ds[1][j]);
            run.dpath[j] += self.compliance * dmean;
            run.dt[j] = dt_prox;
        }
        run.t = t_prox;
    }
}

/// What [`creep_return`] gives: σ, ∂σ_i/∂σ_trial,j (zeros when not asked for) and the root x
/// (NaN for the Coulomb return).
type CreepReturn = ([f64; 2], [[f64; 2]; 2], f64);

/// The friction state after a step of Δt \[s\] from the elastic predictor `trial`, for the
/// presliding lengths `d` = (δ_a, δ_c) \[m\] and the full model's regularised friction μ·N·tanh(c_v·v)
/// (Eq. 4.17, c_v \[s/m\]; `a` = (a_a, a_c) below, 0 for c_v = ∞): the element creeps with the
/// slip velocity v = atanh(|σ|)/c_v along σ, by implicit Euler σ_i = σ_trial,i − λ·σ_i/(|σ|·δ_i), λ = |v|·dt the creep of the step.
/// With x = c_v·λ/dt, |σ| = tanh x and σ_i = σ_trial,i·tanh x/(tanh x + a_i·x), a_i =
/// dt/(c_v·δ_i), so x is the root of H(x) = Σ σ_trial,i²/(tanh x + a_i·x)² − 1, decreasing in x:
/// Newton from the one-dimensional root (tanh x + a·x = |σ_trial|, concave, reached from below by
/// Halley's iteration), kept inside a bracket. Sliding at speed v gives |σ| = tanh(c_v·v), the full model's law;
/// c_v → ∞ the Coulomb return onto |σ| = 1. Returns σ, its derivatives ∂σ_i/∂σ_trial,j when
/// `jacobian` is set (by the implicit function theorem on H: ∂x/∂σ_trial,j =
/// −(∂H/∂σ_trial,j)/(∂H/∂x)), and the root x. A finite positive `guess` (the root of a nearby
/// evaluation; NaN for none) starts the iteration there instead of at the lower bound; the
/// result is the same to rounding ([`settled`] ends it).
///
/// Where the one-dimensional root has tanh x = 1 (in f64: sliding faster than about 19/c_v, most
/// of a stroke) it is x = (|σ_trial| − 1)/a exactly and the return is σ_trial/|σ_trial|: no tanh
/// is evaluated.
#[inline(always)]
fn creep_return(
    trial: [f64; 2],
    d: [f64; 2],
    a: [f64; 2],
    guess: f64,
    jacobian: bool,
) -> CreepReturn {
    if !(a[0] > 0.0 && a[1] > 0.0 && a[0].is_finite() && a[1].is_finite()) {
        let (s, j) = coulomb_return(trial, d);
        return (s, j, f64::NAN);
    }
    let q = [trial[0] * trial[0], trial[1] * trial[1]];
    let n2 = q[0] + q[1];
    if n2 == 0.0 {
        // σ = σ_trial/(1 + a_i) to first order about 0.
        return (
            trial,
            [[1.0 / (1.0 + a[0]), 0.0], [0.0, 1.0 / (1.0 + a[1])]],
            0.0,
        );
    }
    let nt = n2.sqrt();
    let one_direction = q[0] == 0.0 || q[1] == 0.0;
    if one_direction {
        let k = if q[0] == 0.0 { 1 } else { 0 };
        if nt - 1.0 >= TANH_IS_ONE * a[k] {
            // Sliding along one direction with tanh x = 1: the root is x = (|σ_trial| − 1)/a_k
            // and σ = σ_trial/|σ_trial| (|σ_k| = 1 exactly); the other component σ_j =
            // σ_trial,j/(1 + a_j·x), x not depending on it.
            // (Built whole, not by an indexed store: the caller reads it as vectors.)
            let other = a[k] / (a[k] + a[1 - k] * (nt - 1.0));
            let jac = if k == 0 {
                [[0.0, 0.0], [0.0, other]]
            } else {
                [[other, 0.0], [0.0, 0.0]]
            };
            return ([trial[0] / nt, trial[1] / nt], jac, (nt - 1.0) / a[k]);
        }
    }
    // The one-dimensional root with the share-weighted a: tanh x + a·x = |σ_trial|.
    let a1 = (q[0] * a[0] + q[1] * a[1]) / n2;
    // Both starts are below the root (tanh x ≤ x, tanh x < 1), where the second is at or above
    // TANH_IS_ONE it is the root; Halley's iteration on the concave function reaches it from
    // there in about three steps (Newton's took four or five).
    let lower = (nt / (1.0 + a1)).max((nt - 1.0) / a1);
    // A guess starts the two-direction root below directly; in one direction it starts this
    // root (at or above the lower bound, where the iteration stays).
    let warm = guess > 0.0 && guess.is_finite();
    let (start_2d, start_1d) = (warm && !one_direction, warm && guess < TANH_IS_ONE);
    let mut x = if start_2d {
        guess
    } else if start_1d {
        guess.max(lower)
    } else {
        lower
    };
    let mut t = tanh(x);
    if !start_2d && x < TANH_IS_ONE {
        for _ in 0..12 {
            let h = t + a1 * x - nt;
            if h.abs() < 1e-14 * nt {
                break;
            }
            // f'' = −2t·(1 − t²). A Halley step may pass the root, and the step back from
            // above may land below the start: kept at or above it (so x ≥ 0, as tanh wants).
            let xn = (x - halley_step(h, 1.0 - t * t + a1, -2.0 * t * (1.0 - t * t))).max(lower);
            if settled(&mut x, &mut t, xn) {
                break;
            }
        }
    }
    let sigma = if one_direction {
        // One direction: that root is the return.
        let g = t + a1 * x;
        [trial[0] * t / g, trial[1] * t / g]
    } else {
        // The root of H lies in (0, |σ_trial|/a_min].
        let (mut lo, mut hi) = (0.0, nt / a[0].min(a[1]));
        // H, H' and H'' at x (t = tanh x; g_i' = t' + a_i, g_i'' = −2t·t').
        let h_of = |x: f64, t: f64| -> (f64, f64, f64) {
            let dt_dx = 1.0 - t * t;
            let (mut h, mut dh, mut d2h) = (-1.0, 0.0, 0.0);
            for i in 0..2 {
                // (One division per direction: 1/g.)
                let inv_g = 1.0 / (t + a[i] * x);
                let w = q[i] * inv_g * inv_g;
                let slope = (dt_dx + a[i]) * inv_g;
                h += w;
                dh -= 2.0 * w * slope;
                d2h += w * (6.0 * slope * slope + 4.0 * t * dt_dx * inv_g);
            }
            (h, dh, d2h)
        };
        let xc = x.clamp(lo, hi);
        if xc != x {
            x = xc;
            t = tanh(x);
        }
        for _ in 0..40 {
            let (h, dh, d2h) = h_of(x, t);
            if h.abs() < 1e-13 {
                break;
            }
            if h > 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            // Bisection where the step would leave the bracket.
            let xn = x - halley_step(h, dh, d2h);
            if dh < 0.0 && xn > lo && xn < hi {
                if settled(&mut x, &mut t, xn) {
                    break;
                }
            } else {
                x = 0.5 * (lo + hi);
                t = tanh(x);
            }
            if hi - lo < 1e-15 * hi {
                break;
            }
        }
        let g = [t + a[0] * x, t + a[1] * x];
        let s = [trial[0] * t / g[0], trial[1] * t / g[1]];
        // Rounding: inside the unit disc.
        // (|σ| ≈ 1: no overflow to guard against, so no `hypot`.)
        let n = (s[0] * s[0] + s[1] * s[1]).sqrt().max(1.0);
        [s[0] / n, s[1] / n]
    };
    // ∂σ_i/∂σ_trial,j = δ_ij·t/g_i + ∂σ_i/∂x·∂x/∂σ_trial,j, with ∂σ_i/∂x = σ_trial,i·a_i·(t'·x
    // − t)/g_i², ∂H/∂x = −2Σ σ_trial,i²·(t' + a_i)/g_i³ and ∂H/∂σ_trial,j = 2σ_trial,j/g_j².
    // (One direction: the root is that of a1; the other component's σ_j = σ_trial,j·t/(t +
    // a_j·x) has ∂x/∂σ_trial,j = 0 there.)
    let a_eff = if one_direction {
        [
            if q[0] == 0.0 { a[0] } else { a1 },
            if q[1] == 0.0 { a[1] } else { a1 },
        ]
    } else {
        a
    };
    if !jacobian {
        return (sigma, [[0.0; 2]; 2], x);
    }
    // (Three divisions: 1/g_i and 1/∂H/∂x.)
    let inv_g = [1.0 / (t + a_eff[0] * x), 1.0 / (t + a_eff[1] * x)];
    let dt_dx = 1.0 - t * t;
    let mut dh = 0.0;
    for i in 0..2 {
        dh -= 2.0 * q[i] * (dt_dx + a_eff[i]) * inv_g[i] * inv_g[i] * inv_g[i];
    }
    let inv_dh = if dh < 0.0 { 1.0 / dh } else { 0.0 };
    let mut jac = [[0.0; 2]; 2];
    for i in 0..2 {
        let ds_dx = trial[i] * a_eff[i] * (dt_dx * x - t) * inv_g[i] * inv_g[i];
        for j in 0..2 {
            let dx_dtrial = 2.0 * trial[j] * inv_g[j] * inv_g[j] * inv_dh;
            jac[i][j] = if i == j { t * inv_g[i] } else { 0.0 } - ds_dx * dx_dtrial;
        }
    }
    (sigma, jac, x)
}

/// Moves a root iteration's (x, t = tanh x) to `xn`, the point after a Halley step: true when the
/// step was below 1e-6·x, which Halley's cubic convergence puts within about 1e-18·x of the
/// root, so the iteration ends there with tanh xn by its Taylor series about x to second order
/// (t + (1 − t²)·(δ − t·δ²), the first term left out ~δ³ below 1e-16 here) instead of one more
/// `tanh`.
#[inline]
fn settled(x: &mut f64, t: &mut f64, xn: f64) -> bool {
    let step = xn - *x;
    let done = step.abs() <= 1e-6 * *x;
    if done {
        *t += (1.0 - *t * *t) * (step - *t * step * step);
    } else {
        *t = tanh(xn);
    }
    *x = xn;
    done
}

/// The correction of one step on the root of f with value `f`, slope `d1` and curvature `d2`
/// (x ← x − the result): Halley's, 2f·f'/(2f'² − f·f'') (cubic convergence), where it is less
/// than twice Newton's (near the root), else Newton's, f/f'.
fn halley_step(f: f64, d1: f64, d2: f64) -> f64 {
    let den = 2.0 * d1 * d1 - f * d2;
    if den > d1 * d1 {
        2.0 * f * d1 / den
    } else {
        f / d1
    }
}

/// The Coulomb return: the elastic predictor `trial` inside the unit disc, else returned onto it
/// along the physical slip (σ_i = σ_trial,i/(1 + λ/δ_i), λ ≥ 0 the plastic slip \[m\]); with
/// ∂σ_i/∂σ_trial,j.
fn coulomb_return(trial: [f64; 2], d: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
    if trial[0].hypot(trial[1]) <= 1.0 {
        return (trial, [[1.0, 0.0], [0.0, 1.0]]);
    }
    if trial[0] == 0.0 || trial[1] == 0.0 {
        // Sliding along one direction only: the return is a clamp.
        let free = |v: f64| if v.abs() > 1.0 { 0.0 } else { 1.0 };
        return (
            [trial[0].clamp(-1.0, 1.0), trial[1].clamp(-1.0, 1.0)],
            [[free(trial[0]), 0.0], [0.0, free(trial[1])]],
        );
    }
    // F(λ) = 1/|σ(λ)| − 1 is exactly linear in λ when one component dominates (and
    // concave otherwise): Newton from λ = 0 reaches its root in a few steps.
    let mut lambda = 0.0;
    for _ in 0..30 {
        let (mut n2, mut dn2) = (0.0, 0.0);
        for i in 0..2 {
            let f = 1.0 + lambda / d[i];
            let si = trial[i] / f;
            n2 += si * si;
            dn2 -= 2.0 * si * si / (f * d[i]);
        }
        let inv = 1.0 / n2.sqrt();
        let f = inv - 1.0;
        let df = -0.5 * inv * dn2 / n2;
        let step = -f / df;
        lambda = (lambda + step).max(0.0);
        if f.abs() < 1e-14 {
            break;
        }
    }
    let f = [1.0 + lambda / d[0], 1.0 + lambda / d[1]];
    let sig = [trial[0] / f[0], trial[1] / f[1]];
    // ∂λ/∂σ_trial,j from Σ σ_trial,i²/f_i² = 1.
    let dn2: f64 = (0..2)
        .map(|i| -2.0 * trial[i] * trial[i] / (f[i] * f[i] * f[i] * d[i]))
        .sum();
    let mut jac = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            let dl = -2.0 * trial[j] / (f[j] * f[j] * dn2);
            jac[i][j] =
                if i == j { 1.0 / f[i] } else { 0.0 } - trial[i] / (f[i] * f[i] * d[i]) * dl;
        }
    }
    // Rounding: back onto the unit disc.
    let n = sig[0].hypot(sig[1]).max(1.0);
    ([sig[0] / n, sig[1] / n], jac)
}

impl Chain {
    pub fn new(blocks: Vec<BlockParams>, tip: TipLoad) -> Result<Chain, String> {
        if blocks.is_empty() {
            return Err("transfer block: a chain needs at least one bend".into());
        }
        for b in &blocks {
            b.validate()?;
        }
        if !(tip.stiffness.is_finite() && tip.stiffness >= 0.0 && tip.preload.is_finite()) {
            return Err(format!(
                "transfer block: tip stiffness {} N/m must be finite and >= 0, preload {} N finite",
                tip.stiffness, tip.preload
            ));
        }
        let torsional_stiffness = 1.0
            / blocks
                .iter()
                .map(|b| 1.0 / b.torsional_stiffness)
                .sum::<f64>();
        let total: f64 = blocks.iter().map(|b| b.axial_compliance).sum();
        let share = 1.0 / ELEMENTS_PER_BEND as f64;
        let mut elements = Vec::with_capacity(blocks.len() * ELEMENTS_PER_BEND);
        let mut before = 0.0;
        for (bend, b) in blocks.iter().enumerate() {
            for _ in 0..ELEMENTS_PER_BEND {
                let c = b.axial_compliance * share;
                let wrap = b.wrap_angle * share;
                let mu_wrap = b.mu * wrap;
                let f_b = b.bending_friction * share;
                let d = [b.presliding_axial, b.presliding_circumferential];
                let c_v = b.friction_regularisation;
                let weight = (before + 0.5 * c) / total;
                elements.push(Element {
                    bend,
                    weight,
                    ratio: b.static_ratio.powf(share),
                    wrap,
                    mu_wrap,
                    sliding: [Capstan::of(-mu_wrap), Capstan::of(mu_wrap)],
                    bending_friction: f_b,
                    bending_normal: if b.mu > 0.0 { f_b / b.mu } else { 0.0 },
                    mu_radius: b.mu * b.wire_radius,
                    mu_squared: b.mu * b.mu,
                    compliance: b.axial_compliance * share,
                    wire_radius: b.wire_radius,
                    presliding: d,
                    trial_slope: [weight / d[0], b.wire_radius / d[1]],
                    creep_rate: [1.0 / (c_v * d[0]), 1.0 / (c_v * d[1])],
                });
                before += c;
            }
        }
        let residual_weight = elements.iter().fold([0.0f64; 2], |m, e| {
            [m[0].max(e.trial_slope[0]), m[1].max(e.trial_slope[1])]
        });
        let mut chain = Chain {
            residual_weight,
            anisotropy_torque: blocks.iter().map(|b| b.anisotropy_torque).sum(),
            precurvature_torque: blocks.iter().map(|b| b.precurvature_torque).sum(),
            blocks,
            tip,
            torsional_stiffness,
            elements,
            path_ref: 0.0,
        };
        let zero = vec![[0.0; 2]; chain.elements.len()];
        chain.path_ref = chain.transmit(tip.preload, &zero).path;
        Ok(chain)
    }

    /// Number of friction elements (the length of [`ChainState::sigma`]).
    pub fn element_count(&self) -> usize {
        self.elements.len()
    }

    /// The state at rest at t = 0.
    pub fn initial_state(&self) -> ChainState {
        ChainState {
            x_in: 0.0,
            theta_in: 0.0,
            x_out: 0.0,
            theta_out: 0.0,
            v_out: 0.0,
            omega_out: 0.0,
            sigma: vec![[0.0; 2]; self.elements.len()],
            friction_energy: 0.0,
            whipped: false,
        }
    }

    /// A workspace for [`Chain::advance_in`].
    pub fn workspace(&self) -> Workspace {
        Workspace {
            current: vec![[0.0; 2]; self.elements.len()],
            trial: vec![[0.0; 2]; self.elements.len()],
            root_current: vec![0.0; self.elements.len()],
            root_trial: vec![0.0; self.elements.len()],
            next: None,
            f_in: 0.0,
        }
    }

    /// The stability index of the chain: β = Σ(2T_p + T_c)/k_t with the chain's k_t.
    pub fn stability_index(&self) -> f64 {
        self.blocks
            .iter()
            .map(|b| 2.0 * b.anisotropy_torque + b.precurvature_torque)
            .sum::<f64>()
            / self.torsional_stiffness
    }

    /// The whipping torque T_p·sin 2φ + T_c·sin φ of the chain and its derivative in φ.
    fn whipping_torque(&self, phi: f64) -> (f64, f64) {
        let (t_p, t_c) = (self.anisotropy_torque, self.precurvature_torque);
        if t_p == 0.0 && t_c == 0.0 {
            return (0.0, 0.0);
        }
        let (s1, c1) = phi.sin_cos();
        let (s2, c2) = (2.0 * phi).sin_cos();
        (t_p * s2 + t_c * s1, 2.0 * t_p * c2 + t_c * c1)
    }

    /// The chain from the tip back, for `f_tip` leaving it: each element of a share ε of its
    /// bend, T_prox = g^ε·T_dist·e^{a} − ε·F_b·σ_a with a = −μ·εθ·σ_a (Eq. 4.22 with the friction
    /// state), its mean tension T̄ = g^ε·T_dist·(e^{a} − 1)/a − ε·F_b·σ_a/2, its torque
    /// μ·r_o·(T̄·εθ + ε·F_b/μ)·σ_c, its path ε·C·T̄.
    fn transmit(&self, f_tip: f64, sigma: &[[f64; 2]]) -> Running {
        let mut run = Running::at_tip(f_tip, [0.0; 2]);
        for (e, s) in self.elements.iter().zip(sigma).rev() {
            e.pass::<false>(*s, [[0.0; 2]; 2], &mut run);
        }
        run
    }

    /// The residuals of the axial (path) and torsional balance at tip (x, φ) for the increment
    /// `inc` (inputs (x_in, θ_in) from the state `st`): x − x_in − (ΣC_i·T̄_i − its value at
    /// rest) \[m\] and (k_t·(θ_in − φ) − friction − T_p·sin 2φ − T_c·sin φ)/k_t \[rad\]; with their
    /// Jacobian in (x, φ), and every element's friction state there into `sigma`.
    ///
    /// The Maxwell-slip update of each element for the input's increment dx_in and the tip's
    /// slip (dx, dφ): the element slides by du = (1 − w)·dx_in + w·dx; an elastic predictor σ + q
    /// with q = (du/δ_a, r_o·dφ/δ_c), less the creep over `dt` \[s\] ([`creep_return`]; the
    /// Coulomb return onto |σ| ≤ 1 for c_v = ∞). In sliding the friction so points along the slip
    /// velocity: σ_a = v_a/√(v_a² + v_c²), the ζ of Eq. 5.14. Circumferentially the elastic part
    /// is the wire rolling up the tube wall before it slides.
    fn evaluate<const JACOBIAN: bool>(
        &self,
        inc: &Increment,
        (x, phi): (f64, f64),
        guess: Option<&[f64]>,
        sigma: &mut [[f64; 2]],
        roots: &mut [f64],
    ) -> Evaluation {
        let Increment {
            st,
            x_in,
            th_in,
            dt,
        } = *inc;
        let (dx_in, dx, dphi) = (x_in - st.x_in, x - st.x_out, phi - st.theta_out);
        let mut run = Running::at_tip(self.tip.force(x), [-self.tip.stiffness, 0.0]);
        // Without an axial increment the elements of a bend (the same presliding and creep
        // constants, the same twist increment) that are in the same state repeat the creep
        // return exactly (pure rotation: all of them): the last one is kept with its bend and
        // the bits of its trial state and root guess.
        let axial_still = dx_in == 0.0 && dx == 0.0;
        let mut last: Option<(usize, [u64; 3], CreepReturn)> = None;
        for (i, ((e, old), new)) in self
            .elements
            .iter()
            .zip(&st.sigma)
            .zip(sigma)
            .enumerate()
            .rev()
        {
            let d = e.presliding;
            let du = (1.0 - e.weight) * dx_in + e.weight * dx;
            let trial = [old[0] + du / d[0], old[1] + e.wire_radius * dphi / d[1]];
            let a = [dt * e.creep_rate[0], dt * e.creep_rate[1]];
            let g = guess.map_or(f64::NAN, |g| g[i]);
            let (s, j, root) = if axial_still {
                let key = [trial[0], trial[1], g].map(f64::to_bits);
                match last {
                    Some((b, k, r)) if b == e.bend && k == key => r,
                    _ => {
                        let r = creep_return(trial, d, a, g, JACOBIAN);
                        last = Some((e.bend, key, r));
                        r
                    }
                }
            } else {
                creep_return(trial, d, a, g, JACOBIAN)
            };
            roots[i] = root;
            *new = s;
            if JACOBIAN {
                // ∂σ_trial/∂x = (w/δ_a, 0), ∂σ_trial/∂φ = (0, r_o/δ_c).
                let [tx, tp] = e.trial_slope;
                let ds = [[j[0][0] * tx, j[0][1] * tp], [j[1][0] * tx, j[1][1] * tp]];
                e.pass::<true>(s, ds, &mut run);
            } else {
                e.pass::<false>(s, [[0.0; 2]; 2], &mut run);
            }
        }
        let k_t = self.torsional_stiffness;
        let m_el = k_t * (th_in - phi);
        let (m_geo, dm_geo) = self.whipping_torque(phi);
        Evaluation {
            r: [
                x - x_in - (run.path - self.path_ref),
                (m_el - run.torque - m_geo) / k_t,
            ],
            jacobian: [
                [1.0 - run.dpath[0], -run.dpath[1]],
                [
                    -run.dtorque[0] / k_t,
                    (-k_t - run.dtorque[1] - dm_geo) / k_t,
                ],
            ],
            f_in: run.t,
            torque: run.torque,
        }
    }

    /// Solves one increment of the inputs by damped Newton; None when it does not converge.
    /// Starting from the tip's own motion over the last sub-step carried on (on the default
    /// scene it needs 2.1 chain evaluations per 1 ms step on the translation sine, 2.0 on the
    /// rotation sine and 2.1 on both, one of them with the Jacobian; with the earlier tolerance
    /// of 1e-12 on both residuals in m and rad, 2.1 and 2.9 on translation and rotation, and 2.2
    /// and 3.0 with the tip following the input's increment), then from the tip at rest; or, with
    /// `snap`, from tip angles beyond the current one toward the input's (the branch a folded
    /// equilibrium jumps to). On Some, `ws.current` holds the friction states at the solution.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        st: &ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
        snap: bool,
        ws: &mut Workspace,
    ) -> Option<(f64, f64, Evaluation)> {
        let inc = Increment {
            st,
            x_in,
            th_in,
            dt,
        };
        if !snap {
            // The predictor: the tip goes on at its velocity of the last sub-step; else it stays.
            let (x_p, phi_p) = (st.x_out + st.v_out * dt, st.theta_out + st.omega_out * dt);
            return self
                .newton(&inc, (x_p, phi_p), ws)
                .or_else(|| self.newton(&inc, (st.x_out, st.theta_out), ws));
        }
        let x0 = st.x_out + (x_in - st.x_in);
        let dir = if th_in >= st.theta_out { 1.0 } else { -1.0 };
        (1..=SNAP_GUESSES).find_map(|j| {
            let phi0 = st.theta_out + dir * SNAP_SPACING * j as f64;
            self.newton(&inc, (x0, phi0), ws)
        })
    }

    /// Damped Newton from (x0, φ0) with the analytic Jacobian (the creep returns' derivatives by
    /// the implicit function theorem, carried through the capstan from the tip back), taken at
    /// the start and kept while it serves: the later evaluations compute the residual alone
    /// (most solves end at the second, whose Jacobian would go unused), and the Jacobian is
    /// taken afresh at the current point where a step with the kept one is not accepted at full
    /// length or reduces the residual by less than [`CHORD_CONTRACTION`].
    fn newton(
        &self,
        inc: &Increment,
        (x0, phi0): (f64, f64),
        ws: &mut Workspace,
    ) -> Option<(f64, f64, Evaluation)> {
        let (mut x, mut phi) = (x0, phi0);
        let mut ev =
            self.evaluate::<true>(inc, (x, phi), None, &mut ws.current, &mut ws.root_current);
        let mut jacobian = ev.jacobian;
        let mut fresh = true;
        let [w_x, w_phi] = self.residual_weight;
        let norm = |r: &[f64; 2]| (r[0] * w_x).abs().max((r[1] * w_phi).abs());
        for _ in 0..MAX_ITERATIONS {
            let r = ev.r;
            if norm(&r) < TOLERANCE {
                return Some((x, phi, ev));
            }
            let j = jacobian;
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !(det.is_finite() && det.abs() > 1e-300) {
                return None;
            }
            let dx = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dp = -(j[0][0] * r[1] - j[1][0] * r[0]) / det;
            let mut lambda = 1.0;
            let accepted = loop {
                let (xt, pt) = (x + lambda * dx, phi + lambda * dp);
                let et = self.evaluate::<false>(
                    inc,
                    (xt, pt),
                    Some(&ws.root_current),
                    &mut ws.trial,
                    &mut ws.root_trial,
                );
                let n = norm(&et.r);
                if n.is_finite() && n < (1.0 - 0.25 * lambda) * norm(&r) {
                    (x, phi, ev) = (xt, pt, et);
                    std::mem::swap(&mut ws.current, &mut ws.trial);
                    std::mem::swap(&mut ws.root_current, &mut ws.root_trial);
                    break lambda == 1.0 && n <= CHORD_CONTRACTION * norm(&r);
                }
                if !fresh {
                    // The kept Jacobian no longer serves: it is taken here afresh.
                    break false;
                }
                lambda *= 0.5;
                if lambda < 1e-6 {
                    // Stalled at rounding level: good enough when it is small.
                    return (norm(&r) < ACCEPTABLE).then_some((x, phi, ev));
                }
            };
            fresh = false;
            if !accepted && norm(&ev.r) >= TOLERANCE {
                ev = self.evaluate::<true>(
                    inc,
                    (x, phi),
                    Some(&ws.root_current),
                    &mut ws.current,
                    &mut ws.root_trial,
                );
                std::mem::swap(&mut ws.root_current, &mut ws.root_trial);
                jacobian = ev.jacobian;
                fresh = true;
            }
        }
        (norm(&ev.r) < ACCEPTABLE).then_some((x, phi, ev))
    }

    /// Advances the state to the inputs (x_in, θ_in) reached after `dt` \[s\], dividing the
    /// increment where the solve needs it. Err(why) leaves the state as it was.
    pub fn advance(
        &self,
        st: &mut ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
    ) -> Result<(), String> {
        self.advance_in(st, x_in, th_in, dt, &mut self.workspace())
            .map(|_| ())
    }

    /// [`Chain::advance`] with the caller's workspace (reused from step to step, it makes the step
    /// allocate nothing); returns F_in at the new state \[N\].
    pub fn advance_in(
        &self,
        st: &mut ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
        ws: &mut Workspace,
    ) -> Result<f64, String> {
        if !(x_in.is_finite() && th_in.is_finite() && dt.is_finite() && dt > 0.0) {
            return Err(format!(
                "transfer block: inputs x_in = {x_in} m, theta_in = {th_in} rad over dt = {dt} s \
                 must be finite (dt > 0)"
            ));
        }
        let mut next = ws.next.take().unwrap_or_else(|| st.clone());
        next.clone_from(st);
        let result = self.advance_inner(&mut next, x_in, th_in, dt, 0, ws);
        if result.is_ok() {
            std::mem::swap(st, &mut next);
        }
        ws.next = Some(next);
        result.map(|()| ws.f_in)
    }

    /// [`Chain::advance`] on a state the caller discards on Err (it may be partly advanced),
    /// `depth` halvings deep; F_in of the new state in `ws.f_in`.
    pub(super) fn advance_inner(
        &self,
        st: &mut ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
        depth: usize,
        ws: &mut Workspace,
    ) -> Result<(), String> {
        let n = self.elements.len();
        if ws.current.len() != n || ws.trial.len() != n || ws.root_current.len() != n {
            ws.current.resize(n, [0.0; 2]);
            ws.trial.resize(n, [0.0; 2]);
            ws.root_current.resize(n, 0.0);
            ws.root_trial.resize(n, 0.0);
        }
        if let Some((x, phi, ev)) = self.solve(st, x_in, th_in, dt, false, ws) {
            self.commit(st, x_in, th_in, x, phi, dt, &ev, ws);
            return Ok(());
        }
        if depth < MAX_HALVINGS {
            let (xm, tm) = (0.5 * (st.x_in + x_in), 0.5 * (st.theta_in + th_in));
            self.advance_inner(st, xm, tm, 0.5 * dt, depth + 1, ws)?;
            return self.advance_inner(st, x_in, th_in, 0.5 * dt, depth + 1, ws);
        }
        // The equilibrium ends here (a fold): the tip snaps to the next branch.
        match self.solve(st, x_in, th_in, dt, true, ws) {
            Some((x, phi, ev)) => {
                self.commit(st, x_in, th_in, x, phi, dt, &ev, ws);
                st.whipped = true;
                Ok(())
            }
            None => Err(format!(
                "transfer block: no quasi-static equilibrium at x_in = {x_in} m, theta_in = {th_in} rad"
            )),
        }
    }

    /// Takes the solved tip (x, φ) into the state: the friction states (`ws.current`, those of
    /// the solve's last evaluation `ev`), velocities, the dissipated energy (friction force times
    /// slip, the positive part) and the fold test.
    #[allow(clippy::too_many_arguments)]
    fn commit(
        &self,
        st: &mut ChainState,
        x_in: f64,
        th_in: f64,
        x: f64,
        phi: f64,
        dt: f64,
        ev: &Evaluation,
        ws: &mut Workspace,
    ) {
        let (dx, dphi) = (x - st.x_out, phi - st.theta_out);
        let work = (self.tip.force(x) - ev.f_in) * dx + ev.torque * dphi;
        st.friction_energy += work.max(0.0);
        st.v_out = dx / dt;
        st.omega_out = dphi / dt;
        st.x_in = x_in;
        st.theta_in = th_in;
        st.x_out = x;
        st.theta_out = phi;
        std::mem::swap(&mut st.sigma, &mut ws.current);
        ws.f_in = ev.f_in;
        // The equilibrium θ_in = φ + (T_p sin 2φ + T_c sin φ)/k_t folds where dθ_in/dφ ≤ 0.
        let slope = 1.0 + self.whipping_torque(phi).1 / self.torsional_stiffness;
        st.whipped |= slope <= 0.0;
    }

    /// F_in through the chain, M_in = k_t·(θ_in − θ_out), F_out of the tip load.
    pub fn forces(&self, st: &ChainState) -> Forces {
        let f_out = self.tip.force(st.x_out);
        self.forces_with(st, self.transmit(f_out, &st.sigma).t)
    }

    /// [`Chain::forces`] with F_in known (from [`Chain::advance_in`]).
    pub fn forces_with(&self, st: &ChainState, f_in: f64) -> Forces {
        Forces {
            f_in,
            m_in: self.torsional_stiffness * (st.theta_in - st.theta_out),
            f_out: self.tip.force(st.x_out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bend of R = 0.3 m, θ = π/2, μ = 0.2 without bending friction or static ratio.
    fn bend() -> BlockParams {
        BlockParams {
            bend_radius: 0.3,
            wrap_angle: std::f64::consts::FRAC_PI_2,
            mu: 0.2,
            wire_radius: 0.25e-3,
            axial_compliance: 2.6e-4,
            presliding_axial: 1e-5,
            presliding_circumferential: 1e-5,
            torsional_stiffness: 1.7e-3,
            friction_regularisation: f64::INFINITY,
            bending_friction: 0.0,
            static_ratio: 1.0,
            anisotropy_torque: 0.0,
            precurvature_torque: 0.0,
        }
    }

    fn spring() -> TipLoad {
        TipLoad {
            stiffness: 120.0,
            preload: 7.2,
        }
    }

    /// 10 mm pushed at 20 mm/s, then retracted.
    fn push_then_retract(t: f64) -> f64 {
        if t < 0.5 {
            0.02 * t
        } else {
            0.01 - 0.02 * (t - 0.5)
        }
    }

    /// Runs the chain on x_in(t), θ_in(t) at 1 ms to `t_end`, returning the state at each step.
    fn run(chain: &Chain, t_end: f64, input: impl Fn(f64) -> (f64, f64)) -> Vec<(f64, ChainState)> {
        let mut st = chain.initial_state();
        let n = (t_end / 1e-3).round() as usize;
        let mut out = Vec::with_capacity(n);
        for k in 1..=n {
            let t = k as f64 * 1e-3;
            let (x, th) = input(t);
            chain.advance(&mut st, x, th, 1e-3).unwrap();
            out.push((t, st.clone()));
        }
        out
    }

    #[test]
    fn steady_sliding_gives_the_capstan_ratio_both_ways() {
        let chain = Chain::new(vec![bend()], spring()).unwrap();
        let mu_theta = 0.2 * std::f64::consts::FRAC_PI_2;
        let states = run(&chain, 1.0, |t| (push_then_retract(t), 0.0));
        let f = |st: &ChainState| chain.forces(st);
        let (_, push) = &states[400];
        let (_, pull) = &states[900];
        let r_push = (f(push).f_in / f(push).f_out).ln();
        let r_pull = (f(pull).f_in / f(pull).f_out).ln();
        assert!((r_push + mu_theta).abs() < 1e-6, "pushing: {r_push}");
        assert!((r_pull - mu_theta).abs() < 1e-6, "retracting: {r_pull}");
    }

    #[test]
    fn rotation_reduces_the_axial_friction_by_zeta() {
        // v_a = 5 mm/s with v_c = r_o·ω = 2·v_a: σ_a = 1/√5 (Eq. 5.14), and the wall's tilt
        // cos ψ = 1/√(1 + μ²·σ_c²) on the normal force: ζ = σ_a·cos ψ.
        let chain = Chain::new(vec![bend()], spring()).unwrap();
        let omega = 2.0 * 5e-3 / 0.25e-3;
        let states = run(&chain, 1.0, |t| (5e-3 * t, omega * t));
        let (_, st) = states.last().unwrap();
        let f = chain.forces(st);
        let zeta = -(f.f_in / f.f_out).ln() / (0.2 * std::f64::consts::FRAC_PI_2);
        // The elements slide between the input's speed and the tip's (the unloading spring lets
        // the tip lag the input): ζ lies between Eq. 5.14 at the two velocity ratios.
        let eq_5_14 = |ratio: f64| {
            let n = 1.0f64.hypot(ratio);
            (1.0 / n) / (1.0 + 0.04 * (ratio / n).powi(2)).sqrt()
        };
        let tip = eq_5_14(0.25e-3 * st.omega_out / st.v_out);
        let input = eq_5_14(2.0);
        assert!((input - tip).abs() < 0.02, "tip {tip}, input {input}");
        assert!(
            zeta > tip.min(input) - 1e-4 && zeta < tip.max(input) + 1e-4,
            "zeta = {zeta}, Eq. 5.14: {tip} (tip), {input} (input)"
        );
    }

    #[test]
    fn the_wall_tilt_lowers_the_axial_friction_by_cos_psi() {
        // Steady combined sliding at v_c = v_a (σ_a = σ_c = 1/√2): ln(F_in/F_out) over that of
        // the same push without rotation is σ_a·cos ψ, cos ψ = 1/√(1 + μ²/2), so it falls with μ
        // as the full model's ζ does (docs/transfer_block.md, *Held-out accuracy*).
        let reduction = |mu: f64| {
            let chain = Chain::new(vec![BlockParams { mu, ..bend() }], spring()).unwrap();
            let omega = 5e-3 / 0.25e-3;
            let ratio = |turn: f64| {
                let states = run(&chain, 0.4, |t| (5e-3 * t, turn * omega * t));
                let f = chain.forces(&states.last().unwrap().1);
                (f.f_in / f.f_out).ln()
            };
            ratio(1.0) / ratio(0.0)
        };
        let cos_psi = |mu: f64| 1.0 / (1.0 + 0.5 * mu * mu).sqrt();
        let (low, high) = (reduction(0.1), reduction(0.35));
        // (the tip lags the input a little, as in the test above: σ_a a little below 1/√2)
        for (mu, r) in [(0.1, low), (0.35, high)] {
            let expected = std::f64::consts::FRAC_1_SQRT_2 * cos_psi(mu);
            assert!(
                (r - expected).abs() < 0.01,
                "mu {mu}: {r} against {expected}"
            );
        }
        // The lag cancels in the ratio of the two: without the tilt it would be 1.
        let expected = cos_psi(0.35) / cos_psi(0.1);
        assert!(
            (high / low - expected).abs() < 0.003,
            "{} against {expected}",
            high / low
        );
    }

    #[test]
    fn a_reversal_sticks_the_tip_over_the_backlash() {
        let chain = Chain::new(vec![bend()], spring()).unwrap();
        let states = run(&chain, 1.0, |t| (push_then_retract(t), 0.0));
        let (_, at_reversal) = &states[499];
        // The input travels back by C times the swing of the mean tension before the tip
        // follows: T̄ = F_out·(e^a − 1)/a goes from a = −μθ to a = +μθ.
        let f_out = chain.forces(at_reversal).f_out;
        let a = 0.2 * std::f64::consts::FRAC_PI_2;
        let growth = |a: f64| a.exp_m1() / a;
        let expected = 2.6e-4 * f_out * (growth(a) - growth(-a));
        let back = states
            .iter()
            .skip(500)
            .find(|(_, s)| at_reversal.x_out - s.x_out > 1e-4)
            .map(|(_, s)| at_reversal.x_in - s.x_in - 1e-4)
            .unwrap();
        assert!(
            back > 0.8 * expected && back < 1.1 * expected,
            "backlash {back} m, swing/K {expected} m"
        );
    }

    #[test]
    fn steady_rotation_needs_the_torque_mu_r_t_theta() {
        // Sliding round (σ_c = 1), the wall's tilt takes the normal force to T/R·cos ψ with
        // tan ψ = μ: M = μ·r_o·T·θ/√(1 + μ²).
        let chain = Chain::new(vec![bend()], spring()).unwrap();
        let states = run(&chain, 0.5, |t| (0.0, 40.0 * t));
        let (_, st) = states.last().unwrap();
        let f = chain.forces(st);
        let b = bend();
        let expected = b.mu * b.wire_radius * 7.2 * b.wrap_angle / (1.0 + b.mu * b.mu).sqrt();
        assert!(
            (f.m_in / expected - 1.0).abs() < 1e-3,
            "M_in {} vs {expected}",
            f.m_in
        );
        assert!(!st.whipped);
    }

    #[test]
    fn the_fold_sets_the_whip_flag_only_above_beta_one() {
        for (t_p, whips) in [(0.4 * 1.7e-3, false), (0.7 * 1.7e-3, true)] {
            let b = BlockParams {
                anisotropy_torque: t_p,
                ..bend()
            };
            let chain = Chain::new(vec![b], spring()).unwrap();
            assert_eq!(chain.stability_index() > 1.0, whips);
            let states = run(&chain, 1.0, |t| (0.0, std::f64::consts::TAU * t));
            let (_, st) = states.last().unwrap();
            assert_eq!(st.whipped, whips, "beta = {}", chain.stability_index());
        }
    }

    #[test]
    fn a_creeping_element_slides_by_the_regularised_law() {
        // Steady slip at v: |σ| → tanh(c_v·v) along the slip, whatever the presliding lengths.
        let (c_v, dt, d) = (1e3, 1e-3, [3e-5, 7e-4]);
        for v in [2e-4, 1e-3, 5e-3] {
            let mut s = [0.0, 0.0];
            for _ in 0..20_000 {
                let trial = [s[0] + v * 0.6 * dt / d[0], s[1] + v * 0.8 * dt / d[1]];
                s = creep_return(
                    trial,
                    d,
                    [dt / (c_v * d[0]), dt / (c_v * d[1])],
                    f64::NAN,
                    true,
                )
                .0;
            }
            let n = s[0].hypot(s[1]);
            assert!((n - (c_v * v).tanh()).abs() < 1e-9, "v {v}: |sigma| {n}");
            assert!((s[0] / n - 0.6).abs() < 1e-9, "direction {s:?}");
        }
    }

    /// A bend that creeps (c_v = 1e3 s/m) and rolls (δ_c = 4e-4 m), with bending friction, a
    /// static ratio and whipping torques: every term of the residual.
    fn creeping_bend() -> BlockParams {
        BlockParams {
            presliding_axial: 3e-5,
            presliding_circumferential: 4e-4,
            friction_regularisation: 1e3,
            bending_friction: 0.05,
            static_ratio: 0.998,
            anisotropy_torque: 2e-4,
            precurvature_torque: 3e-4,
            ..bend()
        }
    }

    /// Largest difference of the analytic Jacobian from central differences of the residual,
    /// each entry against its own size (floored), at points (x, φ) about the predictor.
    #[allow(clippy::needless_range_loop)]
    fn jacobian_error(chain: &Chain, st: &ChainState, x_in: f64, th_in: f64) -> f64 {
        let dt = 1e-3;
        let n = chain.element_count();
        let mut buf = vec![[0.0; 2]; n];
        let (mut roots, mut scratch) = (vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for (ox, op) in [(0.0, 0.0), (2e-6, -1e-3), (-3e-6, 2e-3)] {
            let x = st.x_out + (x_in - st.x_in) + ox;
            let phi = st.theta_out + (th_in - st.theta_in) + op;
            let inc = Increment {
                st,
                x_in,
                th_in,
                dt,
            };
            let ev = chain.evaluate::<true>(&inc, (x, phi), None, &mut buf, &mut roots);
            // Without the Jacobian the residual and the friction states are the same.
            let mut states = vec![[0.0; 2]; n];
            let bare = chain.evaluate::<false>(&inc, (x, phi), None, &mut states, &mut scratch);
            assert_eq!((bare.r, bare.f_in, &states), (ev.r, ev.f_in, &buf));
            let (hx, hp) = (1e-10, 1e-8);
            // The differences start the creep roots from those at (x, φ), as the Newton
            // iteration's later evaluations do: the residual must not depend on the start.
            let mut r = |x: f64, p: f64, buf: &mut Vec<[f64; 2]>| {
                chain
                    .evaluate::<false>(&inc, (x, p), Some(&roots), buf, &mut scratch)
                    .r
            };
            let (xp, xm) = (r(x + hx, phi, &mut buf), r(x - hx, phi, &mut buf));
            let (pp, pm) = (r(x, phi + hp, &mut buf), r(x, phi - hp, &mut buf));
            let fd = [
                [(xp[0] - xm[0]) / (2.0 * hx), (pp[0] - pm[0]) / (2.0 * hp)],
                [(xp[1] - xm[1]) / (2.0 * hx), (pp[1] - pm[1]) / (2.0 * hp)],
            ];
            // Each entry against its own size, with a floor of 1e-4 of its row's largest (the
            // rows are in m and rad, the columns per m and per rad; the differences' rounding).
            for i in 0..2 {
                let row = fd[i][0].abs().max(fd[i][1].abs());
                for j in 0..2 {
                    let e = (ev.jacobian[i][j] - fd[i][j]).abs() / (fd[i][j].abs() + 1e-4 * row);
                    worst = worst.max(e);
                }
            }
        }
        worst
    }

    #[test]
    fn the_analytic_jacobian_is_the_residuals_derivative() {
        // Creeping elements in combined motion (both components of σ, tanh unsaturated near the
        // reversal), in steady sliding (|σ_a| = 1, tanh x = 1) and Coulomb elements.
        let creeping = Chain::new(vec![creeping_bend(), creeping_bend()], spring()).unwrap();
        let coulomb = Chain::new(vec![bend()], spring()).unwrap();
        let combined = |t: f64| (push_then_retract(t), 30.0 * t);
        for (chain, input, ends) in [
            (&creeping, combined as fn(f64) -> (f64, f64), [0.3, 0.505]),
            (&creeping, |t| (push_then_retract(t), 0.0), [0.3, 0.502]),
            (&coulomb, combined, [0.3, 0.52]),
        ] {
            for end in ends {
                let states = run(chain, end, input);
                let (t, st) = states.last().unwrap();
                let (x_in, th_in) = input(t + 1e-3);
                let e = jacobian_error(chain, st, x_in, th_in);
                assert!(e < 1e-5, "t = {t}: Jacobian off by {e} (relative)");
            }
        }
    }

    #[test]
    fn the_creep_return_s_derivative_and_its_sliding_shortcut() {
        // tanh rounds to 1 from TANH_IS_ONE on, so the shortcut returns what tanh would give.
        assert_eq!(TANH_IS_ONE.tanh(), 1.0);
        let (c_v, dt, d) = (1e3, 1e-3, [3e-5, 4e-4]);
        // Sliding axially (the one-dimensional root above TANH_IS_ONE): σ = σ_trial/|σ_trial|.
        let (s, _, _) = creep_return(
            [1.8, 0.0],
            d,
            [dt / (c_v * d[0]), dt / (c_v * d[1])],
            f64::NAN,
            true,
        );
        assert_eq!(s, [1.0, 0.0]);
        let (s, _, _) = creep_return(
            [-1.8, 0.0],
            d,
            [dt / (c_v * d[0]), dt / (c_v * d[1])],
            f64::NAN,
            true,
        );
        assert_eq!(s, [-1.0, 0.0]);
        // ∂σ/∂σ_trial against central differences: below and above saturation, one and two
        // directions.
        for trial in [
            [0.3, 0.0],
            [0.9, 0.2],
            [1.05, -0.4],
            [1.8, 0.0],
            [1.8, 1e-3],
            [-2.5, 0.7],
            [0.0, 0.8],
        ] {
            let (_, jac, _) = creep_return(
                trial,
                d,
                [dt / (c_v * d[0]), dt / (c_v * d[1])],
                f64::NAN,
                true,
            );
            for j in 0..2 {
                let h = 1e-7;
                let (mut tp, mut tm) = (trial, trial);
                tp[j] += h;
                tm[j] -= h;
                let (sp, _, _) = creep_return(
                    tp,
                    d,
                    [dt / (c_v * d[0]), dt / (c_v * d[1])],
                    f64::NAN,
                    true,
                );
                let (sm, _, _) = creep_return(
                    tm,
                    d,
                    [dt / (c_v * d[0]), dt / (c_v * d[1])],
                    f64::NAN,
                    true,
                );
                for i in 0..2 {
                    let fd = (sp[i] - sm[i]) / (2.0 * h);
                    assert!(
                        (jac[i][j] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "trial {trial:?}: d sigma_{i}/d trial_{j} = {} against {fd}",
                        jac[i][j]
                    );
                }
            }
        }
    }

    #[test]
    fn a_warm_started_creep_return_equals_the_cold_one() {
        // The Newton iteration's later evaluations start each root from the previous
        // evaluation's: from below, above and far above the root, in one and two directions
        // (in the transition, creeping and sliding), σ, its derivative and the root are the cold
        // start's to rounding.
        let (c_v, dt, d) = (1e3, 1e-3, [3e-5, 4e-4]);
        let a = [dt / (c_v * d[0]), dt / (c_v * d[1])];
        for trial in [
            [0.3, 0.0],
            [0.0, 0.8],
            [0.0, 1.3],
            [0.9, 0.2],
            [1.05, -0.4],
            [1.8, 1e-3],
            [-2.5, 0.7],
        ] {
            let (s0, j0, x0) = creep_return(trial, d, a, f64::NAN, true);
            assert!(x0 > 0.0 && x0.is_finite(), "trial {trial:?}: root {x0}");
            for guess in [
                0.5 * x0,
                x0 * (1.0 - 1e-4),
                x0 * (1.0 + 1e-4),
                2.0 * x0,
                30.0,
            ] {
                let (s, j, x) = creep_return(trial, d, a, guess, true);
                let close = |p: f64, q: f64| (p - q).abs() <= 1e-12 * (1.0 + q.abs());
                assert!(
                    close(x, x0),
                    "trial {trial:?} from {guess}: root {x} against {x0}"
                );
                for i in 0..2 {
                    assert!(
                        close(s[i], s0[i]),
                        "trial {trial:?} from {guess}: {s:?} against {s0:?}"
                    );
                    for k in 0..2 {
                        assert!(
                            close(j[i][k], j0[i][k]),
                            "trial {trial:?} from {guess}: {j:?} against {j0:?}"
                        );
                    }
                }
            }
        }
        // The last Halley step's tanh by its Taylor series: the library's to two ulp.
        for (x, step) in [(0.3, 1e-7), (2.0, -1.5e-6), (8.0, 7e-6)] {
            let (mut xs, mut t) = (x, f64::tanh(x));
            assert!(settled(&mut xs, &mut t, x + step));
            assert!(
                (t - (x + step).tanh()).abs() <= 2.0 * f64::EPSILON,
                "x {x}: {t}"
            );
        }
        let (mut xs, mut t) = (1.0, f64::tanh(1.0));
        assert!(!settled(&mut xs, &mut t, 1.01));
        assert_eq!(t, tanh(1.01));
    }

    #[test]
    fn the_capstan_factors_hold_their_digits_on_both_sides_of_the_series() {
        for a in [
            0.0, 1e-9, -1e-7, 5e-4, -9.99e-4, 1e-3, -1.001e-3, 0.02, -0.19, 0.2499, -0.2501, -0.3,
            0.7,
        ] {
            let c = Capstan::of(a);
            // References from expm1, and the slope (e^a − (e^a − 1)/a)/a = (a·e^a − expm1 a)/a²
            // by central differences of expm1(a)/a.
            let growth = if a == 0.0 { 1.0 } else { a.exp_m1() / a };
            let g = |x: f64| if x == 0.0 { 1.0 } else { x.exp_m1() / x };
            let h = 1e-5;
            let slope = (g(a + h) - g(a - h)) / (2.0 * h);
            assert!(
                (c.exp - a.exp()).abs() < 2e-16 * a.exp(),
                "a {a}: exp {}",
                c.exp
            );
            // The series below CAPSTAN_SERIES to rounding; (e^a − 1)/a above it loses the
            // digits of the difference, ε/|a| at most.
            let tol = if a.abs() < CAPSTAN_SERIES {
                4e-16
            } else {
                4e-16 + f64::EPSILON / a.abs()
            };
            assert!(
                (c.growth - growth).abs() < tol * growth,
                "a {a}: growth {} against {growth}",
                c.growth
            );
            assert!(
                (c.growth_slope - slope).abs() < 1e-9,
                "a {a}: slope {} against {slope}",
                c.growth_slope
            );
        }
    }

    #[test]
    fn the_creep_return_s_tanh_is_the_library_s_to_a_few_ulp() {
        // The three branches and the switches between them, up to where tanh rounds to 1, and
        // densely about the first switch.
        let mut worst = 0.0f64;
        let grid = (0..=20_000)
            .map(|i| TANH_IS_ONE * i as f64 / 20_000.0)
            .chain((0..=20_000).map(|i| 2.0 * TANH_BY_EXP * i as f64 / 20_000.0));
        for x in grid {
            let (ours, lib) = (tanh(x), x.tanh());
            if lib > 0.0 {
                worst = worst.max((ours - lib).abs() / lib);
            } else {
                assert_eq!(ours, 0.0);
            }
        }
        assert!(
            worst < 4.0 * f64::EPSILON,
            "largest relative difference {worst:e}"
        );
        assert_eq!(
            tanh(TANH_BY_EXP),
            1.0 - 2.0 / ((2.0 * TANH_BY_EXP).exp() + 1.0)
        );
    }

    #[test]
    fn a_failed_step_leaves_the_state_and_the_workspace_usable() {
        let chain = Chain::new(vec![creeping_bend()], spring()).unwrap();
        let mut ws = chain.workspace();
        let mut st = chain.initial_state();
        for k in 1..=50 {
            chain
                .advance_in(&mut st, 1e-4 * k as f64, 0.0, 1e-3, &mut ws)
                .unwrap();
        }
        let before = st.clone();
        assert!(chain
            .advance_in(&mut st, f64::NAN, 0.0, 1e-3, &mut ws)
            .is_err());
        assert_eq!(st, before);
        // The same step from the same state, with this workspace and a fresh one, bit for bit.
        let mut other = before.clone();
        let f_a = chain
            .advance_in(&mut st, 5.1e-3, 0.01, 1e-3, &mut ws)
            .unwrap();
        let f_b = chain
            .advance_in(&mut other, 5.1e-3, 0.01, 1e-3, &mut chain.workspace())
            .unwrap();
        assert_eq!(st, other);
        assert_eq!(f_a, f_b);
        assert_eq!(f_a, chain.forces(&st).f_in);
    }

    #[test]
    fn validate_states_the_constraint() {
        let b = BlockParams {
            axial_compliance: 0.0,
            ..bend()
        };
        let e = b.validate().unwrap_err();
        assert_eq!(
            e,
            "transfer block: axial_compliance = 0 m/N must be finite and > 0"
        );
        let b = BlockParams {
            wrap_angle: 7.0,
            ..bend()
        };
        assert_eq!(
            b.validate().unwrap_err(),
            "transfer block: wrap_angle = 7 rad must be in (0, 2*pi]"
        );
        assert!(Chain::new(vec![], spring()).is_err());
    }

    #[test]
    fn a_turning_bend_s_repeated_creep_returns_are_the_computed_ones() {
        // Turned from rest, the elements of each bend stay in one state, and an evaluation
        // without an axial increment takes their creep returns from the bend's first: the
        // residual, its Jacobian, F_in and the states must be those of every return computed.
        let chain = Chain::new(vec![creeping_bend(), bend()], spring()).unwrap();
        let states = run(&chain, 0.05, |t| (0.0, 0.8 * t));
        let (_, st) = states.last().unwrap();
        assert!(
            st.sigma[0] == st.sigma[3] && st.sigma[0][1] != 0.0,
            "{:?}",
            st.sigma
        );
        let n = chain.element_count();
        let (x, phi, dt) = (st.x_out, st.theta_out + 3e-4, 1e-3);
        let th_in = st.theta_in + 1e-3;
        let (mut sigma, mut roots) = (vec![[0.0; 2]; n], vec![0.0; n]);
        let ev = chain.evaluate::<true>(
            &Increment {
                st,
                x_in: st.x_in,
                th_in,
                dt,
            },
            (x, phi),
            None,
            &mut sigma,
            &mut roots,
        );
        // The same loop with every return computed.
        let mut run = Running::at_tip(chain.tip.force(x), [-chain.tip.stiffness, 0.0]);
        let mut each = vec![[0.0; 2]; n];
        for (i, e) in chain.elements.iter().enumerate().rev() {
            let d = e.presliding;
            let old = st.sigma[i];
            let trial = [old[0], old[1] + e.wire_radius * (phi - st.theta_out) / d[1]];
            let a = [dt * e.creep_rate[0], dt * e.creep_rate[1]];
            let (s, j, _) = creep_return(trial, d, a, f64::NAN, true);
            let [tx, tp] = e.trial_slope;
            let ds = [[j[0][0] * tx, j[0][1] * tp], [j[1][0] * tx, j[1][1] * tp]];
            each[i] = s;
            e.pass::<true>(s, ds, &mut run);
        }
        assert_eq!(sigma, each);
        assert_eq!(ev.f_in, run.t);
        assert_eq!(ev.torque, run.torque);
        assert_eq!(
            ev.jacobian[1][1],
            (-chain.torsional_stiffness - run.dtorque[1] - chain.whipping_torque(phi).1)
                / chain.torsional_stiffness
        );
        assert_eq!(ev.jacobian[0][1], -run.dpath[1]);
    }

    #[test]
    fn a_chain_of_two_bends_multiplies_the_capstan() {
        let chain = Chain::new(vec![bend(), bend()], spring()).unwrap();
        let states = run(&chain, 0.4, |t| (-0.02 * t, 0.0));
        let (_, st) = states.last().unwrap();
        let f = chain.forces(st);
        let r = (f.f_in / f.f_out).ln();
        assert!(
            (r - 2.0 * 0.2 * std::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "{r}"
        );
    }
}
