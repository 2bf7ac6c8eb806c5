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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
}

/// Maxwell-slip elements along each arc: a reversal starts at the proximal end and runs toward
/// the tip, so the proximal elements turn their friction before the distal ones.
pub const ELEMENTS_PER_BEND: usize = 4;

/// One element: a share of its bend's arc, and where it sits in the chain's compliance.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Element {
    block: usize,
    /// Its share of the arc (1/[`ELEMENTS_PER_BEND`]).
    share: f64,
    /// w ∈ (0, 1): the element slides by (1 − w)·Δx_in + w·Δx_out, w the compliance of the chain
    /// between the proximal end and the element's middle over the chain's total.
    weight: f64,
    /// Its share of the static ratio, g^share.
    ratio: f64,
}

/// Largest sub-step of the quasi-static solve \[s\]: a longer communication step is divided.
pub const MAX_SUBSTEP: f64 = 1e-3;
/// The Newton iteration's tolerance on both residuals (\[m\] and \[rad\]), and what it accepts
/// where the line search stalls at rounding level.
const TOLERANCE: f64 = 1e-12;
const ACCEPTABLE: f64 = 1e-10;
/// Newton iterations per solve before the increment is halved.
const MAX_ITERATIONS: usize = 40;
/// Halvings of an increment before the solve looks for the branch a fold jumps to.
const MAX_HALVINGS: usize = 12;
/// Tip angles tried beyond the current one for that branch, and their spacing \[rad\].
const SNAP_GUESSES: usize = 32;
const SNAP_SPACING: f64 = 0.2;

/// What the chain transmits for a tension leaving it and the friction states.
struct Transmitted {
    /// F_in \[N\].
    f_in: f64,
    /// Σ M_f,i·σ_c,i \[N·m\].
    torque: f64,
    /// Σ C_i·T̄_i \[m\].
    path: f64,
}

/// The friction state after a step of `dt` \[s\] from the elastic predictor `trial`, for the
/// presliding lengths `d` = (δ_a, δ_c) \[m\] and the full model's regularised friction μ·N·tanh(c_v·v)
/// (Eq. 4.17, `c_v` \[s/m\]): the element creeps with the slip velocity v = atanh(|σ|)/c_v along σ,
/// by implicit Euler σ_i = σ_trial,i − λ·σ_i/(|σ|·δ_i), λ = |v|·dt the creep of the step.
/// With x = c_v·λ/dt, |σ| = tanh x and σ_i = σ_trial,i·tanh x/(tanh x + a_i·x), a_i =
/// dt/(c_v·δ_i), so x is the root of H(x) = Σ σ_trial,i²/(tanh x + a_i·x)² − 1, decreasing in x:
/// Newton from the one-dimensional root (tanh x + a·x = |σ_trial|, concave, reached from below),
/// kept inside a bracket. Sliding at speed v gives |σ| = tanh(c_v·v), the full model's law;
/// c_v → ∞ the Coulomb return onto |σ| = 1.
fn creep_return(trial: [f64; 2], d: [f64; 2], dt: f64, c_v: f64) -> [f64; 2] {
    let a = [dt / (c_v * d[0]), dt / (c_v * d[1])];
    if !(a[0] > 0.0 && a[1] > 0.0 && a[0].is_finite() && a[1].is_finite()) {
        return coulomb_return(trial, d);
    }
    let q = [trial[0] * trial[0], trial[1] * trial[1]];
    let n2 = q[0] + q[1];
    if n2 == 0.0 {
        return trial;
    }
    let nt = n2.sqrt();
    // The one-dimensional root with the share-weighted a: tanh x + a·x = |σ_trial|.
    let a1 = (q[0] * a[0] + q[1] * a[1]) / n2;
    // Both starts are below the root (tanh x ≤ x, tanh x < 1): Newton on the concave function
    // climbs to it from below.
    let mut x = (nt / (1.0 + a1)).max((nt - 1.0) / a1);
    for _ in 0..12 {
        let t = x.tanh();
        let h = t + a1 * x - nt;
        x -= h / (1.0 - t * t + a1);
        if h.abs() < 1e-14 * nt {
            break;
        }
    }
    if q[0] == 0.0 || q[1] == 0.0 {
        // One direction: that root is the return.
        let t = x.tanh();
        return [trial[0] * t / (t + a1 * x), trial[1] * t / (t + a1 * x)];
    }
    // The root of H lies in (0, |σ_trial|/a_min].
    let (mut lo, mut hi) = (0.0, nt / a[0].min(a[1]));
    let h_of = |x: f64| -> (f64, f64) {
        let t = x.tanh();
        let dt_dx = 1.0 - t * t;
        let (mut h, mut dh) = (-1.0, 0.0);
        for i in 0..2 {
            let g = t + a[i] * x;
            let w = q[i] / (g * g);
            h += w;
            dh -= 2.0 * w * (dt_dx + a[i]) / g;
        }
        (h, dh)
    };
    x = x.clamp(lo, hi);
    for _ in 0..40 {
        let (h, dh) = h_of(x);
        if h.abs() < 1e-13 {
            break;
        }
        if h > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let xn = x - h / dh;
        x = if dh < 0.0 && xn > lo && xn < hi {
            xn
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo < 1e-15 * hi {
            break;
        }
    }
    let t = x.tanh();
    let s = [trial[0] * t / (t + a[0] * x), trial[1] * t / (t + a[1] * x)];
    // Rounding: inside the unit disc.
    let n = s[0].hypot(s[1]).max(1.0);
    [s[0] / n, s[1] / n]
}

/// The Coulomb return: the elastic predictor `trial` inside the unit disc, else returned onto it
/// along the physical slip (σ_i = σ_trial,i/(1 + λ/δ_i), λ ≥ 0 the plastic slip \[m\]).
fn coulomb_return(trial: [f64; 2], d: [f64; 2]) -> [f64; 2] {
    if trial[0].hypot(trial[1]) <= 1.0 {
        return trial;
    }
    if trial[0] == 0.0 || trial[1] == 0.0 {
        // Sliding along one direction only: the return is a clamp.
        return [trial[0].clamp(-1.0, 1.0), trial[1].clamp(-1.0, 1.0)];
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
    let sig = [
        trial[0] / (1.0 + lambda / d[0]),
        trial[1] / (1.0 + lambda / d[1]),
    ];
    // Rounding: back onto the unit disc.
    let n = sig[0].hypot(sig[1]).max(1.0);
    [sig[0] / n, sig[1] / n]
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
        for (i, b) in blocks.iter().enumerate() {
            for _ in 0..ELEMENTS_PER_BEND {
                let c = b.axial_compliance * share;
                elements.push(Element {
                    block: i,
                    share,
                    weight: (before + 0.5 * c) / total,
                    ratio: b.static_ratio.powf(share),
                });
                before += c;
            }
        }
        let mut chain = Chain {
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

    /// The stability index of the chain: β = Σ(2T_p + T_c)/k_t with the chain's k_t.
    pub fn stability_index(&self) -> f64 {
        self.blocks
            .iter()
            .map(|b| 2.0 * b.anisotropy_torque + b.precurvature_torque)
            .sum::<f64>()
            / self.torsional_stiffness
    }

    /// The chain from the tip back, for `f_tip` leaving it: each element of a share ε of its
    /// bend, T_prox = g^ε·T_dist·e^{a} − ε·F_b·σ_a with a = −μ·εθ·σ_a (Eq. 4.22 with the friction
    /// state), its mean tension T̄ = g^ε·T_dist·(e^{a} − 1)/a − ε·F_b·σ_a/2, its torque
    /// μ·r_o·(T̄·εθ + ε·F_b/μ)·σ_c, its path ε·C·T̄.
    fn transmit(&self, f_tip: f64, sigma: &[[f64; 2]]) -> Transmitted {
        let mut t = f_tip;
        let (mut torque, mut path) = (0.0, 0.0);
        for (e, s) in self.elements.iter().zip(sigma).rev() {
            let b = &self.blocks[e.block];
            let wrap = b.wrap_angle * e.share;
            let a = -b.mu * wrap * s[0];
            let ea = a.exp();
            // (e^a − 1)/a, by its series where the difference would lose digits.
            let growth = if a.abs() < 1e-3 {
                1.0 + a * (0.5 + a / 6.0)
            } else {
                (ea - 1.0) / a
            };
            let g = e.ratio;
            let f_b = b.bending_friction * e.share;
            let mean = g * t * growth - 0.5 * f_b * s[0];
            let t_prox = g * t * ea - f_b * s[0];
            let normal = mean.max(0.0) * wrap + if b.mu > 0.0 { f_b / b.mu } else { 0.0 };
            torque += b.mu * b.wire_radius * normal * s[1];
            path += b.axial_compliance * e.share * mean;
            t = t_prox;
        }
        Transmitted {
            f_in: t,
            torque,
            path,
        }
    }

    /// The Maxwell-slip update of every element's friction state for the input's increment
    /// `dx_in` and the tip's slip (dx, dφ): the element slides by du = (1 − w)·dx_in + w·dx; an
    /// elastic predictor σ + q with q = (du/δ_a, r_o·dφ/δ_c), less the creep over `dt` \[s\]
    /// ([`creep_return`]; the Coulomb return onto |σ| ≤ 1 for c_v = ∞). In sliding the friction
    /// so points along the slip velocity: σ_a = v_a/√(v_a² + v_c²), the ζ of Eq. 5.14.
    /// Circumferentially the elastic part is the wire rolling up the tube wall before it slides.
    #[allow(clippy::too_many_arguments)]
    fn updated_sigma(
        &self,
        old: &[[f64; 2]],
        dx_in: f64,
        dx: f64,
        dphi: f64,
        dt: f64,
        out: &mut Vec<[f64; 2]>,
    ) {
        out.clear();
        for (e, s) in self.elements.iter().zip(old) {
            let b = &self.blocks[e.block];
            let du = (1.0 - e.weight) * dx_in + e.weight * dx;
            let d = [b.presliding_axial, b.presliding_circumferential];
            let trial = [s[0] + du / d[0], s[1] + b.wire_radius * dphi / d[1]];
            out.push(creep_return(trial, d, dt, b.friction_regularisation));
        }
    }

    /// The residuals of the axial (path) and torsional balance at tip (x, φ) for inputs
    /// (x_in, θ_in) from the state `st`: x − x_in − (ΣC_i·T̄_i − its value at
    /// rest) \[m\] and (k_t·(θ_in − φ) − friction − T_p·sin 2φ − T_c·sin φ)/k_t \[rad\].
    #[allow(clippy::too_many_arguments)]
    fn residual(
        &self,
        st: &ChainState,
        x_in: f64,
        th_in: f64,
        x: f64,
        phi: f64,
        dt: f64,
        buf: &mut Vec<[f64; 2]>,
    ) -> [f64; 2] {
        self.updated_sigma(
            &st.sigma,
            x_in - st.x_in,
            x - st.x_out,
            phi - st.theta_out,
            dt,
            buf,
        );
        let tr = self.transmit(self.tip.force(x), buf);
        let m_el = self.torsional_stiffness * (th_in - phi);
        let m_geo: f64 = self
            .blocks
            .iter()
            .map(|b| b.anisotropy_torque * (2.0 * phi).sin() + b.precurvature_torque * phi.sin())
            .sum();
        [
            x - x_in - (tr.path - self.path_ref),
            (m_el - tr.torque - m_geo) / self.torsional_stiffness,
        ]
    }

    /// Solves one increment of the inputs by damped Newton; None when it does not converge.
    /// Starting from the rigid guess (the tip follows the input's increment), or, with `snap`,
    /// from tip angles beyond the current one toward the input's (the branch a folded
    /// equilibrium jumps to).
    fn solve(
        &self,
        st: &ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
        snap: bool,
    ) -> Option<(f64, f64)> {
        let x0 = st.x_out + (x_in - st.x_in);
        if !snap {
            // The predictor: the tip follows the input's increments (sliding), else it stays.
            let phi_p = st.theta_out + (th_in - st.theta_in);
            return self
                .newton(st, x_in, th_in, dt, x0, phi_p)
                .or_else(|| self.newton(st, x_in, th_in, dt, st.x_out, st.theta_out));
        }
        let dir = if th_in >= st.theta_out { 1.0 } else { -1.0 };
        (1..=SNAP_GUESSES).find_map(|j| {
            let phi0 = st.theta_out + dir * SNAP_SPACING * j as f64;
            self.newton(st, x_in, th_in, dt, x0, phi0)
        })
    }

    /// Damped Newton from (x0, φ0) with a finite-difference Jacobian.
    #[allow(clippy::too_many_arguments)]
    fn newton(
        &self,
        st: &ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
        x0: f64,
        phi0: f64,
    ) -> Option<(f64, f64)> {
        let mut buf = Vec::with_capacity(self.elements.len());
        let (mut x, mut phi) = (x0, phi0);
        let mut r = self.residual(st, x_in, th_in, x, phi, dt, &mut buf);
        let norm = |r: &[f64; 2]| r[0].abs().max(r[1].abs());
        // The Jacobian is kept while full steps succeed (the chord method: the creeping
        // elements make the residual smooth) and evaluated afresh where a step must be damped.
        let mut jac: Option<[[f64; 2]; 2]> = None;
        for _ in 0..MAX_ITERATIONS {
            if norm(&r) < TOLERANCE {
                return Some((x, phi));
            }
            let fresh = jac.is_none();
            let j = match jac {
                Some(j) => j,
                None => {
                    let hx = 1e-9 * (1.0 + x.abs());
                    let hp = 1e-9 * (1.0 + phi.abs());
                    let rx = self.residual(st, x_in, th_in, x + hx, phi, dt, &mut buf);
                    let rp = self.residual(st, x_in, th_in, x, phi + hp, dt, &mut buf);
                    [
                        [(rx[0] - r[0]) / hx, (rp[0] - r[0]) / hp],
                        [(rx[1] - r[1]) / hx, (rp[1] - r[1]) / hp],
                    ]
                }
            };
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !(det.is_finite() && det.abs() > 1e-300) {
                return None;
            }
            jac = Some(j);
            let dx = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dp = -(j[0][0] * r[1] - j[1][0] * r[0]) / det;
            let mut lambda = 1.0;
            loop {
                let (xt, pt) = (x + lambda * dx, phi + lambda * dp);
                let rt = self.residual(st, x_in, th_in, xt, pt, dt, &mut buf);
                if norm(&rt).is_finite() && norm(&rt) < (1.0 - 0.25 * lambda) * norm(&r) {
                    (x, phi, r) = (xt, pt, rt);
                    if lambda < 1.0 {
                        jac = None;
                    }
                    break;
                }
                if !fresh {
                    // An old Jacobian that does not descend: evaluate it afresh.
                    jac = None;
                    break;
                }
                lambda *= 0.5;
                if lambda < 1e-6 {
                    // Stalled at rounding level: good enough when it is small.
                    return (norm(&r) < ACCEPTABLE).then_some((x, phi));
                }
            }
        }
        (norm(&r) < ACCEPTABLE).then_some((x, phi))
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
        let mut next = st.clone();
        self.advance_inner(&mut next, x_in, th_in, dt, 0)?;
        *st = next;
        Ok(())
    }

    /// [`Chain::advance`] on a state the caller discards on Err (it may be partly advanced),
    /// `depth` halvings deep.
    pub(super) fn advance_inner(
        &self,
        st: &mut ChainState,
        x_in: f64,
        th_in: f64,
        dt: f64,
        depth: usize,
    ) -> Result<(), String> {
        if let Some((x, phi)) = self.solve(st, x_in, th_in, dt, false) {
            self.commit(st, x_in, th_in, x, phi, dt);
            return Ok(());
        }
        if depth < MAX_HALVINGS {
            let (xm, tm) = (0.5 * (st.x_in + x_in), 0.5 * (st.theta_in + th_in));
            self.advance_inner(st, xm, tm, 0.5 * dt, depth + 1)?;
            return self.advance_inner(st, x_in, th_in, 0.5 * dt, depth + 1);
        }
        // The equilibrium ends here (a fold): the tip snaps to the next branch.
        match self.solve(st, x_in, th_in, dt, true) {
            Some((x, phi)) => {
                self.commit(st, x_in, th_in, x, phi, dt);
                st.whipped = true;
                Ok(())
            }
            None => Err(format!(
                "transfer block: no quasi-static equilibrium at x_in = {x_in} m, theta_in = {th_in} rad"
            )),
        }
    }

    /// Takes the solved tip (x, φ) into the state: the friction states, velocities, the dissipated
    /// energy (friction force times slip, the positive part) and the fold test.
    fn commit(&self, st: &mut ChainState, x_in: f64, th_in: f64, x: f64, phi: f64, dt: f64) {
        let (dx, dphi) = (x - st.x_out, phi - st.theta_out);
        let mut sigma = Vec::with_capacity(self.elements.len());
        self.updated_sigma(&st.sigma, x_in - st.x_in, dx, dphi, dt, &mut sigma);
        let tr = self.transmit(self.tip.force(x), &sigma);
        let work = (self.tip.force(x) - tr.f_in) * dx + tr.torque * dphi;
        st.friction_energy += work.max(0.0);
        st.v_out = dx / dt;
        st.omega_out = dphi / dt;
        st.x_in = x_in;
        st.theta_in = th_in;
        st.x_out = x;
        st.theta_out = phi;
        st.sigma = sigma;
        // The equilibrium θ_in = φ + (T_p sin 2φ + T_c sin φ)/k_t folds where dθ_in/dφ ≤ 0.
        let slope: f64 = 1.0
            + self
                .blocks
                .iter()
                .map(|b| {
                    2.0 * b.anisotropy_torque * (2.0 * phi).cos()
                        + b.precurvature_torque * phi.cos()
                })
                .sum::<f64>()
                / self.torsional_stiffness;
        st.whipped |= slope <= 0.0;
    }

    /// F_in through the chain, M_in = k_t·(θ_in − θ_out), F_out of the tip load.
    pub fn forces(&self, st: &ChainState) -> Forces {
        let f_out = self.tip.force(st.x_out);
        Forces {
            f_in: self.transmit(f_out, &st.sigma).f_in,
            m_in: self.torsional_stiffness * (st.theta_in - st.theta_out),
            f_out,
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
        // v_a = 5 mm/s with v_c = r_o·ω = 2·v_a: ζ = 1/√5 (Eq. 5.14).
        let chain = Chain::new(vec![bend()], spring()).unwrap();
        let omega = 2.0 * 5e-3 / 0.25e-3;
        let states = run(&chain, 1.0, |t| (5e-3 * t, omega * t));
        let (_, st) = states.last().unwrap();
        let f = chain.forces(st);
        let zeta = -(f.f_in / f.f_out).ln() / (0.2 * std::f64::consts::FRAC_PI_2);
        // The elements slide between the input's speed and the tip's (the unloading spring lets
        // the tip lag the input): ζ lies between Eq. 5.14 at the two velocity ratios.
        let eq_5_14 = |ratio: f64| 1.0 / (1.0 + ratio * ratio).sqrt();
        let tip = eq_5_14(0.25e-3 * st.omega_out / st.v_out);
        let input = eq_5_14(2.0);
        assert!((input - tip).abs() < 0.02, "tip {tip}, input {input}");
        assert!(
            zeta > tip.min(input) - 1e-4 && zeta < tip.max(input) + 1e-4,
            "zeta = {zeta}, Eq. 5.14: {tip} (tip), {input} (input)"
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
        let chain = Chain::new(vec![bend()], spring()).unwrap();
        let states = run(&chain, 0.5, |t| (0.0, 40.0 * t));
        let (_, st) = states.last().unwrap();
        let f = chain.forces(st);
        let b = bend();
        let expected = b.mu * b.wire_radius * 7.2 * b.wrap_angle;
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
                s = creep_return(trial, d, dt, c_v);
            }
            let n = s[0].hypot(s[1]);
            assert!((n - (c_v * v).tanh()).abs() < 1e-9, "v {v}: |sigma| {n}");
            assert!((s[0] / n - 0.6).abs() < 1e-9, "direction {s:?}");
        }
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
