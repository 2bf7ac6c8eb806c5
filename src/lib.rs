//! # instrument_in_tube
//!
//! The engine of the `InstrumentInTube` FMU: a flexible surgical instrument (a thin wire) moving inside
//! the curved, rigid access channel of an endoscope, after J.P. Khatait's thesis (Univ. Twente, 2013).
//!
//! The pipeline is mirrored by the folders:
//!
//! | stage | module |
//! |---|---|
//! | scene file (JSON, serde) | [`scene`] |
//! | validated scene (SI, derived properties) | [`scene::ValidatedScene`] |
//! | prescribed proximal motion | [`inputs`] |
//! | tube geometry: centerline, closest point, contact triad | [`geometry`] |
//! | rotations on SO(3) | [`math`] |
//! | model assembly: beam elements, contact law, tip load | [`model`] |
//! | block-tridiagonal linear algebra | [`linalg`] |
//! | time integration (implicit TR-BDF2, explicit RK3 reference) | [`integrator`] |
//! | outputs (tip motion, forces, platform, load cells) | [`outputs`] |
//! | the stand-alone simulation driver used by the CLI and the FMU | [`engine`] |
//! | the reduced model of a tube of bends (thesis §6.2.2) | [`transfer_block`] |
//!
//! All quantities are SI (m, kg, s, N, rad) unless a doc comment says otherwise. The FMI boundary
//! is [`fmi`]; the only `unsafe` code of the crate is there, each block with its `SAFETY` comment.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

pub mod codec;
pub mod engine;

/// Diagnostics on stderr, switched on by the environment variable `WIRE_DEBUG` (read once).
pub(crate) fn debug_enabled() -> bool {
    static FLAG: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FLAG.get_or_init(|| std::env::var_os("WIRE_DEBUG").is_some())
}

pub mod fmi;
pub mod geometry;
pub mod inputs;
pub mod integrator;
pub mod linalg;
pub mod math;
pub mod model;
pub mod outputs;
pub mod scene;
pub mod transfer_block;
