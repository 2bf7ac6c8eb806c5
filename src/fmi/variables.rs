//! The value-reference table of the `InstrumentInTube` FMU: the one source of the variable list.
//! `modelDescription/modelDescription.xml` is generated from it (`cargo run --bin
//! gen-model-description`) and a test fails when the committed file drifts from it.
//!
//! Value references are unique across all types. Units are SI.

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    String,
    /// An Enumeration of the declared type (set and got with fmi2SetInteger/fmi2GetInteger; the
    /// value of the k-th item is k, from 1).
    Enumeration(&'static EnumType),
}

/// An Enumeration type of `TypeDefinitions`: its name and its items (name, description); the
/// value of the k-th item is k, from 1.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [(&'static str, &'static str)],
}

impl EnumType {
    /// The name of the item with value `value`, if any.
    pub fn item(&self, value: i32) -> Option<&'static str> {
        usize::try_from(value)
            .ok()
            .and_then(|k| k.checked_sub(1))
            .and_then(|k| self.items.get(k))
            .map(|(name, _)| *name)
    }

    /// The item names joined for a message: `1 (auto), 2 (on), 3 (off)`.
    pub fn listing(&self) -> String {
        self.items
            .iter()
            .enumerate()
            .map(|(k, (name, _))| format!("{} ({name})", k + 1))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The switch of a model reduction, as the scene's `fidelity` has it (docs/scene.md).
pub static FIDELITY: EnumType = EnumType {
    name: "Fidelity",
    description: "Switch of a model reduction: auto decides from what the FMU knows, on forces it (an error at initialisation when it cannot apply), off never uses it",
    items: &[
        ("auto", "Decided by the FMU (see the parameter's description)"),
        ("on", "Always; an error at fmi2ExitInitializationMode when the reduction cannot apply"),
        ("off", "Never: the full model"),
    ],
};

/// Value of the `auto` item of [`FIDELITY`].
pub const FIDELITY_AUTO: i32 = 1;
/// Value of the `on` item of [`FIDELITY`].
pub const FIDELITY_ON: i32 = 2;
/// Value of the `off` item of [`FIDELITY`].
pub const FIDELITY_OFF: i32 = 3;

/// What an input means within a communication step (`src/fmi/input_motion.rs`).
pub static INPUT_INTERPOLATION: EnumType = EnumType {
    name: "InputInterpolation",
    description: "What the value set before fmi2DoStep(t, h) means over the step",
    items: &[
        ("hold", "Zero-order hold: the value holds over the step, or follows the input derivatives when the master sets them"),
        ("extrapolate", "Smooth ramp: without input derivatives, the value is extrapolated with the slope and curvature of the last set values"),
    ],
};

/// Value of the `hold` item of [`INPUT_INTERPOLATION`].
pub const INTERPOLATION_HOLD: i32 = 1;
/// Value of the `extrapolate` item of [`INPUT_INTERPOLATION`].
pub const INTERPOLATION_EXTRAPOLATE: i32 = 2;

/// Which model the FMU runs (`src/transfer_block/` for the reduced one).
pub static MODEL: EnumType = EnumType {
    name: "Model",
    description: "The model behind the variables: the full beam model, or the transfer block identified from it",
    items: &[
        ("full", "The flexible multibody model of the wire in the tube"),
        ("transfer_block", "The reduced model of a tube of bends, a chain of capstan blocks with presliding friction and compliance (docs/transfer_block.md)"),
    ],
};

/// Value of the `full` item of [`MODEL`].
pub const MODEL_FULL: i32 = 1;
/// Value of the `transfer_block` item of [`MODEL`].
pub const MODEL_TRANSFER_BLOCK: i32 = 2;

/// The friction law, as the scene's `contact.friction` has it (docs/scene.md).
pub static FRICTION: EnumType = EnumType {
    name: "Friction",
    description: "The friction law of the wall contact (Eq. 4.17)",
    items: &[
        ("regularised", "The thesis law mu F_n tanh(c_v v) with the parameter c_v"),
        ("coulomb", "Coulomb friction to the velocity tolerance: the same law with c_v = 3/atol_velocity; dynamic runs only (docs/engine.md)"),
    ],
};

/// Value of the `regularised` item of [`FRICTION`].
pub const FRICTION_REGULARISED: i32 = 1;
/// Value of the `coulomb` item of [`FRICTION`].
pub const FRICTION_COULOMB: i32 = 2;

/// Every Enumeration type, in `TypeDefinitions` order.
pub const ENUM_TYPES: &[&EnumType] = &[&FIDELITY, &INPUT_INTERPOLATION, &MODEL, &FRICTION];

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

/// The two inputs: the prescribed proximal translation \[m\] and rotation \[rad\].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputId {
    X = 0,
    Theta = 1,
}

/// The parameters but the scene file (Real, and the Enumerations), in table order; each names the scene field it overrides
/// (`Instance::apply_overrides` in `src/fmi/instance.rs` has one arm per parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    Mu,
    CV,
    /// `contact.friction` (Enumeration [`FRICTION`]).
    Friction,
    WallStiffness,
    WallDamping,
    TubeInnerRadius,
    WireDiameter,
    WireLength,
    YoungsModulus,
    ShearModulus,
    Density,
    AnisotropyP,
    PrecurvatureRadius,
    BendRadius,
    BendAngle,
    EntryLength,
    ExitLength,
    SpringStiffness,
    SpringExtension,
    TipMass,
    TipJx,
    TipJy,
    TipJz,
    PlatformA,
    PlatformB,
    Rtol,
    /// `fidelity.quasi_static` (Enumeration [`FIDELITY`]).
    QuasiStatic,
    /// `fidelity.planar` (Enumeration [`FIDELITY`]).
    Planar,
    /// `fidelity.broad_phase` (Enumeration [`FIDELITY`]).
    BroadPhase,
    /// `fidelity.jacobian_reuse` (Enumeration [`FIDELITY`]).
    JacobianReuse,
    /// What an input means within a step (Enumeration [`INPUT_INTERPOLATION`]).
    InputInterpolation,
    /// Shortest time constant of the blend that joins the path to a new input value \[s\].
    InputSmoothing,
    /// Declared input bandwidth \[Hz\] (the quasi-static `auto` criterion).
    InputBandwidth,
    /// Declared peak translation speed \[m/s\] (the quasi-static `auto` criterion).
    InputSpeed,
    /// Which model runs (Enumeration [`MODEL`]).
    Model,
}

/// Number of parameters but the scene file ([`Param`] variants; an Enumeration's value is held
/// as a float).
pub const N_PARAMS: usize = Param::Model as usize + 1;

/// Outputs that are no column of `outputs::COLUMNS`: they describe the model, not the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Indicator {
    /// 1 from the step on where the transfer block's torsional equilibrium folded (the full model
    /// would whip there); always 0 with the full model, which simulates the whip itself.
    WhipFlag,
    /// The stability index β of the scene (docs/VALIDATION.md, *Whipping*).
    StabilityIndex,
}

/// What a variable is bound to inside the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// An input channel.
    Input(InputId),
    /// An output: the column of the same name in `outputs::COLUMNS`.
    Output,
    /// A Real or Enumeration parameter.
    Param(Param),
    /// The `scene_file` String parameter.
    SceneFile,
    /// An output that describes the model ([`Indicator`]).
    Indicator(Indicator),
}

impl Role {
    /// The FMI causality that follows from the role.
    pub const fn causality(self) -> Causality {
        match self {
            Role::Input(_) => Causality::Input,
            Role::Output | Role::Indicator(_) => Causality::Output,
            Role::Param(_) | Role::SceneFile => Causality::Parameter,
        }
    }
}

/// One scalar variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub var_type: VarType,
    pub causality: Causality,
    /// What the variable is bound to (its causality follows from it).
    pub role: Role,
    /// Unit name (declared in UnitDefinitions), "" for none.
    pub unit: &'static str,
    /// Start value for inputs and parameters (Real/Integer); ignored for outputs.
    pub start: f64,
    pub description: &'static str,
}

const fn real(
    name: &'static str,
    vr: u32,
    role: Role,
    unit: &'static str,
    start: f64,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        vr,
        var_type: VarType::Real,
        causality: role.causality(),
        role,
        unit,
        start,
        description,
    }
}

// Inputs.
pub const VR_X_IN: u32 = 1;
pub const VR_THETA_IN: u32 = 2;
// Outputs.
pub const VR_X_OUT: u32 = 10;
pub const VR_THETA_OUT: u32 = 11;
pub const VR_V_OUT: u32 = 12;
pub const VR_OMEGA_OUT: u32 = 13;
pub const VR_TIP_X: u32 = 14;
pub const VR_TIP_Y: u32 = 15;
pub const VR_TIP_Z: u32 = 16;
pub const VR_F_IN: u32 = 17;
pub const VR_M_IN: u32 = 18;
pub const VR_F_PROX_X: u32 = 19;
pub const VR_M_PROX_X: u32 = 22;
pub const VR_F_OUT: u32 = 25;
pub const VR_F_PLATFORM_X: u32 = 26;
pub const VR_M_PLATFORM_X: u32 = 29;
pub const VR_F_CELL_1: u32 = 32;
pub const VR_MAX_CONTACT_FORCE: u32 = 38;
pub const VR_MAX_BENDING_STRESS: u32 = 39;
pub const VR_FRICTION_ENERGY: u32 = 40;
pub const VR_CONTACT_COUNT: u32 = 41;
pub const VR_WHIP_FLAG: u32 = 42;
pub const VR_STABILITY_INDEX: u32 = 43;
// Parameters.
pub const VR_MU: u32 = 100;
pub const VR_C_V: u32 = 101;
pub const VR_WALL_STIFFNESS: u32 = 102;
pub const VR_WALL_DAMPING: u32 = 103;
pub const VR_TUBE_INNER_RADIUS: u32 = 104;
pub const VR_WIRE_DIAMETER: u32 = 105;
pub const VR_WIRE_LENGTH: u32 = 106;
pub const VR_E: u32 = 107;
pub const VR_G: u32 = 108;
pub const VR_DENSITY: u32 = 109;
pub const VR_ANISOTROPY_P: u32 = 110;
pub const VR_PRECURVATURE_RADIUS: u32 = 111;
pub const VR_BEND_RADIUS: u32 = 112;
pub const VR_BEND_ANGLE: u32 = 113;
pub const VR_ENTRY_LENGTH: u32 = 114;
pub const VR_EXIT_LENGTH: u32 = 115;
pub const VR_SPRING_STIFFNESS: u32 = 116;
pub const VR_SPRING_EXTENSION: u32 = 117;
pub const VR_TIP_MASS: u32 = 118;
pub const VR_TIP_JX: u32 = 119;
pub const VR_TIP_JY: u32 = 120;
pub const VR_TIP_JZ: u32 = 121;
pub const VR_PLATFORM_A: u32 = 122;
pub const VR_PLATFORM_B: u32 = 123;
pub const VR_RTOL: u32 = 124;
pub const VR_QUASI_STATIC: u32 = 130;
pub const VR_PLANAR: u32 = 131;
pub const VR_BROAD_PHASE: u32 = 132;
pub const VR_JACOBIAN_REUSE: u32 = 133;
pub const VR_INPUT_INTERPOLATION: u32 = 134;
pub const VR_INPUT_SMOOTHING: u32 = 135;
pub const VR_INPUT_BANDWIDTH: u32 = 136;
pub const VR_INPUT_SPEED: u32 = 137;
pub const VR_MODEL: u32 = 138;
pub const VR_FRICTION: u32 = 139;
pub const VR_SCENE_FILE: u32 = 200;

const fn enumeration(
    name: &'static str,
    vr: u32,
    p: Param,
    t: &'static EnumType,
    start: i32,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        vr,
        var_type: VarType::Enumeration(t),
        causality: Causality::Parameter,
        role: Role::Param(p),
        unit: "",
        start: start as f64,
        description,
    }
}

/// Every variable, in modelDescription order.
pub const VARIABLES: &[Variable] = &[
    real("x_in", VR_X_IN, Role::Input(InputId::X), "m", 0.0, "Proximal translation along the entry axis (+X), relative to the initial placement"),
    real("theta_in", VR_THETA_IN, Role::Input(InputId::Theta), "rad", 0.0, "Proximal rotation about the entry axis (+X), relative to the initial placement"),
    real("x_out", VR_X_OUT, Role::Output, "m", 0.0, "Tip displacement along the exit tangent since t = 0"),
    real("theta_out", VR_THETA_OUT, Role::Output, "rad", 0.0, "Tip rotation about the exit tangent since t = 0 (unwrapped)"),
    real("v_out", VR_V_OUT, Role::Output, "m/s", 0.0, "Tip velocity along the exit tangent"),
    real("omega_out", VR_OMEGA_OUT, Role::Output, "rad/s", 0.0, "Tip angular velocity about the exit tangent"),
    real("tip_x", VR_TIP_X, Role::Output, "m", 0.0, "Tip position, x (tube frame)"),
    real("tip_y", VR_TIP_Y, Role::Output, "m", 0.0, "Tip position, y (tube frame)"),
    real("tip_z", VR_TIP_Z, Role::Output, "m", 0.0, "Tip position, z (tube frame)"),
    real("F_in", VR_F_IN, Role::Output, "N", 0.0, "Proximal axial force applied by the actuator, tension positive"),
    real("M_in", VR_M_IN, Role::Output, "N.m", 0.0, "Proximal axial torque applied by the actuator about +X"),
    real("F_prox_x", VR_F_PROX_X, Role::Output, "N", 0.0, "Force applied by the actuator at the proximal end, x"),
    real("F_prox_y", VR_F_PROX_X + 1, Role::Output, "N", 0.0, "Force applied by the actuator at the proximal end, y"),
    real("F_prox_z", VR_F_PROX_X + 2, Role::Output, "N", 0.0, "Force applied by the actuator at the proximal end, z"),
    real("M_prox_x", VR_M_PROX_X, Role::Output, "N.m", 0.0, "Moment applied by the actuator at the proximal end, x"),
    real("M_prox_y", VR_M_PROX_X + 1, Role::Output, "N.m", 0.0, "Moment applied by the actuator at the proximal end, y"),
    real("M_prox_z", VR_M_PROX_X + 2, Role::Output, "N.m", 0.0, "Moment applied by the actuator at the proximal end, z"),
    real("F_out", VR_F_OUT, Role::Output, "N", 0.0, "Distal axial force: tip spring force, or axial force in the last element without a spring"),
    real("F_platform_x", VR_F_PLATFORM_X, Role::Output, "N", 0.0, "Force of the wire on the tube, x"),
    real("F_platform_y", VR_F_PLATFORM_X + 1, Role::Output, "N", 0.0, "Force of the wire on the tube, y"),
    real("F_platform_z", VR_F_PLATFORM_X + 2, Role::Output, "N", 0.0, "Force of the wire on the tube, z"),
    real("M_platform_x", VR_M_PLATFORM_X, Role::Output, "N.m", 0.0, "Moment of the wire on the tube about the platform origin, x"),
    real("M_platform_y", VR_M_PLATFORM_X + 1, Role::Output, "N.m", 0.0, "Moment of the wire on the tube about the platform origin, y"),
    real("M_platform_z", VR_M_PLATFORM_X + 2, Role::Output, "N.m", 0.0, "Moment of the wire on the tube about the platform origin, z"),
    real("F_cell_1", VR_F_CELL_1, Role::Output, "N", 0.0, "Load cell 1 force, F_n = A^-1 F_x (Eq. 3.2)"),
    real("F_cell_2", VR_F_CELL_1 + 1, Role::Output, "N", 0.0, "Load cell 2 force (Eq. 3.2)"),
    real("F_cell_3", VR_F_CELL_1 + 2, Role::Output, "N", 0.0, "Load cell 3 force (Eq. 3.2)"),
    real("F_cell_4", VR_F_CELL_1 + 3, Role::Output, "N", 0.0, "Load cell 4 force (Eq. 3.2)"),
    real("F_cell_5", VR_F_CELL_1 + 4, Role::Output, "N", 0.0, "Load cell 5 force (Eq. 3.2)"),
    real("F_cell_6", VR_F_CELL_1 + 5, Role::Output, "N", 0.0, "Load cell 6 force (Eq. 3.2)"),
    Variable { name: "contact_count", vr: VR_CONTACT_COUNT, var_type: VarType::Integer, causality: Causality::Output, role: Role::Output, unit: "", start: 0.0, description: "Number of contact points in contact with the wall" },
    real("max_contact_force", VR_MAX_CONTACT_FORCE, Role::Output, "N", 0.0, "Largest contact force at one integration point"),
    real("max_bending_stress", VR_MAX_BENDING_STRESS, Role::Output, "Pa", 0.0, "Largest bending stress in the wire"),
    real("friction_energy", VR_FRICTION_ENERGY, Role::Output, "J", 0.0, "Energy dissipated by friction since t = 0"),
    Variable { name: "whip_flag", vr: VR_WHIP_FLAG, var_type: VarType::Integer, causality: Causality::Output, role: Role::Indicator(Indicator::WhipFlag), unit: "", start: 0.0, description: "model transfer_block: 1 from the step on where the tip's torsional equilibrium folded, i.e. where the full model would whip (its outputs are then no prediction); 0 otherwise and with the full model" },
    real("stability_index", VR_STABILITY_INDEX, Role::Indicator(Indicator::StabilityIndex), "1", 0.0, "Stability index beta = (2 T_p + T_c)/k_t of the tip's torsion: whipping is possible only for beta > 1 (anisotropy and pre-curvature torques over the torsional stiffness)"),
    Variable { name: "scene_file", vr: VR_SCENE_FILE, var_type: VarType::String, causality: Causality::Parameter, role: Role::SceneFile, unit: "", start: 0.0, description: "Scene file (JSON); empty: the default scene in resources/, a relative path is looked up in resources/" },
    real("mu", VR_MU, Role::Param(Param::Mu), "1", 0.2, "Coefficient of friction (Eq. 4.17)"),
    real("c_v", VR_C_V, Role::Param(Param::CV), "s/m", 1.0e3, "Velocity coefficient of the friction law (Eq. 4.17)"),
    enumeration("friction", VR_FRICTION, Param::Friction, &FRICTION, FRICTION_REGULARISED, "Friction law: regularised (Eq. 4.17 with c_v) or coulomb (the same law with c_v = 3/atol_velocity, so a point slides with mu F_n as soon as it slides faster than the velocity tolerance and sticks below it; dynamic runs only, c_v has no effect; docs/engine.md); unset, the scene file's contact.friction applies"),
    real("wall_stiffness", VR_WALL_STIFFNESS, Role::Param(Param::WallStiffness), "N/m2", 2.0e4, "Wall stiffness k per unit length (Eq. 4.16)"),
    real("wall_damping", VR_WALL_DAMPING, Role::Param(Param::WallDamping), "N.s/m2", 10.0, "Wall damping c_w per unit length (Eq. 4.16)"),
    real("tube_inner_radius", VR_TUBE_INNER_RADIUS, Role::Param(Param::TubeInnerRadius), "m", 2.0e-3, "Tube inner radius r_a"),
    real("wire_diameter", VR_WIRE_DIAMETER, Role::Param(Param::WireDiameter), "m", 0.5e-3, "Wire diameter"),
    real("wire_length", VR_WIRE_LENGTH, Role::Param(Param::WireLength), "m", 0.571238898038469, "Wire length"),
    real("E", VR_E, Role::Param(Param::YoungsModulus), "Pa", 200e9, "Young's modulus"),
    real("G", VR_G, Role::Param(Param::ShearModulus), "Pa", 79e9, "Shear modulus"),
    real("density", VR_DENSITY, Role::Param(Param::Density), "kg/m3", 7800.0, "Wire density"),
    real("anisotropy_p", VR_ANISOTROPY_P, Role::Param(Param::AnisotropyP), "1", 0.0, "Bending anisotropy p: EI_y = (1+p)EI, EI_z = (1-p)EI"),
    real("precurvature_radius", VR_PRECURVATURE_RADIUS, Role::Param(Param::PrecurvatureRadius), "m", 0.0, "Radius of the stress-free pre-curvature (0: straight wire)"),
    real("bend_radius", VR_BEND_RADIUS, Role::Param(Param::BendRadius), "m", 0.3, "Radius of the single bend of the default tube"),
    real("bend_angle", VR_BEND_ANGLE, Role::Param(Param::BendAngle), "rad", std::f64::consts::FRAC_PI_2, "Angle of the single bend of the default tube"),
    real("entry_length", VR_ENTRY_LENGTH, Role::Param(Param::EntryLength), "m", 0.05, "Straight entry length of the default tube"),
    real("exit_length", VR_EXIT_LENGTH, Role::Param(Param::ExitLength), "m", 0.1, "Straight exit length of the default tube"),
    real("spring_stiffness", VR_SPRING_STIFFNESS, Role::Param(Param::SpringStiffness), "N/m", 120.0, "Tip spring stiffness k_sp (0: no spring)"),
    real("spring_extension", VR_SPRING_EXTENSION, Role::Param(Param::SpringExtension), "m", 0.06, "Tip spring initial extension"),
    real("tip_mass", VR_TIP_MASS, Role::Param(Param::TipMass), "kg", 0.0, "Lumped tip mass"),
    real("tip_Jx", VR_TIP_JX, Role::Param(Param::TipJx), "kg.m2", 0.0, "Lumped tip inertia about the wire axis"),
    real("tip_Jy", VR_TIP_JY, Role::Param(Param::TipJy), "kg.m2", 0.0, "Lumped tip inertia about the section y axis"),
    real("tip_Jz", VR_TIP_JZ, Role::Param(Param::TipJz), "kg.m2", 0.0, "Lumped tip inertia about the section z axis"),
    real("platform_a", VR_PLATFORM_A, Role::Param(Param::PlatformA), "m", 0.1, "Platform dimension a of Eq. 3.2"),
    real("platform_b", VR_PLATFORM_B, Role::Param(Param::PlatformB), "m", 0.1, "Platform dimension b of Eq. 3.2"),
    real("rtol", VR_RTOL, Role::Param(Param::Rtol), "1", 1.0e-4, "Relative tolerance of the integrator; the absolute tolerances the scene leaves absent follow it (rtol x 1 mm, rtol x 0.1 m/s); unset, the master's fmi2SetupExperiment tolerance sets it"),
    enumeration("quasi_static", VR_QUASI_STATIC, Param::QuasiStatic, &FIDELITY, FIDELITY_AUTO, "Quasi-static mode (no inertia, for inputs far below the lowest natural frequency f1). auto: quasi-static when input_bandwidth > 0 is at most f1/10 and the inertia of input_speed is below 1 % of the tip preload (docs/quasi_static.md), else dynamic; unset, the scene file's fidelity.quasi_static applies"),
    enumeration("planar", VR_PLANAR, Param::Planar, &FIDELITY, FIDELITY_AUTO, "Planar model (3 DOF per node while the motion stays in the tube's plane). auto: on when the scene is planar, 3-D from the first proximal rotation on; on: an error when the scene is not planar"),
    enumeration("broad_phase", VR_BROAD_PHASE, Param::BroadPhase, &FIDELITY, FIDELITY_AUTO, "Contact broad phase (exact). auto = on"),
    enumeration("jacobian_reuse", VR_JACOBIAN_REUSE, Param::JacobianReuse, &FIDELITY, FIDELITY_AUTO, "Newton iteration matrix kept across steps while Newton converges (error-controlled). auto = on"),
    enumeration("input_interpolation", VR_INPUT_INTERPOLATION, Param::InputInterpolation, &INPUT_INTERPOLATION, INTERPOLATION_HOLD, "What x_in, theta_in set before fmi2DoStep(t, h) mean over the step: hold (a held value stays held; the input derivatives, when set, are followed) or extrapolate (without derivatives, slope and curvature of the last set values)"),
    real("input_smoothing", VR_INPUT_SMOOTHING, Role::Param(Param::InputSmoothing), "s", 1.0e-3, "Shortest time constant of the critically damped blend that joins the proximal path to a new input value (> 0; the blend uses max(input_smoothing, h) for a value set before a step of h): no force spike from a jump or a tiny step"),
    real("input_bandwidth", VR_INPUT_BANDWIDTH, Role::Param(Param::InputBandwidth), "Hz", 0.0, "Highest frequency the master's inputs will contain (0: not declared, quasi_static auto means dynamic)"),
    real("input_speed", VR_INPUT_SPEED, Role::Param(Param::InputSpeed), "m/s", 0.0, "Peak translation speed the master's x_in will have (for the quasi-static auto criterion's inertia test)"),
    enumeration("model", VR_MODEL, Param::Model, &MODEL, MODEL_FULL, "Which model runs: full (the beam model) or transfer_block (the reduced model of a tube of bends, a chain of arcs, identified from the full model; docs/transfer_block.md)"),
];

/// The variable with value reference `vr`, if any.
pub fn by_vr(vr: u32) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.vr == vr)
}

/// The column of an output (or input) in `outputs::COLUMNS`, found by name.
pub fn column(v: &Variable) -> Option<usize> {
    crate::outputs::COLUMNS
        .iter()
        .position(|(name, _)| *name == v.name)
}

/// The table entry of a parameter.
pub fn param_variable(p: Param) -> &'static Variable {
    VARIABLES
        .iter()
        .find(|v| v.role == Role::Param(p))
        .expect("every parameter is in the table (tested)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_is_in_the_table_once_in_order() {
        let params: Vec<Param> = VARIABLES
            .iter()
            .filter_map(|v| match v.role {
                Role::Param(p) => Some(p),
                _ => None,
            })
            .collect();
        assert_eq!(params.len(), N_PARAMS);
        for (k, p) in params.into_iter().enumerate() {
            assert_eq!(p as usize, k, "{p:?}");
            assert!(matches!(
                param_variable(p).var_type,
                VarType::Real | VarType::Enumeration(_)
            ));
        }
    }

    #[test]
    fn outputs_columns_follow_the_table() {
        // outputs::COLUMNS is time, then the inputs and the outputs in table order, same units.
        let cols = crate::outputs::COLUMNS;
        assert_eq!(cols[0], ("time", "s"));
        let vars: Vec<&Variable> = VARIABLES
            .iter()
            .filter(|v| matches!(v.role, Role::Input(_) | Role::Output))
            .collect();
        assert_eq!(cols.len(), 1 + vars.len());
        for (k, v) in vars.iter().enumerate() {
            let unit = if v.var_type == VarType::Integer {
                "1"
            } else {
                v.unit
            };
            assert_eq!(cols[k + 1], (v.name, unit), "column {}", k + 1);
            assert_eq!(column(v), Some(k + 1));
        }
    }

    #[test]
    fn value_references_and_names_are_unique() {
        for (i, a) in VARIABLES.iter().enumerate() {
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.vr, b.vr, "{} and {}", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
        }
    }
}
