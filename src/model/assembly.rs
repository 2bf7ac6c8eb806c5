//! The wire model's loads and tangents: internal beam forces, wall contact, tip spring, gravity.
//!
//! Loads are evaluated in f64 on the hot path. The tangents K = ∂(f, τ)/∂(δx, δθ) and
//! C = ∂(f, τ)/∂(v, ω) are exact, the chain rule on the closed-form expressions of
//! [`beam`](super::beam) and [`contact`](super::contact), not a finite difference:
//! - the beam elements' K and C in closed form ([`element_tangents`]);
//! - each contact point's derivative in its position, ∂(F, M)/∂x (6×3), on 3-component dual
//!   numbers (num-dual) through [`ContactLaw::load`], and its 6×6 rate Jacobian in closed form
//!   ([`ContactLaw::load_rate_jacobian`], [`ContactLaw::lagged_friction_rate_jacobian`]); mapped to
//!   the nodes through the Hermite interpolation of the point (`Hermite::map_position_jacobian`,
//!   `Hermite::map_rate_jacobian`: Gᵀ·C·G with G the rate map, the nodal loads being Gᵀ·(F, M)).
//!
//! Every contribution involves one node or the two nodes of one element, so K and C
//! are block-tridiagonal with 6×6 blocks.

use super::beam::{element_loads, ElementProps};
use super::beam_tangent::element_tangents;
use super::contact::{ContactLaw, LaggedNormal};
use super::layout::lay_along;
use super::{MotionSource, ProfileMotion, ProximalMotion};
use crate::geometry::{Centerline, ProjectionHint};
use crate::integrator::{MechanicalSystem, NodeStates, QuadratureRates, SystemError, TangentPart};
use crate::linalg::{unit_column_selection, BlockTridiagonal};
use crate::math::{c, exp_so3, skew};
use crate::scene::{ContactPoints, MassLumping, PlaneOfMotion, ValidatedScene};
use nalgebra::{Matrix3, Matrix6, RealField, SMatrix, SVector, Vector3};
use num_dual::{Derivative, DualSVec64};

/// Bending rotary inertia per end node of an element under [`MassLumping::Hrz`], as a multiple of
/// ρA·l₀³ \[kg·m²\]. The cubic Hermite element's consistent mass, (ρA·l₀/420)·[[156, 22l₀, 54,
/// −13l₀], …], has the diagonal 156, 4l₀², 156, 4l₀²; scaled so that the translational entries
/// sum to the element's mass ρA·l₀, the rotational ones are 4l₀²·ρA·l₀/312 = ρA·l₀³/78
/// (Hinton, Rock and Zienkiewicz 1976), in each of the two bending planes.
pub const HRZ_BENDING_INERTIA: f64 = 1.0 / 78.0;

/// Prescribed proximal node at one instant: (x, R, v, ω, a, α).
pub type ProximalState = (
    Vector3<f64>,
    Matrix3<f64>,
    Vector3<f64>,
    Vector3<f64>,
    Vector3<f64>,
    Vector3<f64>,
);

/// One point where the contact law is evaluated.
#[derive(Debug, Clone, Copy)]
enum ContactSite {
    /// At node i.
    Node(usize),
    /// Inside element e (between nodes e and e + 1), at ξ ∈ (0, 1) of the cubic Hermite
    /// interpolation of the centerline ([`Hermite`]): the midpoint ξ = ½ of the thesis'
    /// nodes-and-midpoints rule, or a Gauss point of the line contact.
    Interior(usize, Hermite),
}

#[derive(Debug, Clone)]
struct TubeContact {
    centerline: Centerline,
    law: ContactLaw,
    sites: Vec<(ContactSite, f64)>,
}

/// Contact broad phase: where a site was when its closest point was last computed, and its
/// distance x_n \[m\] from the centerline then. The distance to the centerline is 1-Lipschitz in
/// the position, so while x_n + |P_o − position| < a the site is certainly in the no-contact
/// region and its closest-point search is skipped: exact (a skipped site has zero load either way).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BroadPhaseAnchor {
    pub position: Vector3<f64>,
    pub distance: f64,
}

#[derive(Debug, Clone, Copy)]
struct TipSpringLoad {
    stiffness: f64,
    initial_extension: f64,
    /// Unit exit tangent (direction of the pull).
    direction: Vector3<f64>,
    /// Tip position at which the extension equals `initial_extension`.
    reference: Vector3<f64>,
}

impl TipSpringLoad {
    fn extension<T: RealField + Copy>(&self, x_tip: &Vector3<T>) -> T {
        c::<T>(self.initial_extension)
            - (x_tip - self.reference.map(c::<T>)).dot(&self.direction.map(c::<T>))
    }
}

/// Contact quantities of one load evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactSummary {
    /// Points in contact (F_n < 0).
    pub count: usize,
    /// Largest contact force magnitude at one integration point \[N\].
    pub max_force: f64,
    /// Force of the wire on the tube \[N\] (tube frame).
    pub tube_force: Vector3<f64>,
    /// Moment of the wire on the tube about the platform origin [N·m].
    pub tube_moment: Vector3<f64>,
    /// Power dissipated by friction \[W\].
    pub friction_power: f64,
}

/// Tip rotation about the exit tangent relative to a reference orientation, unwrapped across
/// turns by accumulating the wrapped increment of every accepted step (a step of at most
/// `max_step` turns the tip by less than π below 50 rev/s at the default 10 ms).
#[derive(Debug, Clone, Copy)]
struct TipTwist {
    reference: Matrix3<f64>,
    axis: Vector3<f64>,
    unwrapped: f64,
    previous: f64,
}

impl TipTwist {
    fn update(&mut self, r_tip: &Matrix3<f64>) {
        let tw = crate::math::twist_angle(&(r_tip * self.reference.transpose()), &self.axis);
        self.unwrapped += crate::math::wrap_angle(tw - self.previous);
        self.previous = tw;
    }
}

/// Mechanical energy terms \[J\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    pub strain: f64,
    pub contact: f64,
    pub spring: f64,
    /// Potential of gravity, −Σ m g·x.
    pub gravity: f64,
}

impl Energy {
    pub fn total(&self) -> f64 {
        self.kinetic + self.strain + self.contact + self.spring + self.gravity
    }
}

/// Everything the outputs need from one load evaluation.
#[derive(Debug, Clone, Default)]
pub struct LoadReport {
    /// Wrench (force, moment) the actuator applies to the proximal node to keep it on its path:
    /// m₀a₀ − f₀ and J₀α₀ + ω₀ × J₀ω₀ − τ₀, with (f₀, τ₀) the loads of the wire, contact and gravity
    /// on node 0 (for an axially rigid wire, less the first link's tension, which the model does not
    /// know).
    pub actuator_wrench: (Vector3<f64>, Vector3<f64>),
    /// Generalised stresses σ of every element \[N\].
    pub sigma: Vec<SVector<f64, 6>>,
    pub contact: ContactSummary,
    /// Tip spring force magnitude k_sp·extension \[N\] (0 without spring).
    pub spring_force: f64,
}

/// The assembled wire-in-tube model.
pub struct WireModel {
    elements: Vec<ElementProps>,
    /// Lumped mass of every node (node 0 included) [kg].
    node_mass: Vec<f64>,
    /// Principal inertia of every node in its material frame [kg·m²].
    node_inertia: Vec<Vector3<f64>>,
    tube: Option<TubeContact>,
    hints: Vec<Option<ProjectionHint>>,
    /// Per contact site, from the last f64 load evaluation: (v_t, e₁) of a point in contact with
    /// friction, for [`ContactLaw::slip_step_limit`]; None when not in contact or frictionless.
    slips: Vec<Option<(Vector3<f64>, Vector3<f64>)>>,
    /// Per contact site, the normal force and frame from the last f64 load evaluation (None: not
    /// in contact), for [`MechanicalSystem::lag_friction`].
    normals: Vec<Option<LaggedNormal>>,
    /// Per contact site, the lagged normal force and frame the friction uses while `lag_active`.
    lag: Vec<Option<LaggedNormal>>,
    /// The friction uses `lag` (an implicit stage is being solved) instead of the current normal
    /// force.
    lag_active: bool,
    /// From the last f64 load evaluation under a lag, per node (node 0 first, as `load_f`): the
    /// thesis law's loads at that state minus the lagged law's (force, moment), and the same
    /// difference of the friction power, for [`MechanicalSystem::relag_friction`].
    relag_f: Vec<Vector3<f64>>,
    relag_m: Vec<Vector3<f64>>,
    relag_power: f64,
    /// Per contact site, the broad-phase anchor (None: search next time). Unused when off.
    anchors: Vec<Option<BroadPhaseAnchor>>,
    broad_phase: bool,
    /// The planar model's plane (None: 3-D). Loads are projected onto it and tangents taken in
    /// its three degrees of freedom per node; [`WireModel::leave_plane`] drops to 3-D for good.
    plane: Option<PlaneOfMotion>,
    /// Evaluate with the proximal node at rest (its velocity and acceleration zero), for the
    /// static equilibrium: a prescribed motion that starts at full speed (a sine) must not put
    /// damping and friction loads into the equations of a static state.
    at_rest: bool,
    tip_spring: Option<TipSpringLoad>,
    gravity: Vector3<f64>,
    /// Unwrapped tip rotation about the exit tangent, updated at every accepted step.
    twist: TipTwist,
    /// Element lengths when the wire is axially rigid (elongation held by constraints).
    axial_lengths: Option<Vec<f64>>,
    /// Constant external force and moment on the tip node (tests, tissue loads) [N, N·m].
    tip_load: (Vector3<f64>, Vector3<f64>),
    platform_origin: Vector3<f64>,
    /// Initial placement of the proximal node.
    proximal_x0: Vector3<f64>,
    proximal_r0: Matrix3<f64>,
    motion: Box<dyn MotionSource>,
    /// Laid-out configuration of all nodes.
    initial_x: Vec<Vector3<f64>>,
    initial_r: Vec<Matrix3<f64>>,
    // Scratch for all nodes (node 0 = prescribed).
    all: NodeStates,
    load_f: Vec<Vector3<f64>>,
    load_m: Vec<Vector3<f64>>,
    sigma: Vec<SVector<f64, 6>>,
    summary: ContactSummary,
    spring_force: f64,
    actuator_wrench: (Vector3<f64>, Vector3<f64>),
    /// The last [`WireModel::report`]'s evaluation, for the next step's first evaluation.
    reported: ReportedEvaluation,
    /// f64 load evaluations made so far (diagnostics).
    evaluations: u64,
}

/// The evaluation [`WireModel::report`] made for the outputs at a communication point, kept for
/// the next TR-BDF2 step's first (explicit) evaluation, which is at the same time and state: the
/// loads, the contact data and the returned power stay in the model's buffers, and a call of
/// [`MechanicalSystem::loads`] whose inputs match these bit for bit takes them over instead of
/// evaluating again (one load evaluation of the four or five of a 1 ms step).
///
/// The report leaves the warm-start hints and broad-phase anchors as it found them and keeps the
/// ones it produced here; the evaluation that takes the report over installs them. A snapshot
/// taken between the two thus holds the hints the report started from, and a restored run, which
/// evaluates afresh from them, repeats the report's bits: a rollback stays bit-identical.
#[derive(Debug, Clone)]
struct ReportedEvaluation {
    /// The buffers hold this evaluation (cleared by every other evaluation and every change
    /// of the hints, anchors or plane).
    valid: bool,
    t: f64,
    /// The nodes as evaluated (node 0's prescribed state first, as `WireModel::all`).
    all: NodeStates,
    tip_load: (Vector3<f64>, Vector3<f64>),
    /// The hints and anchors the evaluation left.
    hints: Vec<Option<ProjectionHint>>,
    anchors: Vec<Option<BroadPhaseAnchor>>,
}

impl ReportedEvaluation {
    fn new(n_nodes: usize) -> Self {
        ReportedEvaluation {
            valid: false,
            t: f64::NAN,
            all: NodeStates::zeros(n_nodes),
            tip_load: (Vector3::zeros(), Vector3::zeros()),
            hints: Vec::new(),
            anchors: Vec::new(),
        }
    }

    /// Whether an evaluation at `t` of the nodes `all` with the tip load `tip_load` has exactly
    /// this one's inputs (compared bit for bit) but for node 0's accelerations.
    fn matches(&self, t: f64, all: &NodeStates, tip_load: &(Vector3<f64>, Vector3<f64>)) -> bool {
        /// Equal lengths and every entry the same bits.
        fn same<const R: usize, const C: usize>(
            a: &[SMatrix<f64, R, C>],
            b: &[SMatrix<f64, R, C>],
        ) -> bool {
            a.len() == b.len()
                && a.iter().zip(b).all(|(x, y)| {
                    x.iter()
                        .zip(y.iter())
                        .all(|(p, q)| p.to_bits() == q.to_bits())
                })
        }
        let r = &self.all;
        self.valid
            && t.to_bits() == self.t.to_bits()
            && same(&all.x, &r.x)
            && same(&all.r, &r.r)
            && same(&all.v, &r.v)
            && same(&all.w, &r.w)
            && same(
                &[tip_load.0, tip_load.1],
                &[self.tip_load.0, self.tip_load.1],
            )
    }
}

/// Adds the load (force, moment) \[N, N·m\] of contact site `site` to the nodal loads `f`, `m`
/// (all nodes, node 0 first): at its node, or shared between its element's two nodes.
fn add_site_load(
    site: ContactSite,
    r: &[Matrix3<f64>],
    load: (Vector3<f64>, Vector3<f64>),
    f: &mut [Vector3<f64>],
    m: &mut [Vector3<f64>],
) {
    match site {
        ContactSite::Node(i) => {
            f[i] += load.0;
            m[i] += load.1;
        }
        ContactSite::Interior(e, h) => {
            let d = h.distribute(&r[e], &r[e + 1], &load.0, &load.1);
            f[e] += d[0];
            m[e] += d[1];
            f[e + 1] += d[2];
            m[e + 1] += d[3];
        }
    }
}

impl std::fmt::Debug for WireModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WireModel")
            .field("elements", &self.elements.len())
            .field("tube", &self.tube.is_some())
            .finish()
    }
}

/// The coordinates of one node that the model's tangents live in: the 6-vectors (δx, δθ) of the
/// columns of a basis b. The 3-D model has all six (M = 6, b = I); the planar model the two
/// in-plane translations and the rotation about the normal (M = 3), and its tangents are the full
/// ones projected, P·J·P with P = b·bᵀ.
#[derive(Debug, Clone, Copy)]
struct TangentBasis<const M: usize> {
    /// P = b·bᵀ, the projection onto the model's coordinates.
    p: Matrix6<f64>,
    /// b is the identity (the 3-D model): tangents are copied, not projected.
    identity: bool,
    /// Every column of b is ±1 in one row and zero elsewhere (a plane of motion spanned by
    /// two coordinate axes): (row, sign) of each column, with which the projection
    /// P·J·P is a scatter of J's entries, the same numbers without the products by zero.
    selection: Option<[(usize, f64); M]>,
}

impl TangentBasis<6> {
    fn full() -> Self {
        TangentBasis {
            p: Matrix6::identity(),
            identity: true,
            selection: None,
        }
    }
}

impl TangentBasis<3> {
    fn planar(p: &PlaneOfMotion) -> Self {
        let b = p.in_plane_basis();
        TangentBasis {
            p: b * b.transpose(),
            identity: false,
            selection: unit_column_selection(&b),
        }
    }
}

impl<const M: usize> TangentBasis<M> {
    /// P·J·P for a one-node 6×6 tangent J in the full coordinates: the model's own
    /// rows and columns of J (J itself for the 3-D model).
    fn project(&self, j: &Matrix6<f64>) -> Matrix6<f64> {
        if self.identity {
            return *j;
        }
        if let Some(sel) = &self.selection {
            // P is 1 on the selected diagonal entries (sᵢ² = 1) and 0 elsewhere.
            let mut out = Matrix6::zeros();
            for &(ri, _) in sel {
                for &(rj, _) in sel {
                    out[(ri, rj)] = j[(ri, rj)];
                }
            }
            return out;
        }
        self.p * j * self.p
    }

    /// [`TangentBasis::project`] block by block on a two-node 12×12 tangent.
    fn project_pair(&self, j: &SMatrix<f64, 12, 12>) -> SMatrix<f64, 12, 12> {
        if self.identity {
            return *j;
        }
        let mut out = SMatrix::<f64, 12, 12>::zeros();
        for (pr, pc) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let blk: Matrix6<f64> = j.fixed_view::<6, 6>(6 * pr, 6 * pc).into_owned();
            out.fixed_view_mut::<6, 6>(6 * pr, 6 * pc)
                .copy_from(&self.project(&blk));
        }
        out
    }
}

#[inline]
fn lift_vec<const N: usize>(v: &Vector3<f64>) -> Vector3<DualSVec64<N>> {
    v.map(DualSVec64::<N>::from_re)
}

#[inline]
fn grad<const N: usize>(x: &DualSVec64<N>) -> SVector<f64, N> {
    x.eps.0.unwrap_or_else(SVector::zeros)
}

/// Adds a 12×12 two-node Jacobian into the free-node block matrix (node 0 is prescribed).
fn add_pair(m: &mut BlockTridiagonal<6>, p: usize, jac: &nalgebra::SMatrix<f64, 12, 12>) {
    let q = p + 1;
    if p >= 1 {
        m.add_block(p - 1, p - 1, &jac.fixed_view::<6, 6>(0, 0));
        m.add_block(p - 1, q - 1, &jac.fixed_view::<6, 6>(0, 6));
        m.add_block(q - 1, p - 1, &jac.fixed_view::<6, 6>(6, 0));
    }
    m.add_block(q - 1, q - 1, &jac.fixed_view::<6, 6>(6, 6));
}

/// The cubic Hermite interpolation of an element's centerline at ξ ∈ [0, 1] from its end nodes
/// (positions x_p, x_q and tangents l₀·e_x^p, l₀·e_x^q, e_x the first material director):
/// x(ξ) = H₁x_p + H₂l₀e_x^p + H₃x_q + H₄l₀e_x^q with H₁ = 2ξ³ − 3ξ² + 1, H₂ = ξ³ − 2ξ² + ξ,
/// H₃ = 3ξ² − 2ξ³, H₄ = ξ³ − ξ², and the angular velocity interpolated linearly,
/// ω(ξ) = (1 − ξ)ω_p + ξω_q. At ξ = ½: x = (x_p + x_q)/2 + l₀/8·(e_x^p − e_x^q), the thesis' midpoint.
/// Velocities and virtual displacements follow from the same map, so the nodal loads of a point
/// load are the virtual-work-consistent ones ([`Hermite::distribute`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hermite {
    /// H₁, H₃: weights of x_p, x_q.
    h1: f64,
    h3: f64,
    /// l₀·H₂, l₀·H₄ [m]: weights of e_x^p, e_x^q.
    g2: f64,
    g4: f64,
    /// ξ.
    xi: f64,
}

impl Hermite {
    fn at(l0: f64, xi: f64) -> Self {
        let (x2, x3) = (xi * xi, xi * xi * xi);
        Hermite {
            h1: 2.0 * x3 - 3.0 * x2 + 1.0,
            h3: 3.0 * x2 - 2.0 * x3,
            g2: l0 * (x3 - 2.0 * x2 + xi),
            g4: l0 * (x3 - x2),
            xi,
        }
    }

    /// x(ξ).
    #[inline]
    fn point<T: RealField + Copy>(
        &self,
        xp: &Vector3<T>,
        rp: &Matrix3<T>,
        xq: &Vector3<T>,
        rq: &Matrix3<T>,
    ) -> Vector3<T> {
        let exp: Vector3<T> = rp.column(0).into();
        let exq: Vector3<T> = rq.column(0).into();
        if self.xi == 0.5 {
            // The thesis' midpoint, in the operation order it always had (bit for bit).
            return (xp + xq) * c::<T>(0.5) + (exp - exq) * c::<T>(self.g2);
        }
        xp * c::<T>(self.h1) + xq * c::<T>(self.h3) + exp * c::<T>(self.g2) + exq * c::<T>(self.g4)
    }

    /// Velocity and angular velocity at ξ, consistent with [`Hermite::point`].
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn rates<T: RealField + Copy>(
        &self,
        rp: &Matrix3<T>,
        rq: &Matrix3<T>,
        vp: &Vector3<T>,
        wp: &Vector3<T>,
        vq: &Vector3<T>,
        wq: &Vector3<T>,
    ) -> (Vector3<T>, Vector3<T>) {
        let exp: Vector3<T> = rp.column(0).into();
        let exq: Vector3<T> = rq.column(0).into();
        if self.xi == 0.5 {
            let h: T = c(0.5);
            return (
                (vp + vq) * h + (wp.cross(&exp) - wq.cross(&exq)) * c::<T>(self.g2),
                (wp + wq) * h,
            );
        }
        (
            vp * c::<T>(self.h1)
                + vq * c::<T>(self.h3)
                + wp.cross(&exp) * c::<T>(self.g2)
                + wq.cross(&exq) * c::<T>(self.g4),
            wp * c::<T>(1.0 - self.xi) + wq * c::<T>(self.xi),
        )
    }

    /// The linear map G (6×12) of [`Hermite::rates`] from the nodal rates (v_p, ω_p, v_q, ω_q) to
    /// (v, ω) at ξ: v = H₁v_p − l₀H₂[e_x^p]×ω_p + H₃v_q − l₀H₄[e_x^q]×ω_q, ω = (1 − ξ)ω_p + ξω_q.
    /// [`Hermite::distribute`] is its transpose, so a point's rate Jacobian C maps to the nodes
    /// as Gᵀ·C·G ([`Hermite::map_rate_jacobian`], which the tests check against this map).
    #[cfg(test)]
    fn rate_map(&self, rp: &Matrix3<f64>, rq: &Matrix3<f64>) -> SMatrix<f64, 6, 12> {
        let exp: Vector3<f64> = rp.column(0).into();
        let exq: Vector3<f64> = rq.column(0).into();
        let (g2, g4) = (self.g2, self.g4);
        let mut g = SMatrix::<f64, 6, 12>::zeros();
        let id = Matrix3::<f64>::identity();
        g.fixed_view_mut::<3, 3>(0, 0).copy_from(&(id * self.h1));
        g.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(skew(&exp) * -g2));
        g.fixed_view_mut::<3, 3>(0, 6).copy_from(&(id * self.h3));
        g.fixed_view_mut::<3, 3>(0, 9)
            .copy_from(&(skew(&exq) * -g4));
        g.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(id * (1.0 - self.xi)));
        g.fixed_view_mut::<3, 3>(3, 9).copy_from(&(id * self.xi));
        g
    }

    /// Gᵀ·C·G (G the rate map of [`Hermite::rates`]) for a point's 6×6 rate Jacobian
    /// C = [A, B; E, D] (F and M in v and ω), block by block: with X_p = [e_x^p]×, X_q = [e_x^q]× and the column blocks
    /// (T_j; U_j) of C·G — (H₁A; H₁E), (−l₀H₂·A·X_p + (1 − ξ)B; −l₀H₂·E·X_p + (1 − ξ)D),
    /// (H₃A; H₃E), (−l₀H₄·A·X_q + ξB; −l₀H₄·E·X_q + ξD) — the row blocks of Gᵀ·(C·G) are
    /// H₁T_j, l₀H₂·X_p·T_j + (1 − ξ)U_j, H₃T_j and l₀H₄·X_q·T_j + ξU_j (Xᵀ = −X).
    fn map_rate_jacobian(
        &self,
        rp: &Matrix3<f64>,
        rq: &Matrix3<f64>,
        c: &Matrix6<f64>,
    ) -> SMatrix<f64, 12, 12> {
        let xp = skew(&rp.column(0).into_owned());
        let xq = skew(&rq.column(0).into_owned());
        let (g2, g4) = (self.g2, self.g4);
        let (wp, wq) = (1.0 - self.xi, self.xi);
        let a: Matrix3<f64> = c.fixed_view::<3, 3>(0, 0).into_owned();
        let b: Matrix3<f64> = c.fixed_view::<3, 3>(0, 3).into_owned();
        let e: Matrix3<f64> = c.fixed_view::<3, 3>(3, 0).into_owned();
        let d: Matrix3<f64> = c.fixed_view::<3, 3>(3, 3).into_owned();
        let cols = [
            (a * self.h1, e * self.h1),
            (a * xp * -g2 + b * wp, e * xp * -g2 + d * wp),
            (a * self.h3, e * self.h3),
            (a * xq * -g4 + b * wq, e * xq * -g4 + d * wq),
        ];
        self.distribute_columns(&xp, &xq, &cols)
    }

    /// Gᵀ·A for A (6×12) given as its column blocks (T_j; U_j) (the F rows and the M rows): the
    /// row blocks H₁T_j, l₀H₂·X_p·T_j + (1 − ξ)U_j, H₃T_j and l₀H₄·X_q·T_j + ξU_j, with
    /// X_p = [e_x^p]×, X_q = [e_x^q]× ([`Hermite::distribute`] applied to each column).
    fn distribute_columns(
        &self,
        xp: &Matrix3<f64>,
        xq: &Matrix3<f64>,
        cols: &[(Matrix3<f64>, Matrix3<f64>); 4],
    ) -> SMatrix<f64, 12, 12> {
        let (wp, wq) = (1.0 - self.xi, self.xi);
        let mut out = SMatrix::<f64, 12, 12>::zeros();
        for (j, (t, u)) in cols.iter().enumerate() {
            let rows = [
                t * self.h1,
                xp * t * self.g2 + u * wp,
                t * self.h3,
                xq * t * self.g4 + u * wq,
            ];
            for (i, blk) in rows.iter().enumerate() {
                out.fixed_view_mut::<3, 3>(3 * i, 3 * j).copy_from(blk);
            }
        }
        out
    }

    /// The stiffness of a point load (F, M)(x, v, ω) at ξ on the nodes: the derivative of
    /// [`Hermite::distribute`]'s nodal loads in (δx_p, δθ_p, δx_q, δθ_q), the nodal rates held.
    /// With J_x = ∂(F, M)/∂x and J_v = ∂(F, M)/∂v (6×3 each), the point moves as
    /// δx(ξ) = X·δu = H₁δx_p − l₀H₂[e_x^p]×δθ_p + H₃δx_q − l₀H₄[e_x^q]×δθ_q and its velocity as
    /// δv(ξ) = V·δu = l₀H₂·W_p·δθ_p + l₀H₄·W_q·δθ_q, W = (ω·e_x)·I − e_x·ωᵀ (from
    /// δ(ω × e_x) = ω × (δθ × e_x); ω(ξ) does not move). The stiffness is Gᵀ·(J_x·X + J_v·V)
    /// plus the turn of the lever arms, l₀H₂·(e_x^p·Fᵀ − (F·e_x^p)·I) in (θ_p, θ_p) and
    /// l₀H₄·(e_x^q·Fᵀ − (F·e_x^q)·I) in (θ_q, θ_q).
    #[allow(clippy::too_many_arguments)]
    fn map_position_jacobian(
        &self,
        rp: &Matrix3<f64>,
        rq: &Matrix3<f64>,
        wp: &Vector3<f64>,
        wq: &Vector3<f64>,
        jx: &SMatrix<f64, 6, 3>,
        jv: &SMatrix<f64, 6, 3>,
        force: &Vector3<f64>,
    ) -> SMatrix<f64, 12, 12> {
        let exp: Vector3<f64> = rp.column(0).into();
        let exq: Vector3<f64> = rq.column(0).into();
        let (sxp, sxq) = (skew(&exp), skew(&exq));
        let (g2, g4) = (self.g2, self.g4);
        let id = Matrix3::<f64>::identity();
        let turn = |e: &Vector3<f64>, w: &Vector3<f64>| id * w.dot(e) - e * w.transpose();
        // The column blocks of A = J_x·X + J_v·V, split into their F and M rows.
        let split = |a: SMatrix<f64, 6, 3>| -> (Matrix3<f64>, Matrix3<f64>) {
            (
                a.fixed_view::<3, 3>(0, 0).into(),
                a.fixed_view::<3, 3>(3, 0).into(),
            )
        };
        let cols = [
            split(jx * self.h1),
            split(jx * (sxp * -g2) + jv * (turn(&exp, wp) * g2)),
            split(jx * self.h3),
            split(jx * (sxq * -g4) + jv * (turn(&exq, wq) * g4)),
        ];
        let mut out = self.distribute_columns(&sxp, &sxq, &cols);
        let lever = |e: &Vector3<f64>| e * force.transpose() - id * force.dot(e);
        let mut pp = out.fixed_view_mut::<3, 3>(3, 3);
        pp += lever(&exp) * g2;
        let mut qq = out.fixed_view_mut::<3, 3>(9, 9);
        qq += lever(&exq) * g4;
        out
    }

    /// Virtual-work-consistent nodal loads (f_p, τ_p, f_q, τ_q) of a load (F, M) at ξ.
    #[inline]
    fn distribute<T: RealField + Copy>(
        &self,
        rp: &Matrix3<T>,
        rq: &Matrix3<T>,
        force: &Vector3<T>,
        moment: &Vector3<T>,
    ) -> [Vector3<T>; 4] {
        let exp: Vector3<T> = rp.column(0).into();
        let exq: Vector3<T> = rq.column(0).into();
        if self.xi == 0.5 {
            let h: T = c(0.5);
            let k: T = c(self.g2);
            return [
                force * h,
                moment * h + exp.cross(force) * k,
                force * h,
                moment * h - exq.cross(force) * k,
            ];
        }
        [
            force * c::<T>(self.h1),
            moment * c::<T>(1.0 - self.xi) + exp.cross(force) * c::<T>(self.g2),
            force * c::<T>(self.h3),
            moment * c::<T>(self.xi) + exq.cross(force) * c::<T>(self.g4),
        ]
    }
}

/// Gauss–Legendre points and weights on [0, 1], for `n` = 1..=6.
fn gauss_legendre_unit(n: usize) -> Vec<(f64, f64)> {
    let (x, w): (&[f64], &[f64]) = match n {
        1 => (&[0.0], &[2.0]),
        2 => (
            &[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
            &[1.0, 1.0],
        ),
        3 => (
            &[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            &[5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
        ),
        4 => (
            &[
                -0.861_136_311_594_052_6,
                -0.339_981_043_584_856_3,
                0.339_981_043_584_856_3,
                0.861_136_311_594_052_6,
            ],
            &[
                0.347_854_845_137_453_9,
                0.652_145_154_862_546_1,
                0.652_145_154_862_546_1,
                0.347_854_845_137_453_9,
            ],
        ),
        5 => (
            &[
                -0.906_179_845_938_664,
                -0.538_469_310_105_683,
                0.0,
                0.538_469_310_105_683,
                0.906_179_845_938_664,
            ],
            &[
                0.236_926_885_056_189_1,
                0.478_628_670_499_366_5,
                0.568_888_888_888_888_9,
                0.478_628_670_499_366_5,
                0.236_926_885_056_189_1,
            ],
        ),
        _ => (
            &[
                -0.932_469_514_203_152,
                -0.661_209_386_466_264_5,
                -0.238_619_186_083_196_9,
                0.238_619_186_083_196_9,
                0.661_209_386_466_264_5,
                0.932_469_514_203_152,
            ],
            &[
                0.171_324_492_379_170_3,
                0.360_761_573_048_138_6,
                0.467_913_934_572_691,
                0.467_913_934_572_691,
                0.360_761_573_048_138_6,
                0.171_324_492_379_170_3,
            ],
        ),
    };
    x.iter()
        .zip(w)
        .map(|(&xi, &wi)| (0.5 * (xi + 1.0), 0.5 * wi))
        .collect()
}

/// Position, velocity and angular velocity of a contact site's centerline point.
#[inline]
fn site_kinematics(
    site: ContactSite,
    all: &NodeStates,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    match site {
        ContactSite::Node(i) => (all.x[i], all.v[i], all.w[i]),
        ContactSite::Interior(e, h) => {
            let (p, q) = (e, e + 1);
            let x = h.point(&all.x[p], &all.r[p], &all.x[q], &all.r[q]);
            let (v, w) = h.rates(
                &all.r[p], &all.r[q], &all.v[p], &all.w[p], &all.v[q], &all.w[q],
            );
            (x, v, w)
        }
    }
}

/// The wall's load at a point and its derivative in the point's position.
struct WallStiffness {
    /// F \[N\].
    force: Vector3<f64>,
    /// ∂(F, M)/∂x (6×3) \[N/m, N\].
    jx: SMatrix<f64, 6, 3>,
}

/// [`ContactLaw::load`] at the point x (velocity v, angular velocity ω, projection `proj`) with
/// its derivative in x, on 3-component dual numbers seeded with x; None where the point is in
/// the no-contact region.
fn wall_load_and_position_jacobian(
    law: &ContactLaw,
    x: &Vector3<f64>,
    v: &Vector3<f64>,
    w: &Vector3<f64>,
    proj: &crate::geometry::Projection,
    weight: f64,
    lagged: bool,
) -> Option<WallStiffness> {
    let xd = Vector3::from_fn(|a, _| {
        DualSVec64::<3>::new(x[a], Derivative::some(SVector::<f64, 3>::ith(a, 1.0)))
    });
    let cl = law.load(
        &xd,
        &lift_vec::<3>(v),
        &lift_vec::<3>(w),
        x,
        proj,
        weight,
        lagged,
    )?;
    let mut jx = SMatrix::<f64, 6, 3>::zeros();
    for a in 0..3 {
        jx.set_row(a, &grad(&cl.force[a]).transpose());
        jx.set_row(3 + a, &grad(&cl.moment[a]).transpose());
    }
    Some(WallStiffness {
        force: cl.force.map(|d| d.re),
        jx,
    })
}

impl WireModel {
    /// Builds the model from a validated scene, with the scene's own input profiles as the motion.
    pub fn from_scene(scene: &ValidatedScene) -> Self {
        let motion = ProfileMotion {
            translation: scene.inputs.translation.clone(),
            rotation: scene.inputs.rotation.clone(),
        };
        Self::new(scene, Box::new(motion))
    }

    /// Builds the model from a validated scene and an external source of proximal motion.
    pub fn new(scene: &ValidatedScene, motion: Box<dyn MotionSource>) -> Self {
        let w = &scene.wire;
        let n_el = w.element_lengths.len();
        let centerline = scene.tube.as_ref().map(|t| &t.centerline);
        let (xs, rs) = lay_along(centerline, w.proximal_arclength, &w.element_lengths);
        let elements: Vec<ElementProps> = w
            .element_lengths
            .iter()
            .map(|&l0| {
                let mut eps0 = SVector::<f64, 6>::zeros();
                if let Some(rc) = w.precurvature_radius {
                    // Stress-free arc of radius R_c curving toward the section's +y axis: the chord
                    // makes the angle l₀/(2R_c) with both end triads, ε₅ = ε₆ = l₀·l₀/(2R_c).
                    let e = l0 * (l0 / (2.0 * rc));
                    eps0[4] = e;
                    eps0[5] = e;
                }
                ElementProps {
                    l0,
                    eps0,
                    // An axially rigid wire carries its tension in the constraint forces instead.
                    k_axial: if w.axially_rigid { 0.0 } else { w.ea / l0 },
                    k_torsion: w.gj / l0.powi(3),
                    k_bend_y: w.ei_y / l0.powi(3),
                    k_bend_z: w.ei_z / l0.powi(3),
                    damping: w.structural_damping,
                }
            })
            .collect();
        let n_nodes = n_el + 1;
        let mut node_mass = vec![0.0; n_nodes];
        let mut node_inertia = vec![Vector3::zeros(); n_nodes];
        for (e, &l0) in w.element_lengths.iter().enumerate() {
            let bending = match w.mass_lumping {
                MassLumping::Hrz => HRZ_BENDING_INERTIA * w.rho_a * l0.powi(3),
                MassLumping::Nodal => 0.0,
            };
            for node in [e, e + 1] {
                node_mass[node] += 0.5 * l0 * w.rho_a;
                node_inertia[node] += Vector3::new(w.rho_j, w.rho_i, w.rho_i) * (0.5 * l0)
                    + Vector3::new(0.0, bending, bending);
            }
        }
        node_mass[n_el] += scene.tip.mass;
        node_inertia[n_el] += Vector3::from(scene.tip.inertia);

        let tube = scene.tube.as_ref().map(|t| {
            let law = ContactLaw {
                a: t.inner_radius - w.radius,
                b: t.inner_radius + t.transition - w.radius,
                k: t.wall_stiffness,
                c_w: t.wall_damping,
                mu: scene.contact.mu,
                c_v: scene.contact.c_v,
                r_o: w.radius,
                mouth_length: t.mouth_length,
                tube_length: t.centerline.length(),
            };
            let mut sites = Vec::new();
            match t.contact_points {
                ContactPoints::Nodes => {
                    for i in 0..n_nodes {
                        sites.push((ContactSite::Node(i), 1.0));
                    }
                }
                ContactPoints::NodesAndMidpoints => {
                    // Simpson's rule per element: l/6 at each end, 2l/3 at the midpoint.
                    for i in 0..n_nodes {
                        let left = if i > 0 { w.element_lengths[i - 1] } else { 0.0 };
                        let right = if i < n_el { w.element_lengths[i] } else { 0.0 };
                        sites.push((ContactSite::Node(i), (left + right) / 6.0));
                    }
                    for (e, &l0) in w.element_lengths.iter().enumerate() {
                        sites.push((
                            ContactSite::Interior(e, Hermite::at(l0, 0.5)),
                            2.0 * l0 / 3.0,
                        ));
                    }
                }
                ContactPoints::Line { points_per_element } => {
                    // Gauss–Legendre along each element on the interpolated centerline.
                    let rule = gauss_legendre_unit(points_per_element);
                    for (e, &l0) in w.element_lengths.iter().enumerate() {
                        for &(xi, wi) in &rule {
                            sites.push((ContactSite::Interior(e, Hermite::at(l0, xi)), wi * l0));
                        }
                    }
                }
            }
            TubeContact {
                centerline: t.centerline.clone(),
                law,
                sites,
            }
        });
        let n_sites = tube.as_ref().map_or(0, |t| t.sites.len());
        let exit_tangent = scene
            .tube
            .as_ref()
            .map_or(Vector3::x(), |t| t.centerline.exit_tangent());
        let tip_spring = scene.tip.spring.map(|s| TipSpringLoad {
            stiffness: s.stiffness,
            initial_extension: s.initial_extension,
            direction: exit_tangent,
            reference: xs[n_el],
        });
        let mut all = NodeStates::zeros(n_nodes);
        all.x.clone_from(&xs);
        all.r.clone_from(&rs);
        WireModel {
            elements,
            node_mass,
            node_inertia,
            tube,
            hints: vec![None; n_sites],
            slips: vec![None; n_sites],
            normals: vec![None; n_sites],
            lag: vec![None; n_sites],
            lag_active: false,
            relag_f: vec![Vector3::zeros(); n_nodes],
            relag_m: vec![Vector3::zeros(); n_nodes],
            relag_power: 0.0,
            anchors: vec![None; n_sites],
            broad_phase: scene.fidelity.broad_phase,
            plane: scene.fidelity.planar,
            at_rest: false,
            tip_spring,
            gravity: scene.gravity,
            tip_load: (Vector3::zeros(), Vector3::zeros()),
            twist: TipTwist {
                reference: rs[n_el],
                axis: exit_tangent,
                unwrapped: 0.0,
                previous: 0.0,
            },
            axial_lengths: w.axially_rigid.then(|| w.element_lengths.clone()),
            platform_origin: scene.platform.origin,
            proximal_x0: xs[0],
            proximal_r0: rs[0],
            motion,
            initial_x: xs,
            initial_r: rs,
            all,
            load_f: vec![Vector3::zeros(); n_nodes],
            load_m: vec![Vector3::zeros(); n_nodes],
            sigma: vec![SVector::zeros(); n_el],
            summary: ContactSummary::default(),
            spring_force: 0.0,
            actuator_wrench: (Vector3::zeros(), Vector3::zeros()),
            reported: ReportedEvaluation::new(n_nodes),
            evaluations: 0,
        }
    }

    /// Number of elements N (nodes 0..=N).
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }
    pub fn elements(&self) -> &[ElementProps] {
        &self.elements
    }
    /// Laid-out configuration of the free nodes, at rest.
    pub fn initial_states(&self) -> NodeStates {
        NodeStates {
            x: self.initial_x[1..].to_vec(),
            r: self.initial_r[1..].to_vec(),
            v: vec![Vector3::zeros(); self.elements.len()],
            w: vec![Vector3::zeros(); self.elements.len()],
        }
    }
    /// Replaces the source of the proximal motion (the FMU feeds the master's inputs).
    pub fn set_motion(&mut self, motion: Box<dyn MotionSource>) {
        self.motion = motion;
    }
    pub fn motion(&self) -> &dyn MotionSource {
        self.motion.as_ref()
    }
    /// Proximal node state (x, R, v, ω, a, α) at time t.
    pub fn proximal_state(&self, t: f64) -> ProximalState {
        let ProximalMotion {
            translation: tr,
            rotation: rot,
        } = self.motion.sample(t);
        let ex = Vector3::x();
        (
            self.proximal_x0 + ex * tr.position,
            exp_so3(&(ex * rot.position)) * self.proximal_r0,
            ex * tr.velocity,
            ex * rot.velocity,
            ex * tr.acceleration,
            ex * rot.acceleration,
        )
    }
    pub fn tube_centerline(&self) -> Option<&Centerline> {
        self.tube.as_ref().map(|t| &t.centerline)
    }
    pub fn has_tip_spring(&self) -> bool {
        self.tip_spring.is_some()
    }
    /// Unit direction of the tip spring's pull (the tube's exit tangent; +X without a tube).
    pub fn exit_tangent(&self) -> Vector3<f64> {
        self.tube
            .as_ref()
            .map_or(Vector3::x(), |t| t.centerline.exit_tangent())
    }

    /// The quadrature rates of the evaluation in the buffers (the friction power, the power the
    /// prescribed proximal motion delivers) and the actuator wrench, for node 0 at (R₀, v₀, ω₀)
    /// with the accelerations (a₀, α₀): the wrench that keeps node 0 on its path,
    /// m₀a₀ − f₀ and J₀α₀ + ω₀×J₀ω₀ − τ₀, times the node's velocity.
    fn actuator_power(
        &mut self,
        r0: &Matrix3<f64>,
        v0: &Vector3<f64>,
        w0: &Vector3<f64>,
        a0: &Vector3<f64>,
        al0: &Vector3<f64>,
    ) -> QuadratureRates {
        let js0 = crate::integrator::spatial_inertia(r0, &self.node_inertia[0]);
        let f_act = a0 * self.node_mass[0] - self.load_f[0];
        let m_act = js0 * al0 + w0.cross(&(js0 * w0)) - self.load_m[0];
        self.actuator_wrench = (f_act, m_act);
        QuadratureRates::new(self.summary.friction_power, f_act.dot(v0) + m_act.dot(w0))
    }

    /// Node 0's state at time t as the evaluations take it: [`WireModel::proximal_state`], at rest
    /// while `at_rest`.
    fn proximal_state_held(&self, t: f64) -> ProximalState {
        let mut prox = self.proximal_state(t);
        if self.at_rest {
            // Static equilibrium: the proximal node is held where it is, not moving.
            prox.2 = Vector3::zeros();
            prox.3 = Vector3::zeros();
            prox.4 = Vector3::zeros();
            prox.5 = Vector3::zeros();
        }
        prox
    }

    /// Copies the free nodes and the prescribed node 0 at time t into `all`; returns node 0's
    /// state (for the reaction and the actuator power).
    fn fill_all(&mut self, t: f64, s: &NodeStates) -> ProximalState {
        let prox = self.proximal_state_held(t);
        let (x0, r0, v0, w0, _, _) = prox;
        self.all.x[0] = x0;
        self.all.r[0] = r0;
        self.all.v[0] = v0;
        self.all.w[0] = w0;
        for i in 0..s.len() {
            self.all.x[i + 1] = s.x[i];
            self.all.r[i + 1] = s.r[i];
            self.all.v[i + 1] = s.v[i];
            self.all.w[i + 1] = s.w[i];
        }
        prox
    }

    /// Evaluates the loads on all nodes into the scratch buffers; returns the friction power.
    fn evaluate_all(&mut self, t: f64, s: &NodeStates) -> Result<QuadratureRates, SystemError> {
        self.reported.valid = false;
        self.evaluations += 1;
        let (_, r0, v0, w0, a0, al0) = self.fill_all(t, s);
        let n = self.all.len();
        for i in 0..n {
            self.load_f[i] = self.gravity * self.node_mass[i];
            self.load_m[i] = Vector3::zeros();
        }
        for (e, props) in self.elements.iter().enumerate() {
            let (p, q) = (e, e + 1);
            let rates = [self.all.v[p], self.all.w[p], self.all.v[q], self.all.w[q]];
            let (l, sigma) = element_loads(
                props,
                &self.all.x[p],
                &self.all.r[p],
                &self.all.x[q],
                &self.all.r[q],
                Some(&rates),
            );
            self.load_f[p] += l[0];
            self.load_m[p] += l[1];
            self.load_f[q] += l[2];
            self.load_m[q] += l[3];
            self.sigma[e] = sigma;
        }
        let mut summary = ContactSummary::default();
        if self.lag_active {
            self.relag_f.fill(Vector3::zeros());
            self.relag_m.fill(Vector3::zeros());
            self.relag_power = 0.0;
        }
        if let Some(tube) = &self.tube {
            for (k, &(site, weight)) in tube.sites.iter().enumerate() {
                let (xo, vo, wo) = site_kinematics(site, &self.all);
                self.slips[k] = None;
                self.normals[k] = None;
                let mut load = (Vector3::zeros(), Vector3::zeros());
                let mut loaded = false;
                // Under a lag: the thesis friction at this state minus the lagged one.
                let mut relag = (Vector3::zeros(), Vector3::zeros(), 0.0);
                if let (true, Some(lag)) = (self.lag_active, self.lag[k]) {
                    loaded = true;
                    // Friction with the lagged normal force acts whether or not the point is in
                    // contact now (the stage's outer iteration updates the lag).
                    let fr = tube.law.lagged_friction(&vo, &wo, &lag);
                    relag = (-fr.force, -fr.moment, -fr.power);
                    summary.friction_power += fr.power;
                    let p_contact = xo + lag.e1 * tube.law.r_o;
                    summary.tube_force -= fr.force;
                    summary.tube_moment -= (p_contact - self.platform_origin).cross(&fr.force);
                    load = (fr.force, fr.moment);
                }
                if !self.certainly_free(k, &xo, tube.law.a) {
                    match tube.centerline.project(&xo, self.hints[k]) {
                        None => {
                            self.hints[k] = None;
                            self.anchors[k] = None;
                        }
                        Some(proj) => {
                            self.hints[k] = Some(proj.hint);
                            self.anchors[k] = Some(BroadPhaseAnchor {
                                position: xo,
                                distance: proj.distance,
                            });
                            let lagged = self.lag_active;
                            if let Some(cl) =
                                tube.law.load(&xo, &vo, &wo, &xo, &proj, weight, lagged)
                            {
                                if cl.f_n < 0.0 {
                                    summary.count += 1;
                                    let now = LaggedNormal {
                                        f_n: cl.f_n,
                                        e1: cl.e1,
                                    };
                                    self.normals[k] = Some(now);
                                    if lagged && tube.law.mu > 0.0 {
                                        let fr = tube.law.lagged_friction(&vo, &wo, &now);
                                        relag.0 += fr.force;
                                        relag.1 += fr.moment;
                                        relag.2 += fr.power;
                                    }
                                    if tube.law.mu > 0.0 && !lagged {
                                        self.slips[k] = Some((cl.slip, cl.e1));
                                    }
                                }
                                summary.friction_power += cl.friction_power;
                                let p_contact = xo + cl.e1 * tube.law.r_o;
                                summary.tube_force -= cl.force;
                                summary.tube_moment -=
                                    (p_contact - self.platform_origin).cross(&cl.force);
                                load.0 += cl.force;
                                load.1 += cl.moment;
                                loaded = true;
                            }
                        }
                    }
                }
                if !loaded {
                    continue;
                }
                summary.max_force = summary.max_force.max(load.0.norm());
                add_site_load(site, &self.all.r, load, &mut self.load_f, &mut self.load_m);
                if self.lag_active {
                    self.relag_power += relag.2;
                    let d = (relag.0, relag.1);
                    add_site_load(site, &self.all.r, d, &mut self.relag_f, &mut self.relag_m);
                }
            }
        }
        self.load_f[n - 1] += self.tip_load.0;
        self.load_m[n - 1] += self.tip_load.1;
        self.spring_force = 0.0;
        if let Some(sp) = &self.tip_spring {
            let tip = n - 1;
            let f = sp.stiffness * sp.extension(&self.all.x[tip]);
            self.load_f[tip] += sp.direction * f;
            self.spring_force = f;
        }
        self.summary = summary;
        let power = self.actuator_power(&r0, &v0, &w0, &a0, &al0);
        for i in 0..n {
            if !(self.load_f[i].iter().all(|z| z.is_finite())
                && self.load_m[i].iter().all(|z| z.is_finite()))
            {
                return Err(SystemError(format!(
                    "non-finite load at node {i} (t = {t} s)"
                )));
            }
        }
        Ok(power)
    }

    /// The power of the kept [`WireModel::report`] evaluation when an evaluation at `t` and `s`
    /// would have its inputs exactly (no friction lag active): its hints and anchors are installed
    /// and its loads left in the buffers. None: evaluate.
    fn take_over_report(&mut self, t: f64, s: &NodeStates) -> Option<QuadratureRates> {
        if !self.reported.valid || self.lag_active {
            return None;
        }
        let (_, r0, v0, w0, a0, al0) = self.fill_all(t, s);
        let rec = &mut self.reported;
        if !rec.matches(t, &self.all, &self.tip_load) {
            return None;
        }
        rec.valid = false;
        std::mem::swap(&mut rec.hints, &mut self.hints);
        std::mem::swap(&mut rec.anchors, &mut self.anchors);
        // Node 0's accelerations enter the actuator's wrench and power alone: an input path
        // restarted at the communication point changes them there (a sampled input's ramp).
        Some(self.actuator_power(&r0, &v0, &w0, &a0, &al0))
    }

    /// The f64 load evaluations this model has made (a [`MechanicalSystem::loads`] call that takes
    /// over a report makes none).
    pub fn evaluation_count(&self) -> u64 {
        self.evaluations
    }

    /// Warm-start hints of the closest-point searches (part of a complete snapshot: a Bézier
    /// projection started elsewhere converges to the same point only up to round-off).
    pub fn hints(&self) -> &[Option<ProjectionHint>] {
        &self.hints
    }
    pub fn set_hints(&mut self, hints: &[Option<ProjectionHint>]) {
        self.reported.valid = false;
        self.hints.clear();
        self.hints.extend_from_slice(hints);
    }
    /// With the broad phase on: true when contact site `k`, now at `p`, is certainly in the
    /// no-contact region x_n < `a` (see [`BroadPhaseAnchor`]), so its search can be skipped.
    #[inline]
    fn certainly_free(&self, k: usize, p: &Vector3<f64>, a: f64) -> bool {
        self.broad_phase
            && self.anchors[k].is_some_and(|b| b.distance + (p - b.position).norm() < a)
    }

    /// Holds the proximal node at rest in every evaluation (see the `at_rest` field).
    pub fn set_at_rest(&mut self, at_rest: bool) {
        self.at_rest = at_rest;
    }

    /// Broad-phase anchors of the contact sites (part of a snapshot: restoring them keeps a
    /// rolled-back run bit-identical to the original).
    pub fn broad_phase_anchors(&self) -> &[Option<BroadPhaseAnchor>] {
        &self.anchors
    }
    pub fn set_broad_phase_anchors(&mut self, anchors: &[Option<BroadPhaseAnchor>]) {
        self.reported.valid = false;
        self.anchors.clear();
        self.anchors.extend_from_slice(anchors);
    }

    /// Measures the tip twist from this orientation of the tip on (after the static equilibrium).
    pub fn set_twist_reference(&mut self, r_tip: &Matrix3<f64>) {
        self.twist.reference = *r_tip;
        self.twist.unwrapped = 0.0;
        self.twist.previous = 0.0;
    }
    /// (unwrapped tip rotation \[rad\], last wrapped value \[rad\]).
    pub fn tip_twist(&self) -> (f64, f64) {
        (self.twist.unwrapped, self.twist.previous)
    }
    pub fn set_tip_twist(&mut self, unwrapped: f64, previous: f64) {
        self.twist.unwrapped = unwrapped;
        self.twist.previous = previous;
    }

    /// Sets a constant (dead) external force \[N\] and moment [N·m] on the tip node. A planar
    /// model drops to 3-D when the load leaves its plane (a force along the normal, a moment
    /// about an in-plane axis).
    pub fn set_tip_load(&mut self, force: Vector3<f64>, moment: Vector3<f64>) {
        self.tip_load = (force, moment);
        if let Some(p) = self.plane {
            let m_in_plane = moment - p.normal * p.normal.dot(&moment);
            if force.dot(&p.normal) != 0.0 || m_in_plane != Vector3::zeros() {
                self.leave_plane();
            }
        }
    }

    /// The planar model's plane, None for the 3-D model.
    pub fn plane_of_motion(&self) -> Option<PlaneOfMotion> {
        self.plane
    }

    /// Drops the planar model to the full 3-D model (for good: a planar state is a valid 3-D
    /// state, so the switch is exact at any instant).
    pub fn leave_plane(&mut self) {
        self.reported.valid = false;
        self.plane = None;
    }

    /// Restores the planar flag from a snapshot (only back to the scene's plane).
    pub fn set_plane_of_motion(&mut self, plane: Option<PlaneOfMotion>) {
        self.reported.valid = false;
        self.plane = plane;
    }

    /// Mechanical energy at a state \[J\]: (kinetic, beam strain, wall contact potential, tip-spring
    /// potential). The contact potential is the mouth factor times the elastic part of Eq. 4.16
    /// integrated ([`ContactLaw::elastic_potential`]), times the site's weight.
    pub fn energy(&mut self, t: f64, s: &NodeStates) -> Energy {
        self.fill_all(t, s);
        let all = &self.all;
        let mut e = Energy::default();
        for i in 0..all.len() {
            let js = crate::integrator::spatial_inertia(&all.r[i], &self.node_inertia[i]);
            e.kinetic += 0.5 * self.node_mass[i] * all.v[i].norm_squared()
                + 0.5 * all.w[i].dot(&(js * all.w[i]));
            e.gravity -= self.node_mass[i] * self.gravity.dot(&all.x[i]);
        }
        for (el, props) in self.elements.iter().enumerate() {
            let d = super::beam::deformation(
                props.l0,
                &all.x[el],
                &all.r[el],
                &all.x[el + 1],
                &all.r[el + 1],
            );
            let strain = d.eps - props.eps0;
            e.strain += 0.5 * strain.dot(&props.stiffness_times(&strain));
        }
        if let Some(tube) = &self.tube {
            let law = tube.law;
            for &(site, weight) in &tube.sites {
                let (xo, _, _) = site_kinematics(site, all);
                let Some(proj) = tube.centerline.project(&xo, None) else {
                    continue;
                };
                // The mouths scale the wall's potential: w(s, x_n)·U(x_n).
                e.contact += weight
                    * law.mouth_weight(proj.s, proj.distance).0
                    * law.elastic_potential(proj.distance);
            }
        }
        if let Some(sp) = &self.tip_spring {
            let ext = sp.extension(&all.x[all.len() - 1]);
            e.spring = 0.5 * sp.stiffness * ext * ext;
        }
        e
    }

    /// Evaluates the loads and returns the report the outputs need (proximal load, stresses,
    /// contact summary, spring force).
    ///
    /// The evaluation is kept for the next step's first one at the same inputs
    /// (`ReportedEvaluation` in this file): a [`MechanicalSystem::loads`] call whose inputs match
    /// it bit for bit takes it over. The model's hints and anchors are left as they were.
    pub fn report(&mut self, t: f64, s: &NodeStates) -> Result<LoadReport, SystemError> {
        let rec = &mut self.reported;
        rec.hints.clone_from(&self.hints);
        rec.anchors.clone_from(&self.anchors);
        let evaluated = self.evaluate_all(t, s);
        let rec = &mut self.reported;
        std::mem::swap(&mut rec.hints, &mut self.hints);
        std::mem::swap(&mut rec.anchors, &mut self.anchors);
        evaluated?;
        if !self.lag_active {
            let rec = &mut self.reported;
            rec.valid = true;
            rec.t = t;
            rec.all.clone_from(&self.all);
            rec.tip_load = self.tip_load;
        }
        Ok(LoadReport {
            actuator_wrench: self.actuator_wrench,
            sigma: self.sigma.clone(),
            contact: self.summary,
            spring_force: self.spring_force,
        })
    }
}

impl WireModel {
    /// The tangents in the coordinates of `basis` (see [`TangentBasis`]).
    fn tangents_in<const M: usize>(
        &mut self,
        t: f64,
        s: &NodeStates,
        k: &mut BlockTridiagonal<6>,
        cm: &mut BlockTridiagonal<6>,
        basis: &TangentBasis<M>,
        part: Option<TangentPart>,
    ) -> Result<(), SystemError> {
        self.fill_all(t, s);
        k.set_zero();
        cm.set_zero();
        // Slow: the beam, the tip spring and the contact's stiffness; fast: the contact's
        // velocity Jacobian (the friction's tanh and the wall damping).
        let slow = part != Some(TangentPart::Fast);
        let fast = part != Some(TangentPart::Slow);
        if slow {
            self.beam_tangents_in::<M>(k, cm, basis);
        }
        self.contact_tangents_in::<M>(k, cm, basis, slow, fast);
        Ok(())
    }

    /// The beam elements' and the tip spring's tangents, added into `k` and `cm`: each element's
    /// in closed form ([`element_tangents`]), projected onto the model's coordinates.
    fn beam_tangents_in<const M: usize>(
        &self,
        k: &mut BlockTridiagonal<6>,
        cm: &mut BlockTridiagonal<6>,
        basis: &TangentBasis<M>,
    ) {
        let all = &self.all;
        for (e, props) in self.elements.iter().enumerate() {
            let (p, q) = (e, e + 1);
            let rates = [all.v[p], all.w[p], all.v[q], all.w[q]];
            let t = element_tangents(props, &all.x[p], &all.r[p], &all.x[q], &all.r[q], &rates);
            add_pair(k, p, &basis.project_pair(&t.k));
            if let Some(c) = &t.c {
                add_pair(cm, p, &basis.project_pair(c));
            }
        }
        if let Some(sp) = &self.tip_spring {
            let tip = self.elements.len();
            let mut blk = Matrix6::zeros();
            let kk = -sp.direction * sp.direction.transpose() * sp.stiffness;
            blk.fixed_view_mut::<3, 3>(0, 0).copy_from(&kk);
            k.add_block(tip - 1, tip - 1, &blk);
        }
    }

    /// The wall contact's and the friction's tangents, added into `k` (with `with_k`: the
    /// derivatives in the positions and rotations) and `cm` (with `with_c`: in the rates).
    fn contact_tangents_in<const M: usize>(
        &self,
        k: &mut BlockTridiagonal<6>,
        cm: &mut BlockTridiagonal<6>,
        basis: &TangentBasis<M>,
        with_k: bool,
        with_c: bool,
    ) {
        let all = &self.all;
        if let Some(tube) = &self.tube {
            let lagged = self.lag_active;
            for (idx, &(site, weight)) in tube.sites.iter().enumerate() {
                let lag = if lagged { self.lag[idx] } else { None };
                match site {
                    ContactSite::Node(i) => {
                        if i == 0 {
                            continue;
                        }
                        let xo = all.x[i];
                        // A node's own contact load depends on its position and rates, not on
                        // its orientation: node 0's rotation seeds stay unused; node 1's seeds
                        // carry the rates.
                        let free = self.certainly_free(idx, &xo, tube.law.a);
                        if free && lag.is_none() {
                            continue;
                        }
                        let (vo, wo) = (&all.v[i], &all.w[i]);
                        if let (Some(lag), true) = (&lag, with_c) {
                            let jc = tube.law.lagged_friction_rate_jacobian(vo, wo, lag);
                            cm.add_block(i - 1, i - 1, &basis.project(&jc));
                        }
                        if free {
                            continue;
                        }
                        let Some(proj) = tube.centerline.project(&xo, self.hints[idx]) else {
                            continue;
                        };
                        if proj.distance < tube.law.a {
                            continue;
                        }
                        if with_k {
                            if let Some(wall) = wall_load_and_position_jacobian(
                                &tube.law, &xo, vo, wo, &proj, weight, lagged,
                            ) {
                                let mut blk = Matrix6::zeros();
                                blk.fixed_view_mut::<6, 3>(0, 0).copy_from(&wall.jx);
                                k.add_block(i - 1, i - 1, &basis.project(&blk));
                            }
                        }
                        if with_c {
                            if let Some(jc) = tube
                                .law
                                .load_rate_jacobian(&xo, vo, wo, &proj, weight, lagged)
                            {
                                cm.add_block(i - 1, i - 1, &basis.project(&jc));
                            }
                        }
                    }
                    ContactSite::Interior(e, h) => {
                        let (p, q) = (e, e + 1);
                        let xm0 = h.point(&all.x[p], &all.r[p], &all.x[q], &all.r[q]);
                        let proj = if self.certainly_free(idx, &xm0, tube.law.a) {
                            None
                        } else {
                            tube.centerline
                                .project(&xm0, self.hints[idx])
                                .filter(|pr| pr.distance >= tube.law.a)
                        };
                        if proj.is_none() && lag.is_none() {
                            continue;
                        }
                        let (rp, rq) = (&all.r[p], &all.r[q]);
                        let (vm, wm) = h.rates(rp, rq, &all.v[p], &all.w[p], &all.v[q], &all.w[q]);
                        // The point's rate Jacobian ∂(F, M)/∂(v, ω): the wall's and the lagged
                        // friction's, in closed form.
                        let wall_c = proj.as_ref().and_then(|pr| {
                            tube.law
                                .load_rate_jacobian(&xm0, &vm, &wm, pr, weight, lagged)
                        });
                        let friction_c = lag
                            .as_ref()
                            .map(|l| tube.law.lagged_friction_rate_jacobian(&vm, &wm, l));
                        let site_c = match (wall_c, friction_c) {
                            (Some(a), Some(b)) => Some(a + b),
                            (a, b) => a.or(b),
                        };
                        // The stiffness: the point's load moves with x(ξ) and, through
                        // v(ξ) = … + l₀H₂·ω_p × e_x^p + …, with the nodes' rotations.
                        if with_k {
                            let wall = proj.as_ref().and_then(|pr| {
                                wall_load_and_position_jacobian(
                                    &tube.law, &xm0, &vm, &wm, pr, weight, lagged,
                                )
                            });
                            let friction = lag
                                .as_ref()
                                .map(|l| tube.law.lagged_friction(&vm, &wm, l).force);
                            if wall.is_some() || friction.is_some() {
                                let (force, jx) = wall.map_or(
                                    (Vector3::zeros(), SMatrix::<f64, 6, 3>::zeros()),
                                    |w| (w.force, w.jx),
                                );
                                let force = force + friction.unwrap_or_else(Vector3::zeros);
                                let jv: SMatrix<f64, 6, 3> = site_c.map_or(SMatrix::zeros(), |c| {
                                    c.fixed_view::<6, 3>(0, 0).into()
                                });
                                let ks = h.map_position_jacobian(
                                    rp, rq, &all.w[p], &all.w[q], &jx, &jv, &force,
                                );
                                add_pair(k, p, &basis.project_pair(&ks));
                            }
                        }
                        // The rates: the point's rate Jacobian, mapped to the nodes.
                        if with_c {
                            if let Some(cs) = site_c {
                                let nodal = h.map_rate_jacobian(rp, rq, &cs);
                                add_pair(cm, p, &basis.project_pair(&nodal));
                            }
                        }
                    }
                }
            }
        }
    }
}

impl MechanicalSystem for WireModel {
    fn n_nodes(&self) -> usize {
        self.elements.len()
    }
    fn newton_step_limit(&self, dv: &[Vector3<f64>], dw: &[Vector3<f64>]) -> f64 {
        let Some(tube) = &self.tube else {
            return 1.0;
        };
        // Node 0 is prescribed: its correction is zero.
        let node = |i: usize| {
            if i == 0 {
                (Vector3::zeros(), Vector3::zeros())
            } else {
                (dv[i - 1], dw[i - 1])
            }
        };
        let mut alpha: f64 = 1.0;
        for (k, &(site, _)) in tube.sites.iter().enumerate() {
            let Some((slip, e1)) = self.slips[k] else {
                continue;
            };
            // The midpoint's rates are linear in its nodes' (at the last evaluated directors).
            let (d_v, d_w) = match site {
                ContactSite::Node(i) => node(i),
                ContactSite::Interior(e, h) => {
                    let (p, q) = (node(e), node(e + 1));
                    h.rates(&self.all.r[e], &self.all.r[e + 1], &p.0, &p.1, &q.0, &q.1)
                }
            };
            let d = d_v + d_w.cross(&e1) * tube.law.r_o;
            let d_t = d - e1 * e1.dot(&d);
            alpha = alpha.min(tube.law.slip_step_limit(&slip, &d_t));
        }
        alpha
    }
    fn lag_friction(&mut self) -> f64 {
        let mu = self.tube.as_ref().map_or(0.0, |t| t.law.mu);
        if mu == 0.0 {
            return 0.0;
        }
        let first = !self.lag_active;
        let (mut change, mut scale): (f64, f64) = (0.0, 0.0);
        for (lag, now) in self.lag.iter_mut().zip(&self.normals) {
            let d = match (&*lag, now) {
                (None, None) => 0.0,
                (Some(a), None) | (None, Some(a)) => a.f_n.abs(),
                (Some(a), Some(b)) => (a.f_n - b.f_n).abs() + b.f_n.abs() * (a.e1 - b.e1).norm(),
            };
            change = change.max(d);
            scale = scale.max(now.map_or(0.0, |b| b.f_n.abs()));
            *lag = *now;
        }
        self.lag_active = true;
        if first {
            f64::INFINITY
        } else if change == 0.0 {
            0.0
        } else {
            change / scale.max(f64::MIN_POSITIVE)
        }
    }
    fn relag_friction(&mut self, df: &mut [Vector3<f64>], dtau: &mut [Vector3<f64>]) -> f64 {
        let n = df.len();
        if !self.lag_active {
            df.fill(Vector3::zeros());
            dtau.fill(Vector3::zeros());
            return 0.0;
        }
        df.copy_from_slice(&self.relag_f[1..=n]);
        dtau.copy_from_slice(&self.relag_m[1..=n]);
        if let Some(pl) = &self.plane {
            for (fi, ti) in df.iter_mut().zip(dtau.iter_mut()) {
                *fi = pl.e1 * pl.e1.dot(fi) + pl.e2 * pl.e2.dot(fi);
                *ti = pl.normal * pl.normal.dot(ti);
            }
        }
        let power = self.relag_power;
        self.lag_friction();
        power
    }
    fn release_friction_lag(&mut self) {
        self.lag_active = false;
    }
    fn mass(&self, i: usize) -> f64 {
        self.node_mass[i + 1]
    }
    fn inertia(&self, i: usize) -> Vector3<f64> {
        self.node_inertia[i + 1]
    }
    fn loads(
        &mut self,
        t: f64,
        s: &NodeStates,
        f: &mut [Vector3<f64>],
        tau: &mut [Vector3<f64>],
    ) -> Result<QuadratureRates, SystemError> {
        let p = match self.take_over_report(t, s) {
            Some(p) => p,
            None => self.evaluate_all(t, s)?,
        };
        let n = s.len();
        f[..n].copy_from_slice(&self.load_f[1..=n]);
        tau[..n].copy_from_slice(&self.load_m[1..=n]);
        if let Some(pl) = &self.plane {
            // The planar model: in-plane forces, moments about the normal.
            for (fi, ti) in f[..n].iter_mut().zip(tau[..n].iter_mut()) {
                *fi = pl.e1 * pl.e1.dot(fi) + pl.e2 * pl.e2.dot(fi);
                *ti = pl.normal * pl.normal.dot(ti);
            }
        }
        Ok(p)
    }

    fn tangents(
        &mut self,
        t: f64,
        s: &NodeStates,
        k: &mut BlockTridiagonal<6>,
        cm: &mut BlockTridiagonal<6>,
    ) -> Result<(), SystemError> {
        match self.plane {
            None => self.tangents_in::<6>(t, s, k, cm, &TangentBasis::full(), None),
            Some(p) => self.tangents_in::<3>(t, s, k, cm, &TangentBasis::planar(&p), None),
        }
    }

    fn tangent_part(
        &mut self,
        t: f64,
        s: &NodeStates,
        part: TangentPart,
        k: &mut BlockTridiagonal<6>,
        cm: &mut BlockTridiagonal<6>,
    ) -> Result<bool, SystemError> {
        let part = Some(part);
        match self.plane {
            None => self.tangents_in::<6>(t, s, k, cm, &TangentBasis::full(), part)?,
            Some(p) => self.tangents_in::<3>(t, s, k, cm, &TangentBasis::planar(&p), part)?,
        }
        Ok(true)
    }

    fn plane(&self) -> Option<PlaneOfMotion> {
        self.plane
    }

    fn breakpoints(&self, t0: f64, t1: f64, out: &mut Vec<f64>) {
        self.motion.breakpoints(t0, t1, out);
    }

    fn chain_lengths(&self) -> Option<&[f64]> {
        self.axial_lengths.as_deref()
    }

    fn accept_step(&mut self, _t: f64, s: &NodeStates) {
        if let Some(r_tip) = s.r.last() {
            self.twist.update(r_tip);
        }
    }

    fn base_motion(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (x0, _, v0, _, a0, _) = self.proximal_state(t);
        (x0, v0, a0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hermite rate map G reproduces [`Hermite::rates`], its transpose
    /// [`Hermite::distribute`], and the block-wise Gᵀ·C·G the dense product (ξ = ½ and a Gauss
    /// point).
    #[test]
    fn hermite_rate_map_is_the_rates_and_maps_rate_jacobians() {
        let rp = exp_so3(&Vector3::new(0.1, -0.2, 0.3));
        let rq = exp_so3(&Vector3::new(-0.2, 0.1, 0.25));
        let (vp, wp) = (Vector3::new(0.1, 0.2, -0.3), Vector3::new(3.0, -1.0, 2.0));
        let (vq, wq) = (Vector3::new(-0.2, 0.1, 0.4), Vector3::new(-1.0, 4.0, 0.5));
        let c = Matrix6::from_fn(|r, k| ((3 * r + 5 * k) as f64 * 0.41).sin());
        for xi in [0.5, 0.112_701_665_379_258_3] {
            let h = Hermite::at(0.047, xi);
            let g = h.rate_map(&rp, &rq);
            let mut rates = SVector::<f64, 12>::zeros();
            for (blk, u) in [vp, wp, vq, wq].iter().enumerate() {
                rates.fixed_rows_mut::<3>(3 * blk).copy_from(u);
            }
            let (v, w) = h.rates(&rp, &rq, &vp, &wp, &vq, &wq);
            let gv = g * rates;
            assert!((gv.fixed_rows::<3>(0) - v).amax() < 1e-15 * v.amax());
            assert!((gv.fixed_rows::<3>(3) - w).amax() < 1e-15 * w.amax());
            let (f, m) = (
                Vector3::new(0.3, -1.2, 0.7),
                Vector3::new(1e-3, 2e-3, -5e-4),
            );
            let loads = h.distribute(&rp, &rq, &f, &m);
            let mut fm = SVector::<f64, 6>::zeros();
            fm.fixed_rows_mut::<3>(0).copy_from(&f);
            fm.fixed_rows_mut::<3>(3).copy_from(&m);
            let gt = g.transpose() * fm;
            for (blk, l) in loads.iter().enumerate() {
                assert!((gt.fixed_rows::<3>(3 * blk) - l).amax() < 1e-15 * f.amax());
            }
            let dense = g.transpose() * c * g;
            let blocks = h.map_rate_jacobian(&rp, &rq, &c);
            assert!((blocks - dense).amax() <= 1e-14 * dense.amax());
        }
    }

    /// On a plane spanned by coordinate axes (normal −Y: e2 = −Z, a sign to carry), the scatter
    /// of [`TangentBasis::selection`] gives the projected tangents P·J·P bit for bit.
    #[test]
    fn planar_projection_scatter_equals_the_product() {
        let normal = -Vector3::y();
        let plane = PlaneOfMotion {
            normal,
            e1: Vector3::x(),
            e2: normal.cross(&Vector3::x()),
        };
        let fast = TangentBasis::planar(&plane);
        assert!(fast.selection.is_some());
        let generic = TangentBasis {
            selection: None,
            ..fast
        };
        let j = SMatrix::<f64, 12, 12>::from_fn(|r, c| ((13 * r + c) as f64 * 0.37).sin());
        let (a, b) = (fast.project_pair(&j), generic.project_pair(&j));
        assert!(b.amax() > 0.0);
        assert_eq!(a, b);
        let b = plane.in_plane_basis();
        let p = b * b.transpose();
        let blk: Matrix6<f64> = j.fixed_view::<6, 6>(0, 6).into();
        assert_eq!(fast.project(&blk), p * blk * p);
    }

    /// The stiffness of a point load through the Hermite map ([`Hermite::map_position_jacobian`])
    /// is the chain rule on dual numbers through [`Hermite::point`], [`Hermite::rates`] and
    /// [`Hermite::distribute`], for a load that depends nonlinearly on the point's position and
    /// velocity, at Gauss points and at ξ = ½.
    #[test]
    fn hermite_position_jacobian_is_the_chain_rule() {
        use crate::model::beam_tangent::tests::{jacobian, seeded, seeded_rot};
        fn load<T: RealField + Copy>(x: &Vector3<T>, v: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
            let f = Vector3::new(
                x.x.sin() * c::<T>(30.0) + v.z * x.y * c::<T>(100.0),
                x.z * x.z * c::<T>(5e3) - v.x,
                (x.x * c::<T>(20.0) + v.y).cos(),
            );
            let m = Vector3::new(
                v.y * c::<T>(0.01),
                x.x * v.z * c::<T>(2.0),
                x.y * c::<T>(-0.4) + v.x * v.x * c::<T>(0.1),
            );
            (f, m)
        }
        let l0 = 0.047;
        let rp = exp_so3(&Vector3::new(0.1, -0.2, 0.3));
        let rq = exp_so3(&Vector3::new(-0.2, 0.1, 0.25));
        let (xp, xq) = (
            Vector3::new(0.01, 0.02, 0.0),
            Vector3::new(0.056, 0.023, 0.004),
        );
        let (vp, wp) = (Vector3::new(0.1, 0.2, -0.3), Vector3::new(3.0, -1.0, 2.0));
        let (vq, wq) = (Vector3::new(-0.2, 0.1, 0.4), Vector3::new(-1.0, 4.0, 0.5));
        let lift = |v: &Vector3<f64>| v.map(DualSVec64::<12>::from_re);
        for (xi, _) in gauss_legendre_unit(4).into_iter().chain([(0.5, 0.0)]) {
            let h = Hermite::at(l0, xi);
            // The chain rule on duals through the whole map.
            let (xpd, rpd, xqd, rqd) = (
                seeded(&xp, 0),
                seeded_rot(&rp, 3),
                seeded(&xq, 6),
                seeded_rot(&rq, 9),
            );
            let xm = h.point(&xpd, &rpd, &xqd, &rqd);
            let (vm, _) = h.rates(&rpd, &rqd, &lift(&vp), &lift(&wp), &lift(&vq), &lift(&wq));
            let (f, m) = load(&xm, &vm);
            let by_duals = jacobian(&h.distribute(&rpd, &rqd, &f, &m));
            // The point's own derivatives, mapped.
            let xm0 = h.point(&xp, &rp, &xq, &rq);
            let (vm0, _) = h.rates(&rp, &rq, &vp, &wp, &vq, &wq);
            let (f, m) = load(&seeded(&xm0, 0), &seeded(&vm0, 3));
            let d = jacobian(&[f, m, Vector3::zeros(), Vector3::zeros()]);
            let jx: SMatrix<f64, 6, 3> = d.fixed_view::<6, 3>(0, 0).into();
            let jv: SMatrix<f64, 6, 3> = d.fixed_view::<6, 3>(0, 3).into();
            let force = f.map(|z| z.re);
            let mapped = h.map_position_jacobian(&rp, &rq, &wp, &wq, &jx, &jv, &force);
            let scale = by_duals.amax();
            assert!(scale > 0.0);
            for (a, b) in mapped.iter().zip(by_duals.iter()) {
                assert!((a - b).abs() <= 1e-12 * scale, "ξ = {xi}: {a} against {b}");
            }
        }
    }

    /// The nodal loads of a point load are the transpose of the point's rate map (virtual work:
    /// F·v(ξ) + M·ω(ξ) = Σ f_i·v_i + τ_i·ω_i for any rates), and ξ = ½ is the thesis' midpoint.
    #[test]
    fn hermite_point_loads_do_the_work_of_the_nodal_loads() {
        let l0 = 0.047;
        let rp = exp_so3(&Vector3::new(0.1, -0.2, 0.3));
        let rq = exp_so3(&Vector3::new(-0.2, 0.1, 0.25));
        let (vp, wp) = (Vector3::new(0.1, 0.2, -0.3), Vector3::new(3.0, -1.0, 2.0));
        let (vq, wq) = (Vector3::new(-0.2, 0.1, 0.4), Vector3::new(-1.0, 4.0, 0.5));
        let (f, m) = (
            Vector3::new(1.0, -2.0, 0.5),
            Vector3::new(0.01, 0.02, -0.03),
        );
        for (xi, _) in gauss_legendre_unit(5).into_iter().chain([(0.5, 0.0)]) {
            let h = Hermite::at(l0, xi);
            let (v, w) = h.rates(&rp, &rq, &vp, &wp, &vq, &wq);
            let d = h.distribute(&rp, &rq, &f, &m);
            let work_point = f.dot(&v) + m.dot(&w);
            let work_nodes = d[0].dot(&vp) + d[1].dot(&wp) + d[2].dot(&vq) + d[3].dot(&wq);
            assert!((work_point - work_nodes).abs() <= 1e-14 * work_point.abs().max(1.0));
        }
        let (xp, xq) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.046, 0.003, 0.0));
        let mid = Hermite::at(l0, 0.5).point(&xp, &rp, &xq, &rq);
        let exp: Vector3<f64> = rp.column(0).into();
        let exq: Vector3<f64> = rq.column(0).into();
        let thesis = (xp + xq) * 0.5 + (exp - exq) * (l0 / 8.0);
        assert!((mid - thesis).norm() <= 1e-16);
    }

    /// The Gauss rules integrate polynomials of degree 2n − 1 on [0, 1] exactly.
    #[test]
    fn gauss_legendre_rules_are_exact_to_degree_2n_minus_1() {
        for n in 1..=6 {
            let rule = gauss_legendre_unit(n);
            for p in 0..2 * n {
                let q: f64 = rule.iter().map(|&(x, w)| w * x.powi(p as i32)).sum();
                assert!(
                    (q - 1.0 / (p as f64 + 1.0)).abs() < 1e-14,
                    "n {n}, degree {p}: {q}"
                );
            }
        }
    }
}
