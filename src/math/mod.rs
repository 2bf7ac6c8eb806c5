//! Rotations on SO(3) and small helpers shared by the model and the integrators.
//!
//! Nodal orientations are rotation matrices R (columns = the material directors e_x, e_y, e_z of the
//! node, e_x along the wire). Increments are spatial rotation vectors ψ \[rad\]: R ← exp(\[ψ\]×)·R, and the
//! spatial angular velocity ω [rad/s] satisfies Ṙ = \[ω\]×·R. Within one time step the integrators work
//! in the chart R = exp(ψ)·R_n, where ω = T(ψ)·ψ̇ with T the left Jacobian of SO(3) ([`dexp`]).
//! Functions are generic over `T: RealField` so that the same code runs on `f64` and on num-dual's
//! dual numbers (exact first derivatives for the Newton Jacobian).

use nalgebra::{Matrix3, RealField, Rotation3, Vector3};

/// Converts an `f64` constant into the scalar type `T`.
#[inline(always)]
pub fn c<T: RealField>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Rotation angle \[rad\] below which [`exp_so3`] and [`dexp_inv_apply`] take their factors from
/// Taylor series (to round-off) instead of sin and cos: the increments of a step or a stage, which
/// the chart updates evaluate several times per node and residual.
pub const ROTATION_SERIES_BOUND: f64 = 0.3;

/// The skew-symmetric matrix \[v\]× with \[v\]×·w = v × w.
#[inline]
pub fn skew<T: RealField + Copy>(v: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -v.z, v.y, v.z, z, -v.x, -v.y, v.x, z)
}

/// exp(\[ψ\]×), the rotation by θ = |ψ| about ψ/|ψ|: Rodrigues' formula
/// I + (sin θ/θ)·\[ψ\]× + ((1 − cos θ)/θ²)·\[ψ\]×², with the two factors from their Taylor series
/// below [`ROTATION_SERIES_BOUND`] (the increments of a step and a stage; three terms below
/// θ = 1e-2 rad, six above, truncated below 1e-16 relative; no trigonometric call) and in closed
/// form above.
pub fn exp_so3(psi: &Vector3<f64>) -> Matrix3<f64> {
    let th2 = psi.norm_squared();
    let (a, b) = if th2 < 1e-4 {
        // Truncation below θ⁸/9! < 3e-22.
        (
            1.0 - th2 / 6.0 * (1.0 - th2 / 20.0 * (1.0 - th2 / 42.0)),
            0.5 - th2 / 24.0 * (1.0 - th2 / 30.0 * (1.0 - th2 / 56.0)),
        )
    } else if th2 < ROTATION_SERIES_BOUND * ROTATION_SERIES_BOUND {
        // Horner in t = θ²; the first terms left out are t⁶/13! and t⁶/14!.
        let t = th2;
        (
            1.0 - t / 6.0
                * (1.0 - t / 20.0 * (1.0 - t / 42.0 * (1.0 - t / 72.0 * (1.0 - t / 110.0)))),
            0.5 - t / 24.0
                * (1.0 - t / 30.0 * (1.0 - t / 56.0 * (1.0 - t / 90.0 * (1.0 - t / 132.0)))),
        )
    } else {
        let th = th2.sqrt();
        let (s, c) = th.sin_cos();
        (s / th, (1.0 - c) / th2)
    };
    let (x, y, z) = (psi.x, psi.y, psi.z);
    let d = 1.0 - b * th2;
    Matrix3::new(
        d + b * x * x,
        b * x * y - a * z,
        b * x * z + a * y,
        b * x * y + a * z,
        d + b * y * y,
        b * y * z - a * x,
        b * x * z - a * y,
        b * y * z + a * x,
        d + b * z * z,
    )
}

/// The rotation vector ψ with exp(\[ψ\]×) = R (|ψ| ≤ π).
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix_unchecked(*r).scaled_axis()
}

/// Left Jacobian T(ψ) of SO(3): for R(t) = exp(ψ(t))·R_n the spatial angular velocity is ω = T(ψ)·ψ̇.
/// T(ψ) = I + (1 − cos θ)/θ²·\[ψ\]× + (θ − sin θ)/θ³·\[ψ\]×², θ = |ψ| (series below 1e-2 rad).
pub fn dexp(psi: &Vector3<f64>) -> Matrix3<f64> {
    let th2 = psi.norm_squared();
    let th = th2.sqrt();
    let (a, b) = if th < 1e-2 {
        (
            0.5 - th2 / 24.0 + th2 * th2 / 720.0,
            1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0,
        )
    } else {
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    let k = skew(psi);
    Matrix3::identity() + k * a + k * k * b
}

/// T(ψ)⁻¹·ω: the chart velocity ψ̇ for a spatial angular velocity ω.
/// T⁻¹ = I − ½\[ψ\]× + (1/θ² − (1 + cos θ)/(2θ sin θ))·\[ψ\]×², the factor from its Taylor series
/// below [`ROTATION_SERIES_BOUND`].
pub fn dexp_inv_apply(psi: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
    let th2 = psi.norm_squared();
    let g = if th2 < 1e-4 {
        1.0 / 12.0 + th2 / 720.0 + th2 * th2 / 30240.0
    } else if th2 < ROTATION_SERIES_BOUND * ROTATION_SERIES_BOUND {
        // Taylor series in t = θ² (truncated below 1e-16 relative: the next term is θ¹²/74724249600)
        let t = th2;
        1.0 / 12.0
            + t * (1.0 / 720.0
                + t * (1.0 / 30240.0
                    + t * (1.0 / 1209600.0
                        + t * (1.0 / 47900160.0 + t * (691.0 / 1307674368000.0)))))
    } else {
        let th = th2.sqrt();
        let (s, c) = th.sin_cos();
        1.0 / th2 - (1.0 + c) / (2.0 * th * s)
    };
    let pxw = psi.cross(omega);
    omega - pxw * 0.5 + psi.cross(&pxw) * g
}

/// Re-orthonormalises a nearly orthonormal rotation matrix by Gram–Schmidt on its columns (guards
/// round-off drift over millions of updates; e_x keeps its direction).
pub fn orthonormalize(r: &Matrix3<f64>) -> Matrix3<f64> {
    let c0: Vector3<f64> = r.column(0).normalize();
    let c1: Vector3<f64> = r.column(1).into_owned();
    let c1 = (c1 - c0 * c0.dot(&c1)).normalize();
    let c2 = c0.cross(&c1);
    Matrix3::from_columns(&[c0, c1, c2])
}

/// Rotation angle \[rad\] of `r` about the unit axis `axis` (swing–twist decomposition), in (−π, π].
///
/// `r` must be a rotation matrix (orthonormal to round-off): its quaternion is taken in closed form
/// (nalgebra's `from_rotation_matrix`), not by the iterative nearest-rotation fit, which costs
/// about 20 times more.
pub fn twist_angle(r: &Matrix3<f64>, axis: &Vector3<f64>) -> f64 {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    // q and −q are the same rotation: the one with w ≥ 0 gives the angle in (−π, π].
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    let proj = sign * q.imag().dot(axis);
    2.0 * proj.atan2(sign * q.w)
}

/// Wraps an angle difference into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut x = a % two_pi;
    if x > std::f64::consts::PI {
        x -= two_pi;
    } else if x <= -std::f64::consts::PI {
        x += two_pi;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn dexp_is_the_angular_velocity_map() {
        let psi = Vector3::new(0.3, -0.7, 0.2);
        let psidot = Vector3::new(0.1, 0.4, -0.9);
        let r0 = exp_so3(&Vector3::new(1.0, 2.0, 0.5));
        let h = 1e-6;
        let rp = exp_so3(&(psi + psidot * h)) * r0;
        let rm = exp_so3(&(psi - psidot * h)) * r0;
        let r = exp_so3(&psi) * r0;
        let rdot = (rp - rm) / (2.0 * h);
        let w = rdot * r.transpose();
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        assert_relative_eq!(omega, dexp(&psi) * psidot, epsilon = 1e-8);
        assert_relative_eq!(dexp_inv_apply(&psi, &omega), psidot, epsilon = 1e-8);
    }

    #[test]
    fn exp_so3_is_nalgebra_s_rotation_on_both_sides_of_the_series_bound() {
        for scale in [0.0, 1e-9, 3e-3, 9.9e-3, 1.01e-2, 0.2999, 0.3001, 2.5] {
            let psi = Vector3::new(0.6, -0.48, 0.64) * scale;
            let r = Rotation3::from_scaled_axis(psi).into_inner();
            assert_relative_eq!(exp_so3(&psi), r, epsilon = 4e-16);
        }
    }

    #[test]
    fn small_angle_series_match() {
        for th in [1e-6, 5e-5, 9.9e-3, 1.01e-2, 0.1, 0.2999, 0.3001, 1.2] {
            let psi = Vector3::new(0.6, 0.0, 0.8) * th;
            let w = Vector3::new(0.3, 0.2, -0.5);
            let z = dexp(&psi) * dexp_inv_apply(&psi, &w);
            assert_relative_eq!(z, w, epsilon = 1e-13);
        }
    }

    #[test]
    fn log_inverts_exp_and_twist_is_recovered() {
        let psi = Vector3::new(0.2, -1.1, 0.4);
        assert_relative_eq!(log_so3(&exp_so3(&psi)), psi, epsilon = 1e-12);
        let axis = Vector3::new(0.0, 0.6, 0.8);
        assert_relative_eq!(
            twist_angle(&exp_so3(&(axis * 2.5)), &axis),
            2.5,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            wrap_angle(3.5 * std::f64::consts::PI),
            -0.5 * std::f64::consts::PI,
            epsilon = 1e-12
        );
    }
}
