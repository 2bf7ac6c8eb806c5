//! The identification table: the [`Corrections`] of the block's physical estimates fitted to
//! full-model runs at points of a parameter grid (bend radius R \[m\], wrap angle θ \[rad\],
//! clearance r_a − r_o \[m\], bending stiffness EI \[N·m²\], μ, tip preload \[N\]), shipped as
//! `resources/transfer_block_table.json` and read at initialisation. A bend between the points
//! takes the inverse-distance-weighted mean of the points' corrections in the coordinates
//! ln R, θ, ln clearance, ln EI, μ/0.1, ln(1 + preload/1 N), except two that follow a
//! least-squares plane in those coordinates better (docs/transfer_block.md, *Parameters and
//! identification*): the rolling factor, the one the block's torque is the most sensitive to, and
//! the wrap factor through its deficit angle Δ = (1 − wrap)·θ \[rad\], the part of the bend the
//! wire does not press on (the clamp tilt at its ends): nearly the same angle at every point
//! (0.04–0.06 rad), so the factor 1 − Δ/θ falls toward small θ, which a mean of neighbours of
//! larger θ misses.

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
            wrap: self.wrap_plane(&x).unwrap_or(sum[4] / wsum),
        }
    }

    /// The least-squares plane v = c_0 + Σ c_i·x_i through the entries' `value` at coordinates
    /// `x` (unclamped); None with fewer entries than twice its 7 coefficients or a degenerate fit.
    fn plane(&self, x: &[f64; 6], value: impl Fn(&Entry) -> f64) -> Option<f64> {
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
        let b = nalgebra::DVector::from_iterator(n, self.entries.iter().map(value));
        let c = a.svd(true, true).solve(&b, 1e-12).ok()?;
        let v = c[0] + (0..6).map(|i| c[i + 1] * x[i]).sum::<f64>();
        v.is_finite().then_some(v)
    }

    /// The smallest and largest of the entries' `value`.
    fn range(&self, value: impl Fn(&Entry) -> f64) -> (f64, f64) {
        self.entries
            .iter()
            .map(value)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// The rolling factor at coordinates `x` on the least-squares plane through the entries,
    /// clamped to the entries' range.
    fn rolling_plane(&self, x: &[f64; 6]) -> Option<f64> {
        let r = self.plane(x, |e| e.corrections.rolling)?;
        let (lo, hi) = self.range(|e| e.corrections.rolling);
        Some(r.clamp(lo, hi))
    }

    /// The wrap factor 1 − Δ/θ at coordinates `x`, the deficit angle Δ = (1 − wrap)·θ \[rad\] on
    /// the least-squares plane through the entries' and clamped to their range; outside the
    /// entries' θ the factor at the nearest of their θ.
    fn wrap_plane(&self, x: &[f64; 6]) -> Option<f64> {
        let deficit = |e: &Entry| (1.0 - e.corrections.wrap) * e.point.bend_angle;
        let (th_lo, th_hi) = self.range(|e| e.point.bend_angle);
        let mut xc = *x;
        xc[1] = x[1].clamp(th_lo, th_hi);
        let (lo, hi) = self.range(deficit);
        let w = 1.0 - self.plane(&xc, deficit)?.clamp(lo, hi) / xc[1];
        (w.is_finite() && w > 0.0).then_some(w)
    }

    /// The grid point of each bend of a scene (the tip preload passes through every bend; an arc
    /// of a curve's approximation is read as the curve's part it belongs to,
    /// [`super::params::Bend::table_bend`]).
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
                bend_radius: b.table_bend.0,
                bend_angle: b.table_bend.1,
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
    fn the_wrap_factor_follows_a_plane_of_its_deficit_angle() {
        // Entries whose deficit angle (1 − wrap)·θ is a plane in the coordinates: the factor
        // 1 − Δ/θ comes back between them, and at the smallest θ below their range.
        let mut t = Table::built_in();
        let deficit = |p: &GridPoint| 0.05 + 0.004 * (p.mu / 0.1 - 2.2) - 0.003 * p.bend_angle;
        for e in &mut t.entries {
            e.corrections.wrap = 1.0 - deficit(&e.point) / e.point.bend_angle;
        }
        let p = GridPoint {
            bend_angle: 0.7,
            mu: 0.3,
            ..t.entries[0].point
        };
        let w = t.at(&p).wrap;
        let expected = 1.0 - deficit(&p) / 0.7;
        assert!((w - expected).abs() < 1e-9, "{w} against {expected}");
        let th_lo = t
            .entries
            .iter()
            .map(|e| e.point.bend_angle)
            .fold(9.0, f64::min);
        let below = GridPoint {
            bend_angle: 0.3,
            ..p
        };
        let at_lo = GridPoint {
            bend_angle: th_lo,
            ..p
        };
        assert!((t.at(&below).wrap - t.at(&at_lo).wrap).abs() < 1e-12);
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
