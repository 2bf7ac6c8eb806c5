//! # The transfer block (thesis §6.2.2)
//!
//! A reduced model of the wire in a tube of single bends, with the FMU's inputs and outputs
//! (x_in \[m\], θ_in \[rad\] → F_in \[N\], M_in \[N·m\], x_out \[m\], θ_out \[rad\], v_out, ω_out, the
//! proximal and platform wrenches and the load cells), selected in the FMU by the parameter
//! `model = transfer_block`. It costs a 2×2 Newton solve per millisecond instead of the full
//! model's beam. Validity and measured accuracy: docs/transfer_block.md.
//!
//! Per bend i (radius R, wrap angle θ, friction μ, wire radius r_o), from the tip back, with the
//! friction state σ_i = (σ_a, σ_c) of the wire's slip at the wall (|σ| ≤ 1):
//!
//! * **capstan** (Eq. 4.22): T_prox = g·T_dist·e^{−μθσ_a} − F_b·σ_a, so that in steady sliding
//!   ln(F_in/F_out) = ∓μθ (pushing/retracting); F_b is the friction of the contact forces that
//!   bend the wire into the arc, g the static ratio at rest;
//! * **rotation reduces it** (Eqs. 5.11–5.14): σ follows the direction of the slip velocity
//!   (v_a, v_c = r_o·ω), so in steady combined motion σ_a = v_a/√(v_a² + v_c²), the axial share
//!   of the slip velocity;
//! * **the wall's tilt**: turning, the wire rolls up the wall by ψ, tan ψ = μ·σ_c, and the normal
//!   force that with the circumferential friction balances the tension's pull T/R per length is
//!   (T/R)·cos ψ = (T/R)/√(1 + μ²σ_c²); every friction force of an element (the capstan's, F_b's,
//!   the torque's) is μ·N·σ with that N, so in steady combined motion ζ = σ_a·cos ψ, which falls
//!   with μ as the full model's does (docs/transfer_block.md, *Held-out accuracy*);
//! * **presliding and creep**: σ ← the elastic predictor σ + q for the slip increment q =
//!   (Δx/δ_a, r_o·Δφ/δ_c), less the creep of the full model's regularised friction μ·N·tanh(c_v·v)
//!   (Eq. 4.17: the element slides at v = atanh(|σ|)/c_v along σ, implicit Euler over the
//!   sub-step): stick and hysteresis at reversals, the rolling wire's loop, |σ| = tanh(c_v·v) in
//!   steady sliding;
//! * **torque** μ·r_o·(T̄·θ + F_b/μ)·cos ψ·σ_c \[N·m\], T̄ the bend's mean tension \[N\] (the
//!   normal force T/R per length over the arc Rθ);
//! * **compliance**: F_in = F_ref + K·(x_out − x_in) (the elastic depth of the wire in the wall,
//!   K_a = R·k/θ per bend, in series), M_in = k_t·(θ_in − θ_out) (the twist of the straight before
//!   the bend and half the arc, GJ/L_eff, in series: the torsional lag);
//! * **whipping**: the bending energy of an anisotropic or pre-curved wire adds T_p·sin 2φ +
//!   T_c·sin φ to the torque; its equilibrium folds, and the full model whips, where
//!   dθ_in/dθ_out = 1 + (2T_p cos 2φ + T_c cos φ)/k_t ≤ 0 (stability index β = (2T_p + T_c)/k_t
//!   > 1, docs/VALIDATION.md): the block latches the output `whip_flag` there.
//!
//! The tip load closes the chain: F_out = k_sp·(e_0 − x_out). Each step solves the two balances
//! for (x_out, θ_out) quasi-statically (no inertia: the full model's quasi-static mode).

pub mod model;
pub mod params;
pub mod table;

pub use model::{Chain, ChainState, Forces, TipLoad, Workspace, MAX_SUBSTEP};
pub use params::{bends, from_bend, BlockParams, Corrections};

use crate::geometry::Centerline;
use crate::outputs::{LoadCells, Outputs};
use crate::scene::ValidatedScene;
use nalgebra::Vector3;

/// The block of a scene: the chain, what places its outputs in the tube frame, and its state.
#[derive(Debug, Clone)]
pub struct TransferBlock {
    pub chain: Chain,
    pub state: ChainState,
    /// The step's scratch: the state it advances (taken only when the step succeeds) and the
    /// solve's buffers.
    next: ChainState,
    workspace: Workspace,
    centerline: Centerline,
    /// Arc length of the proximal end and of the tip at t = 0 \[m\].
    s_prox: f64,
    s_tip: f64,
    exit_tangent: Vector3<f64>,
    platform_origin: Vector3<f64>,
    cells: LoadCells,
    /// Largest bending stress, E·r_o/R_min \[Pa\].
    bending_stress: f64,
}

impl TransferBlock {
    /// The block of a validated scene of a line-and-arc tube; an error says why the scene does
    /// not admit one.
    pub fn from_scene(scene: &ValidatedScene, corrections: &[Corrections]) -> Result<Self, String> {
        let bends = params::bends(scene)?;
        let tube = scene.tube.as_ref().expect("bends() checked the tube");
        let corr: Vec<Corrections> = (0..bends.len())
            .map(|i| corrections.get(i).copied().unwrap_or_default())
            .collect();
        // The tip load at the initial equilibrium: from the laid-out wire, the tension draws the
        // wire across the clearance c = r_a − r_o and into the wall of every bend, shortening its
        // path by θ·c + C·T, so F_out = k_sp·(e_0 − Σθ_i·c)/(1 + k_sp·ΣC_i).
        let clearance = (tube.inner_radius - scene.wire.radius).max(0.0);
        let k_wall = tube.wall_stiffness.max(1e-9);
        let tip = match scene.tip.spring {
            Some(s) => {
                let slack: f64 = bends.iter().map(|b| b.angle * clearance).sum();
                let compliance: f64 = bends
                    .iter()
                    .zip(&corr)
                    .map(|(b, c)| c.compliance * b.angle / (b.radius * k_wall))
                    .sum();
                let preload =
                    s.stiffness * (s.initial_extension - slack) / (1.0 + s.stiffness * compliance);
                TipLoad {
                    stiffness: s.stiffness,
                    preload: preload.max(0.0),
                }
            }
            None => TipLoad {
                stiffness: 0.0,
                preload: 0.0,
            },
        };
        let mut blocks = Vec::with_capacity(bends.len());
        for (b, c) in bends.iter().zip(&corr) {
            blocks.push(params::from_bend(scene, b, b.entry, c));
        }
        let chain = Chain::new(blocks, tip)?;
        let state = chain.initial_state();
        let workspace = chain.workspace();
        let cl = tube.centerline.clone();
        let s_prox = scene.wire.proximal_arclength;
        let s_tip = s_prox + scene.wire.length;
        let r_min = bends.iter().map(|b| b.radius).fold(f64::INFINITY, f64::min);
        let w = &scene.wire;
        let second_moment = std::f64::consts::FRAC_PI_4 * w.radius.powi(4);
        Ok(TransferBlock {
            exit_tangent: cl.tangent(s_tip.min(cl.length())),
            chain,
            next: state.clone(),
            state,
            workspace,
            centerline: cl,
            s_prox,
            s_tip,
            platform_origin: scene.platform.origin,
            cells: LoadCells::new(scene.platform.a, scene.platform.b)
                .ok_or("transfer block: platform a and b must be nonzero")?,
            bending_stress: w.ei.max(w.ei_y).max(w.ei_z) / r_min * w.radius / second_moment,
        })
    }

    /// The stability index β of the chain.
    pub fn stability_index(&self) -> f64 {
        self.chain.stability_index()
    }

    /// Advances to the inputs at the end of a step of `h` \[s\], sampled by `input` at the ends of
    /// sub-steps of at most [`MAX_SUBSTEP`], and returns the outputs at `t_end`. Err(why) leaves
    /// the state as it was.
    pub fn step(
        &mut self,
        h: f64,
        t_end: f64,
        input: impl Fn(f64) -> (f64, f64),
    ) -> Result<Outputs, String> {
        let n = (h / MAX_SUBSTEP).ceil().clamp(1.0, 1e6) as usize;
        // The step advances a copy (into storage kept from step to step), taken on success.
        self.next.clone_from(&self.state);
        for k in 1..=n {
            let s = h * k as f64 / n as f64;
            let (x, th) = input(s);
            if !(x.is_finite() && th.is_finite()) {
                return Err(format!(
                    "transfer block: input not finite at {s} s into the step"
                ));
            }
            self.chain.advance_inner(
                &mut self.next,
                x,
                th,
                h / n as f64,
                0,
                &mut self.workspace,
            )?;
        }
        let f = self.chain.forces_with(&self.next, self.workspace.f_in);
        let out = self.outputs_of(&self.next, f, t_end)?;
        std::mem::swap(&mut self.state, &mut self.next);
        Ok(out)
    }

    /// The outputs of the current state at time `t` \[s\]: the tip on the centerline at
    /// x_out past its initial arc length, the actuator's wrench along the entry axis, the platform
    /// wrench from the quasi-static balance F_platform = F_prox + F_out·t_exit (moments about the
    /// platform origin likewise), the load cells of Eq. 3.2. Not modelled: contact_count and
    /// max_contact_force are 0.
    pub fn outputs(&self, t: f64) -> Result<Outputs, String> {
        self.outputs_of(&self.state, self.chain.forces(&self.state), t)
    }

    fn outputs_of(&self, st: &ChainState, f: Forces, t: f64) -> Result<Outputs, String> {
        let tip = self.centerline.point(self.s_tip + st.x_out);
        let p_prox = self.centerline.point(self.s_prox + st.x_in);
        let f_prox = Vector3::new(-f.f_in, 0.0, 0.0);
        let m_prox = Vector3::new(f.m_in, 0.0, 0.0);
        let f_tip = self.exit_tangent * f.f_out;
        let o = self.platform_origin;
        let f_platform = f_prox + f_tip;
        let m_platform = m_prox + (p_prox - o).cross(&f_prox) + (tip - o).cross(&f_tip);
        let out = Outputs {
            time: t,
            x_in: st.x_in,
            theta_in: st.theta_in,
            x_out: st.x_out,
            theta_out: st.theta_out,
            v_out: st.v_out,
            omega_out: st.omega_out,
            tip,
            f_in: f.f_in,
            m_in: f.m_in,
            f_prox,
            m_prox,
            f_out: f.f_out,
            f_platform,
            m_platform,
            f_cell: self.cells.forces(&f_platform, &m_platform),
            contact_count: 0,
            max_contact_force: 0.0,
            max_bending_stress: self.bending_stress,
            friction_energy: st.friction_energy,
        };
        if out.is_finite() {
            Ok(out)
        } else {
            Err(format!(
                "transfer block: an output is not finite at t = {t} s"
            ))
        }
    }
}
