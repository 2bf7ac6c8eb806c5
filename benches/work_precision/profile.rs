//! Where the time goes: the per-call cost of the integrator's kernels on a scene's model, and the
//! breakdown of a run's CPU time it implies from the run's counters.
//!
//! Kernels, each timed (thread CPU time) in a loop of at least 0.2 s at the configuration after the static
//! equilibrium (contacts engaged): one residual (load) evaluation, one exact Jacobian (tangent,
//! dual numbers) evaluation, one factorisation and one solve of the block-tridiagonal Newton
//! matrix (7×7 blocks, as TR-BDF2 uses). Estimated share of a run = count × cost / CPU time; the rest
//! is the integrator's own work (stage updates, error estimate, projections, bookkeeping) and the
//! outputs. Units: µs per call, s of CPU time.

use super::runner::thread_cpu_seconds;
use instrument_in_tube::engine::Simulation;
use instrument_in_tube::integrator::{IntegratorStats, MechanicalSystem};
use instrument_in_tube::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use instrument_in_tube::scene::Scene;
use nalgebra::{Matrix6, Vector3};
use std::hint::black_box;

/// Cost of one call of each kernel [µs].
#[derive(Debug, Clone, Copy)]
pub struct KernelCosts {
    pub load_us: f64,
    pub tangent_us: f64,
    pub factor_us: f64,
    pub solve_us: f64,
    pub nodes: usize,
}

/// Estimated CPU time per kernel for one run [s], and the remainder.
#[derive(Debug, Clone, Copy)]
pub struct Breakdown {
    /// CPU time of the run [s].
    pub total: f64,
    pub loads: f64,
    pub tangents: f64,
    pub factorizations: f64,
    pub solves: f64,
}

impl Breakdown {
    pub fn rest(&self) -> f64 {
        self.total - self.loads - self.tangents - self.factorizations - self.solves
    }
}

/// Mean CPU time of `f` over a loop of at least `min_seconds` [µs].
fn time_us(min_seconds: f64, mut f: impl FnMut()) -> f64 {
    f();
    let mut reps = 1usize;
    loop {
        let t0 = thread_cpu_seconds();
        for _ in 0..reps {
            f();
        }
        let dt = thread_cpu_seconds() - t0;
        if dt >= min_seconds {
            return dt / reps as f64 * 1e6;
        }
        reps *= 2;
    }
}

/// Times the kernels on `scene` (after its static equilibrium).
pub fn kernel_costs(scene: &Scene) -> Result<KernelCosts, String> {
    let valid = scene.validate().map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(&valid).map_err(|e| e.to_string())?;
    let nodes = sim.nodes().clone();
    let model = sim.model_mut();
    let n = model.n_nodes();
    let mut f = vec![Vector3::zeros(); n];
    let mut tau = vec![Vector3::zeros(); n];
    let mut err = None;
    let load_us = time_us(0.2, || {
        if let Err(e) = model.loads(0.0, &nodes, &mut f, &mut tau) {
            err = Some(e.0.clone());
        }
        black_box(&f);
    });
    let mut k = BlockTridiagonal::<6>::zeros(n);
    let mut c = BlockTridiagonal::<6>::zeros(n);
    let tangent_us = time_us(0.2, || {
        if let Err(e) = model.tangents(0.0, &nodes, &mut k, &mut c) {
            err = Some(e.0.clone());
        }
        black_box(&k);
    });
    if let Some(e) = err {
        return Err(e);
    }
    // A Newton matrix of the TR-BDF2 form M − hd·C − (hd)²·K at hd = 1e-4 s, bordered to 7×7.
    let hd = 1e-4;
    let mut a = BlockTridiagonal::<7>::zeros(n);
    for i in 0..n {
        let m = model.mass(i).max(1e-12);
        let d: Matrix6<f64> = Matrix6::identity() * m - c.diag(i) * hd - k.diag(i) * (hd * hd);
        a.diag_mut(i).fixed_view_mut::<6, 6>(0, 0).copy_from(&d);
        a.diag_mut(i)[(6, 6)] = 1.0;
        if i + 1 < n {
            let u: Matrix6<f64> = -(c.upper(i) * hd + k.upper(i) * (hd * hd));
            a.upper_mut(i).fixed_view_mut::<6, 6>(0, 0).copy_from(&u);
            let l: Matrix6<f64> = -(c.lower(i + 1) * hd + k.lower(i + 1) * (hd * hd));
            a.lower_mut(i + 1)
                .fixed_view_mut::<6, 6>(0, 0)
                .copy_from(&l);
        }
    }
    let mut lu = BlockTridiagonalLu::<7>::new(n);
    let mut ferr = None;
    let factor_us = time_us(0.2, || {
        if let Err(e) = lu.factor(black_box(&a)) {
            ferr = Some(format!("{e}"));
        }
    });
    if let Some(e) = ferr {
        return Err(format!("factorisation: {e}"));
    }
    let rhs: Vec<f64> = (0..7 * n).map(|j| (j as f64 * 0.37).sin()).collect();
    let mut x = rhs.clone();
    let solve_us = time_us(0.2, || {
        x.copy_from_slice(&rhs);
        lu.solve_in_place(black_box(&mut x));
    });
    Ok(KernelCosts {
        load_us,
        tangent_us,
        factor_us,
        solve_us,
        nodes: n,
    })
}

/// The breakdown of a run of `total` CPU seconds with counters `st` (one solve per Newton
/// iteration).
pub fn breakdown(costs: &KernelCosts, st: &IntegratorStats, total: f64) -> Breakdown {
    Breakdown {
        total,
        loads: st.load_evaluations as f64 * costs.load_us * 1e-6,
        tangents: st.tangent_evaluations as f64 * costs.tangent_us * 1e-6,
        factorizations: st.factorizations as f64 * costs.factor_us * 1e-6,
        solves: st.newton_iterations as f64 * costs.solve_us * 1e-6,
    }
}
