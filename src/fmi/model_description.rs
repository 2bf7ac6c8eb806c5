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
The proximal end follows the input, and where the input jumps (a new held value, the start: the \
wire starts at rest at the initial placement) the difference is blended out by a critically damped \
second-order decay with the time constant input_smoothing (default 1 ms): positions and \
velocities never jump, no step however short forces a large acceleration, and a jump is followed \
with a delay of about 2 input_smoothing. The blend carries over communication points, so with \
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

/// `documentation/index.html`: the variable table, the sign conventions and the input interpolation.
pub fn render_documentation() -> String {
    use std::fmt::Write;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(h, "<title>{} FMU</title>", escape(MODEL_NAME));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}\
         table{border-collapse:collapse}td,th{border:1px solid #999;padding:.2em .5em;text-align:left}\
         th{background:#eee}code{background:#f4f4f4}</style>\n</head>\n<body>\n",
    );
    let _ = writeln!(h, "<h1>{} (FMI 2.0 Co-Simulation)</h1>", escape(MODEL_NAME));
    let _ = writeln!(h, "<p>{}.</p>", escape(DESCRIPTION));
    let _ = writeln!(
        h,
        "<p>GUID <code>{}</code>, version {}. Default experiment: 0 to {} s, communication step {} s.</p>",
        escape(GUID),
        env!("CARGO_PKG_VERSION"),
        fmt_real(DEFAULT_EXPERIMENT.1),
        fmt_real(DEFAULT_EXPERIMENT.2)
    );
    h.push_str("<h2>Scene file</h2>\n<p>The parameter <code>scene_file</code> names a JSON scene \
        (wire, tube, contact, tip load, platform, solver). Empty means the default scene \
        <code>resources/default_scene.json</code> (the chapter-4 translation scene, Table 4.1); a \
        relative path is looked up in <code>resources/</code>, where the thesis scenes are packed. \
        A scalar parameter that the master sets overrides the scene file's value; one that does not \
        apply to the loaded scene is an error at fmi2ExitInitializationMode. The format is \
        described in docs/scene.md of the source repository.</p>\n");
    h.push_str("<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>\n");
    for v in VARIABLES {
        let start = match start_text(v) {
            Some(s) if v.var_type == VarType::String && s.is_empty() => "\"\"".to_string(),
            Some(s) => s,
            None => "–".to_string(),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(v.name),
            v.vr,
            type_name(v.var_type),
            causality_name(v.causality),
            escape(v.unit),
            escape(&start),
            escape(v.description)
        );
    }
    h.push_str("</table>\n<h2>Sign conventions</h2>\n<ul>\n");
    for s in SIGN_CONVENTIONS {
        let _ = writeln!(h, "<li>{}</li>", escape(s));
    }
    h.push_str("</ul>\n<h2>Inputs within a communication step</h2>\n");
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
