//! The committed `modelDescription/modelDescription.xml` against the value-reference table:
//! no drift from `render()`, and every variable of the XML in the table with the same value
//! reference, type, causality, variability, unit and start value (and the other way round).

use instrument_in_tube::fmi::model_description::{self, GUID, MODEL_IDENTIFIER, UNITS};
use instrument_in_tube::fmi::variables::{self, Causality, VarType, VARIABLES};

const COMMITTED: &str = include_str!("../modelDescription/modelDescription.xml");

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

fn children<'a, 'i>(
    node: roxmltree::Node<'a, 'i>,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

#[test]
fn committed_file_matches_the_table() {
    let rendered = model_description::render();
    if COMMITTED != rendered {
        let line = COMMITTED
            .lines()
            .zip(rendered.lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| "(length)".to_string(), |i| format!("line {}", i + 1));
        panic!(
            "modelDescription/modelDescription.xml has drifted from src/fmi/variables.rs at {line}: \
             run `cargo run --bin gen-model-description` and commit the result"
        );
    }
}

#[test]
fn xml_variables_agree_with_the_table() {
    let doc = roxmltree::Document::parse(COMMITTED).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "fmiModelDescription");
    assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
    assert_eq!(root.attribute("guid"), Some(GUID));
    assert_eq!(root.attribute("variableNamingConvention"), Some("flat"));
    assert_eq!(root.attribute("numberOfEventIndicators"), Some("0"));

    let cs = child(root, "CoSimulation").expect("CoSimulation");
    assert_eq!(cs.attribute("modelIdentifier"), Some(MODEL_IDENTIFIER));
    for (attr, value) in [
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("canInterpolateInputs", "true"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("needsExecutionTool", "false"),
        ("maxOutputDerivativeOrder", "0"),
    ] {
        assert_eq!(cs.attribute(attr), Some(value), "CoSimulation/@{attr}");
    }

    let declared: Vec<&str> = children(child(root, "UnitDefinitions").unwrap(), "Unit")
        .map(|u| u.attribute("name").unwrap())
        .collect();
    assert_eq!(declared.len(), UNITS.len());

    let categories: Vec<&str> = children(child(root, "LogCategories").unwrap(), "Category")
        .map(|c| c.attribute("name").unwrap())
        .collect();
    assert_eq!(
        categories,
        [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll"
        ]
    );

    let mv = child(root, "ModelVariables").expect("ModelVariables");
    let svs: Vec<_> = children(mv, "ScalarVariable").collect();
    assert_eq!(svs.len(), VARIABLES.len(), "number of variables");
    let mut output_indices = Vec::new();
    for (i, sv) in svs.iter().enumerate() {
        let name = sv.attribute("name").expect("name");
        let v = VARIABLES
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{name} is in the XML but not in the table"));
        assert_eq!(
            VARIABLES[i].name,
            name,
            "ModelVariables order differs at index {}",
            i + 1
        );
        let vr: u32 = sv.attribute("valueReference").unwrap().parse().unwrap();
        assert_eq!(vr, v.vr, "{name}: value reference");
        assert_eq!(variables::by_vr(vr).map(|w| w.name), Some(name));
        let causality = sv.attribute("causality").expect("causality");
        let expected = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        assert_eq!(causality, expected, "{name}: causality");
        let variability = sv.attribute("variability").unwrap();
        match v.causality {
            Causality::Parameter => {
                assert_eq!(variability, "fixed", "{name}");
                assert_eq!(sv.attribute("initial"), Some("exact"), "{name}");
            }
            Causality::Input => {
                assert_eq!(variability, "continuous", "{name}");
                assert_eq!(sv.attribute("initial"), None, "{name}");
            }
            Causality::Output => {
                let want = if v.var_type == VarType::Real {
                    "continuous"
                } else {
                    "discrete"
                };
                assert_eq!(variability, want, "{name}");
                assert_eq!(sv.attribute("initial"), Some("calculated"), "{name}");
                output_indices.push(i + 1);
            }
        }
        assert!(
            !sv.attribute("description").unwrap_or("").is_empty(),
            "{name}: description"
        );
        let ty = sv
            .children()
            .find(|c| c.is_element())
            .expect("type element");
        let want_type = match v.var_type {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::String => "String",
            VarType::Enumeration(_) => "Enumeration",
        };
        assert_eq!(ty.tag_name().name(), want_type, "{name}: type");
        let unit = ty.attribute("unit").unwrap_or("");
        assert_eq!(unit, v.unit, "{name}: unit");
        if !unit.is_empty() {
            assert!(declared.contains(&unit), "{name}: unit {unit} not declared");
        }
        match (v.causality, v.var_type) {
            (Causality::Output, _) => assert_eq!(ty.attribute("start"), None, "{name}: start"),
            (_, VarType::Real) => {
                let s: f64 = ty.attribute("start").expect("start").parse().unwrap();
                assert_eq!(s, v.start, "{name}: start");
            }
            (_, VarType::String) => assert_eq!(ty.attribute("start"), Some(""), "{name}"),
            (_, VarType::Enumeration(t)) => {
                assert_eq!(ty.attribute("declaredType"), Some(t.name), "{name}");
                let s: i32 = ty.attribute("start").expect("start").parse().unwrap();
                assert_eq!(s as f64, v.start, "{name}: start");
                assert!(t.item(s).is_some(), "{name}: start {s} is not an item");
            }
            (_, VarType::Integer) => {
                let s: i64 = ty.attribute("start").expect("start").parse().unwrap();
                assert_eq!(s as f64, v.start, "{name}: start");
            }
        }
    }

    let ms = child(root, "ModelStructure").expect("ModelStructure");
    for section in ["Outputs", "InitialUnknowns"] {
        let idx: Vec<usize> = children(child(ms, section).unwrap(), "Unknown")
            .map(|u| u.attribute("index").unwrap().parse().unwrap())
            .collect();
        assert_eq!(idx, output_indices, "ModelStructure/{section}");
    }
    // No output depends directly on an input (outputs change only in fmi2DoStep); initially every
    // output depends on every parameter and on no input.
    let parameter_indices: Vec<String> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter)
        .map(|(i, _)| (i + 1).to_string())
        .collect();
    for u in children(child(ms, "Outputs").unwrap(), "Unknown") {
        assert_eq!(u.attribute("dependencies"), Some(""));
        assert_eq!(u.attribute("dependenciesKind"), None);
    }
    for u in children(child(ms, "InitialUnknowns").unwrap(), "Unknown") {
        let deps: Vec<&str> = u.attribute("dependencies").unwrap().split(' ').collect();
        assert_eq!(deps, parameter_indices);
        let kinds: Vec<&str> = u
            .attribute("dependenciesKind")
            .unwrap()
            .split(' ')
            .collect();
        assert_eq!(kinds, vec!["dependent"; deps.len()]);
    }

    let de = child(root, "DefaultExperiment").expect("DefaultExperiment");
    for (attr, value) in [
        ("startTime", 0.0),
        ("stopTime", 2.0),
        ("stepSize", 1e-3),
        ("tolerance", 1e-4),
    ] {
        let got: f64 = de.attribute(attr).unwrap().parse().unwrap();
        assert_eq!(got, value, "DefaultExperiment/@{attr}");
    }
}

#[test]
fn documentation_lists_every_variable() {
    let scenes = vec![(
        "ch4_rotation.json".to_string(),
        "Fine manipulation in rotation".to_string(),
    )];
    let html = model_description::render_documentation(&scenes);
    for section in [
        "What it is",
        "First run (fmpy)",
        "Control use",
        "Model reductions",
        "Inputs within a communication step",
        "Errors",
        "Packed scenes",
        "<code>ch4_rotation.json</code>",
        "Enumeration Fidelity",
    ] {
        assert!(html.contains(section), "{section}");
    }
    // The page speaks of the FMU, not of paths outside it or the project's history.
    for word in ["/work/", "session", "issue "] {
        assert!(!html.contains(word), "{word}");
    }
    for v in VARIABLES {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{}",
            v.name
        );
    }
    assert!(html.contains("Sign conventions"));
}

#[test]
fn readme_lists_every_variable() {
    let readme = include_str!("../README.md");
    for v in VARIABLES {
        assert!(
            readme.contains(&format!("| `{}` | {} |", v.name, v.vr)),
            "README.md's variable tables miss {} (VR {})",
            v.name,
            v.vr
        );
    }
}
