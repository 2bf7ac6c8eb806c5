//! The quasi-static criterion (docs/quasi_static.md): the lowest natural frequency f₁
//! \[Hz\] of a [`MechanicalSystem`] linearised at a static state, the characteristic frequency
//! \[Hz\] of the prescribed input profiles, and the decision `fidelity.quasi_static: "auto"` takes
//! from them.
//!
//! **f₁.** Undamped small vibrations about the static state q*: M·q̈ = K·q (K = ∂(f, τ)/∂(δx, δθ)
//! from [`MechanicalSystem::tangents`], negative for a stable state), so ω² are the eigenvalues of
//! K_s φ = ω² M φ with K_s = −K (+ λ·H, the geometric stiffness of tensioned links), M the lumped
//! masses and spatial inertias R·diag(J)·Rᵀ. Distance constraints G·φ = 0 (the axially rigid wire)
//! are bordered, not eliminated: [K_s − σM, Gᵀ; G, 0]·[y; μ] = [M·x; 0] gives y = (K_s − σM)⁻¹M·x
//! restricted to the constraint space, so inverse iteration on it converges to the lowest
//! constrained mode. The bordered matrix is block-tridiagonal (7×7 blocks) and factorised once by
//! [`BlockTridiagonalLu`], so each iteration is O(n) (a dense eigen-solve of 6n × 6n would be
//! O(n³): 200 elements are 1200 unknowns). The eigenvalue estimate is the Rayleigh-type quotient
//! (yᵀMx)/(yᵀMy) + σ, iterated to a relative change below 1e-10.
//! - Singular K_s (a free rigid-body mode, e.g. an unclamped wire or a free translation): the
//!   factorisation with σ = 0 fails; σ is then moved to −10⁻⁹·max(K_s,ii/M_ii) (a small positive
//!   mass shift), the iteration converges to ω² ≈ 0 and f₁ = 0: no quasi-static mode.
//! - Indefinite K_s (an unstable static state, a buckled wire): inverse iteration with σ = 0
//!   converges to the eigenvalue of smallest magnitude; if it is negative, f₁ is reported as 0 too.
//! - A planar system ([`MechanicalSystem::plane`]): the out-of-plane rows (translation along the
//!   normal, rotations about the in-plane axes) carry no stiffness; they get the projector on
//!   their diagonal and the iterate is projected onto the in-plane DOFs, so only in-plane modes
//!   are found (the planar model has no others).
//!
//! **Input frequency** ([`profile_frequency`]): sines and Eq. 5.15: their frequency f; a triangle
//! wave (constant speed reversing every P): its fundamental 1/(2P) ([`REVERSAL_FACTOR`]); a
//! constant rate: 0 (its start from rest, a single transient, is not weighed; nor the start and
//! stop jumps of an insertion without ramps); an insertion: its ramps, 1/(2t_a) (a ramp of
//! duration t_a is half a cycle of a velocity change) weighted by [`RAMP_WEIGHT`]; sums: the
//! largest term. **Criterion**: quasi-static is allowed when f_input ≤ f₁ / [`FREQUENCY_RATIO`],
//! f₁ > 0, the model dissipates ([`is_dissipative`]) and the input's inertial force is at most
//! [`INERTIA_RATIO`] of the tip preload ([`inertia_ratio`]; no tip load: dynamic).

use crate::inputs::Profile;
use crate::integrator::constraints::{self, Link};
use crate::integrator::{spatial_inertia, MechanicalSystem, NodeStates};
use crate::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use crate::scene::{InputSpec, ValidatedScene};
use nalgebra::{SMatrix, Vector3};

/// N of the criterion f_input ≤ f₁/N (measured: docs/quasi_static.md). An undamped mode driven
/// by a sine at f/f₁ = 1/N is amplified by 1/(1 − 1/N²) − 1 = 1 % for N = 10. Measured on the
/// chapter-5 wire (f₁ = 1.40 Hz), triangle waves of 5 mm strokes: F_in within 0.05 % at
/// f₁/14 (1 mm/s), 0.4 % at f₁/5.6 (2.5 mm/s), 1.0 % at f₁/2.8 (5 mm/s), 4.5 % at f₁/1.4.
pub const FREQUENCY_RATIO: f64 = 10.0;

/// Factor on a triangle wave's fundamental 1/(2P). The velocity jumps at the reversals are part
/// of what the criterion was measured on (docs/quasi_static.md: time-scaled Table 5.3 rows, all
/// triangle waves), so the wave counts at its fundamental.
pub const REVERSAL_FACTOR: f64 = 1.0;

/// Weight of a ramp's frequency 1/(2·t_a) (insertion profiles; t_a the acceleration time). A ramp
/// is a one-off transient which friction damps; counted at 1/[`FREQUENCY_RATIO`] of its
/// frequency, the criterion allows ramps of t_a ≥ half the lowest natural period. Measured: the
/// 1 s rotation ramp of the Table 5.3 rows (f₁·2t_a = 2.8) costs 0.13 % of F_in; with a 0.1 s
/// ramp (f₁·2t_a = 0.28, 10 mm/s, 10π rad/s) the quasi-static solution jumps and the stepper
/// stops (docs/quasi_static.md, limits).
pub const RAMP_WEIGHT: f64 = 1.0 / FREQUENCY_RATIO;

/// Iterations of the inverse iteration before it reports what it has.
const MAX_ITERATIONS: usize = 500;

/// Result of [`lowest_natural_frequency`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NaturalFrequency {
    /// Lowest eigenvalue ω₁² [1/s²] (negative: unstable state; ≈ 0: a free mode).
    pub omega_sq: f64,
    /// f₁ = √ω₁²/(2π) \[Hz\], 0 when ω₁² ≤ 0.
    pub f1: f64,
    /// Inverse iterations done.
    pub iterations: usize,
    /// Where the mode lives: the free node and DOF (0–2 translation x, y, z; 3–5 rotation about
    /// x, y, z) of the mode's largest mass-weighted component √(M_jj)·|φ_j|.
    pub dominant: (usize, usize),
}

/// Lowest natural frequency of `sys` linearised at the static state `s` (time `t`, link tensions
/// `lambda`, empty when unconstrained). Err on a failed tangent evaluation.
pub fn lowest_natural_frequency<S: MechanicalSystem>(
    sys: &mut S,
    t: f64,
    s: &NodeStates,
    lambda: &[f64],
) -> Result<NaturalFrequency, String> {
    let n = sys.n_nodes();
    let mut k = BlockTridiagonal::<6>::zeros(n);
    let mut c = BlockTridiagonal::<6>::zeros(n);
    sys.tangents(t, s, &mut k, &mut c).map_err(|e| e.0)?;
    let plane = sys.plane();
    // Mass blocks (6×6 per node) and the in-plane projector.
    let mut m_blocks = vec![SMatrix::<f64, 6, 6>::zeros(); n];
    for (i, mb) in m_blocks.iter_mut().enumerate() {
        let m = sys.mass(i);
        for r in 0..3 {
            mb[(r, r)] = m;
        }
        let js = spatial_inertia(&s.r[i], &sys.inertia(i));
        mb.fixed_view_mut::<3, 3>(3, 3).copy_from(&js);
    }
    let mut out_of_plane = SMatrix::<f64, 6, 6>::zeros();
    if let Some(p) = plane {
        let (pt, pr) = p.out_of_plane_projectors();
        out_of_plane.fixed_view_mut::<3, 3>(0, 0).copy_from(&pt);
        out_of_plane.fixed_view_mut::<3, 3>(3, 3).copy_from(&pr);
    }
    let lengths = sys.chain_lengths().map(|l| l.to_vec());
    let mut links = vec![Link::default(); n];
    if let Some(l) = &lengths {
        let (xb, _, _) = sys.base_motion(t);
        constraints::links(&xb, &s.x, l, &mut links);
    }
    let lam: Vec<f64> = if lambda.len() == n {
        lambda.to_vec()
    } else {
        vec![0.0; n]
    };
    // Scale of K_s/M for the fallback shift.
    let mut ratio_max: f64 = 0.0;
    for (i, mb) in m_blocks.iter().enumerate() {
        for d in 0..6 {
            if mb[(d, d)] > 0.0 {
                ratio_max = ratio_max.max((k.diag(i)[(d, d)] / mb[(d, d)]).abs());
            }
        }
    }
    let mut lu = BlockTridiagonalLu::<7>::new(n);
    let mut a = BlockTridiagonal::<7>::zeros(n);
    let mut factor = |sigma: f64, lu: &mut BlockTridiagonalLu<7>| -> bool {
        a.set_leading(&k, -1.0);
        for (i, mb) in m_blocks.iter().enumerate() {
            let mut d = -mb * sigma;
            if plane.is_some() {
                d += out_of_plane;
            }
            let mut corner = a.diag_mut(i).fixed_view_mut::<6, 6>(0, 0);
            corner += d;
        }
        constraints::add_blocks(&mut a, lengths.as_ref().map(|_| &links[..]), &lam, 1.0);
        lu.factor(&a).is_ok() && lu.rcond_estimate() > 1e-14
    };
    let mut sigma = 0.0;
    if !factor(sigma, &mut lu) {
        sigma = -1e-9 * ratio_max.max(1.0);
        if !factor(sigma, &mut lu) {
            return Err("singular stiffness and shifted stiffness".into());
        }
    }
    let project = |x: &mut [f64]| {
        if let Some(p) = plane {
            for b in x.chunks_mut(6) {
                let u = Vector3::new(b[0], b[1], b[2]);
                let r = Vector3::new(b[3], b[4], b[5]);
                let u = u - p.normal * p.normal.dot(&u);
                let r = p.normal * p.normal.dot(&r);
                b[..3].copy_from_slice(u.as_slice());
                b[3..].copy_from_slice(r.as_slice());
            }
        }
    };
    let mass_mul = |x: &[f64], y: &mut [f64]| {
        for i in 0..n {
            let xi = SMatrix::<f64, 6, 1>::from_column_slice(&x[6 * i..6 * i + 6]);
            let yi = m_blocks[i] * xi;
            y[6 * i..6 * i + 6].copy_from_slice(yi.as_slice());
        }
    };
    // Deterministic start vector with every DOF excited.
    let mut x: Vec<f64> = (0..6 * n)
        .map(|j| 1.0 + 0.5 * (1.37 * j as f64 + 0.3).sin())
        .collect();
    project(&mut x);
    let mut mx = vec![0.0; 6 * n];
    let mut rhs = vec![0.0; 7 * n];
    let mut y = vec![0.0; 6 * n];
    let mut my = vec![0.0; 6 * n];
    let mut est = f64::NAN;
    let mut iterations = 0;
    for it in 0..MAX_ITERATIONS {
        iterations = it + 1;
        mass_mul(&x, &mut mx);
        for i in 0..n {
            rhs[7 * i..7 * i + 6].copy_from_slice(&mx[6 * i..6 * i + 6]);
            rhs[7 * i + 6] = 0.0;
        }
        lu.solve_in_place(&mut rhs);
        for i in 0..n {
            y[6 * i..6 * i + 6].copy_from_slice(&rhs[7 * i..7 * i + 6]);
        }
        project(&mut y);
        mass_mul(&y, &mut my);
        let ymx: f64 = y.iter().zip(&mx).map(|(a, b)| a * b).sum();
        let ymy: f64 = y.iter().zip(&my).map(|(a, b)| a * b).sum();
        if ymy.is_nan() || ymy <= 0.0 || !ymx.is_finite() {
            return Err("inverse iteration broke down".into());
        }
        let new = ymx / ymy + sigma;
        let norm = ymy.sqrt();
        for (xi, yi) in x.iter_mut().zip(&y) {
            *xi = yi / norm;
        }
        let converged = it >= 5 && (new - est).abs() <= 1e-10 * new.abs().max(f64::MIN_POSITIVE);
        est = new;
        if converged {
            break;
        }
    }
    let mut dominant = (0, 0);
    let mut best = -1.0;
    for i in 0..n {
        for d in 0..6 {
            let w = m_blocks[i][(d, d)].max(0.0).sqrt() * x[6 * i + d].abs();
            if w > best {
                best = w;
                dominant = (i, d);
            }
        }
    }
    let tiny = 1e-12 * ratio_max.max(1.0);
    let f1 = if est > tiny {
        est.sqrt() / std::f64::consts::TAU
    } else {
        0.0
    };
    Ok(NaturalFrequency {
        omega_sq: est,
        f1,
        iterations,
        dominant,
    })
}

/// Characteristic frequency \[Hz\] of one input profile (module doc).
pub fn profile_frequency(p: &Profile) -> f64 {
    match p {
        Profile::Zero {} | Profile::Sine { .. } | Profile::CosineOffset { .. } => p.max_frequency(),
        Profile::ConstantSpeed {
            speed,
            reversal_period,
            ..
        } => {
            if *speed == 0.0 || *reversal_period <= 0.0 {
                0.0
            } else {
                REVERSAL_FACTOR / (2.0 * reversal_period)
            }
        }
        Profile::Insertion {
            distance,
            speed,
            acceleration,
            ..
        } => {
            if *distance == 0.0 || *speed == 0.0 {
                0.0
            } else if acceleration.is_finite() && *acceleration != 0.0 {
                RAMP_WEIGHT * acceleration.abs() / (2.0 * speed.abs())
            } else {
                // Jumps at start and stop only: transients, not weighed (as a constant rate).
                0.0
            }
        }
        Profile::Sum { terms } => terms.iter().map(profile_frequency).fold(0.0, f64::max),
    }
}

/// Highest characteristic frequency \[Hz\] of a run's translation and rotation profiles.
pub fn input_frequency(inputs: &InputSpec) -> f64 {
    profile_frequency(&inputs.translation).max(profile_frequency(&inputs.rotation))
}

/// True when the scene's model dissipates energy: friction or wall damping against a tube, or
/// structural damping. Without dissipation the free vibrations that every start, reversal or
/// ramp excites never decay, so the dynamic result keeps differing from the quasi-static one by
/// them however slow the input (and energy-conservation runs are about the dynamics).
pub fn is_dissipative(scene: &ValidatedScene) -> bool {
    scene.wire.structural_damping > 0.0
        || scene
            .tube
            .as_ref()
            .is_some_and(|t| scene.contact.mu > 0.0 || t.wall_damping > 0.0)
}

/// Largest ratio of the input's inertial force to the tip preload allowed by `auto`.
pub const INERTIA_RATIO: f64 = 0.01;

/// Peak speed [m/s or rad/s] of a profile (sums: the sum of the terms' peaks, an upper bound).
pub fn profile_peak_speed(p: &Profile) -> f64 {
    match p {
        Profile::Zero {} => 0.0,
        Profile::Sine {
            amplitude,
            frequency,
            ..
        }
        | Profile::CosineOffset {
            amplitude,
            frequency,
            ..
        } => (std::f64::consts::TAU * frequency * amplitude).abs(),
        Profile::ConstantSpeed { speed, .. } => speed.abs(),
        Profile::Insertion { speed, .. } => speed.abs(),
        Profile::Sum { terms } => terms.iter().map(profile_peak_speed).sum(),
    }
}

/// Ratio of the inertial force of the translation input to the load that dominates the wire's
/// forces: M·2π·f_input·v_peak (the acceleration of a sine of the characteristic frequency and the
/// input's peak speed, on the whole wire's mass ρA·L plus the tip mass) over the tip spring's
/// preload k_sp·|extension| \[N\]. Infinite without a tip load: the forces are then the wire's own
/// friction, which the criterion does not estimate at t = 0 (measured: the unloaded chapter-4 wire,
/// F_in ≈ 10 mN, is 25 % off quasi-statically at f₁/11). The rotation's inertia is not weighed.
pub fn inertia_ratio(scene: &ValidatedScene) -> f64 {
    let v_peak = profile_peak_speed(&scene.inputs.translation);
    let f_input = input_frequency(&scene.inputs);
    let force = std::f64::consts::TAU
        * f_input
        * v_peak
        * (scene.wire.rho_a * scene.wire.length + scene.tip.mass);
    if force == 0.0 {
        return 0.0;
    }
    let preload = scene
        .tip
        .spring
        .as_ref()
        .map_or(0.0, |s| (s.stiffness * s.initial_extension).abs());
    if preload > 0.0 {
        force / preload
    } else {
        f64::INFINITY
    }
}

/// The decision of `fidelity.quasi_static: "auto"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    /// Lowest natural frequency f₁ \[Hz\] at the initial static state.
    pub f1: f64,
    /// Characteristic input frequency \[Hz\].
    pub f_input: f64,
    /// The model dissipates ([`is_dissipative`]).
    pub dissipative: bool,
    /// Input inertia over the tip preload ([`inertia_ratio`]).
    pub inertia_ratio: f64,
    /// f_input ≤ f₁/N, f₁ > 0, dissipative and inertia ratio ≤ [`INERTIA_RATIO`].
    pub quasi_static: bool,
}

impl Criterion {
    pub fn new(f1: f64, f_input: f64, dissipative: bool, inertia_ratio: f64) -> Self {
        Criterion {
            f1,
            f_input,
            dissipative,
            inertia_ratio,
            quasi_static: dissipative
                && inertia_ratio <= INERTIA_RATIO
                && f1 > 0.0
                && f_input <= f1 / FREQUENCY_RATIO,
        }
    }
}
