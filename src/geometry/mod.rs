//! Tube geometry: the centerline of the rigid curved tube (the endoscope's access channel), its
//! arc-length parametrisation and rotation-minimising frame, the closest point P_c on the centerline
//! to a point P_o of the wire (§2.2.2 and §4.2.2 of the thesis), and the contact triad of Eq. 4.7.
//!
//! The centerline is a tangent-continuous chain of straight lines, circular arcs and cubic Bézier
//! curves ([`SegmentSpec`]) starting at the origin of the tube frame with tangent +X. Every segment
//! is parametrised by arc length `s` measured from the tube entry; outside `[0, length]` the
//! centerline is extended by straight lines (along −X before the entry, along the exit tangent after
//! the exit), which is where the wire lies at t = 0.
//!
//! Units: SI throughout — lengths in metres, angles in radians, curvatures in 1/m.
//!
//! Closest point ([`Centerline::project`]): analytic on lines and arcs (Eqs. 4.9–4.11); on Bézier
//! segments a safeguarded Newton iteration on (P(u) − P_o)·P'(u) = 0 (Eq. 2.14) warm-started from the
//! previous result, with a global fall-back that finds all real roots in [0, 1] of the quintic of
//! Eq. 2.15 (coefficients from the algebraic form Eqs. 2.11–2.12). The call does not allocate.

mod bezier;
mod error;
mod poly;
pub mod spec;

pub use error::GeometryError;
pub use spec::SegmentSpec;

use bezier::{min_rotate, orthonormal_frame, BezierCurve, NewtonFoot};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::TAU;

type V3 = Vector3<f64>;

/// A foot point closer than this \[m\] to a segment end is clamped onto that end (so that a point
/// exactly across a joint is always projected onto one of the two segments).
pub const JOINT_TOLERANCE: f64 = 1e-12;
/// Largest gap \[m\] tolerated between a Bézier segment's P1 and the end of the previous segment.
pub const POSITION_TOLERANCE: f64 = 1e-9;
/// Largest angle \[rad\] tolerated between a Bézier segment's P2 − P1 and the incoming tangent.
pub const TANGENT_TOLERANCE: f64 = 1e-6;
/// Tolerance \[m\] of [`Centerline::plane_normal`].
pub const PLANARITY_TOLERANCE: f64 = 1e-12;
/// A tube end nearer than a point's nearest perpendicular foot by more than this \[m\] makes
/// the point one beyond that end (no foot; see [`Centerline::project`]).
const END_MARGIN: f64 = 1e-12;

/// Where a previous projection landed: the segment index and the local parameter of P_c on it
/// (a line: arc length from the segment start \[m\]; an arc: turning angle from its start \[rad\]; a
/// Bézier: the curve parameter u ∈ [0, 1]). Used to warm-start [`Centerline::project`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectionHint {
    pub segment: usize,
    pub param: f64,
}

/// Closest point P_c on the centerline to a point P_o.
#[derive(Debug, Clone, Copy)]
pub struct Projection {
    /// Arc length of P_c from the tube entry \[m\], in [0, length].
    pub s: f64,
    /// P_c \[m\].
    pub point: Vector3<f64>,
    /// Unit tangent at P_c (e2 of Eq. 4.7).
    pub tangent: Vector3<f64>,
    /// dt/ds at P_c \[1/m\] (zero on lines).
    pub curvature: Vector3<f64>,
    /// |P_o − P_c| \[m\].
    pub distance: f64,
    /// Segment and local parameter of P_c, to warm-start the next call.
    pub hint: ProjectionHint,
}

/// The contact triad of Eq. 4.7 at an interacting point P_o: radial `e1`, axial `e2`,
/// circumferential `e3 = e1 × e2`, and the normal displacement `x_n` = |P_o − P_c| \[m\] of P_o from
/// the centerline (§4.2.3).
#[derive(Debug, Clone, Copy)]
pub struct ContactTriad {
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
    pub e3: Vector3<f64>,
    pub x_n: f64,
}

impl ContactTriad {
    /// The triad at `p_o` from its projection. `e1` is the radial direction (P_o − P_c), made exactly
    /// orthogonal to the tangent (this only matters when P_c was clamped onto a segment end);
    /// `e2` is the tangent at P_c. None when P_o lies on the centerline (distance < 1e-14 m): the
    /// radial direction is undefined.
    pub fn new(p_o: &Vector3<f64>, projection: &Projection) -> Option<ContactTriad> {
        let r = p_o - projection.point;
        let x_n = r.norm();
        if x_n.is_nan() || x_n < 1e-14 {
            return None;
        }
        let e2 = projection.tangent;
        let radial = r - e2 * e2.dot(&r);
        let rn = radial.norm();
        if rn.is_nan() || rn < 1e-14 {
            return None;
        }
        let e1 = radial / rn;
        Some(ContactTriad {
            e1,
            e2,
            e3: e1.cross(&e2),
            x_n,
        })
    }
}

/// The geometric kind of a built segment.
#[derive(Debug, Clone)]
enum Kind {
    Line,
    Arc {
        center: V3,
        radius: f64,
        angle: f64,
        /// Unit vector from the start point towards the centre.
        n0: V3,
        /// Binormal t0 × n0.
        eb: V3,
    },
    Bezier(Box<BezierCurve>),
}

/// A built segment of the chain.
#[derive(Debug, Clone)]
struct Segment {
    /// Arc length at the segment start \[m\].
    s0: f64,
    length: f64,
    start: V3,
    t0: V3,
    frame0: Matrix3<f64>,
    end: V3,
    t_end: V3,
    min_radius: f64,
    /// A sphere containing the segment (for pruning the global search).
    bound_center: V3,
    bound_radius: f64,
    kind: Kind,
}

/// A foot point inside a segment.
#[derive(Debug, Clone, Copy)]
struct Hit {
    param: f64,
    sigma: f64,
    point: V3,
    tangent: V3,
    curvature: V3,
    distance: f64,
}

/// Result of a local closest-point search on one segment.
enum Foot {
    Hit(Hit),
    /// The foot lies before the segment start.
    Before,
    /// The foot lies after the segment end.
    Beyond,
    /// No (unique) foot point, or the local search did not converge.
    Absent,
}

/// Rodrigues rotation matrix about the unit axis `e` by `theta`.
fn axis_rotation(e: &V3, theta: f64) -> Matrix3<f64> {
    let (sn, cs) = theta.sin_cos();
    let k = Matrix3::new(0.0, -e.z, e.y, e.z, 0.0, -e.x, -e.y, e.x, 0.0);
    Matrix3::identity() * cs + k * sn + (e * e.transpose()) * (1.0 - cs)
}

impl Segment {
    /// Point, unit tangent and dt/ds at local arc length `sigma` ∈ [0, length], plus the local
    /// parameter.
    fn eval(&self, sigma: f64) -> (V3, V3, V3) {
        let sigma = sigma.clamp(0.0, self.length);
        match &self.kind {
            Kind::Line => (self.start + self.t0 * sigma, self.t0, V3::zeros()),
            Kind::Arc {
                center, radius, n0, ..
            } => {
                let (sn, cs) = (sigma / radius).sin_cos();
                let p = center + (self.t0 * sn - n0 * cs) * *radius;
                let t = self.t0 * cs + n0 * sn;
                let k = (n0 * cs - self.t0 * sn) / *radius;
                (p, t, k)
            }
            Kind::Bezier(b) => {
                let u = b.u_of_s(sigma);
                (b.position(u), b.tangent(u), b.curvature_vector(u))
            }
        }
    }

    fn frame(&self, sigma: f64) -> Matrix3<f64> {
        let sigma = sigma.clamp(0.0, self.length);
        match &self.kind {
            Kind::Line => self.frame0,
            Kind::Arc { radius, eb, .. } => axis_rotation(eb, sigma / radius) * self.frame0,
            Kind::Bezier(b) => b.frame(b.u_of_s(sigma)),
        }
    }

    /// Local parameter of local arc length `sigma`.
    fn param_of_sigma(&self, sigma: f64) -> f64 {
        let sigma = sigma.clamp(0.0, self.length);
        match &self.kind {
            Kind::Line => sigma,
            Kind::Arc { radius, .. } => sigma / radius,
            Kind::Bezier(b) => b.u_of_s(sigma),
        }
    }

    /// Analytic foot on a line.
    #[inline]
    fn line_foot(&self, p: &V3) -> Foot {
        let mut sigma = (p - self.start).dot(&self.t0);
        if sigma < 0.0 {
            if sigma < -JOINT_TOLERANCE {
                return Foot::Before;
            }
            sigma = 0.0;
        } else if sigma > self.length {
            if sigma > self.length + JOINT_TOLERANCE {
                return Foot::Beyond;
            }
            sigma = self.length;
        }
        let point = self.start + self.t0 * sigma;
        Foot::Hit(Hit {
            param: sigma,
            sigma,
            point,
            tangent: self.t0,
            curvature: V3::zeros(),
            distance: (p - point).norm(),
        })
    }

    /// Analytic foot on an arc (Eqs. 4.9–4.11).
    #[inline]
    fn arc_foot(&self, p: &V3, center: &V3, radius: f64, angle: f64, n0: &V3, eb: &V3) -> Foot {
        let v = p - center;
        let v_plane = v - eb * eb.dot(&v);
        let r = v_plane.norm();
        if r.is_nan() || r <= 1e-13 * radius {
            return Foot::Absent; // on the arc's axis: no unique foot
        }
        let ec = v_plane / r;
        let mut theta = ec.dot(&self.t0).atan2(-ec.dot(n0));
        if theta < 0.0 {
            theta += TAU;
        }
        let (ec, theta) = if theta <= angle {
            (ec, theta)
        } else if (theta - angle) * radius <= JOINT_TOLERANCE {
            let (sn, cs) = angle.sin_cos();
            (self.t0 * sn - n0 * cs, angle)
        } else if (TAU - theta) * radius <= JOINT_TOLERANCE {
            (-n0, 0.0)
        } else if theta - angle < TAU - theta {
            return Foot::Beyond;
        } else {
            return Foot::Before;
        };
        let point = center + ec * radius;
        Foot::Hit(Hit {
            param: theta,
            sigma: theta * radius,
            point,
            tangent: eb.cross(&ec),
            curvature: -ec / radius,
            distance: (p - point).norm(),
        })
    }

    /// The hit on a Bézier segment at the curve parameter `u` (already clamped to [0, 1]).
    #[inline]
    fn bezier_hit(b: &BezierCurve, p: &V3, u: f64) -> Hit {
        let point = b.position(u);
        Hit {
            param: u,
            sigma: b.s_of_u(u),
            point,
            tangent: b.tangent(u),
            curvature: b.curvature_vector(u),
            distance: (p - point).norm(),
        }
    }

    /// Foot point on this segment: analytic for lines and arcs; for a Bézier, Newton from
    /// `warm` if given, else the global quintic search.
    fn foot(&self, p: &V3, warm: Option<f64>) -> Foot {
        match &self.kind {
            Kind::Line => self.line_foot(p),
            Kind::Arc {
                center,
                radius,
                angle,
                n0,
                eb,
            } => self.arc_foot(p, center, *radius, *angle, n0, eb),
            Kind::Bezier(b) => match warm {
                Some(u0) => match b.newton_foot(p, u0) {
                    NewtonFoot::At(u) => {
                        let (m0, m1) = b.end_margins(JOINT_TOLERANCE);
                        if u < -m0 {
                            Foot::Before
                        } else if u > 1.0 + m1 {
                            Foot::Beyond
                        } else {
                            Foot::Hit(Self::bezier_hit(b, p, u.clamp(0.0, 1.0)))
                        }
                    }
                    NewtonFoot::Before => Foot::Before,
                    NewtonFoot::Beyond => Foot::Beyond,
                    NewtonFoot::Failed => Foot::Absent,
                },
                None => match b.global_foot(p, JOINT_TOLERANCE) {
                    Some((u, _)) => Foot::Hit(Self::bezier_hit(b, p, u)),
                    None => Foot::Absent,
                },
            },
        }
    }

    /// Start/end parameters for warm-starting a neighbour.
    fn start_param(&self) -> f64 {
        0.0
    }

    fn end_param(&self) -> f64 {
        match &self.kind {
            Kind::Line => self.length,
            Kind::Arc { angle, .. } => *angle,
            Kind::Bezier(_) => 1.0,
        }
    }
}

/// The validated, arc-length parametrised tube centerline.
#[derive(Debug, Clone)]
pub struct Centerline {
    specs: Vec<SegmentSpec>,
    segs: Vec<Segment>,
    length: f64,
    exit_frame: Matrix3<f64>,
    min_radius: f64,
    /// Estimated reach (radius of the unique-closest-point neighbourhood) \[m\].
    reach: f64,
    plane_normal: Option<V3>,
}

fn check_finite(
    index: usize,
    kind: &'static str,
    field: &'static str,
    values: &[f64],
) -> Result<(), GeometryError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(GeometryError::NonFinite {
            index,
            kind,
            field,
            value,
        }),
        None => Ok(()),
    }
}

fn arr(v: &V3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Centerline {
    /// Builds the chain starting at the origin with tangent +X. Checks each segment's own validity
    /// and tangent continuity (Bézier P1 at the previous end within 1e-9 m, P2 − P1 along the
    /// incoming tangent within 1e-6 rad). Arc-length parametrises every segment (Bézier: tabulated
    /// arc length with 8-point Gauss–Legendre quadrature per adaptively refined sub-interval and
    /// Newton inversion, so that s ↔ u is accurate to ~1e-13 relative) and precomputes the
    /// rotation-minimising frame at the tabulation nodes.
    pub fn new(segments: &[SegmentSpec]) -> Result<Centerline, GeometryError> {
        if segments.is_empty() {
            return Err(GeometryError::EmptyChain);
        }
        let mut segs = Vec::with_capacity(segments.len());
        let mut end = V3::zeros();
        let mut t = V3::x();
        let mut frame = Matrix3::identity();
        let mut s0 = 0.0;
        for (index, spec) in segments.iter().enumerate() {
            let seg = match spec {
                SegmentSpec::Line { length } => {
                    check_finite(index, "line", "length", &[*length])?;
                    if *length <= 0.0 {
                        return Err(GeometryError::LineLength {
                            index,
                            length: *length,
                        });
                    }
                    Segment {
                        s0,
                        length: *length,
                        start: end,
                        t0: t,
                        frame0: frame,
                        end: end + t * *length,
                        t_end: t,
                        min_radius: f64::INFINITY,
                        bound_center: end + t * (0.5 * length),
                        bound_radius: 0.5 * length,
                        kind: Kind::Line,
                    }
                }
                SegmentSpec::Arc {
                    radius,
                    angle,
                    bend_direction,
                } => {
                    check_finite(index, "arc", "radius", &[*radius])?;
                    check_finite(index, "arc", "angle", &[*angle])?;
                    check_finite(index, "arc", "bend_direction", bend_direction)?;
                    if *radius <= 0.0 {
                        return Err(GeometryError::ArcRadius {
                            index,
                            radius: *radius,
                        });
                    }
                    if *angle <= 0.0 || *angle >= TAU {
                        return Err(GeometryError::ArcAngle {
                            index,
                            angle: *angle,
                        });
                    }
                    let b = V3::from(*bend_direction);
                    let b_perp = b - t * t.dot(&b);
                    let bn = b.norm();
                    if bn == 0.0 || b_perp.norm() <= 1e-9 * bn {
                        return Err(GeometryError::ArcBendParallel {
                            index,
                            bend_direction: *bend_direction,
                            tangent: arr(&t),
                        });
                    }
                    let n0 = b_perp.normalize();
                    let eb = t.cross(&n0);
                    let center = end + n0 * *radius;
                    let (sn, cs) = angle.sin_cos();
                    let arc_end = center + (t * sn - n0 * cs) * *radius;
                    let t_end = t * cs + n0 * sn;
                    Segment {
                        s0,
                        length: radius * angle,
                        start: end,
                        t0: t,
                        frame0: frame,
                        end: arc_end,
                        t_end,
                        min_radius: *radius,
                        bound_center: center,
                        bound_radius: *radius,
                        kind: Kind::Arc {
                            center,
                            radius: *radius,
                            angle: *angle,
                            n0,
                            eb,
                        },
                    }
                }
                SegmentSpec::Bezier { control_points } => {
                    for cp in control_points {
                        check_finite(index, "bezier", "control_points", cp)?;
                    }
                    let p = control_points.map(V3::from);
                    let scale = p.iter().map(|q| (q - p[0]).norm()).fold(0.0, f64::max);
                    let d12 = (p[1] - p[0]).norm();
                    let d34 = (p[3] - p[2]).norm();
                    if d12 <= 1e-12 * scale || d34 <= 1e-12 * scale {
                        return Err(GeometryError::BezierDegenerate {
                            index,
                            p2_p1: d12,
                            p4_p3: d34,
                        });
                    }
                    let gap = (p[0] - end).norm();
                    if gap > POSITION_TOLERANCE {
                        return Err(GeometryError::BezierStart {
                            index,
                            p1: control_points[0],
                            previous_end: arr(&end),
                            gap,
                        });
                    }
                    let dir = p[1] - p[0];
                    let ang = dir.cross(&t).norm().atan2(dir.dot(&t));
                    if ang > TANGENT_TOLERANCE {
                        return Err(GeometryError::BezierNotTangent {
                            index,
                            p2_minus_p1: arr(&dir),
                            tangent: arr(&t),
                            angle: ang,
                        });
                    }
                    check_cusp(index, &p)?;
                    let tb = dir / d12;
                    let frame0 =
                        orthonormal_frame(&tb, &min_rotate(&t, &tb, &frame.column(1).into()));
                    let curve = BezierCurve::new(p, frame0);
                    let centroid = (p[0] + p[1] + p[2] + p[3]) * 0.25;
                    let bound_radius = p.iter().map(|q| (q - centroid).norm()).fold(0.0, f64::max);
                    Segment {
                        s0,
                        length: curve.length,
                        start: p[0],
                        t0: tb,
                        frame0,
                        end: p[3],
                        t_end: (p[3] - p[2]) / d34,
                        min_radius: curve.min_radius,
                        bound_center: centroid,
                        bound_radius,
                        kind: Kind::Bezier(Box::new(curve)),
                    }
                }
            };
            end = seg.end;
            t = seg.t_end;
            frame = match &seg.kind {
                Kind::Bezier(b) => b.end_frame(),
                _ => seg.frame(seg.length),
            };
            s0 += seg.length;
            segs.push(seg);
        }
        let min_radius = segs
            .iter()
            .map(|g| g.min_radius)
            .fold(f64::INFINITY, f64::min);
        let plane_normal = compute_plane_normal(&segs);
        let mut centerline = Centerline {
            specs: segments.to_vec(),
            segs,
            length: s0,
            exit_frame: frame,
            min_radius,
            reach: min_radius,
            plane_normal,
        };
        centerline.reach = min_radius.min(0.45 * centerline.bottleneck_estimate());
        Ok(centerline)
    }

    /// Smallest distance between two distinct parts of the chain that face each other (a "double
    /// normal": the chord is normal to the centerline at both ends), estimated as the smallest
    /// off-diagonal local minimum of the pairwise distances of ≤ 2001 samples; ∞ if none.
    fn bottleneck_estimate(&self) -> f64 {
        let l = self.length;
        let h = (self.min_radius / 8.0).min(l / 200.0);
        let n = ((l / h).ceil() as usize).clamp(4, 2000);
        let pts: Vec<V3> = (0..=n)
            .map(|i| self.point(l * i as f64 / n as f64))
            .collect();
        let d = |i: usize, j: usize| (pts[i] - pts[j]).norm();
        let mut best = f64::INFINITY;
        for i in 1..n - 1 {
            for j in i + 2..n {
                let dij = d(i, j);
                if dij >= best {
                    continue;
                }
                let is_min = [i - 1, i, i + 1].iter().all(|&a| {
                    [j - 1, j, j + 1]
                        .iter()
                        .all(|&b| a >= b || (a, b) == (i, j) || d(a, b) >= dij)
                });
                if is_min {
                    best = dij;
                }
            }
        }
        best
    }

    /// Estimated reach of the centerline \[m\]: points closer to it than this have a unique closest
    /// point, so a warm-started local projection closer than this is the global one. It is
    /// min(R_min, 0.45 × the bottleneck distance between parts of the chain that face each other),
    /// the bottleneck being estimated by sampling (∞ for a chain that never comes back towards
    /// itself and has no curvature).
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The segment descriptions the chain was built from.
    pub fn segments(&self) -> &[SegmentSpec] {
        &self.specs
    }

    /// Total arc length \[m\].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Arc-length range `[s_start, s_end]` \[m\] of segment `i`. Panics if `i` is out of range.
    pub fn segment_range(&self, i: usize) -> (f64, f64) {
        let g = &self.segs[i];
        (g.s0, g.s0 + g.length)
    }

    /// Index of the segment containing arc length `s` (clamped to the chain; at a joint, the later
    /// segment).
    pub fn segment_at(&self, s: f64) -> usize {
        self.segs.partition_point(|g| g.s0 <= s).saturating_sub(1)
    }

    /// A warm-start hint for [`Centerline::project`] at arc length `s` (clamped to `[0, length]`),
    /// e.g. for the first projection of a material point whose arc length is known.
    pub fn hint_at(&self, s: f64) -> ProjectionHint {
        let s = s.clamp(0.0, self.length);
        let i = self.segment_at(s);
        let g = &self.segs[i];
        ProjectionHint {
            segment: i,
            param: g.param_of_sigma(s - g.s0),
        }
    }

    fn locate(&self, s: f64) -> (&Segment, f64) {
        let g = &self.segs[self.segment_at(s)];
        (g, s - g.s0)
    }

    /// Point at arc length s \[m\]; for s < 0 continues straight along −X from the origin, for
    /// s > length continues straight along the exit tangent (the wire lies along this extended line
    /// at t = 0).
    pub fn point(&self, s: f64) -> Vector3<f64> {
        if s < 0.0 {
            return V3::new(s, 0.0, 0.0);
        }
        if s > self.length {
            return self.exit_point() + self.exit_tangent() * (s - self.length);
        }
        let (g, sigma) = self.locate(s);
        g.eval(sigma).0
    }

    /// Unit tangent at arc length s (same extension rule as [`Centerline::point`]).
    pub fn tangent(&self, s: f64) -> Vector3<f64> {
        if s < 0.0 {
            return V3::x();
        }
        if s > self.length {
            return self.exit_tangent();
        }
        let (g, sigma) = self.locate(s);
        g.eval(sigma).1
    }

    /// dt/ds \[1/m\] at arc length s; zero outside [0, length].
    pub fn curvature_vector(&self, s: f64) -> Vector3<f64> {
        if !(0.0..=self.length).contains(&s) {
            return V3::zeros();
        }
        let (g, sigma) = self.locate(s);
        g.eval(sigma).2
    }

    /// Point, unit tangent and dt/ds at arc length s in one call (same rules as the single getters).
    pub fn evaluate(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        if !(0.0..=self.length).contains(&s) {
            return (self.point(s), self.tangent(s), V3::zeros());
        }
        let (g, sigma) = self.locate(s);
        g.eval(sigma)
    }

    /// Rotation-minimising (parallel-transported, zero-twist) frame at arc length s: a rotation
    /// matrix whose columns are [tangent, n1, n2]; identity at s ≤ 0, constant beyond the exit;
    /// continuous in s. Exact on lines (constant) and arcs (rotation about the binormal by s/R); on
    /// Bézier segments transported from frames precomputed at the arc-length table nodes by
    /// integrating the twist of the minimal-rotation frame with Gauss–Legendre quadrature.
    pub fn frame(&self, s: f64) -> Matrix3<f64> {
        if s.is_nan() || s <= 0.0 {
            return Matrix3::identity();
        }
        if s >= self.length {
            return self.exit_frame;
        }
        let (g, sigma) = self.locate(s);
        g.frame(sigma)
    }

    /// End point of the centerline \[m\].
    pub fn exit_point(&self) -> Vector3<f64> {
        self.segs.last().map_or(V3::zeros(), |g| g.end)
    }

    /// Unit tangent at the exit.
    pub fn exit_tangent(&self) -> Vector3<f64> {
        self.segs.last().map_or(V3::x(), |g| g.t_end)
    }

    /// Smallest radius of curvature over the whole chain \[m\] (f64::INFINITY if all straight). On
    /// Bézier segments: dense sampling (2049 points) plus golden-section refinement of every
    /// sampled local maximum of the curvature.
    pub fn min_radius_of_curvature(&self) -> f64 {
        self.min_radius
    }

    /// The minimum radius of curvature of segment i alone \[m\]. Panics if `i` is out of range.
    pub fn segment_min_radius(&self, i: usize) -> f64 {
        self.segs[i].min_radius
    }

    /// Normal of the plane containing the whole centerline, if it is planar (within 1e-12 m); a
    /// straight chain returns Some(+Z). The sign is chosen so that the first non-zero component
    /// among (z, y, x) is positive (a chain in the XY plane gives +Z).
    pub fn plane_normal(&self) -> Option<Vector3<f64>> {
        self.plane_normal
    }

    /// The closest point on the centerline (restricted to s in [0, length]) to `p`, or None if the
    /// foot of the perpendicular is not inside the tube's length (p beyond the entry or the exit:
    /// the point is outside the tube and gets no contact force).
    ///
    /// `hint` (the previous result's hint for the same material point) warm-starts the search on
    /// the hinted segment (analytic for lines and arcs, safeguarded Newton on
    /// (P(u) − p)·P'(u) = 0 from `hint.param` on Bézier segments); when the foot has moved past
    /// one of its ends the neighbouring segment is tried. The warm result is accepted if it is an
    /// interior foot closer to the centerline than its [reach](Centerline::reach) (so it is the
    /// unique closest point); otherwise, and without a hint, a global
    /// search takes every segment's nearest interior foot (Bézier: all real roots of the quintic
    /// Eq. 2.15 in [0, 1]) and the point of a joint when `p` lies in the thin wedge between the
    /// normal planes of two segments meeting at a (within 1e-6 rad) tangent-continuous joint, and
    /// picks the nearest. Feet within 1e-12 m of a segment end are clamped onto it. Points on an
    /// arc's axis have no foot on that arc. Does not allocate.
    pub fn project(&self, p: &Vector3<f64>, hint: Option<ProjectionHint>) -> Option<Projection> {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return None;
        }
        if let Some(h) = hint {
            if let Some(r) = self.project_warm(p, h) {
                return Some(r);
            }
        }
        self.project_global(p)
    }

    fn make(&self, i: usize, h: &Hit) -> Projection {
        let g = &self.segs[i];
        Projection {
            s: (g.s0 + h.sigma).min(self.length),
            point: h.point,
            tangent: h.tangent,
            curvature: h.curvature,
            distance: h.distance,
            hint: ProjectionHint {
                segment: i,
                param: h.param,
            },
        }
    }

    fn project_warm(&self, p: &V3, h: ProjectionHint) -> Option<Projection> {
        let i = h.segment;
        let g = self.segs.get(i)?;
        let accept = |j: usize, foot: Foot| -> Option<Projection> {
            match foot {
                Foot::Hit(hit) if hit.distance < self.reach.min(self.segs[j].min_radius) => {
                    Some(self.make(j, &hit))
                }
                _ => None,
            }
        };
        match g.foot(p, Some(h.param)) {
            Foot::Hit(hit) => accept(i, Foot::Hit(hit)),
            Foot::Beyond if i + 1 < self.segs.len() => {
                let n = &self.segs[i + 1];
                accept(i + 1, n.foot(p, Some(n.start_param())))
            }
            Foot::Before if i > 0 => {
                let n = &self.segs[i - 1];
                accept(i - 1, n.foot(p, Some(n.end_param())))
            }
            _ => None,
        }
    }

    fn project_global(&self, p: &V3) -> Option<Projection> {
        let mut best: Option<(usize, Hit)> = None;
        for (i, g) in self.segs.iter().enumerate() {
            if let Some((_, b)) = &best {
                if (p - g.bound_center).norm() - g.bound_radius >= b.distance {
                    continue;
                }
            }
            if let Foot::Hit(hit) = g.foot(p, None) {
                if best.as_ref().is_none_or(|(_, b)| hit.distance < b.distance) {
                    best = Some((i, hit));
                }
            }
        }
        // Joints: p in the wedge between the end normal plane of segment j-1 and the start normal
        // plane of segment j has the joint as its closest point.
        for j in 1..self.segs.len() {
            let g = &self.segs[j];
            let prev = &self.segs[j - 1];
            let r = p - g.start;
            if r.dot(&prev.t_end) > 0.0 && r.dot(&g.t0) < 0.0 {
                let distance = r.norm();
                if best.as_ref().is_none_or(|(_, b)| distance < b.distance) {
                    let (point, tangent, curvature) = g.eval(0.0);
                    best = Some((
                        j,
                        Hit {
                            param: g.start_param(),
                            sigma: 0.0,
                            point,
                            tangent,
                            curvature,
                            distance,
                        },
                    ));
                }
            }
        }
        let (i, h) = best?;
        // The centerline's nearest point may be one of its two ends, where no perpendicular foot
        // lies: p is then beyond the entry or the exit (outside the tube, no contact), however
        // near a perpendicular foot on a farther part of the tube is (a wire tip beyond the exit
        // of a tube that bends back would otherwise be pulled onto that part). A foot clamped
        // onto an end has the end's distance and stands.
        let entry = self.segs.first().map_or(V3::zeros(), |g| g.start);
        let to_end = (p - entry).norm().min((p - self.exit_point()).norm());
        if to_end + END_MARGIN < h.distance {
            return None;
        }
        Some(self.make(i, &h))
    }
}

/// All real roots u ∈ [0, 1] of the closest-point quintic Eq. 2.15 of the cubic Bézier with control
/// points P1..P4 (Eq. 2.10) for the point `p_o`, in ascending order: the parameters where
/// (P(u) − P_o)·P'(u) = 0, i.e. the feet of all perpendiculars (local minima and maxima of the
/// distance). Coefficients from the algebraic form Eqs. 2.11–2.12 with the origin shifted to P_o;
/// roots isolated by recursive derivative splitting and safeguarded Newton (no allocation). Returns
/// the roots and how many of the 5 slots are used. Roots of even multiplicity are not reported.
pub fn bezier_quintic_roots(
    control_points: &[[f64; 3]; 4],
    p_o: &Vector3<f64>,
) -> ([f64; 5], usize) {
    let p = control_points.map(V3::from);
    let c = bezier::quintic_coefficients(&bezier::algebraic_coefficients(&p), p_o);
    let mut roots = [0.0; 5];
    let n = poly::real_roots_in(&c, 5, 0.0, 1.0, &mut roots);
    (roots, n)
}

/// Rejects a Bézier whose parametric speed nearly vanishes inside [0, 1] (a cusp).
fn check_cusp(index: usize, p: &[V3; 4]) -> Result<(), GeometryError> {
    // P'(u) = 3[(1-u)² (P2-P1) + 2u(1-u)(P3-P2) + u² (P4-P3)]
    let (d0, d1, d2) = (p[1] - p[0], p[2] - p[1], p[3] - p[2]);
    let speed = |u: f64| {
        ((d0 * ((1.0 - u) * (1.0 - u)) + d1 * (2.0 * u * (1.0 - u)) + d2 * (u * u)) * 3.0).norm()
    };
    let n = 512;
    let samples: Vec<f64> = (0..=n).map(|i| speed(i as f64 / n as f64)).collect();
    let max_speed = samples.iter().copied().fold(0.0, f64::max);
    let (mut u_min, mut v_min) = (0.0, f64::INFINITY);
    for i in 1..n {
        if samples[i] <= samples[i - 1] && samples[i] <= samples[i + 1] {
            let (u, v) =
                poly::golden_max((i - 1) as f64 / n as f64, (i + 1) as f64 / n as f64, |u| {
                    -speed(u)
                });
            if -v < v_min {
                u_min = u;
                v_min = -v;
            }
        }
    }
    if v_min <= 1e-9 * max_speed {
        return Err(GeometryError::BezierCusp {
            index,
            u: u_min,
            speed: v_min,
            max_speed,
        });
    }
    Ok(())
}

/// The plane containing all characteristic points of the chain (line ends; arc start, middle and
/// end; Bézier control points), if any.
fn compute_plane_normal(segs: &[Segment]) -> Option<V3> {
    let mut pts: Vec<V3> = vec![V3::zeros()];
    for g in segs {
        match &g.kind {
            Kind::Line => pts.push(g.end),
            Kind::Arc { .. } => {
                pts.push(g.eval(0.5 * g.length).0);
                pts.push(g.end);
            }
            Kind::Bezier(b) => pts.extend_from_slice(&b.p),
        }
    }
    let p0 = pts[0];
    let p1 = *pts
        .iter()
        .max_by(|a, b| (*a - p0).norm().total_cmp(&(*b - p0).norm()))
        .expect("non-empty");
    let dir = p1 - p0;
    if dir.norm() <= PLANARITY_TOLERANCE {
        return Some(V3::z());
    }
    let dir = dir.normalize();
    let off_line = |q: &V3| {
        let r = q - p0;
        (r - dir * dir.dot(&r)).norm()
    };
    let p2 = *pts
        .iter()
        .max_by(|a, b| off_line(a).total_cmp(&off_line(b)))
        .expect("non-empty");
    let normal = if off_line(&p2) <= PLANARITY_TOLERANCE {
        // Collinear: any plane through the line; prefer +Z.
        let z = V3::z();
        let cand = z - dir * dir.dot(&z);
        if cand.norm() > 0.5 {
            cand.normalize()
        } else {
            let y = V3::y();
            (y - dir * dir.dot(&y)).normalize()
        }
    } else {
        dir.cross(&(p2 - p0)).normalize()
    };
    if pts
        .iter()
        .any(|q| normal.dot(&(q - p0)).abs() > PLANARITY_TOLERANCE)
    {
        return None;
    }
    let flip = [normal.z, normal.y, normal.x]
        .into_iter()
        .find(|c| c.abs() > 1e-12)
        .is_some_and(|c| c < 0.0);
    Some(if flip { -normal } else { normal })
}

#[cfg(test)]
pub(crate) mod tests;
