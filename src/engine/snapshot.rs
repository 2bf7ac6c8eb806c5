//! The byte encoding of an engine [`Snapshot`]: serde (through [`SnapshotData`], a plain mirror of
//! the snapshot with SI values: time in s, positions in m, velocities in m/s and rad/s, link
//! tensions in N, energies in J) and `postcard` for the bytes.
//!
//! [`Snapshot::to_bytes`] frames it with a header of its own (`src/codec.rs`): the magic `IITS`
//! and [`SNAPSHOT_VERSION`], then the postcard payload. The FMU state (`src/fmi/instance.rs`) embeds
//! [`SnapshotData`] under the FMU state's header and converts it with the same checks. Decoding checks what
//! the bytes cannot be trusted with: every state value finite, the counts consistent, the iteration
//! matrices of the right size (their pivot indices in range); [`super::Simulation::restore`]
//! checks the node count against the model.

use super::Snapshot;
use crate::codec::Frame;
use crate::geometry::ProjectionHint;
use crate::integrator::tr_bdf2::StepperCache;
use crate::integrator::{IntegratorState, NodeStates, QuadratureRates};
use crate::linalg::{BlockTridiagonal, BlockTridiagonalLu};
use crate::model::BroadPhaseAnchor;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Version of the snapshot layout ([`SnapshotData`]); bumped whenever it changes.
pub const SNAPSHOT_VERSION: u32 = 5;
const SNAPSHOT_MAGIC: &[u8; 4] = b"IITS";

/// One free node: position [m], rotation matrix (column-major), velocity [m/s], angular
/// velocity [rad/s].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct NodeData {
    x: [f64; 3],
    r: [f64; 9],
    v: [f64; 3],
    w: [f64; 3],
}

/// TR-BDF2's kept tangents and iteration matrices, as the linear-algebra types write them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct CacheData {
    factored_hd: f64,
    tangents_valid: bool,
    planar: bool,
    k: Vec<f64>,
    c: Vec<f64>,
    /// The slow parts of K and C (the beam's), when the tangents were taken split.
    slow: Option<(Vec<f64>, Vec<f64>)>,
    lu: Vec<f64>,
    lu_reduced: Vec<f64>,
}

/// The serde form of a [`Snapshot`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotData {
    t: f64,
    quadrature: [f64; 2],
    h_next: f64,
    nodes: Vec<NodeData>,
    lambda: Vec<f64>,
    theta_out: f64,
    twist_prev: f64,
    hints: Vec<Option<(u64, f64)>>,
    anchors: Vec<Option<([f64; 3], f64)>>,
    planar: bool,
    cache: Option<CacheData>,
}

impl From<&Snapshot> for SnapshotData {
    fn from(s: &Snapshot) -> Self {
        let st = &s.state;
        let nodes = (0..st.nodes.len())
            .map(|i| NodeData {
                x: st.nodes.x[i].into(),
                r: st.nodes.r[i]
                    .as_slice()
                    .try_into()
                    .expect("a 3x3 matrix has 9 entries"),
                v: st.nodes.v[i].into(),
                w: st.nodes.w[i].into(),
            })
            .collect();
        let cache = s.cache.as_ref().map(|c| {
            let (k, cm, lu, lu_red, hd, valid) = c.parts();
            let write = |f: &dyn Fn(&mut Vec<f64>)| {
                let mut v = Vec::new();
                f(&mut v);
                v
            };
            CacheData {
                factored_hd: hd,
                tangents_valid: valid,
                planar: c.planar(),
                k: write(&|v| k.write_f64s(v)),
                c: write(&|v| cm.write_f64s(v)),
                slow: c
                    .slow_parts()
                    .map(|(ks, cs)| (write(&|v| ks.write_f64s(v)), write(&|v| cs.write_f64s(v)))),
                lu: write(&|v| lu.write_f64s(v)),
                lu_reduced: write(&|v| lu_red.write_f64s(v)),
            }
        });
        SnapshotData {
            t: st.t,
            quadrature: [st.quadrature[0], st.quadrature[1]],
            h_next: st.h_next,
            nodes,
            lambda: st.lambda.clone(),
            theta_out: s.theta_out,
            twist_prev: s.twist_prev,
            hints: s
                .hints
                .iter()
                .map(|h| h.map(|h| (h.segment as u64, h.param)))
                .collect(),
            anchors: s
                .anchors
                .iter()
                .map(|a| a.map(|a| (a.position.into(), a.distance)))
                .collect(),
            planar: s.planar,
            cache,
        }
    }
}

impl TryFrom<SnapshotData> for Snapshot {
    type Error = String;

    fn try_from(d: SnapshotData) -> Result<Snapshot, String> {
        let n = d.nodes.len();
        let finite = [d.t, d.quadrature[0], d.quadrature[1], d.h_next]
            .iter()
            .chain([d.theta_out, d.twist_prev].iter())
            .chain(&d.lambda)
            .chain(d.nodes.iter().flat_map(|nd| {
                nd.x.iter()
                    .chain(nd.r.iter())
                    .chain(nd.v.iter())
                    .chain(nd.w.iter())
            }))
            .chain(d.hints.iter().flatten().map(|(_, p)| p))
            .chain(
                d.anchors
                    .iter()
                    .flatten()
                    .flat_map(|(p, r)| p.iter().chain([r])),
            )
            .all(|x| x.is_finite());
        if !finite {
            return Err("the engine state holds a non-finite value".into());
        }
        if n == 0 {
            return Err("the engine state has no nodes".into());
        }
        if d.anchors.len() != d.hints.len() {
            return Err(format!(
                "the engine state has {} contact sites but {} broad-phase anchors",
                d.hints.len(),
                d.anchors.len()
            ));
        }
        if d.lambda.len() > n {
            return Err(format!(
                "the engine state has {} link tensions for {n} free nodes",
                d.lambda.len()
            ));
        }
        let mut nodes = NodeStates::zeros(n);
        for (i, nd) in d.nodes.iter().enumerate() {
            nodes.x[i] = Vector3::from(nd.x);
            nodes.r[i] = Matrix3::from_column_slice(&nd.r);
            nodes.v[i] = Vector3::from(nd.v);
            nodes.w[i] = Vector3::from(nd.w);
        }
        let cache = match d.cache {
            None => None,
            Some(c) => {
                let bad =
                    |what: &str| format!("the iteration matrix {what} does not fit {n} nodes");
                fn read<T>(
                    v: Vec<f64>,
                    f: impl FnOnce(&mut std::vec::IntoIter<f64>) -> Option<T>,
                ) -> Option<T> {
                    let mut it = v.into_iter();
                    let m = f(&mut it)?;
                    it.next().is_none().then_some(m)
                }
                let k = read(c.k, |it| BlockTridiagonal::<6>::read_f64s(n, it))
                    .ok_or_else(|| bad("K"))?;
                let cm = read(c.c, |it| BlockTridiagonal::<6>::read_f64s(n, it))
                    .ok_or_else(|| bad("C"))?;
                let slow = match c.slow {
                    None => None,
                    Some((ks, cs)) => Some((
                        read(ks, |it| BlockTridiagonal::<6>::read_f64s(n, it))
                            .ok_or_else(|| bad("K (slow part)"))?,
                        read(cs, |it| BlockTridiagonal::<6>::read_f64s(n, it))
                            .ok_or_else(|| bad("C (slow part)"))?,
                    )),
                };
                let lu = read(c.lu, |it| BlockTridiagonalLu::<7>::read_f64s(n, it))
                    .ok_or_else(|| bad("LU"))?;
                let lu_red = read(c.lu_reduced, |it| BlockTridiagonalLu::<4>::read_f64s(n, it))
                    .ok_or_else(|| bad("LU (planar)"))?;
                Some(StepperCache::from_parts(
                    k,
                    cm,
                    slow,
                    lu,
                    lu_red,
                    c.factored_hd,
                    c.tangents_valid,
                    c.planar,
                ))
            }
        };
        Ok(Snapshot {
            state: IntegratorState {
                t: d.t,
                nodes,
                quadrature: QuadratureRates::new(d.quadrature[0], d.quadrature[1]),
                h_next: d.h_next,
                lambda: d.lambda,
            },
            theta_out: d.theta_out,
            twist_prev: d.twist_prev,
            hints: d
                .hints
                .into_iter()
                .map(|h| {
                    h.map(|(segment, param)| ProjectionHint {
                        // An out-of-range segment only makes the projection start from scratch.
                        segment: usize::try_from(segment).unwrap_or(usize::MAX),
                        param,
                    })
                })
                .collect(),
            anchors: d
                .anchors
                .into_iter()
                .map(|a| {
                    a.map(|(p, distance)| BroadPhaseAnchor {
                        position: Vector3::from(p),
                        distance,
                    })
                })
                .collect(),
            planar: d.planar,
            cache,
        })
    }
}

/// The framing of [`Snapshot::to_bytes`].
const FRAME: Frame = Frame {
    magic: SNAPSHOT_MAGIC,
    version: SNAPSHOT_VERSION,
    checksum: false,
    what: "engine state",
};

impl Snapshot {
    /// The snapshot as bytes: magic, [`SNAPSHOT_VERSION`], then the postcard encoding.
    pub fn to_bytes(&self) -> Vec<u8> {
        FRAME.encode(&SnapshotData::from(self))
    }

    /// Inverse of [`Snapshot::to_bytes`]; rejects a wrong magic or version, truncated or
    /// trailing bytes, and contents that fail the checks of the module doc.
    pub fn from_bytes(bytes: &[u8]) -> Result<Snapshot, String> {
        Snapshot::try_from(FRAME.decode::<SnapshotData>(bytes)?)
    }
}
