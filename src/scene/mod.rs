//! The scene file: a JSON description of the wire, the tube, the contact law, the distal load, the
//! force-sensing platform, the integrator and the prescribed motion (SI units throughout).
//!
//! * [`Scene`] is the file as written (serde; unknown fields are rejected, defaults filled in);
//!   read it with [`Scene::from_file`] or [`Scene::from_json_str`].
//! * [`Scene::validate`] checks every field and produces the [`ValidatedScene`] the model consumes,
//!   with the derived section properties, the mesh and the built [`Centerline`](crate::geometry::Centerline).
//! * [`SceneError`] names the offending field path (`wire.diameter`, `tube.segments[2]`) or, for
//!   malformed JSON, the line and column.
//!
//! The reference of every field, its unit, default and constraint is `docs/scene.md`; the scenes
//! of the thesis are shipped in `scenes/`.

mod error;
mod fidelity;
mod schema;
mod validate;
mod validated;

pub use error::SceneError;
pub use schema::{
    ContactPointsSpec, ContactSpec, FidelitySpec, FrictionSpec, InitialStateSpec, InputsSpec,
    MassLumping, MethodSpec, PlatformSpec, Scene, SolverSpec, StageSolverSpec, Switch, TipSpec,
    TipSpringSpec, TubeSpec, WireSpec, ATOL_POSITION_FLOOR, ATOL_POSITION_PER_RTOL,
    ATOL_VELOCITY_FLOOR, ATOL_VELOCITY_PER_RTOL, DEFAULT_SCENE_JSON,
};
pub use validate::{
    DEFAULT_MAX_LENGTH_RATIO, DEFAULT_STRAIGHT_ELEMENTS, ELEMENT_LENGTH_SUM_TOLERANCE, MAX_ELEMENTS,
};
pub use validated::*;

#[cfg(test)]
mod tests;
