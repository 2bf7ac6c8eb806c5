//! The wire–wall contact law of the thesis (§2.2.3, §4.2.3).
//!
//! At an interacting point P_o of the wire centerline (a node or an element midpoint) with
//! translational velocity v_o [m/s] and angular velocity ω_o [rad/s]:
//! - the base point P_c on the tube centerline and its unit tangent give the contact triad of Eq. 4.7:
//!   e₁ = (P_o − P_c)/|P_o − P_c| (radial), e₂ = tangent (axial), e₃ = e₁ × e₂ (circumferential);
//! - x_n = |P_o − P_c| \[m\], a = r_a − r_o, b = r_b − r_o, ξ = (x_n − a)/(b − a);
//! - the contact-point velocity (Eq. 4.12) v = v_o + r_o ω_o × e₁, v_n = v·e₁, v_t its tangent-plane part;
//! - the normal force (Eq. 4.16): 0 for x_n < a; −(k/2)(b − a)ξ² − c_w(3 − 2ξ)ξ²v_n for a ≤ x_n ≤ b;
//!   −k(b − a)(ξ − ½) − c_w v_n beyond b; a positive (adhesive) value is replaced by zero. The elastic
//!   part is C¹ at a and at b;
//! - the friction force (Eq. 4.17): F_t = μF_n tanh(c_v v_t), opposite to the sliding velocity;
//! - the load on the wire at P_o (Eq. 4.19): F = F_n e₁ + F_t e_t and M = r_o e₁ × F.
//!
//! With distributed contact (nodes and midpoints, Simpson's rule) k [N/m²] and c_w [N·s/m²] are per
//! unit length and each point's load is multiplied by its quadrature weight \[m\]; with nodal contact
//! (chapter 2) the weight is 1 and k [N/m], c_w [N·s/m].
//!
//! The functions are generic over the scalar so that dual numbers give the exact tangent. The
//! closest-point projection is done in f64 by [`crate::geometry`]; its first-order dependence on P_o
//! is restored exactly from the curvature of the centerline: ds = t·δP/(1 − (P_o − P_c)·κ),
//! δP_c = t ds, δt = κ ds.

use crate::geometry::Projection;
use crate::math::{c, skew};
use nalgebra::{Matrix3, Matrix6, RealField, Vector3};

/// The contact law's constants, already combined for one scene.
#[derive(Debug, Clone, Copy)]
pub struct ContactLaw {
    /// a = r_a − r_o \[m\].
    pub a: f64,
    /// b = r_b − r_o \[m\].
    pub b: f64,
    /// Wall stiffness k.
    pub k: f64,
    /// Wall damping c_w.
    pub c_w: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Velocity coefficient c_v [s/m].
    pub c_v: f64,
    /// Wire radius r_o \[m\].
    pub r_o: f64,
    /// Mouth length ℓ_m \[m\] at each tube end (0: sharp ends), see [`ContactLaw::mouth_factor`].
    pub mouth_length: f64,
    /// Tube length L \[m\] (arc length of the centerline).
    pub tube_length: f64,
}

/// Load at one contact point and the quantities the outputs need.
#[derive(Debug, Clone, Copy)]
pub struct ContactLoad<T: RealField + Copy> {
    /// Force on the wire at P_o \[N\] (already multiplied by the quadrature weight).
    pub force: Vector3<T>,
    /// Moment on the wire about P_o [N·m] (weighted).
    pub moment: Vector3<T>,
    /// Radial direction e₁ (to place the contact point P = P_o + r_o e₁ on the wall).
    pub e1: Vector3<T>,
    /// Normal force F_n (weighted, ≤ 0).
    pub f_n: T,
    /// Power dissipated by friction \[W\] (weighted, ≥ 0).
    pub friction_power: T,
    /// Sliding velocity v_t of the contact point in the tangent plane [m/s].
    pub slip: Vector3<T>,
}

/// Where a point P_o meets the wall (thesis Fig. 4.4): the centerline's tangent t and curvature
/// vector κ at its base point, the offset d = P_o − C, x_n = |d| \[m\], e₁ = d/x_n, and the mouth
/// weight w with its slopes ∂w/∂s, ∂w/∂x_n.
struct ContactFrame<T: RealField + Copy> {
    t: Vector3<T>,
    kappa: Vector3<T>,
    d: Vector3<T>,
    x_n: T,
    e1: Vector3<T>,
    mouth: T,
    dw_ds: T,
    dw_dxn: T,
}

/// The normal force and contact frame of a point, lagged from an earlier configuration (the start
/// of an implicit stage, updated by the stage's outer iterations): with them held, the friction of
/// Eq. 4.17 is a function of the contact point's velocity only, F_t = −∂ψ/∂v_t with the convex
/// dissipation potential ψ(v_t) = (μ|F̄_n|/c_v)·ln cosh(c_v‖v_t‖) ([`ContactLaw::friction_potential`]),
/// so that an implicit stage becomes the minimisation of an incremental potential.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaggedNormal {
    /// F̄_n \[N\] (weighted and mouth-scaled as [`ContactLoad::f_n`], ≤ 0).
    pub f_n: f64,
    /// ē₁, the radial direction then.
    pub e1: Vector3<f64>,
}

/// Friction load at one point (Eqs. 4.17, 4.19) with a lagged normal force.
#[derive(Debug, Clone, Copy)]
pub struct FrictionLoad<T: RealField + Copy> {
    /// Force on the wire at P_o \[N\].
    pub force: Vector3<T>,
    /// Moment about P_o [N·m]: r_o ē₁ × F_t.
    pub moment: Vector3<T>,
    /// Power dissipated \[W\] (≥ 0).
    pub power: T,
    /// Sliding velocity v_t in the lagged tangent plane [m/s].
    pub slip: Vector3<T>,
}

/// tanh(x) through exp(−2|x|), which stays finite for dual numbers at large |x| (num-dual's tanh
/// goes through cosh and overflows to NaN derivatives beyond |x| ≈ 710).
#[inline]
fn stable_tanh<T: RealField + Copy>(x: T) -> T {
    let one = T::one();
    if x >= T::zero() {
        let e = (x * c::<T>(-2.0)).exp();
        (one - e) / (one + e)
    } else {
        let e = (x * c::<T>(2.0)).exp();
        (e - one) / (e + one)
    }
}

/// tanh(c·√u)/√u as a smooth function of u = v_t² (so that the friction direction has a smooth
/// derivative through v_t = 0).
#[inline]
fn tanh_over_speed<T: RealField + Copy>(cv: f64, u: T) -> T {
    let x2 = u * c::<T>(cv * cv);
    if x2 < c(1e-6) {
        // tanh(x)/x = 1 − x²/3 + 2x⁴/15 − 17x⁶/315
        let one = T::one();
        c::<T>(cv)
            * (one
                - x2 * (c::<T>(1.0 / 3.0) - x2 * (c::<T>(2.0 / 15.0) - x2 * c::<T>(17.0 / 315.0))))
    } else {
        let v = u.sqrt();
        stable_tanh(v * c::<T>(cv)) / v
    }
}

/// [`tanh_over_speed`] g(u) and its derivative dg/du, in f64, branch by branch the derivative of
/// what [`tanh_over_speed`] evaluates (the series below x² = 1e-6, else tanh(c√u)/√u).
#[inline]
fn tanh_over_speed_and_slope(cv: f64, u: f64) -> (f64, f64) {
    let x2 = u * (cv * cv);
    if x2 < 1e-6 {
        let g = cv * (1.0 - x2 * (1.0 / 3.0 - x2 * (2.0 / 15.0 - x2 * (17.0 / 315.0))));
        let dg_dx2 = -(1.0 / 3.0) + x2 * (2.0 * (2.0 / 15.0) - x2 * (3.0 * (17.0 / 315.0)));
        (g, cv * dg_dx2 * (cv * cv))
    } else {
        let v = u.sqrt();
        let th = stable_tanh(v * cv);
        // d/du [tanh(c v)/v] with dv/du = 1/(2v).
        let slope = (cv * (1.0 - th * th) * v - th) / (2.0 * v * v * v);
        (th / v, slope)
    }
}

/// The 6×6 derivative of a point's load (F, M) in its rates (v_o, ω_o), from ∂F/∂v in the contact
/// point's velocity v = v_o + r_o ω_o × e: ∂v/∂v_o = I, ∂v/∂ω_o = −r_o·[e]×, and M = r_o e × F
/// with e held (it does not depend on the rates).
#[inline]
fn rate_jacobian_from(df_dv: &Matrix3<f64>, e: &Vector3<f64>, r_o: f64) -> Matrix6<f64> {
    let ex = skew(e) * r_o;
    let df_dw = -(df_dv * ex);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(df_dv);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&df_dw);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(ex * df_dv));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(ex * df_dw));
    out
}

/// ln cosh(x) without cancellation: ln(1 + 2 sinh²(x/2)) for |x| < 20, and
/// |x| + ln(1 + e^{−2|x|}) − ln 2 beyond (where cosh would overflow first).
#[inline]
fn ln_cosh(x: f64) -> f64 {
    let a = x.abs();
    if a < 20.0 {
        let s = (0.5 * a).sinh();
        (2.0 * s * s).ln_1p()
    } else {
        a + (-2.0 * a).exp().ln_1p() - std::f64::consts::LN_2
    }
}

impl ContactLaw {
    /// The normal force F_n of Eq. 4.16 (unweighted), never positive.
    #[inline]
    pub fn normal_force<T: RealField + Copy>(&self, x_n: T, v_n: T) -> T {
        if x_n < c(self.a) {
            return T::zero();
        }
        let (elastic, damping) = self.normal_force_parts(x_n);
        let f = elastic - damping * v_n;
        if f > T::zero() {
            T::zero()
        } else {
            f
        }
    }

    /// Eq. 4.16 in contact (x_n ≥ a) before the clamp, as elastic part − c·v_n: (elastic part,
    /// damping coefficient c ≥ 0): −(k/2)(b − a)ξ² and c_w(3 − 2ξ)ξ² in the transition,
    /// −k(b − a)(ξ − ½) and c_w beyond it.
    #[inline]
    fn normal_force_parts<T: RealField + Copy>(&self, x_n: T) -> (T, T) {
        let a: T = c(self.a);
        let b: T = c(self.b);
        let ba = b - a;
        let xi = (x_n - a) / ba;
        let k: T = c(self.k);
        let cw: T = c(self.c_w);
        if x_n <= b {
            (
                -(k * c::<T>(0.5)) * ba * xi * xi,
                cw * (c::<T>(3.0) - xi * c::<T>(2.0)) * xi * xi,
            )
        } else {
            (-k * ba * (xi - c::<T>(0.5)), cw)
        }
    }

    /// [`ContactLaw::normal_force`] and its slope ∂N/∂v_n (the wall damping's; 0 out of contact
    /// and where the force is clamped to zero), in f64.
    #[inline]
    fn normal_force_and_slope(&self, x_n: f64, v_n: f64) -> (f64, f64) {
        if x_n < self.a {
            return (0.0, 0.0);
        }
        let (elastic, damping) = self.normal_force_parts(x_n);
        let f = elastic - damping * v_n;
        if f > 0.0 {
            (0.0, 0.0)
        } else {
            (f, -damping)
        }
    }

    /// Largest fraction α ∈ (0, 1] of a Newton correction δv_t of the sliding velocity that keeps
    /// the friction law's linearisation trustworthy (a trust region in the argument x = c_v·v_t of
    /// tanh, which is linear only for |x| ≲ 1 and flat beyond |x| ≈ 3):
    /// - from inside the transition (|x| ≤ 3) the step may leave it, but not beyond |x| = 6: the
    ///   flat tangent found there then takes the iterate on into sliding;
    /// - from sliding (|x| > 3), a step that would cross the transition to sliding the other way
    ///   (reversal) stops at its closest approach to x = 0, where the tangent is steep and right.
    ///   (Also limiting turns of a sliding v_t to |δx| ≤ |x| was tried: 4× more tangent
    ///   evaluations on the chapter-5 scene, no gain on rotation.)
    ///
    /// Without it, Newton on a stage whose sliding reverses (the rotation scenes) overshoots across
    /// the narrow transition and diverges with exact tangents, or stagnates with stale ones.
    pub fn slip_step_limit(&self, slip: &Vector3<f64>, delta: &Vector3<f64>) -> f64 {
        const R: f64 = 3.0;
        let x = slip * self.c_v;
        let dx = delta * self.c_v;
        let x1 = x + dx;
        if x1.norm() <= R {
            return 1.0;
        }
        let dd = dx.norm_squared();
        if dd == 0.0 {
            return 1.0;
        }
        if x.norm() <= R {
            let r2 = 2.0 * R;
            if x1.norm() <= r2 {
                return 1.0;
            }
            // |x + α dx| = 2R, the root in (0, 1).
            let b = x.dot(&dx);
            let cc = x.norm_squared() - r2 * r2;
            let disc = (b * b - dd * cc).max(0.0);
            return ((-b + disc.sqrt()) / dd).clamp(0.0, 1.0);
        }
        let a_star = -x.dot(&dx) / dd;
        if a_star > 0.0 && a_star < 1.0 && (x + dx * a_star).norm() <= R {
            a_star
        } else {
            1.0
        }
    }

    /// The rounded mouths: the factor w(s) ∈ [0, 1] on the contact load of a point whose base point
    /// is at arc length s \[m\]: smoothstep(d/ℓ_m) = u²(3 − 2u), u = d/ℓ_m, with d = min(s, L − s) the
    /// distance to the nearer tube end; 1 deeper than ℓ_m inside. C¹ in s, so a point crossing an
    /// end (the wire entering the tube while pressed against the wall) meets a load that grows
    /// continuously instead of a jump of k(b − a)(ξ − ½) that no step size resolves.
    /// This is the weight of a point on the bore ([`ContactLaw::mouth_weight`] at x_n = a).
    #[inline]
    pub fn mouth_factor<T: RealField + Copy>(&self, s: T) -> T {
        self.mouth_weight(s, c(self.a)).0
    }

    /// The weight of the wall's potential and load near the mouths, with the rim: (w, ∂w/∂s,
    /// ∂w/∂x_n) for a point at distance x_n \[m\] from the centerline whose base point is at arc
    /// length s \[m\]. w = smoothstep(δ/ℓ_m) of the point's depth δ = d − max(0, x_n − a) into
    /// the tube, d = min(s, L − s): each rounded mouth begins with a 45° chamfer of the bore's
    /// edge, so that a point pressed e = x_n − a into the wall near an end counts as e less deep.
    /// A point far outside the bore beside a tube end (a wire leaving the exit sideways) then
    /// feels no wall at all, instead of the large potential U(x_n) of its distance scaled by a
    /// steep w(s). For a point on the bore (x_n ≤ a) it is the factor w(s); with
    /// sharp ends (ℓ_m = 0) it is 1. C¹ in (s, x_n), and w·U is C¹ across x_n = a since U and U'
    /// vanish there.
    #[inline]
    pub fn mouth_weight<T: RealField + Copy>(&self, s: T, x_n: T) -> (T, T, T) {
        let (zero, one) = (T::zero(), T::one());
        if self.mouth_length <= 0.0 {
            return (one, zero, zero);
        }
        let near_entry = s < c(0.5 * self.tube_length);
        let d = if near_entry {
            s
        } else {
            c::<T>(self.tube_length) - s
        };
        let excess = x_n - c::<T>(self.a);
        let pressed = excess > zero;
        let depth = if pressed { d - excess } else { d };
        if depth <= zero {
            return (zero, zero, zero);
        }
        if depth >= c(self.mouth_length) {
            return (one, zero, zero);
        }
        let u = depth / c::<T>(self.mouth_length);
        let w = u * u * (c::<T>(3.0) - u * c::<T>(2.0));
        let dw_ddepth = u * (one - u) * c::<T>(6.0 / self.mouth_length);
        let dw_ds = if near_entry { dw_ddepth } else { -dw_ddepth };
        let dw_dxn = if pressed { -dw_ddepth } else { zero };
        (w, dw_ds, dw_dxn)
    }

    /// The elastic potential U(x_n) of Eq. 4.16 (unweighted) [J/m or J]: (k/6)(b − a)²ξ³ in the
    /// transition, k(b − a)²(1/6 + ξ²/2 − ξ/2) beyond it, 0 before; −dU/dx_n is the elastic part
    /// of [`ContactLaw::normal_force`].
    #[inline]
    pub fn elastic_potential<T: RealField + Copy>(&self, x_n: T) -> T {
        let a: T = c(self.a);
        let ba: T = c(self.b - self.a);
        if x_n <= a {
            return T::zero();
        }
        let xi = (x_n - a) / ba;
        let k: T = c(self.k);
        if xi <= T::one() {
            k / c::<T>(6.0) * ba * ba * xi * xi * xi
        } else {
            k * ba * ba * (c::<T>(1.0 / 6.0) + xi * xi * c::<T>(0.5) - xi * c::<T>(0.5))
        }
    }

    /// The friction of Eq. 4.17 and its moment (Eq. 4.19) at a point with velocity v_o and angular
    /// velocity ω_o, with the normal force and frame `lag` held: v = v_o + r_o ω_o × ē₁,
    /// v_t = v − ē₁(ē₁·v), F_t = μF̄_n·tanh(c_v‖v_t‖)/‖v_t‖·v_t (F̄_n ≤ 0, so F_t opposes v_t),
    /// M = r_o ē₁ × F_t. It is −∂ψ/∂v_t of [`ContactLaw::friction_potential`]; its derivative in
    /// v_t is negative semi-definite.
    pub fn lagged_friction<T: RealField + Copy>(
        &self,
        v_o: &Vector3<T>,
        omega_o: &Vector3<T>,
        lag: &LaggedNormal,
    ) -> FrictionLoad<T> {
        let e1 = lag.e1.map(c::<T>);
        let v = v_o + omega_o.cross(&e1) * c::<T>(self.r_o);
        let v_t = v - e1 * v.dot(&e1);
        let g = tanh_over_speed(self.c_v, v_t.norm_squared());
        let force = v_t * (c::<T>(lag.f_n * self.mu) * g);
        FrictionLoad {
            force,
            moment: e1.cross(&force) * c::<T>(self.r_o),
            power: -force.dot(&v_t),
            slip: v_t,
        }
    }

    /// The derivative of [`ContactLaw::lagged_friction`]'s (F, M) in the rates (v_o, ω_o), in
    /// closed form: ∂F/∂v = μF̄_n·(g·I + 2g'·v_t·v_tᵀ)·P with P = I − ē·ēᵀ, g(‖v_t‖²) the factor
    /// tanh(c_v‖v_t‖)/‖v_t‖ and g' its derivative; the rates enter through v = v_o + r_o ω_o × ē,
    /// as in [`ContactLaw::load_rate_jacobian`].
    pub fn lagged_friction_rate_jacobian(
        &self,
        v_o: &Vector3<f64>,
        omega_o: &Vector3<f64>,
        lag: &LaggedNormal,
    ) -> Matrix6<f64> {
        let e1 = lag.e1;
        let v = v_o + omega_o.cross(&e1) * self.r_o;
        let v_t = v - e1 * v.dot(&e1);
        let (_, a) = self.friction_slope(lag.f_n, &v_t);
        let p = Matrix3::identity() - e1 * e1.transpose();
        rate_jacobian_from(&(a * p), &e1, self.r_o)
    }

    /// The friction μF_n·g(‖v_t‖²)·v_t's derivative in v_t at a held F_n: (g, μF_n·(g·I +
    /// 2g'·v_t·v_tᵀ)), g = tanh(c_v‖v_t‖)/‖v_t‖.
    #[inline]
    fn friction_slope(&self, f_n: f64, v_t: &Vector3<f64>) -> (f64, Matrix3<f64>) {
        let (g, dg) = tanh_over_speed_and_slope(self.c_v, v_t.norm_squared());
        let a = (Matrix3::identity() * g + v_t * v_t.transpose() * (2.0 * dg)) * (f_n * self.mu);
        (g, a)
    }

    /// The friction dissipation potential ψ(v_t) = (μ|F̄_n|/c_v)·ln cosh(c_v‖v_t‖) \[W\] of a point
    /// with lagged normal force F̄_n: convex, smooth at v_t = 0, and
    /// −∂ψ/∂v_t = [`ContactLaw::lagged_friction`]'s force.
    pub fn friction_potential(&self, slip: &Vector3<f64>, lag: &LaggedNormal) -> f64 {
        self.mu * lag.f_n.abs() / self.c_v * ln_cosh(self.c_v * slip.norm())
    }

    /// The contact frame of a point P_o, given the f64 projection of its value `p_o_value` onto
    /// the centerline; None in the no-contact region. The base point and the tangent follow P_o
    /// to first order (exact for dual numbers; for f64, where P_o is its value, they are the
    /// projection's).
    fn frame<T: RealField + Copy>(
        &self,
        p_o: &Vector3<T>,
        p_o_value: &Vector3<f64>,
        proj: &Projection,
    ) -> Option<ContactFrame<T>> {
        if proj.distance < self.a {
            return None;
        }
        let t0 = proj.tangent.map(c::<T>);
        let kappa = proj.curvature.map(c::<T>);
        let pc0 = proj.point.map(c::<T>);
        let d0 = p_o_value - proj.point;
        let denom = 1.0 - d0.dot(&proj.curvature);
        let dp = p_o - p_o_value.map(c::<T>);
        let ds = t0.dot(&dp) / c::<T>(denom);
        let pc = pc0 + t0 * ds;
        let t = t0 + kappa * ds;
        let d = p_o - pc;
        let x_n = d.norm();
        let (mouth, dw_ds, dw_dxn) = self.mouth_weight(c::<T>(proj.s) + ds, x_n);
        Some(ContactFrame {
            t,
            kappa,
            d,
            x_n,
            e1: d / x_n,
            mouth,
            dw_ds,
            dw_dxn,
        })
    }

    /// The load at a point P_o with velocity v_o and angular velocity ω_o, given the f64 projection
    /// of P_o's value onto the centerline. Returns None when the point is in the no-contact region.
    /// With `lagged`, the load leaves out the friction (the caller adds
    /// [`ContactLaw::lagged_friction`] with the normal force of an earlier configuration).
    #[allow(clippy::too_many_arguments)]
    pub fn load<T: RealField + Copy>(
        &self,
        p_o: &Vector3<T>,
        v_o: &Vector3<T>,
        omega_o: &Vector3<T>,
        p_o_value: &Vector3<f64>,
        proj: &Projection,
        weight: f64,
        lagged: bool,
    ) -> Option<ContactLoad<T>> {
        let ContactFrame {
            t,
            kappa,
            d,
            x_n,
            e1,
            mouth,
            dw_ds,
            dw_dxn,
        } = self.frame(p_o, p_o_value, proj)?;
        let v = v_o + omega_o.cross(&e1) * c::<T>(self.r_o);
        let v_n = v.dot(&e1);
        let f_n = self.normal_force(x_n, v_n) * mouth * c::<T>(weight);
        // Sliding velocity in the tangent plane, spanned by e₂ = t and e₃ = e₁ × e₂.
        let e3 = e1.cross(&t);
        let v_t = t * v.dot(&t) + e3 * v.dot(&e3);
        let mut force = e1 * f_n;
        let mut friction_power = T::zero();
        if self.mu > 0.0 && !lagged {
            let g = tanh_over_speed(self.c_v, v_t.norm_squared());
            let ft = v_t * (f_n * c::<T>(self.mu) * g);
            friction_power = -ft.dot(&v_t);
            force += ft;
        }
        // Normal and friction forces act at the wire's surface, r_o·e₁ from its axis.
        let moment = e1.cross(&force) * c::<T>(self.r_o);
        // The mouth scales the wall's potential, w(s, x_n)·U(x_n), a function of the axis point
        // P_o: its gradient also has the axial part −U·∂w/∂s·∇s, ∇s = t/(1 − (P − C)·κ), which
        // pushes a point pressed into the wall out through the mouth, and the rim's radial part
        // −U·∂w/∂x_n·e₁ (no moment: it is the gradient of a potential of P_o). Without them the
        // scaled radial force is circulatory (its work around a closed path is not zero) and
        // pumps energy into a wire in contact at a tube end.
        if dw_ds != T::zero() || dw_dxn != T::zero() {
            let u_w = self.elastic_potential(x_n) * c::<T>(weight);
            let grad_s = t / (T::one() - d.dot(&kappa));
            force -= grad_s * (u_w * dw_ds) + e1 * (u_w * dw_dxn);
        }
        Some(ContactLoad {
            force,
            moment,
            e1,
            f_n,
            friction_power,
            slip: v_t,
        })
    }

    /// The derivative of [`ContactLaw::load`]'s (F, M) in the rates (v_o, ω_o) at the point's
    /// value (`proj` its projection), in closed form; None where `load` is None. The rates enter
    /// through v = v_o + r_o ω_o × e₁ only: the damping in F_n (∂F_n/∂v = ∂N/∂v_n·w·weight·e₁ᵀ)
    /// and, unless `lagged`, the friction μF_n·g(‖v_t‖²)·v_t with v_t = (t·tᵀ + e₃·e₃ᵀ)·v; the
    /// mouth's gradient terms do not depend on them.
    pub fn load_rate_jacobian(
        &self,
        p_o: &Vector3<f64>,
        v_o: &Vector3<f64>,
        omega_o: &Vector3<f64>,
        proj: &Projection,
        weight: f64,
        lagged: bool,
    ) -> Option<Matrix6<f64>> {
        let ContactFrame {
            t, x_n, e1, mouth, ..
        } = self.frame(p_o, p_o, proj)?;
        let v = v_o + omega_o.cross(&e1) * self.r_o;
        let v_n = v.dot(&e1);
        let scale = mouth * weight;
        let (force, slope) = self.normal_force_and_slope(x_n, v_n);
        let f_n = force * scale;
        // ∂F_n/∂v = s_n·e₁ᵀ.
        let s_n = slope * scale;
        let mut df_dv = e1 * e1.transpose() * s_n;
        if self.mu > 0.0 && !lagged {
            let e3 = e1.cross(&t);
            let p_t = t * t.transpose() + e3 * e3.transpose();
            let v_t = p_t * v;
            let (g, a) = self.friction_slope(f_n, &v_t);
            df_dv += v_t * e1.transpose() * (self.mu * g * s_n) + a * p_t;
        }
        Some(rate_jacobian_from(&df_dv, &e1, self.r_o))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ContactLaw {
        ContactLaw {
            a: 1.75e-3,
            b: 2.25e-3,
            k: 2e4,
            c_w: 10.0,
            mu: 0.2,
            c_v: 1e3,
            r_o: 0.25e-3,
            mouth_length: 0.0,
            tube_length: 1.0,
        }
    }

    /// (v_o, ω_o) seeded as 6 dual directions.
    fn seeded_rates(
        v: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (
        Vector3<num_dual::DualSVec64<6>>,
        Vector3<num_dual::DualSVec64<6>>,
    ) {
        let seed = |u: &Vector3<f64>, off: usize| {
            Vector3::from_fn(|i, _| {
                let mut eps = nalgebra::SVector::<f64, 6>::zeros();
                eps[off + i] = 1.0;
                num_dual::DualSVec64::<6>::new(u[i], num_dual::Derivative::some(eps))
            })
        };
        (seed(v, 0), seed(w, 3))
    }

    fn dual_jacobian(
        f: &Vector3<num_dual::DualSVec64<6>>,
        m: &Vector3<num_dual::DualSVec64<6>>,
    ) -> Matrix6<f64> {
        Matrix6::from_fn(|r, c| {
            let z = if r < 3 { &f[r] } else { &m[r - 3] };
            z.eps.0.map_or(0.0, |e| e[c])
        })
    }

    /// The closed-form rate Jacobians of the wall load and of the lagged friction equal the
    /// dual-number derivatives of the loads themselves (to 1e-12 of their size), in the
    /// transition and beyond it, sliding and near v_t = 0 (the series branch of g), with and
    /// without a mouth, lagged and not.
    #[test]
    fn closed_form_rate_jacobians_equal_the_dual_derivatives() {
        let mut worst: f64 = 0.0;
        for mouth_length in [0.0, 5e-3] {
            let l = ContactLaw {
                mouth_length,
                ..law()
            };
            let t = Vector3::new(1.0, 0.2, -0.1).normalize();
            let n = t.cross(&Vector3::z()).normalize();
            let pc = Vector3::new(0.3, 0.01, 0.0);
            for (x_n, v, w) in [
                (
                    2.0e-3,
                    Vector3::new(0.02, -0.01, 0.03),
                    Vector3::new(3.0, -1.0, 2.0),
                ),
                (
                    2.4e-3,
                    Vector3::new(-0.05, 0.02, 0.01),
                    Vector3::new(-1.0, 4.0, 0.5),
                ),
                (
                    1.9e-3,
                    Vector3::new(1e-8, -2e-8, 3e-9),
                    Vector3::new(1e-5, 0.0, -2e-5),
                ),
            ] {
                let p_o = pc + n * x_n;
                let proj = Projection {
                    s: if mouth_length > 0.0 { 3e-3 } else { 0.3 },
                    point: pc,
                    tangent: t,
                    curvature: Vector3::zeros(),
                    distance: x_n,
                    hint: crate::geometry::ProjectionHint {
                        segment: 0,
                        param: 0.3,
                    },
                };
                let (vd, wd) = seeded_rates(&v, &w);
                let pd = p_o.map(num_dual::DualSVec64::<6>::from_re);
                for lagged in [false, true] {
                    let cl = l.load(&pd, &vd, &wd, &p_o, &proj, 0.7, lagged).unwrap();
                    let exact = dual_jacobian(&cl.force, &cl.moment);
                    let closed = l
                        .load_rate_jacobian(&p_o, &v, &w, &proj, 0.7, lagged)
                        .unwrap();
                    worst = worst.max((closed - exact).amax() / exact.amax());
                    assert!(exact.amax() > 0.0);
                }
                let lag = LaggedNormal { f_n: -0.37, e1: n };
                let fr = l.lagged_friction(&vd, &wd, &lag);
                let exact = dual_jacobian(&fr.force, &fr.moment);
                let closed = l.lagged_friction_rate_jacobian(&v, &w, &lag);
                worst = worst.max((closed - exact).amax() / exact.amax());
            }
        }
        println!("closed-form rate Jacobians against duals: worst relative difference {worst:.1e}");
        assert!(worst < 1e-12, "{worst:e}");
        // Leaving the wall fast (v_n = −1 m/s in the transition): the damping would pull, the
        // force is clamped to zero, and so are its derivatives (the friction's with it).
        let l = law();
        let t = Vector3::x();
        let n = Vector3::y();
        let x_n = 2.0e-3;
        let proj = Projection {
            s: 0.3,
            point: Vector3::zeros(),
            tangent: t,
            curvature: Vector3::zeros(),
            distance: x_n,
            hint: crate::geometry::ProjectionHint {
                segment: 0,
                param: 0.3,
            },
        };
        let p_o = n * x_n;
        let (v, w) = (n * -1.0 + t * 0.01, Vector3::new(0.0, 0.0, 2.0));
        assert_eq!(l.normal_force(x_n, -1.0), 0.0);
        let (vd, wd) = seeded_rates(&v, &w);
        let pd = p_o.map(num_dual::DualSVec64::<6>::from_re);
        for lagged in [false, true] {
            let cl = l.load(&pd, &vd, &wd, &p_o, &proj, 0.7, lagged).unwrap();
            assert_eq!(dual_jacobian(&cl.force, &cl.moment).amax(), 0.0);
            let closed = l
                .load_rate_jacobian(&p_o, &v, &w, &proj, 0.7, lagged)
                .unwrap();
            assert_eq!(closed.amax(), 0.0, "lagged {lagged}: {closed}");
        }
    }

    /// Regression (stress seed 213: a frictionless, undamped wire in contact at a tube end gained
    /// 18 % of its energy, 1e3 J in longer runs): at rest and without friction the contact force
    /// near a mouth is −∇(w(s)·U(x_n)), the gradient of the potential the energy balance counts,
    /// with no moment.
    #[test]
    fn mouth_load_is_the_gradient_of_the_scaled_potential() {
        let l = ContactLaw {
            mu: 0.0,
            c_w: 0.0,
            mouth_length: 2e-3,
            ..law()
        };
        // A straight tube along x from 0 to 1 m: s = x, x_n = |(y, z)|.
        let project = |p: &Vector3<f64>| Projection {
            s: p.x,
            point: Vector3::new(p.x, 0.0, 0.0),
            tangent: Vector3::x(),
            curvature: Vector3::zeros(),
            distance: (p.y * p.y + p.z * p.z).sqrt(),
            hint: crate::geometry::ProjectionHint {
                segment: 0,
                param: p.x,
            },
        };
        let phi = |p: &Vector3<f64>| {
            let pr = project(p);
            l.mouth_weight(pr.s, pr.distance).0 * l.elastic_potential(pr.distance)
        };
        let z = Vector3::zeros();
        for (x, y) in [(0.7e-3, 2.0e-3), (1.3e-3, 2.4e-3), (1.0 - 0.5e-3, 2.1e-3)] {
            let p = Vector3::new(x, y, 0.3e-3);
            let load = l
                .load(&p, &z, &z, &p, &project(&p), 1.0, false)
                .expect("in contact");
            let h = 1e-9;
            for k in 0..3 {
                let mut dp = Vector3::zeros();
                dp[k] = h;
                let fd = -(phi(&(p + dp)) - phi(&(p - dp))) / (2.0 * h);
                assert!(
                    (load.force[k] - fd).abs() <= 1e-6 * load.force.norm(),
                    "at ({x}, {y}): F[{k}] = {} against −∂Φ = {fd}",
                    load.force[k]
                );
            }
            assert!(load.moment.norm() <= 1e-12 * load.force.norm() * l.r_o);
        }
    }

    /// The lagged friction is −∂ψ/∂v_t of the convex dissipation potential (central differences,
    /// 1e-6 relative), and its derivative in the velocity is negative semi-definite.
    #[test]
    fn lagged_friction_is_the_negative_gradient_of_a_convex_potential() {
        use num_dual::DualSVec64;
        let l = law();
        let lag = LaggedNormal {
            f_n: -0.37,
            e1: Vector3::new(0.3, -0.4, 0.5).normalize(),
        };
        let z = Vector3::zeros();
        for v in [
            Vector3::new(2e-4, -1e-4, 3e-5),
            Vector3::new(0.02, 0.01, -0.03),
            Vector3::new(-1e-7, 2e-7, 0.0),
        ] {
            let psi = |v: &Vector3<f64>| {
                let vt = v - lag.e1 * lag.e1.dot(v);
                l.friction_potential(&vt, &lag)
            };
            let fr: FrictionLoad<f64> = l.lagged_friction(&v, &z, &lag);
            let h = 1e-6 * v.norm();
            for k in 0..3 {
                let mut dv = Vector3::zeros();
                dv[k] = h;
                let fd = -(psi(&(v + dv)) - psi(&(v - dv))) / (2.0 * h);
                assert!(
                    (fr.force[k] - fd).abs() <= 1e-6 * fr.force.norm(),
                    "v {v:?}: F[{k}] = {} against −∂ψ = {fd}",
                    fr.force[k]
                );
            }
            // ∂F/∂v from dual numbers: symmetric negative semi-definite.
            let vd = Vector3::from_fn(|i, _| {
                let mut eps = nalgebra::SVector::<f64, 3>::zeros();
                eps[i] = 1.0;
                DualSVec64::<3>::new(v[i], num_dual::Derivative::some(eps))
            });
            let fd: FrictionLoad<DualSVec64<3>> =
                l.lagged_friction(&vd, &z.map(DualSVec64::from_re), &lag);
            let jac = nalgebra::Matrix3::from_fn(|r, c| fd.force[r].eps.0.map_or(0.0, |e| e[c]));
            assert!((jac - jac.transpose()).norm() <= 1e-9 * jac.norm());
            let eig = jac.symmetric_eigen().eigenvalues;
            assert!(eig.max() <= 1e-9 * jac.norm(), "eigenvalues {eig:?}");
            assert!(fr.power >= 0.0);
        }
    }

    #[test]
    fn normal_force_is_c1_and_never_adhesive() {
        let l = law();
        let h = 1e-10;
        for x in [l.a, l.b] {
            let f_lo: f64 = l.normal_force(x - h, 0.0);
            let f_hi: f64 = l.normal_force(x + h, 0.0);
            assert!((f_hi - f_lo).abs() < 3.0 * l.k * h, "force jumps at {x}");
            let s_lo = (l.normal_force(x - h, 0.0) - l.normal_force(x - 3.0 * h, 0.0)) / (2.0 * h);
            let s_hi = (l.normal_force(x + 3.0 * h, 0.0) - l.normal_force(x + h, 0.0)) / (2.0 * h);
            assert!(
                (s_hi - s_lo).abs() < 1e-3 * l.k,
                "slope jumps at {x}: {s_lo} vs {s_hi}"
            );
        }
        // Full contact slope equals the wall stiffness.
        let s = (l.normal_force(l.b + 2e-4, 0.0) - l.normal_force(l.b + 1e-4, 0.0)) / 1e-4;
        assert!((s + l.k).abs() < 1e-6 * l.k);
        // Leaving the wall fast: damping would pull, the law clamps to zero.
        let f: f64 = l.normal_force(l.a + 0.1e-3, -10.0);
        assert_eq!(f, 0.0);
    }

    #[test]
    fn mouth_factor_is_c1_zero_at_the_ends_and_one_inside() {
        let l = ContactLaw {
            mouth_length: 2e-3,
            tube_length: 0.5,
            ..law()
        };
        assert_eq!(l.mouth_factor(0.0), 0.0);
        assert_eq!(l.mouth_factor(0.5), 0.0);
        assert_eq!(l.mouth_factor(0.25), 1.0);
        assert_eq!(l.mouth_factor(2e-3), 1.0);
        assert!((l.mouth_factor(1e-3f64) - 0.5).abs() < 1e-15);
        assert!((l.mouth_factor(0.5f64 - 1e-3) - 0.5).abs() < 1e-12);
        // C¹ at both ends of the ramp: the one-sided slopes agree.
        let h = 1e-9;
        for s in [0.0f64, 2e-3, 0.5 - 2e-3] {
            let lo: f64 = (l.mouth_factor(s) - l.mouth_factor(s - h)) / h;
            let hi: f64 = (l.mouth_factor(s + h) - l.mouth_factor(s)) / h;
            assert!(
                (lo - hi).abs() < 1e-3,
                "slope jumps at s = {s}: {lo} vs {hi}"
            );
        }
        // Sharp ends when ℓ_m = 0.
        assert_eq!(law().mouth_factor(0.0), 1.0);
    }

    #[test]
    fn slip_step_limit_stops_a_reversal_in_the_transition_and_keeps_small_steps() {
        let l = law(); // c_v = 1e3 s/m: x = 3 at 3 mm/s
        let t = Vector3::new(0.0, 0.0, 1.0);
        // Small correction, any regime: full step.
        assert_eq!(l.slip_step_limit(&(t * 0.02), &(t * -1e-3)), 1.0);
        assert_eq!(l.slip_step_limit(&(t * 1e-4), &(t * 1e-3)), 1.0);
        // Sliding at x = 20 reversed to x = −20: stop at the closest approach, x = 0.
        let a = l.slip_step_limit(&(t * 0.02), &(t * -0.04));
        assert!((a - 0.5).abs() < 1e-12, "{a}");
        // Reversal that passes x = 0 at a distance above 3: allowed.
        let side = Vector3::new(0.0, 0.01, 0.0);
        assert_eq!(l.slip_step_limit(&(t * 0.02 + side), &(t * -0.04)), 1.0);
        // From the transition (x = 1) out to x = 50: stopped at |x| = 6.
        let a = l.slip_step_limit(&(t * 1e-3), &(t * 0.049));
        assert!(((1e-3 + a * 0.049) * 1e3 - 6.0).abs() < 1e-9, "{a}");
    }

    #[test]
    fn stable_tanh_equals_tanh() {
        use num_dual::DualSVec64;
        for x in [-30.0, -2.0, -0.5, -1e-3, 0.0, 1e-3, 0.3, 1.0, 5.0, 40.0] {
            let a: f64 = stable_tanh(x);
            assert!((a - f64::tanh(x)).abs() < 1e-15, "{x}: {a} vs {}", x.tanh());
            let d = stable_tanh(DualSVec64::<1>::from_re(x).derivative(0));
            let dd = d.eps.0.unwrap()[0];
            let exact = 1.0 - x.tanh().powi(2);
            assert!((dd - exact).abs() < 1e-14, "{x}: {dd} vs {exact}");
        }
    }

    #[test]
    fn friction_derivative_stays_finite_far_into_sliding() {
        use num_dual::DualSVec64;
        // c_v·v_t = 900: cosh overflows in a naive dual tanh.
        let u = DualSVec64::<1>::from_re(0.09f64 * 0.09).derivative(0);
        let g = tanh_over_speed(1e4, u);
        let d = g.eps.0.unwrap()[0];
        assert!(g.re.is_finite() && d.is_finite());
        // d/du (1/√u) = −½ u^{-3/2} where tanh = 1.
        assert!((d + 0.5 * (0.09f64).powi(-3)).abs() < 1e-9 * d.abs());
    }

    #[test]
    fn smooth_tanh_over_speed_matches_direct_formula() {
        for v in [1e-9f64, 1e-7, 9.9e-7, 1.01e-6, 1e-5, 1e-3, 0.1] {
            let direct = (1e3 * v).tanh() / v;
            let smooth: f64 = tanh_over_speed(1e3, v * v);
            assert!(
                (direct - smooth).abs() < 1e-9 * direct,
                "{v}: {direct} vs {smooth}"
            );
        }
    }
}
