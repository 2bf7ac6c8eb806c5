//! Plain descriptions of the centerline segments, as they appear in the scene file (SI units).
//!
//! A tube is a tangent-continuous chain of segments starting at the origin of the tube frame with
//! tangent +X (the thesis' convention, §4.2). The chain is built and checked by
//! [`Centerline::new`](super::Centerline::new).

use serde::{Deserialize, Serialize};

/// One piece of the tube centerline.
///
/// JSON: internally tagged by `"type"`, e.g. `{"type": "line", "length": 0.05}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SegmentSpec {
    /// A straight piece along the current tangent. `length` \[m\] > 0.
    Line { length: f64 },
    /// A circular arc leaving tangentially from the current end point.
    ///
    /// `radius` \[m\] > 0, `angle` \[rad\] in (0, 2π); the centre of curvature lies in the direction of
    /// `bend_direction` (any vector not parallel to the current tangent; its component normal to the
    /// tangent is used).
    Arc {
        radius: f64,
        angle: f64,
        bend_direction: [f64; 3],
    },
    /// A 3-D cubic Bézier curve with control points P1..P4 given in absolute tube-frame coordinates
    /// \[m\] (Eq. 2.10). P1 must coincide with the end of the previous segment and P2 − P1 must point
    /// along the current tangent, otherwise the chain is not tangent-continuous.
    Bezier { control_points: [[f64; 3]; 4] },
}
