//! The identification table: the [`Corrections`] of the block's physical estimates fitted to
//! full-model runs at points of a parameter grid (bend radius R \[m\], wrap angle θ \[rad\],
//! clearance r_a − r_o \[m\], bending stiffness EI \[N·m²\], μ, tip preload \[N\]), shipped as
//! `resources/transfer_block_table.json` and read at initialisation. A bend between the points
//! takes the inverse-distance-weighted mean of the points' corrections in the coordinates
//! ln R, θ, ln clearance, ln EI, μ/0.1, ln(1 + preload/1 N), except the rolling factor: the block's
//! torque is the most sensitive to it, and it follows a least-squares plane in those coordinates
//! better than the inverse-distance mean (docs/transfer_block.md, *Held-out accuracy*).

use super::params::{bends, Corrections};
use crate::scene::ValidatedScene;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file's name in the FMU's `resources/`.
pub const FILE_NAME: &str = "transfer_block_table.json";

/// The table as shipped (compiled in for an instance without a resources folder).
pub const BUILT_IN: &str = include_str!("../../resources/transfer_block_table.json");

/// Where a table point lies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridPoint {
    pub bend_radius: f64,
    pub bend_angle: f64,
    pub clearance: f64,
    pub ei: f64,
    pub mu: f64,
    pub preload: f64,
}

impl GridPoint {
    /// The point's coordinates in the interpolation's metric.
    fn coordinates(&self) -> [f64; 6] {
        [
            self.bend_radius.max(1e-6).ln(),
            self.bend_angle,
            self.clearance.max(1e-7).ln(),
            self.ei.max(1e-12).ln(),
            self.mu / 0.1,
            (1.0 + self.preload.max(0.0)).ln(),
        ]
    }
}

/// One fitted point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    pub point: GridPoint,
    pub corrections: Corrections,
}

/// The identification table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// How the table was made (the study and the fit).
    pub description: String,
    pub entries: Vec<Entry>,
}

impl Table {
    pub fn from_json(text: &str) -> Result<Table, String> {
        let t: Table =
            serde_json::from_str(text).map_err(|e| format!("transfer block table: {e}"))?;
        t.validate()?;
        Ok(t)
    }

    pub fn from_file(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("transfer block table {}: {e}", path.display()))?;
        Table::from_json(&text)
    }

    /// The table compiled in.
    pub fn built_in() -> Table {
        Table::from_json(BUILT_IN).expect("the shipped table parses (tested)")
    }

    /// Every correction finite, the factors > 0.
    pub fn validate(&self) -> Result<(), String> {
        if self.entries.is_empty() {
            return Err("transfer block table: no entries".into());
        }
        for (i, e) in self.entries.iter().enumerate() {
            let c = &e.corrections;
            for (name, v) in [
                ("compliance", c.compliance),
                ("presliding", c.presliding),
                ("rolling", c.rolling),
                ("static_ratio", c.static_ratio),
                ("wrap", c.wrap),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(format!(
                        "transfer block table: entry {}: {name} = {v} must be finite and > 0",
                        i + 1
                    ));
                }
            }
            if !e.point.coordinates().iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "transfer block table: entry {}: a coordinate is not finite",
                    i + 1
                ));
            }
        }
        Ok(())
    }

    /// The corrections at `p`: inverse-distance weights 1/d⁴ (an exact table point gets its own).
    pub fn at(&self, p: &GridPoint) -> Corrections {
        let x = p.coordinates();
        let mut sum = [0.0; 5];
        let mut wsum = 0.0;
        for e in &self.entries {
            let y = e.point.coordinates();
            let d2: f64 = x.iter().zip(&y).map(|(a, b)| (a - b) * (a - b)).sum();
            if d2 < 1e-18 {
                return e.corrections;
            }
            let w = 1.0 / (d2 * d2);
            let c = &e.corrections;
            for (s, v) in sum.iter_mut().zip([
                c.compliance,
                c.presliding,
                c.rolling,
                c.static_ratio,
                c.wrap,
            ]) {
                *s += w * v;
            }
            wsum += w;
        }
        Corrections {
            compliance: sum[0] / wsum,
            presliding: sum[1] / wsum,
            rolling: self.rolling_plane(&x).unwrap_or(sum[2] / wsum),
            static_ratio: sum[3] / wsum,
            wrap: sum[4] / wsum,
        }
    }

    /// The rolling factor at coordinates `x` on the least-squares plane through the entries
    /// (r = c_0 + Σ c_i·x_i), clamped to the entries' range; None with fewer entries than twice
    /// its 7 coefficients or a degenerate fit.
    fn rolling_plane(&self, x: &[f64; 6]) -> Option<f64> {
        let n = self.entries.len();
        if n < 14 {
            return None;
        }
        let a = nalgebra::DMatrix::from_fn(n, 7, |i, j| {
            if j == 0 {
                1.0
            } else {
                self.entries[i].point.coordinates()[j - 1]
            }
        });
        let b =
            nalgebra::DVector::from_iterator(n, self.entries.iter().map(|e| e.corrections.rolling));
        let c = a.svd(true, true).solve(&b, 1e-12).ok()?;
        let r = c[0] + (0..6).map(|i| c[i + 1] * x[i]).sum::<f64>();
        let (lo, hi) = self
            .entries
            .iter()
            .map(|e| e.corrections.rolling)
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        r.is_finite().then_some(r.clamp(lo, hi))
    }

    /// The grid point of each bend of a scene (the tip preload passes through every bend).
    pub fn points_of(scene: &ValidatedScene) -> Vec<GridPoint> {
        let Ok(bends) = bends(scene) else {
            return Vec::new();
        };
        let clearance = scene
            .tube
            .as_ref()
            .map_or(0.0, |t| t.inner_radius - scene.wire.radius);
        let preload = scene
            .tip
            .spring
            .map_or(0.0, |s| s.stiffness * s.initial_extension);
        bends
            .iter()
            .map(|b| GridPoint {
                bend_radius: b.radius,
                bend_angle: b.angle,
                clearance,
                ei: scene.wire.ei,
                mu: scene.contact.mu,
                preload,
            })
            .collect()
    }

    /// The corrections of each bend of a scene.
    pub fn corrections_for(&self, scene: &ValidatedScene) -> Vec<Corrections> {
        Self::points_of(scene).iter().map(|p| self.at(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_table_parses_and_returns_its_points() {
        let t = Table::built_in();
        for e in &t.entries {
            assert_eq!(t.at(&e.point), e.corrections);
        }
    }

    #[test]
    fn the_rolling_factor_follows_the_plane_through_the_entries() {
        // Entries whose rolling factor is a plane in the coordinates: the plane comes back
        // between them (the other factors stay inverse-distance means).
        let mut t = Table::built_in();
        let plane = |p: &GridPoint| 1.5 + 0.2 * (p.bend_angle - 1.4) - 0.1 * (p.mu / 0.1 - 2.2);
        for e in &mut t.entries {
            e.corrections.rolling = plane(&e.point);
        }
        let p = GridPoint {
            bend_angle: 1.3,
            mu: 0.2,
            ..t.entries[0].point
        };
        let r = t.at(&p).rolling;
        assert!((r - plane(&p)).abs() < 1e-9, "{r} against {}", plane(&p));
    }

    #[test]
    fn a_bad_table_is_refused_with_the_constraint() {
        let bad = r#"{"description": "", "entries": [{"point": {"bend_radius": 0.3,
            "bend_angle": 1.5, "clearance": 0.00175, "ei": 6e-4, "mu": 0.2, "preload": 7.2},
            "corrections": {"compliance": -1, "presliding": 1, "rolling": 1, "static_ratio": 1, "wrap": 1}}]}"#;
        let e = Table::from_json(bad).unwrap_err();
        assert!(e.contains("compliance = -1 must be finite and > 0"), "{e}");
    }
}
