//! The FMI 2.0 `modelDescription.xml` of the `InstrumentInTube` FMU, rendered from the value-reference
//! table [`super::variables::VARIABLES`], and the HTML documentation packed into the FMU.
//!
//! `cargo run --bin gen-model-description` writes [`render`] to `modelDescription/modelDescription.xml`;
//! `tests/model_description.rs` fails when the committed file drifts from it, and `package-fmu`
//! refuses to pack a drifted file.
//!
//! Choices that follow the FMI 2.0 standard (§2.2.7, Table of causality × variability × initial):
//! parameters are `fixed` with `initial="exact"` and a start value; inputs are `continuous` with a
//! start value and no `initial` attribute (it is not allowed for inputs); outputs are `continuous`
//! (the Integer `contact_count` is `discrete`) with `initial="calculated"` and no start value.
//!
//! `ModelStructure` declares the dependencies the model has. In `Outputs`, every output has
//! `dependencies=""`: no output depends directly on an input, because the outputs change only in
//! fmi2DoStep (setting `x_in` or `theta_in`, or their derivatives, changes no output until the next
//! step; `tests/fmi_boundary.rs` checks it), so a master coupling the FMU in a loop sees no
//! algebraic loop. In `InitialUnknowns`, every output (being `calculated`) depends on the
//! parameters, all of which feed the static equilibrium at fmi2ExitInitializationMode, with
//! `dependenciesKind="dependent"`, and on no input: the run starts at the initial placement,
//! whatever the inputs are set to (`src/fmi/input_motion.rs`).

use super::states::LogCategory;
use super::variables::{Causality, VarType, Variable, ENUM_TYPES, VARIABLES};

/// The GUID checked by `fmi2Instantiate`. Fixed: it names this model's interface.
pub const GUID: &str = "{5f6a8c49-3608-4c07-a762-c80762f6a8c4}";

/// The FMI model identifier: the name of the shared library in `binaries/linux64/`.
pub const MODEL_IDENTIFIER: &str = "InstrumentInTube";

/// The model name shown by tools.
pub const MODEL_NAME: &str = "InstrumentInTube";

/// The model description text.
pub const DESCRIPTION: &str =
    "A thin flexible wire (surgical instrument) in the curved rigid access \
channel of an endoscope: 3-D beam with contact and regularised Coulomb friction, driven at its \
proximal end (after J.P. Khatait, Univ. Twente, 2013)";

/// Default experiment: (startTime, stopTime, stepSize, tolerance).
pub const DEFAULT_EXPERIMENT: (f64, f64, f64, f64) = (0.0, 2.0, 1e-3, 1e-4);

/// A unit of `UnitDefinitions`: its name and the exponents of the SI base units
/// (kg, m, s, A, K, mol, cd, rad).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnitDef {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
}

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> UnitDef {
    UnitDef {
        name,
        kg,
        m,
        s,
        rad,
    }
}

/// Every unit that a variable of the table uses.
pub const UNITS: &[UnitDef] = &[
    unit("m", 0, 1, 0, 0),
    unit("rad", 0, 0, 0, 1),
    unit("m/s", 0, 1, -1, 0),
    unit("rad/s", 0, 0, -1, 1),
    unit("N", 1, 1, -2, 0),
    unit("N.m", 1, 2, -2, 0),
    unit("Pa", 1, -1, -2, 0),
    unit("J", 1, 2, -2, 0),
    unit("s/m", 0, -1, 1, 0),
    unit("N/m2", 1, -1, -2, 0),
    unit("N.s/m2", 1, -1, -1, 0),
    unit("kg", 1, 0, 0, 0),
    unit("kg/m3", 1, -3, 0, 0),
    unit("kg.m2", 1, 2, 0, 0),
    unit("N/m", 1, 0, -2, 0),
    unit("1", 0, 0, 0, 0),
    unit("s", 0, 0, 1, 0),
    unit("Hz", 0, 0, -1, 0),
];

/// The sign conventions of the outputs (the text of `src/outputs.rs`), one item each: used by the
/// documentation page and the README.
pub const SIGN_CONVENTIONS: &[&str] = &[
    "All quantities are SI and given in the tube frame: the origin is at the tube entry, the entry \
     tangent is +X.",
    "x_in, theta_in: the prescribed proximal translation along +X and rotation about +X, relative to \
     the initial placement.",
    "x_out, v_out: the tip displacement since t = 0 and the tip velocity, along the exit tangent of \
     the tube; theta_out, omega_out: the tip rotation since t = 0 (unwrapped, it counts turns) and \
     the tip angular velocity, about the exit tangent.",
    "F_in: the axial force the actuator applies at the proximal end, tension positive, so that \
     ln(F_in/F_out) = +mu*theta while retracting and -mu*theta while pushing (capstan, Eq. 4.22); \
     F_in = -F_prox_x. M_in: its torque about +X (M_in = M_prox_x).",
    "F_prox, M_prox: the full wrench the actuator applies to the wire at the proximal end.",
    "F_out: the tip spring force k_sp*extension, pulling the tip outward along the exit tangent \
     (with a spring); without a spring, the axial force in the last element, tension positive.",
    "F_platform, M_platform: the wrench the wire exerts on the tube, the moment taken about the \
     platform origin (the tube applies the opposite wrench to the wire).",
    "F_cell_1..6: the six load-cell forces of the platform, F_cell = A^-1 [F_platform; M_platform] \
     with A of Eq. 3.2 (rows Fx = -F4 - F5, Fy = -F6, Fz = F1 + F2 + F3, Mx = b F2 - b F3, \
     My = -a F1 + a F2 + a F3, Mz = b F4 - b F5; a = platform_a, b = platform_b).",
];

/// The text of `canInterpolateInputs`: what an input means within a communication step
/// (`src/fmi/input_motion.rs`).
pub const INPUT_CONVENTION: &str = "The value of x_in or theta_in set before fmi2DoStep(t, h) is \
the input at t. Over the step it is held (input_interpolation = hold, the default: a zero-order \
hold) or, with input_interpolation = extrapolate, extrapolated with the slope and curvature of the \
last set values; in both modes the input derivatives of fmi2SetRealInputDerivatives (orders 1 and \
2), when the master sets them for the step, are followed: the input is then x + dx s + ddx s^2/2. \
The proximal end follows the input. Where the input jumps, the difference is blended out by a \
critically damped second-order decay: in the first 10 ms (the wire starts at rest at the initial \
placement) with a time constant of 2.5 ms, later (a new held value) with max(input_smoothing, h), \
input_smoothing = 1 ms by default and h the step that brings the jump: positions and velocities \
never jump, no step however short forces a large acceleration, and a jump is followed with a \
delay of about twice the time constant. The blends carry over communication points, so with \
constant inputs (or inputs whose derivatives are set) the outputs do not depend on the \
communication step.";

/// The FMI causality attribute.
pub fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

/// The FMI variability attribute of a table entry.
pub fn variability(v: &Variable) -> &'static str {
    match (v.causality, v.var_type) {
        (Causality::Parameter, _) => "fixed",
        (_, VarType::Real) => "continuous",
        _ => "discrete",
    }
}

/// The FMI `initial` attribute of a table entry, `None` where it is not allowed (inputs).
pub fn initial(v: &Variable) -> Option<&'static str> {
    match v.causality {
        Causality::Parameter => Some("exact"),
        Causality::Input => None,
        Causality::Output => Some("calculated"),
    }
}

/// The start value as written in the XML, `None` for outputs (initial = calculated).
pub fn start_text(v: &Variable) -> Option<String> {
    match v.causality {
        Causality::Output => None,
        _ => Some(match v.var_type {
            VarType::Real => fmt_real(v.start),
            VarType::Integer | VarType::Enumeration(_) => format!("{}", v.start as i64),
            VarType::String => String::new(),
        }),
    }
}

/// The FMI type element name.
pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::String => "String",
        VarType::Enumeration(_) => "Enumeration",
    }
}

/// A shortest round-trip `xs:double` literal: plain between 1e-3 and 1e6, scientific elsewhere.
pub fn fmt_real(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_string()
    } else if (1e-3..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Escapes text for an XML attribute or element (also fine for HTML).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// 1-based indices (in ModelVariables order) of the outputs.
pub fn output_indices() -> Vec<usize> {
    VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect()
}

/// 1-based indices (in ModelVariables order) of the parameters.
pub fn parameter_indices() -> Vec<usize> {
    VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter)
        .map(|(i, _)| i + 1)
        .collect()
}

/// The complete `modelDescription.xml`.
pub fn render() -> String {
    use std::fmt::Write;
    let mut x = String::new();
    let (t0, t1, h, tol) = DEFAULT_EXPERIMENT;
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str("<!-- Generated from src/fmi/variables.rs by the gen-model-description binary. Do not edit. -->\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"{}\"\n  guid=\"{}\"\n  description=\"{}\"\n  version=\"{}\"\n  license=\"{}\"\n  generationTool=\"instrument_in_tube gen-model-description {}\"\n  variableNamingConvention=\"flat\"\n  numberOfEventIndicators=\"0\">",
        escape(MODEL_NAME),
        escape(GUID),
        escape(DESCRIPTION),
        env!("CARGO_PKG_VERSION"),
        escape(env!("CARGO_PKG_LICENSE")),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        "  <CoSimulation\n    modelIdentifier=\"{}\"\n    needsExecutionTool=\"false\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    canInterpolateInputs=\"true\"\n    maxOutputDerivativeOrder=\"0\"\n    canRunAsynchronuously=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    canNotUseMemoryManagementFunctions=\"true\"\n    canGetAndSetFMUstate=\"true\"\n    canSerializeFMUstate=\"true\"\n    providesDirectionalDerivative=\"false\"/>",
        escape(MODEL_IDENTIFIER)
    );
    x.push_str("  <UnitDefinitions>\n");
    for u in UNITS {
        let mut attrs = String::new();
        for (name, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if e != 0 {
                let _ = write!(attrs, " {name}=\"{e}\"");
            }
        }
        let _ = writeln!(
            x,
            "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>",
            escape(u.name)
        );
    }
    x.push_str("  </UnitDefinitions>\n");
    x.push_str("  <TypeDefinitions>\n");
    for t in ENUM_TYPES {
        let _ = writeln!(
            x,
            "    <SimpleType name=\"{}\" description=\"{}\">\n      <Enumeration>",
            escape(t.name),
            escape(t.description)
        );
        for (k, (name, description)) in t.items.iter().enumerate() {
            let _ = writeln!(
                x,
                "        <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                escape(name),
                k + 1,
                escape(description)
            );
        }
        x.push_str("      </Enumeration>\n    </SimpleType>\n");
    }
    x.push_str("  </TypeDefinitions>\n");
    x.push_str("  <LogCategories>\n");
    for c in LogCategory::ALL {
        let _ = writeln!(
            x,
            "    <Category name=\"{}\" description=\"{}\"/>",
            escape(c.name()),
            escape(c.description())
        );
    }
    x.push_str("  </LogCategories>\n");
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" tolerance=\"{}\" stepSize=\"{}\"/>",
        fmt_real(t0),
        fmt_real(t1),
        fmt_real(tol),
        fmt_real(h)
    );
    x.push_str("  <ModelVariables>\n");
    for (i, v) in VARIABLES.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let _ = write!(
            x,
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            escape(v.name),
            v.vr,
            escape(v.description),
            causality_name(v.causality),
            variability(v)
        );
        if let Some(init) = initial(v) {
            let _ = write!(x, " initial=\"{init}\"");
        }
        x.push_str(">\n");
        let _ = write!(x, "      <{}", type_name(v.var_type));
        if v.var_type == VarType::Real && !v.unit.is_empty() {
            let _ = write!(x, " unit=\"{}\"", escape(v.unit));
        }
        if let VarType::Enumeration(t) = v.var_type {
            let _ = write!(x, " declaredType=\"{}\"", escape(t.name));
        }
        if let Some(s) = start_text(v) {
            let _ = write!(x, " start=\"{}\"", escape(&s));
        }
        x.push_str("/>\n    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n");
    x.push_str("  <ModelStructure>\n    <Outputs>\n");
    let outputs = output_indices();
    for i in &outputs {
        let _ = writeln!(x, "      <Unknown index=\"{i}\" dependencies=\"\"/>");
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    let params = parameter_indices();
    let deps: Vec<String> = params.iter().map(|i| i.to_string()).collect();
    let kinds = vec!["dependent"; params.len()];
    for i in &outputs {
        let _ = writeln!(
            x,
            "      <Unknown index=\"{i}\" dependencies=\"{}\" dependenciesKind=\"{}\"/>",
            deps.join(" "),
            kinds.join(" ")
        );
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n");
    x.push_str("</fmiModelDescription>\n");
    x
}

/// A paragraph of the documentation page: a heading and its HTML body.
type Section = (&'static str, &'static str);

/// The newcomer's sections of `documentation/index.html` (HTML; the README has the same text).
const GUIDE: &[Section] = &[
    (
        "What it is",
        "<p>A thin flexible wire (a surgical instrument) in the curved, rigid access channel of an \
         endoscope, after J.P. Khatait's thesis (Univ. Twente, 2013): a 3-D beam with contact and \
         regularised Coulomb friction against the tube wall. The master sets the proximal \
         translation <code>x_in</code> [m] and rotation <code>theta_in</code> [rad] at each \
         communication step and reads the forces (<code>F_in</code>, <code>M_in</code>, the tip \
         load <code>F_out</code>, the platform wrench and load cells) and the tip motion \
         (<code>x_out</code>, <code>theta_out</code>, ...). The wire starts at rest in static \
         equilibrium at the initial placement.</p>",
    ),
    (
        "First run (fmpy)",
        "<pre>import numpy as np\nfrom fmpy import simulate_fmu\n\n\
t = np.linspace(0.0, 2.0, 2001)                 # x_in = 20 mm sin(2 pi 1 Hz t), sampled\n\
u = np.zeros(t.size, dtype=[(\"time\", float), (\"x_in\", float), (\"theta_in\", float)])\n\
u[\"time\"], u[\"x_in\"] = t, 0.02 * np.sin(2 * np.pi * t)\n\
r = simulate_fmu(\"/path/to/InstrumentInTube.fmu\", stop_time=2.0, output_interval=1e-3,\n\
                 input=u, start_values={\"input_interpolation\": 2})  # extrapolate the samples\n\
k = np.searchsorted(r[\"time\"], 1.5)             # retracting at full speed\n\
print(np.log(r[\"F_in\"][k] / r[\"F_out\"][k]))     # 0.302, about +mu pi/2 (capstan)</pre>\
         <p>The communication step is fmpy's <code>output_interval</code>.</p>",
    ),
    (
        "Control use",
        "<p>Near rest, F_in responds to the proximal motion like a damper in parallel with a \
         spring: F_in &#8776; F_0 &#8722; G&#183;dx_in/dt &#8722; K&#183;x_in (tension positive). On the \
         default scene G is about 300 N&#183;s/m over the first milliseconds, 1400 N&#183;s/m after \
         0.2 s, approaching about 2000 N&#183;s/m in steady creep (the regularised friction), K about 1e4 N/m over 50 ms (the \
         wall's grip). Command a speed (a velocity-form PI, x_in the integral of the speed) and pass \
         it as the input derivative of x_in; a position-form PI differentiates its own output \
         through the damper (a loop gain of G&#183;Kp/h per step) and diverges unless Kp is far below \
         h/G. Under a held input the regularised friction creeps: the force relaxes slowly and the \
         tip keeps moving. Rotation: once wound up, the tip follows the proximal end with a gain \
         of about 0.93 behind a friction lag. The source repository's <code>examples/</code> has a \
         force loop and a tip-angle loop through fmpy and a force loop through libcosim, with \
         their gains and stable ranges.</p>",
    ),
    (
        "Model reductions",
        "<p>The parameters <code>quasi_static</code>, <code>planar</code>, \
         <code>broad_phase</code> and <code>jacobian_reuse</code> are of the Enumeration type \
         <code>Fidelity</code>: auto (1), on (2), off (3), set with fmi2SetInteger before \
         fmi2ExitInitializationMode; unset, the scene file's <code>fidelity</code> applies. \
         <b>quasi_static</b> (no inertia): <i>auto</i> is quasi-static when the master declares \
         <code>input_bandwidth</code> &gt; 0 [Hz] at most a tenth of the lowest natural frequency \
         f1 of the initial equilibrium (228 Hz on the default scene), the model dissipates and \
         the inertia of a translation at <code>input_speed</code> [m/s] stays below 1 % of the tip \
         preload; dynamic when no bandwidth is declared. On the default scene rotated by \
         (pi/2)&#183;sin(2 pi 2 Hz t) the quasi-static run is within 0.040 % (theta_out) and 0.25 % \
         (M_in) RMS of the dynamic one over its first 50 ms at 10 ms steps, at 83x less CPU. <b>planar</b> (3 DOF per node): \
         <i>auto</i> when the scene is planar, 3-D from the first proximal rotation on (exact); \
         <i>on</i> for a scene that is not planar is an error at initialisation naming the \
         condition. <b>broad_phase</b> (exact) and <b>jacobian_reuse</b> (error-controlled): \
         <i>auto</i> = on. fmi2ExitInitializationMode logs the mode chosen (logEvents).</p>",
    ),
    (
        "Inputs within a communication step",
        "<p>The value set before fmi2DoStep(t, h) is the input at t. With \
         <code>input_interpolation</code> = hold (1, the default) it is held over the step; with \
         extrapolate (2) it is continued with the slope and curvature of the last set values. In \
         both, input derivatives set with fmi2SetRealInputDerivatives (orders 1 and 2) are \
         followed: the input is x + dx&#183;s + ddx&#183;s&#178;/2. Where the input jumps the proximal end \
         joins it by a critically damped blend: over the first 10 ms with a time constant of \
         2.5 ms (the wire starts at rest), later with max(<code>input_smoothing</code>, h), 1 ms by \
         default, h the step that brings the jump: no jump of position or velocity, no force spike \
         from a short step, a delay of about twice the time constant after a jump. The blend \
         carries over communication points, so with constant inputs (or inputs with derivatives) \
         the outputs do not depend on the communication step. A smooth signal sampled without \
         derivatives is best given with extrapolate; held, it is a staircase the wire follows in \
         small stick-slip motions (slower to simulate).</p>",
    ),
    (
        "Errors",
        "<p>A rejected call (a fixed parameter after initialisation, a non-finite value, a value \
         that is not an Enumeration item, a wrong communication point or step size, a function \
         called in the wrong state, an unknown value reference) returns fmi2Error with a message \
         and leaves the instance as it was; a call setting several values is all or nothing. An \
         error at fmi2ExitInitializationMode leaves the instance in initialization mode to be \
         corrected. A step the integrator cannot complete returns fmi2Discard with the reason: the \
         instance stays at the last good point, and fmi2SetFMUstate restarts it from a saved \
         state. The reasons of fmi2Discard, fmi2Error and fmi2Fatal reach the logger also with \
         logging off.</p>",
    ),
    (
        "Scene file and parameters",
        "<p>The parameter <code>scene_file</code> names a JSON scene (wire, tube, contact, tip \
         load, platform, solver). Empty means <code>resources/default_scene.json</code> (the \
         chapter-4 translation scene, Table 4.1); a relative path is looked up in \
         <code>resources/</code>, where the scenes listed below are packed; an absolute path is \
         used as is. A scalar parameter the master sets overrides the scene file's value; one that \
         does not apply to the scene is an error at fmi2ExitInitializationMode.</p>",
    ),
];

/// `documentation/index.html`: the newcomer's guide, the packed scenes (`scenes`: file name and
/// description), the variable table, the Enumeration types, the sign conventions and the log
/// categories.
pub fn render_documentation(scenes: &[(String, String)]) -> String {
    use std::fmt::Write;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(h, "<title>{} FMU</title>", escape(MODEL_NAME));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}\
         table{border-collapse:collapse}td,th{border:1px solid #999;padding:.2em .5em;text-align:left}\
         th{background:#eee}code,pre{background:#f4f4f4}</style>\n</head>\n<body>\n",
    );
    let _ = writeln!(h, "<h1>{} (FMI 2.0 Co-Simulation)</h1>", escape(MODEL_NAME));
    let _ = writeln!(
        h,
        "<p>GUID <code>{}</code>, version {}. Default experiment: 0 to {} s, communication step {} s.</p>",
        escape(GUID),
        env!("CARGO_PKG_VERSION"),
        fmt_real(DEFAULT_EXPERIMENT.1),
        fmt_real(DEFAULT_EXPERIMENT.2)
    );
    for (title, body) in GUIDE {
        let _ = writeln!(h, "<h2>{title}</h2>\n{body}");
    }
    h.push_str(
        "<h2>Packed scenes</h2>\n<table>\n<tr><th>scene_file</th><th>description</th></tr>\n",
    );
    for (name, description) in scenes {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            escape(name),
            escape(description)
        );
    }
    h.push_str("</table>\n<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>\n");
    for v in VARIABLES {
        let start = match start_text(v) {
            Some(s) if v.var_type == VarType::String && s.is_empty() => "\"\"".to_string(),
            Some(s) => match v.var_type {
                VarType::Enumeration(t) => {
                    format!("{s} ({})", t.item(v.start as i32).unwrap_or("?"))
                }
                _ => s,
            },
            None => "–".to_string(),
        };
        let ty = match v.var_type {
            VarType::Enumeration(t) => format!("Enumeration {}", t.name),
            t => type_name(t).to_string(),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(v.name),
            v.vr,
            escape(&ty),
            causality_name(v.causality),
            escape(v.unit),
            escape(&start),
            escape(v.description)
        );
    }
    h.push_str("</table>\n<h2>Enumeration types</h2>\n<ul>\n");
    for t in ENUM_TYPES {
        let items: Vec<String> = t
            .items
            .iter()
            .enumerate()
            .map(|(k, (name, d))| {
                format!("{} = <code>{}</code>: {}", k + 1, escape(name), escape(d))
            })
            .collect();
        let _ = writeln!(
            h,
            "<li><code>{}</code> ({}): {}</li>",
            escape(t.name),
            escape(t.description),
            items.join("; ")
        );
    }
    h.push_str("</ul>\n<h2>Sign conventions</h2>\n<ul>\n");
    for s in SIGN_CONVENTIONS {
        let _ = writeln!(h, "<li>{}</li>", escape(s));
    }
    h.push_str("</ul>\n<h2>The input convention, in short</h2>\n");
    let _ = writeln!(h, "<p>{}</p>", escape(INPUT_CONVENTION));
    h.push_str("<h2>Log categories</h2>\n<ul>\n");
    for c in LogCategory::ALL {
        let _ = writeln!(
            h,
            "<li><code>{}</code>: {}</li>",
            escape(c.name()),
            escape(c.description())
        );
    }
    h.push_str("</ul>\n</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_unit_is_declared_and_used() {
        for v in VARIABLES {
            if v.var_type == VarType::Real {
                assert!(
                    UNITS.iter().any(|u| u.name == v.unit),
                    "{} uses undeclared unit {:?}",
                    v.name,
                    v.unit
                );
            } else {
                assert!(v.unit.is_empty(), "{} is not Real and has a unit", v.name);
            }
        }
        for u in UNITS {
            assert!(
                VARIABLES.iter().any(|v| v.unit == u.name),
                "unit {} is declared but unused",
                u.name
            );
        }
    }

    #[test]
    fn reals_round_trip() {
        for v in VARIABLES {
            let s = fmt_real(v.start);
            assert_eq!(s.parse::<f64>().unwrap(), v.start, "{}", v.name);
        }
        assert_eq!(fmt_real(200e9), "2e11");
        assert_eq!(fmt_real(1e-4), "1e-4");
        assert_eq!(fmt_real(0.05), "0.05");
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & 'c'\""), "a&lt;b &amp; &apos;c&apos;&quot;");
    }
}
