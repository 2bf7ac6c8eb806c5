//! `contact.friction: "coulomb"` on the canonical problem of dry friction: a block on an inclined
//! plane, integrated by TR-BDF2 with the line-search stage solver and the friction lagged exactly
//! as the wire model lags it ([`MechanicalSystem::lag_friction`], `relag_friction`). The block is
//! one node of mass m [kg] resting on a penalty wall (normal z) under gravity tilted by α; its
//! friction is the contact law's ([`ContactLaw::lagged_friction`]) with the c_v and the solver
//! settings a scene with `contact.friction: "coulomb"` validates to. Exact Coulomb answers: it
//! sticks when tan α < μ and slides with a = g(sin α − μ cos α) when tan α > μ. Each test prints
//! its numbers (`--nocapture`).

use instrument_in_tube::integrator::tr_bdf2::TrBdf2;
use instrument_in_tube::integrator::{
    IntegratorState, MechanicalSystem, NodeStates, QuadratureRates, SystemError,
};
use instrument_in_tube::linalg::BlockTridiagonal;
use instrument_in_tube::model::contact::LaggedNormal;
use instrument_in_tube::model::ContactLaw;
use instrument_in_tube::scene::{Friction, FrictionSpec, Scene, SolverParams};
use nalgebra::{Matrix3, Matrix6, Vector3};
use num_dual::{Derivative, DualSVec64};

const G: f64 = 9.81;
const MASS: f64 = 0.1;
/// Wall stiffness [N/m] and damping [N·s/m] (about critical for the block's mass).
const K_WALL: f64 = 1e5;
const C_WALL: f64 = 200.0;

/// A block on the plane z = 0 (solid below), gravity g·(sin α, 0, −cos α).
struct BlockOnIncline {
    law: ContactLaw,
    gravity: Vector3<f64>,
    /// The normal force and frame of the last evaluation (None: off the wall).
    now: Option<LaggedNormal>,
    lag: Option<LaggedNormal>,
    lag_active: bool,
    /// Thesis law minus lagged law at the last evaluation under the lag (force, power).
    relag: (Vector3<f64>, f64),
}

impl BlockOnIncline {
    fn new(alpha: f64, mu: f64, c_v: f64) -> Self {
        BlockOnIncline {
            law: ContactLaw {
                a: 0.0,
                b: 1.0,
                k: K_WALL,
                c_w: C_WALL,
                mu,
                c_v,
                r_o: 0.0,
                mouth_length: 0.0,
                tube_length: 1.0,
            },
            gravity: Vector3::new(alpha.sin(), 0.0, -alpha.cos()) * G,
            now: None,
            lag: None,
            lag_active: false,
            relag: (Vector3::zeros(), 0.0),
        }
    }

    /// The wall's normal force F_n ≤ 0 along ē₁ = −z (the law's convention: F_n·ē₁ pushes out).
    fn normal(&self, s: &NodeStates) -> Option<LaggedNormal> {
        let depth = -s.x[0].z;
        let f = K_WALL * depth - C_WALL * s.v[0].z;
        (depth > 0.0 && f > 0.0).then(|| LaggedNormal {
            f_n: -f,
            e1: -Vector3::z(),
        })
    }

    /// The static position on the wall.
    fn rest(&self) -> NodeStates {
        let mut s = NodeStates::zeros(1);
        s.x[0].z = self.gravity.z * MASS / K_WALL;
        s
    }
}

impl MechanicalSystem for BlockOnIncline {
    fn n_nodes(&self) -> usize {
        1
    }
    fn mass(&self, _i: usize) -> f64 {
        MASS
    }
    fn inertia(&self, _i: usize) -> Vector3<f64> {
        Vector3::repeat(1e-4)
    }
    fn loads(
        &mut self,
        _t: f64,
        s: &NodeStates,
        f: &mut [Vector3<f64>],
        tau: &mut [Vector3<f64>],
    ) -> Result<QuadratureRates, SystemError> {
        self.now = self.normal(s);
        let w = Vector3::zeros();
        let law_now = self.now.map(|n| self.law.lagged_friction(&s.v[0], &w, &n));
        let lag = if self.lag_active { self.lag } else { self.now };
        let fr = lag.map(|l| self.law.lagged_friction(&s.v[0], &w, &l));
        let (ff, power) = fr.map_or((Vector3::zeros(), 0.0), |fr| (fr.force, fr.power));
        let (fl, pl) = law_now.map_or((Vector3::zeros(), 0.0), |fr| (fr.force, fr.power));
        self.relag = (fl - ff, pl - power);
        let wall = self.now.map_or(Vector3::zeros(), |n| n.e1 * n.f_n);
        f[0] = self.gravity * MASS + wall + ff;
        tau[0] = Vector3::zeros();
        Ok(QuadratureRates::new(power, 0.0))
    }
    fn tangents(
        &mut self,
        _t: f64,
        s: &NodeStates,
        k: &mut BlockTridiagonal<6>,
        c: &mut BlockTridiagonal<6>,
    ) -> Result<(), SystemError> {
        k.set_zero();
        c.set_zero();
        let now = self.normal(s);
        let lag = if self.lag_active { self.lag } else { now };
        let mut kb = Matrix6::zeros();
        let mut cb = Matrix6::zeros();
        if now.is_some() {
            kb[(2, 2)] = -K_WALL;
            cb[(2, 2)] = -C_WALL;
        }
        if let Some(l) = lag {
            // ∂F_t/∂v by dual numbers (the normal force held: exact under the lag).
            let v = Vector3::from_fn(|i, _| {
                let mut eps = nalgebra::SVector::<f64, 3>::zeros();
                eps[i] = 1.0;
                DualSVec64::<3>::new(s.v[0][i], Derivative::some(eps))
            });
            let fr = self
                .law
                .lagged_friction(&v, &Vector3::zeros().map(DualSVec64::from_re), &l);
            let jac = Matrix3::from_fn(|r, col| fr.force[r].eps.0.map_or(0.0, |e| e[col]));
            let mut blk = cb.fixed_view_mut::<3, 3>(0, 0);
            blk += jac;
        }
        k.add_block(0, 0, &kb);
        c.add_block(0, 0, &cb);
        Ok(())
    }
    fn lag_friction(&mut self) -> f64 {
        let first = !self.lag_active;
        self.lag = self.now;
        self.lag_active = true;
        if first {
            f64::INFINITY
        } else {
            0.0
        }
    }
    fn relag_friction(&mut self, df: &mut [Vector3<f64>], dtau: &mut [Vector3<f64>]) -> f64 {
        if !self.lag_active {
            df.fill(Vector3::zeros());
            dtau.fill(Vector3::zeros());
            return 0.0;
        }
        df[0] = self.relag.0;
        dtau[0] = Vector3::zeros();
        self.lag = self.now;
        self.relag.1
    }
    fn release_friction_lag(&mut self) {
        self.lag_active = false;
    }
}

/// The friction's μ and c_v and the solver settings of the default scene with `mu`, `friction`
/// and the velocity tolerance `atol_velocity` [m/s].
fn validated(mu: f64, friction: FrictionSpec, atol_velocity: f64) -> (f64, SolverParams) {
    let mut sc = Scene::default_scene();
    sc.contact.mu = mu;
    sc.contact.friction = friction;
    sc.solver.atol_velocity = Some(atol_velocity);
    let v = sc.validate().expect("valid");
    let want = match friction {
        FrictionSpec::Regularised => Friction::Regularised,
        FrictionSpec::Coulomb => Friction::Coulomb,
    };
    assert_eq!(v.contact.friction, want);
    (v.contact.c_v, v.solver)
}

/// What a 1 s run of the block from rest gives.
struct Run {
    /// Displacement down the slope [m].
    x: f64,
    /// Final velocity down the slope [m/s].
    v: f64,
    /// Final friction force's magnitude [N].
    friction: f64,
    steps: u64,
    newton_failures: u64,
}

fn slide(alpha: f64, mu: f64, friction: FrictionSpec, atol_velocity: f64) -> Run {
    let (c_v, params) = validated(mu, friction, atol_velocity);
    let mut sys = BlockOnIncline::new(alpha, mu, c_v);
    let mut state = IntegratorState {
        t: 0.0,
        nodes: sys.rest(),
        quadrature: QuadratureRates::zeros(),
        h_next: params.initial_step,
        lambda: Vec::new(),
    };
    let mut integ = TrBdf2::new(params, 1);
    integ
        .advance(&mut sys, &mut state, 1.0)
        .expect("the block integrates");
    let (mut f, mut tau) = ([Vector3::zeros()], [Vector3::zeros()]);
    sys.loads(1.0, &state.nodes, &mut f, &mut tau)
        .expect("loads");
    let wall = sys.now.map_or(Vector3::zeros(), |n| n.e1 * n.f_n);
    let friction = (f[0] - sys.gravity * MASS - wall).norm();
    Run {
        x: state.nodes.x[0].x,
        v: state.nodes.v[0].x,
        friction,
        steps: integ.stats.steps,
        newton_failures: integ.stats.newton_failures,
    }
}

#[test]
fn coulomb_block_slides_with_the_exact_coulomb_acceleration_above_mu() {
    let (alpha, mu) = (0.5f64.atan(), 0.3);
    let exact = 0.5 * G * (alpha.sin() - mu * alpha.cos());
    let r = slide(alpha, mu, FrictionSpec::Coulomb, 1e-5);
    let err = (r.x - exact) / exact;
    let limit = mu * MASS * G * alpha.cos();
    println!("slip, tan α = 0.5, μ = 0.3: x(1 s) = {:.6} m against ½g(sin α − μ cos α) = {exact:.6} m ({:+.4} %), friction {:.6} N against μmg cos α = {limit:.6} N; {} steps, {} Newton failures", r.x, 100.0 * err, r.friction, r.steps, r.newton_failures);
    assert!(err.abs() < 5e-3);
    assert!((r.friction - limit).abs() < 1e-6 * limit);
    assert_eq!(r.newton_failures, 0);
}

#[test]
fn coulomb_block_sticks_below_mu_holding_exactly_the_load() {
    let (alpha, mu) = (0.2f64.atan(), 0.3);
    let free = 0.5 * G * alpha.sin();
    let load = MASS * G * alpha.sin();
    let reg = slide(alpha, mu, FrictionSpec::Regularised, 1e-5);
    let r = slide(alpha, mu, FrictionSpec::Coulomb, 1e-5);
    println!("stick, tan α = 0.2, μ = 0.3: x(1 s) = {:.3e} m, v = {:.3e} m/s, friction {:.6} N against mg sin α = {load:.6} N ({} steps, {} Newton failures); regularised c_v = 1e3 s/m: x = {:.3e} m, v = {:.3e} m/s; frictionless: {free:.3} m", r.x, r.v, r.friction, r.steps, r.newton_failures, reg.x, reg.v);
    // Held: the friction carries the load (less than μmg cos α), and the block creeps at
    // atanh(tan α/μ)/c_v with c_v = 3/atol_velocity: 2.7e-6 m/s, below the velocity tolerance.
    assert!((r.friction - load).abs() < 1e-3 * load);
    let creep = (alpha.tan() / mu).atanh() * 1e-5 / 3.0;
    assert!((r.v - creep).abs() < 0.02 * creep, "v = {}", r.v);
    assert!((r.x - creep).abs() < 0.05 * creep, "x = {}", r.x);
    // The thesis law at c_v = 1e3 s/m creeps at atanh(tan α/μ)/c_v ≈ 0.8 mm/s.
    assert!(reg.v > 20.0 * r.v.abs());
    assert_eq!(r.newton_failures, 0);
}
