//! Outputs at the current time: tip motion, proximal and distal forces, the wrench on the tube about
//! the force-sensing platform's origin and its six load cells (Eq. 3.2), contact and stress summaries.
//!
//! Conventions (tube frame, SI): `x_out` is the tip displacement along the exit tangent since t = 0,
//! `theta_out` the tip rotation about the exit tangent since t = 0, unwrapped (it counts turns);
//! `F_in` is the axial force the actuator applies at the proximal end, tension positive (so that
//! ln(F_in/F_out) = +μθ while retracting, Eq. 4.22), `M_in` its torque about +X; `F_prox`, `M_prox` the
//! full wrench the actuator applies; `F_out` the tip spring force k_sp·extension (with a spring) or
//! else the axial force in the last element; `F_platform`, `M_platform` the wrench the wire exerts on
//! the tube, about the platform origin; `F_cell` = A⁻¹·[F_platform; M_platform] with A of Eq. 3.2.

use nalgebra::{Matrix6, Vector3, Vector6};

/// Names and units of the output columns, in the order of [`Outputs::values`].
pub const COLUMNS: &[(&str, &str)] = &[
    ("time", "s"),
    ("x_in", "m"),
    ("theta_in", "rad"),
    ("x_out", "m"),
    ("theta_out", "rad"),
    ("v_out", "m/s"),
    ("omega_out", "rad/s"),
    ("tip_x", "m"),
    ("tip_y", "m"),
    ("tip_z", "m"),
    ("F_in", "N"),
    ("M_in", "N.m"),
    ("F_prox_x", "N"),
    ("F_prox_y", "N"),
    ("F_prox_z", "N"),
    ("M_prox_x", "N.m"),
    ("M_prox_y", "N.m"),
    ("M_prox_z", "N.m"),
    ("F_out", "N"),
    ("F_platform_x", "N"),
    ("F_platform_y", "N"),
    ("F_platform_z", "N"),
    ("M_platform_x", "N.m"),
    ("M_platform_y", "N.m"),
    ("M_platform_z", "N.m"),
    ("F_cell_1", "N"),
    ("F_cell_2", "N"),
    ("F_cell_3", "N"),
    ("F_cell_4", "N"),
    ("F_cell_5", "N"),
    ("F_cell_6", "N"),
    ("contact_count", "1"),
    ("max_contact_force", "N"),
    ("max_bending_stress", "Pa"),
    ("friction_energy", "J"),
];
/// Number of output values, [`COLUMNS`]'s length.
pub const N_VALUES: usize = 35;
const _: () = assert!(COLUMNS.len() == N_VALUES);

/// One sample of every output.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Outputs {
    pub time: f64,
    pub x_in: f64,
    pub theta_in: f64,
    pub x_out: f64,
    pub theta_out: f64,
    pub v_out: f64,
    pub omega_out: f64,
    pub tip: Vector3<f64>,
    pub f_in: f64,
    pub m_in: f64,
    pub f_prox: Vector3<f64>,
    pub m_prox: Vector3<f64>,
    pub f_out: f64,
    pub f_platform: Vector3<f64>,
    pub m_platform: Vector3<f64>,
    pub f_cell: [f64; 6],
    pub contact_count: usize,
    pub max_contact_force: f64,
    pub max_bending_stress: f64,
    pub friction_energy: f64,
}

impl Outputs {
    /// Values in the order of [`COLUMNS`].
    pub fn values(&self) -> Vec<f64> {
        self.value_array().to_vec()
    }

    /// [`Outputs::values`] without the allocation (for the per-step finiteness check).
    pub fn value_array(&self) -> [f64; N_VALUES] {
        let (t, f, m) = (&self.tip, &self.f_prox, &self.m_prox);
        let (fp, mp, c) = (&self.f_platform, &self.m_platform, &self.f_cell);
        [
            self.time,
            self.x_in,
            self.theta_in,
            self.x_out,
            self.theta_out,
            self.v_out,
            self.omega_out,
            t.x,
            t.y,
            t.z,
            self.f_in,
            self.m_in,
            f.x,
            f.y,
            f.z,
            m.x,
            m.y,
            m.z,
            self.f_out,
            fp.x,
            fp.y,
            fp.z,
            mp.x,
            mp.y,
            mp.z,
            c[0],
            c[1],
            c[2],
            c[3],
            c[4],
            c[5],
            self.contact_count as f64,
            self.max_contact_force,
            self.max_bending_stress,
            self.friction_energy,
        ]
    }

    /// Inverse of [`Outputs::values`]; None if the length is wrong.
    pub fn from_values(v: &[f64]) -> Option<Outputs> {
        if v.len() != COLUMNS.len() {
            return None;
        }
        let v3 = |k: usize| Vector3::new(v[k], v[k + 1], v[k + 2]);
        Some(Outputs {
            time: v[0],
            x_in: v[1],
            theta_in: v[2],
            x_out: v[3],
            theta_out: v[4],
            v_out: v[5],
            omega_out: v[6],
            tip: v3(7),
            f_in: v[10],
            m_in: v[11],
            f_prox: v3(12),
            m_prox: v3(15),
            f_out: v[18],
            f_platform: v3(19),
            m_platform: v3(22),
            f_cell: [v[25], v[26], v[27], v[28], v[29], v[30]],
            contact_count: v[31] as usize,
            max_contact_force: v[32],
            max_bending_stress: v[33],
            friction_energy: v[34],
        })
    }

    /// True when every value is finite (the chokepoint before anything leaves the engine).
    pub fn is_finite(&self) -> bool {
        self.value_array().iter().all(|v| v.is_finite())
    }
}

/// The load-cell geometry of Eq. 3.2: F_x = A·F_n.
#[derive(Debug, Clone)]
pub struct LoadCells {
    a_inv: Matrix6<f64>,
}

impl LoadCells {
    /// The matrix A of Eq. 3.2 for platform dimensions a, b \[m\].
    pub fn matrix(a: f64, b: f64) -> Matrix6<f64> {
        Matrix6::from_row_slice(&[
            0.0, 0.0, 0.0, -1.0, -1.0, 0.0, //
            0.0, 0.0, 0.0, 0.0, 0.0, -1.0, //
            1.0, 1.0, 1.0, 0.0, 0.0, 0.0, //
            0.0, b, -b, 0.0, 0.0, 0.0, //
            -a, a, a, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, b, -b, 0.0,
        ])
    }

    /// None if A is singular (a = 0 or b = 0).
    pub fn new(a: f64, b: f64) -> Option<Self> {
        Self::matrix(a, b)
            .try_inverse()
            .map(|a_inv| LoadCells { a_inv })
    }

    /// F_n = A⁻¹·[F; M].
    pub fn forces(&self, f: &Vector3<f64>, m: &Vector3<f64>) -> [f64; 6] {
        let fx = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let n = self.a_inv * fx;
        [n[0], n[1], n[2], n[3], n[4], n[5]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn load_cells_reproduce_the_wrench() {
        let cells = LoadCells::new(0.1, 0.07).unwrap();
        let f = Vector3::new(1.5, -0.3, 2.0);
        let m = Vector3::new(0.01, -0.2, 0.05);
        let n = cells.forces(&f, &m);
        let back = LoadCells::matrix(0.1, 0.07) * Vector6::from_row_slice(&n);
        assert_relative_eq!(
            back,
            Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z),
            epsilon = 1e-12
        );
        assert!(LoadCells::new(0.0, 0.1).is_none());
    }

    #[test]
    fn columns_match_values_and_round_trip() {
        // Integer-valued data: contact_count (column 31) is an integer.
        let vals: Vec<f64> = (0..COLUMNS.len()).map(|k| k as f64).collect();
        let o = Outputs::from_values(&vals).unwrap();
        assert_eq!(o.values(), vals);
    }
}
