//! Scene parsing and validation: one test per rule, asserting the field path and the key words of
//! the message; parse errors with line and column; defaults; derived properties against the thesis.

use instrument_in_tube::geometry::SegmentSpec;
use instrument_in_tube::inputs::Profile;
use instrument_in_tube::scene::{
    ContactPoints, ContactPointsSpec, Friction, Method, Scene, SceneError, Switch, TipSpringSpec,
    ValidatedScene, DEFAULT_NEWTON_TOLERANCE,
};
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::path::PathBuf;

// ------------------------------------------------------------------------------------------------
// Helpers.

/// A small valid scene: the Table 4.1 wire (material set) in the chapter-4 tube.
fn base_json() -> Value {
    json!({
        "wire": {
            "diameter": 0.5e-3,
            "length": 0.571238898038469,
            "E": 200e9,
            "G": 79e9,
            "density": 7800.0
        },
        "tube": {
            "inner_radius": 2.0e-3,
            "transition": 0.5e-3,
            "wall_stiffness": 2.0e4,
            "wall_damping": 10.0,
            "segments": [
                { "type": "line", "length": 0.05 },
                { "type": "arc", "radius": 0.3, "angle": PI / 2.0, "bend_direction": [0.0, 1.0, 0.0] },
                { "type": "line", "length": 0.1 }
            ]
        }
    })
}

fn direct_wire_json() -> Value {
    json!({
        "diameter": 0.5e-3,
        "length": 1.0,
        "EA": 39.3e3,
        "EI": 614e-6,
        "GJ": 4.8474e-4,
        "mass_per_length": 1.53e-3
    })
}

/// Set the value at a JSON pointer, creating missing object members on the way.
fn set(v: &mut Value, pointer: &str, new: Value) {
    let mut cur = v;
    let parts: Vec<&str> = pointer.trim_start_matches('/').split('/').collect();
    for (k, part) in parts.iter().enumerate() {
        let last = k + 1 == parts.len();
        cur = match cur {
            Value::Object(map) => {
                if last {
                    map.insert((*part).to_owned(), new);
                    return;
                }
                map.entry((*part).to_owned()).or_insert_with(|| json!({}))
            }
            Value::Array(list) => {
                let i: usize = part.parse().expect("array index");
                if last {
                    list[i] = new;
                    return;
                }
                &mut list[i]
            }
            _ => panic!("cannot descend into {pointer}"),
        };
    }
}

fn remove(v: &mut Value, pointer: &str) {
    let (parent, key) = pointer.rsplit_once('/').expect("pointer");
    v.pointer_mut(parent)
        .and_then(Value::as_object_mut)
        .expect("parent object")
        .remove(key);
}

fn parse(v: &Value) -> Scene {
    Scene::from_json_str(&v.to_string()).unwrap_or_else(|e| panic!("does not parse: {e}"))
}

fn validate_json(v: &Value) -> Result<ValidatedScene, SceneError> {
    parse(v).validate()
}

fn ok(v: &Value) -> ValidatedScene {
    validate_json(v).unwrap_or_else(|e| panic!("should validate: {e}"))
}

/// Assert that `scene` fails validation on `field` with a message containing every word in `words`.
fn expect_invalid(scene: &Scene, field: &str, words: &[&str]) {
    match scene.validate() {
        Ok(_) => panic!("expected an error on {field}, but the scene validated"),
        Err(e) => {
            assert_eq!(e.field(), Some(field), "wrong field in: {e}");
            let msg = e.to_string();
            for w in words {
                assert!(msg.contains(w), "message {msg:?} lacks {w:?}");
            }
            assert!(
                msg.starts_with(field),
                "message {msg:?} does not start with its field {field}"
            );
        }
    }
}

/// Mutate the base JSON at `pointer` and expect an error on `field`.
fn expect_json_invalid(pointer: &str, new: Value, field: &str, words: &[&str]) {
    let mut v = base_json();
    set(&mut v, pointer, new);
    expect_invalid(&parse(&v), field, words);
}

fn base_scene() -> Scene {
    parse(&base_json())
}

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

fn shipped(name: &str) -> ValidatedScene {
    let path = scenes_dir().join(name);
    Scene::from_file(&path)
        .and_then(|s| s.validate())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

// ------------------------------------------------------------------------------------------------
// Parsing.

#[test]
fn base_scene_validates() {
    ok(&base_json());
}

#[test]
fn malformed_json_reports_line_and_column() {
    // Line 3 lacks the comma after 0.5e-3; serde_json stops at the next key, line 4 column 5.
    let text = "{\n  \"wire\": {\n    \"diameter\": 0.5e-3\n    \"length\": 1.0\n  }\n}\n";
    let e = Scene::from_json_str(text).unwrap_err();
    assert_eq!(e.line_column(), Some((4, 5)), "{e}");
    assert_eq!(e.field(), None);
    let msg = e.to_string();
    assert!(msg.starts_with("<string>:4:5: "), "{msg}");
    assert!(msg.contains("expected `,` or `}`"), "{msg}");
    assert!(!msg.contains("at line"), "suffix not stripped: {msg}");
}

#[test]
fn unknown_field_is_rejected_with_line_and_column_and_file_name() {
    let text = r#"{
  "wire": {
    "diameter": 0.5e-3,
    "length": 0.571238898038469,
    "E": 200e9,
    "G": 79e9,
    "density": 7800.0
  },
  "tube": {
    "inner_radius": 2.0e-3,
    "transition": 0.5e-3,
    "stifness": 2.0e4,
    "segments": [{ "type": "line", "length": 0.1 }]
  }
}
"#;
    let dir = std::env::temp_dir().join(format!("scene_validation_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.json");
    std::fs::write(&path, text).unwrap();
    let e = Scene::from_file(&path).unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    // serde_json points at the closing quote of the offending key: line 12, column 14.
    assert_eq!(e.line_column(), Some((12, 14)), "{e}");
    let msg = e.to_string();
    let expected_start = format!(
        "{}:12:14: unknown field `stifness`, expected one of",
        path.display()
    );
    assert!(msg.starts_with(&expected_start), "{msg}");
    assert!(msg.contains("`wall_stiffness`"), "{msg}");
}

#[test]
fn unknown_fields_are_rejected_at_every_level() {
    for pointer in [
        "/bogus",
        "/wire/bogus",
        "/tube/bogus",
        "/tube/segments/0/bogus",
        "/contact/bogus",
        "/tip/bogus",
        "/tip/spring/bogus",
        "/platform/bogus",
        "/solver/bogus",
        "/inputs/bogus",
        "/inputs/translation/bogus",
    ] {
        let mut v = base_json();
        if pointer.starts_with("/tip/spring") {
            set(&mut v, "/tip/spring/stiffness", json!(1.0));
        }
        if pointer.starts_with("/inputs/translation") {
            set(
                &mut v,
                "/inputs/translation",
                json!({"type": "sine", "amplitude": 0.01, "frequency": 1.0}),
            );
        }
        set(&mut v, pointer, json!(1));
        let e = Scene::from_json_str(&serde_json::to_string_pretty(&v).unwrap()).unwrap_err();
        assert!(
            e.to_string().contains("unknown field `bogus`"),
            "{pointer}: {e}"
        );
        let (line, column) = e.line_column().expect("parse error");
        assert!(line > 0 && column > 0, "{pointer}: {e}");
    }
}

#[test]
fn missing_required_fields_are_parse_errors() {
    for (pointer, name) in [
        ("/wire/diameter", "diameter"),
        ("/wire/length", "length"),
        ("/tube/inner_radius", "inner_radius"),
        ("/tube/transition", "transition"),
        ("/tube/wall_stiffness", "wall_stiffness"),
        ("/tube/segments", "segments"),
    ] {
        let mut v = base_json();
        remove(&mut v, pointer);
        let e = Scene::from_json_str(&v.to_string()).unwrap_err();
        assert!(
            e.to_string().contains(&format!("missing field `{name}`")),
            "{pointer}: {e}"
        );
    }
    let e = Scene::from_json_str("{}").unwrap_err();
    assert!(e.to_string().contains("missing field `wire`"), "{e}");
}

#[test]
fn wrong_type_is_a_parse_error() {
    let mut v = base_json();
    set(&mut v, "/wire/elements", json!(-3));
    let e = Scene::from_json_str(&v.to_string()).unwrap_err();
    assert!(e.line_column().is_some(), "{e}");
    set(&mut v, "/wire/elements", json!(4));
    set(&mut v, "/tube/contact_points", json!("everywhere"));
    let e = Scene::from_json_str(&v.to_string()).unwrap_err();
    assert!(
        e.to_string().contains("unknown variant `everywhere`"),
        "{e}"
    );
}

#[test]
fn missing_file_is_an_io_error() {
    let e = Scene::from_file(std::path::Path::new("/nonexistent/scene.json")).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/scene.json"), "{e}");
}

// ------------------------------------------------------------------------------------------------
// Defaults and derived properties.

#[test]
fn defaults_are_applied() {
    let mut v = base_json();
    remove(&mut v, "/tube/wall_damping");
    let scene = parse(&v);
    assert_eq!(
        scene.tube.as_ref().unwrap().contact_points,
        ContactPointsSpec::NodesAndMidpoints
    );
    let s = scene.validate().unwrap();
    // wire
    assert_eq!(s.wire.anisotropy_p, 0.0);
    assert_eq!(s.wire.ei_y, s.wire.ei);
    assert_eq!(s.wire.ei_z, s.wire.ei);
    assert_eq!(s.wire.precurvature_radius, None);
    assert_eq!(s.wire.proximal_arclength, 0.0);
    assert!(!s.wire.axially_rigid);
    assert_eq!(s.wire.structural_damping, 0.0);
    // default mesh: ceil(L / (0.15 · R_min)) = ceil(0.5712 / 0.045) = 13 equal elements
    assert_eq!(s.wire.element_lengths.len(), 13);
    for l in &s.wire.element_lengths {
        assert!((l - 0.571238898038469 / 13.0).abs() < 1e-15);
    }
    // tube
    let t = s.tube.as_ref().unwrap();
    assert_eq!(t.wall_damping, 0.0);
    assert_eq!(t.contact_points, ContactPoints::NodesAndMidpoints);
    assert_eq!(t.mouth_length, t.inner_radius);
    // contact
    assert_eq!(s.contact.mu, 0.0);
    assert_eq!(s.contact.c_v, 1e3);
    // tip
    assert!(s.tip.spring.is_none());
    assert_eq!(s.tip.mass, 0.0);
    assert_eq!(s.tip.inertia, [0.0; 3]);
    // platform
    assert_eq!(s.platform.a, 0.1);
    assert_eq!(s.platform.b, 0.1);
    assert_eq!(s.platform.origin, nalgebra::Vector3::zeros());
    // gravity
    assert_eq!(s.gravity, nalgebra::Vector3::zeros());
    // solver
    assert_eq!(s.solver.method, Method::Implicit);
    assert_eq!(s.solver.rtol, 1e-4);
    // rtol × the nominal length and speed (1 mm, 0.1 m/s), to rounding.
    assert!((s.solver.atol_position - 1e-7).abs() < 1e-21);
    assert!((s.solver.atol_velocity - 1e-5).abs() < 1e-19);
    assert_eq!(s.solver.initial_step, 1e-5);
    assert_eq!(s.solver.min_step, 1e-12);
    assert_eq!(s.solver.max_step, 1e-2);
    assert_eq!(s.solver.max_newton_iterations, 16);
    assert_eq!(s.solver.max_steps, 10_000_000);
    // inputs
    assert_eq!(s.inputs.translation, Profile::Zero {});
    assert_eq!(s.inputs.rotation, Profile::Zero {});
    assert_eq!(s.inputs.duration, 1.0);
    assert_eq!(s.inputs.output_interval, 1e-3);
    // a spring's initial extension defaults to 0
    set(&mut v, "/tip/spring", json!({"stiffness": 5.0}));
    let s = ok(&v);
    assert_eq!(s.tip.spring.unwrap().initial_extension, 0.0);
}

#[test]
fn default_mesh_without_curvature_uses_ten_elements() {
    // no tube
    let mut v = base_json();
    remove(&mut v, "/tube");
    let s = ok(&v);
    assert!(s.tube.is_none());
    assert_eq!(s.wire.element_lengths.len(), 10);
    // a straight tube, even with an explicit ratio
    let mut v = base_json();
    set(
        &mut v,
        "/tube/segments",
        json!([{ "type": "line", "length": 0.7 }]),
    );
    set(&mut v, "/wire/max_length_ratio", json!(0.05));
    assert_eq!(ok(&v).wire.element_lengths.len(), 10);
}

#[test]
fn default_mesh_follows_max_length_ratio_and_has_at_least_two_elements() {
    let mut v = base_json();
    set(&mut v, "/wire/max_length_ratio", json!(0.1));
    // ceil(0.5712 / 0.03) = 20
    assert_eq!(ok(&v).wire.element_lengths.len(), 20);
    // a short wire in a gentle bend still gets two elements
    set(&mut v, "/wire/length", json!(0.01));
    set(&mut v, "/wire/max_length_ratio", json!(1.0));
    assert_eq!(ok(&v).wire.element_lengths.len(), 2);
    // an exact quotient does not round up: 0.6 / (0.2 · 0.3) = 10
    set(&mut v, "/wire/length", json!(0.6));
    set(&mut v, "/wire/max_length_ratio", json!(0.2));
    assert_eq!(ok(&v).wire.element_lengths.len(), 10);
}

#[test]
fn explicit_meshes_are_used() {
    let mut v = base_json();
    set(&mut v, "/wire/elements", json!(7));
    let s = ok(&v);
    assert_eq!(s.wire.element_lengths.len(), 7);
    let sum: f64 = s.wire.element_lengths.iter().sum();
    assert!((sum - s.wire.length).abs() < 1e-12);

    let mut v = base_json();
    set(&mut v, "/wire/length", json!(0.3));
    set(&mut v, "/wire/element_lengths", json!([0.1, 0.05, 0.15]));
    assert_eq!(ok(&v).wire.element_lengths, vec![0.1, 0.05, 0.15]);
}

#[test]
fn ch4_translation_derived_properties_match_table_4_1() {
    let s = shipped("ch4_translation.json");
    let w = &s.wire;
    assert!(rel(w.radius, 0.25e-3) < 1e-12);
    assert!(rel(w.rho_a, 1.532e-3) < 1e-3, "rho_a = {}", w.rho_a);
    assert!(rel(w.ei, 6.14e-4) < 1e-3, "EI = {}", w.ei);
    assert!(rel(w.gj, 4.85e-4) < 2e-3, "GJ = {}", w.gj);
    // EA = E·A, ρI = ρ·I (Table 2.2's 2.39e-11), ρJ = 2ρI
    assert!(rel(w.ea, 200e9 * PI * 0.25e-3_f64.powi(2)) < 1e-12);
    assert!(rel(w.rho_i, 2.39e-11) < 2e-3, "rho_i = {}", w.rho_i);
    assert!(rel(w.rho_j, 2.0 * w.rho_i) < 1e-15);
    assert!(w.axially_rigid);
    // mesh: one 50 mm element at each end, 10 equal in the arc
    assert_eq!(w.element_lengths.len(), 12);
    assert_eq!(w.element_lengths[0], 0.05);
    assert_eq!(w.element_lengths[11], 0.05);
    for l in &w.element_lengths[1..11] {
        assert!(rel(*l, 0.3 * PI / 20.0) < 1e-12);
    }
    let t = s.tube.as_ref().unwrap();
    assert_eq!(
        (
            t.inner_radius,
            t.transition,
            t.wall_stiffness,
            t.wall_damping
        ),
        (2.0e-3, 0.5e-3, 2.0e4, 10.0)
    );
    assert_eq!(t.contact_points, ContactPoints::NodesAndMidpoints);
    assert_eq!((s.contact.mu, s.contact.c_v), (0.2, 1e3));
    let spring = s.tip.spring.unwrap();
    assert_eq!((spring.stiffness, spring.initial_extension), (120.0, 0.06));
    assert_eq!(
        s.inputs.translation,
        Profile::Sine {
            amplitude: 0.02,
            frequency: 1.0,
            start_time: 0.0
        }
    );
    assert_eq!((s.inputs.duration, s.inputs.output_interval), (3.0, 1e-3));
}

#[test]
fn default_scene_is_ch4_translation() {
    let from_file = Scene::from_file(&scenes_dir().join("ch4_translation.json")).unwrap();
    assert_eq!(Scene::default_scene(), from_file);
}

#[test]
fn ch2_direct_properties_match_table_2_2() {
    let s = shipped("ch2_insertion_arc.json");
    let w = &s.wire;
    assert_eq!((w.rho_a, w.ea, w.ei), (1.53e-3, 39.3e3, 614e-6));
    assert_eq!(w.rho_i, 2.39e-11);
    assert_eq!(w.rho_j, 2.0 * 2.39e-11);
    assert!(rel(w.gj, 79e9 * PI * 0.25e-3_f64.powi(4) / 2.0) < 1e-3);
    assert_eq!(w.element_lengths.len(), 10);
    // The whole wire starts inside the 1.0 m guide straight (§2.3.1: it "ensures that the
    // instrument does not buckle"), its tip at the straight's end.
    assert_eq!(w.proximal_arclength, 0.0);
    let t = s.tube.as_ref().unwrap();
    assert!((t.centerline.length() - (1.0 + 0.25 * PI + 0.1)).abs() < 1e-12);
    assert_eq!(t.contact_points, ContactPoints::Nodes);
    assert_eq!((t.wall_stiffness, t.wall_damping), (1.0e3, 0.5));
    assert_eq!((s.contact.mu, s.contact.c_v), (0.0, 1e4));
}

#[test]
fn ch5_properties_match_tables_5_1_and_5_2() {
    let s = shipped("ch5_combined.json");
    let w = &s.wire;
    assert_eq!((w.rho_a, w.ei, w.gj), (3.92e-3, 4.02e-3, 3.18e-3));
    assert!(rel(w.ea, 200e9 * PI * 0.4e-3_f64.powi(2)) < 1e-12);
    assert_eq!(w.element_lengths.len(), 16);
    assert_eq!(s.tip.mass, 0.1);
    assert_eq!(s.tip.inertia, [1.36e-5, 17.47e-5, 17.67e-5]);
    let spring = s.tip.spring.unwrap();
    assert_eq!(
        (spring.stiffness, spring.initial_extension),
        (198.3, 0.0125)
    );
    assert_eq!((s.contact.mu, s.contact.c_v), (0.157, 2e3));
    assert_eq!(s.inputs.duration, 6.0);
}

#[test]
fn direct_properties_default_rotational_inertia_to_a_solid_section() {
    let mut v = base_json();
    set(&mut v, "/wire", direct_wire_json());
    let s = ok(&v);
    let r: f64 = 0.25e-3;
    assert!(rel(s.wire.rho_i, 1.53e-3 * r * r / 4.0) < 1e-15);
    assert!(rel(s.wire.rho_j, 2.0 * s.wire.rho_i) < 1e-15);
    // Table 2.2 lists 2.39e-11: the solid-section default agrees
    assert!(rel(s.wire.rho_i, 2.39e-11) < 2e-3);
}

#[test]
fn anisotropy_splits_the_bending_stiffness() {
    let mut v = base_json();
    set(&mut v, "/wire/anisotropy_p", json!(0.3));
    let s = ok(&v);
    assert!(rel(s.wire.ei_y, 1.3 * s.wire.ei) < 1e-15);
    assert!(rel(s.wire.ei_z, 0.7 * s.wire.ei) < 1e-15);
    assert_eq!(s.wire.anisotropy_p, 0.3);
}

#[test]
fn scenes_round_trip_through_serialization() {
    let scene = Scene::default_scene();
    let text = serde_json::to_string(&scene).unwrap();
    assert_eq!(Scene::from_json_str(&text).unwrap(), scene);
}

// ------------------------------------------------------------------------------------------------
// Wire rules.

#[test]
fn wire_diameter_must_be_positive() {
    expect_json_invalid(
        "/wire/diameter",
        json!(-0.5),
        "wire.diameter",
        &["wire.diameter must be > 0 (got -0.5)"],
    );
}

#[test]
fn wire_length_must_be_positive() {
    expect_json_invalid("/wire/length", json!(0.0), "wire.length", &["> 0", "got 0"]);
}

#[test]
fn material_constants_must_be_positive() {
    for (key, field) in [
        ("E", "wire.E"),
        ("G", "wire.G"),
        ("density", "wire.density"),
    ] {
        expect_json_invalid(
            &format!("/wire/{key}"),
            json!(-1.0),
            field,
            &["> 0", "got -1"],
        );
    }
}

#[test]
fn direct_properties_must_be_positive() {
    for key in [
        "EA",
        "EI",
        "GJ",
        "mass_per_length",
        "rotational_inertia_per_length",
    ] {
        let mut v = base_json();
        set(&mut v, "/wire", direct_wire_json());
        set(&mut v, &format!("/wire/{key}"), json!(0.0));
        expect_invalid(&parse(&v), &format!("wire.{key}"), &["> 0", "got 0"]);
    }
}

#[test]
fn stiffness_must_be_finite() {
    let mut s = base_scene();
    s.wire.youngs_modulus = Some(f64::INFINITY);
    expect_invalid(&s, "wire.E", &["must be finite", "got inf"]);
    let mut s = base_scene();
    s.wire.density = Some(f64::NAN);
    expect_invalid(&s, "wire.density", &["must be finite", "got NaN"]);
}

#[test]
fn material_set_must_be_complete() {
    let mut v = base_json();
    remove(&mut v, "/wire/G");
    expect_invalid(
        &parse(&v),
        "wire.G",
        &["required", "wire.E", "wire.density"],
    );
}

#[test]
fn direct_set_must_be_complete() {
    let mut v = base_json();
    set(&mut v, "/wire", direct_wire_json());
    remove(&mut v, "/wire/GJ");
    expect_invalid(
        &parse(&v),
        "wire.GJ",
        &["required", "wire.EA", "wire.mass_per_length"],
    );
}

#[test]
fn some_stiffness_set_is_required() {
    let mut v = base_json();
    set(&mut v, "/wire", json!({"diameter": 0.5e-3, "length": 1.0}));
    expect_invalid(&parse(&v), "wire", &["material", "direct", "EA", "density"]);
}

#[test]
fn material_and_direct_sets_do_not_mix() {
    expect_json_invalid(
        "/wire/EI",
        json!(6e-4),
        "wire.EI",
        &["cannot be combined", "not both"],
    );
    expect_json_invalid(
        "/wire/rotational_inertia_per_length",
        json!(2e-11),
        "wire.rotational_inertia_per_length",
        &["cannot be combined"],
    );
}

#[test]
fn anisotropy_must_be_below_one() {
    expect_json_invalid(
        "/wire/anisotropy_p",
        json!(1.0),
        "wire.anisotropy_p",
        &["|p| < 1", "got 1"],
    );
    expect_json_invalid(
        "/wire/anisotropy_p",
        json!(-1.5),
        "wire.anisotropy_p",
        &["|p| < 1", "got -1.5"],
    );
    let mut v = base_json();
    set(&mut v, "/wire/anisotropy_p", json!(-0.99));
    ok(&v);
}

#[test]
fn precurvature_radius_must_be_positive() {
    expect_json_invalid(
        "/wire/precurvature_radius",
        json!(0.0),
        "wire.precurvature_radius",
        &["> 0", "got 0"],
    );
    let mut v = base_json();
    set(&mut v, "/wire/precurvature_radius", json!(0.3));
    assert_eq!(ok(&v).wire.precurvature_radius, Some(0.3));
}

#[test]
fn proximal_arclength_must_be_finite_and_may_be_negative() {
    let mut v = base_json();
    set(&mut v, "/wire/proximal_arclength", json!(-0.95));
    assert_eq!(ok(&v).wire.proximal_arclength, -0.95);
    let mut s = base_scene();
    s.wire.proximal_arclength = f64::NAN;
    expect_invalid(&s, "wire.proximal_arclength", &["must be finite", "NaN"]);
}

#[test]
fn structural_damping_must_be_non_negative() {
    expect_json_invalid(
        "/wire/structural_damping",
        json!(-1e-3),
        "wire.structural_damping",
        &[">= 0", "got -0.001"],
    );
}

#[test]
fn elements_must_be_at_least_one() {
    expect_json_invalid(
        "/wire/elements",
        json!(0),
        "wire.elements",
        &[">= 1", "got 0"],
    );
}

#[test]
fn elements_and_element_lengths_are_exclusive() {
    let mut v = base_json();
    set(&mut v, "/wire/elements", json!(2));
    set(
        &mut v,
        "/wire/element_lengths",
        json!([0.3, 0.271238898038469]),
    );
    expect_invalid(
        &parse(&v),
        "wire.element_lengths",
        &["cannot be combined", "wire.elements"],
    );
}

#[test]
fn element_lengths_must_be_positive() {
    let mut v = base_json();
    set(&mut v, "/wire/length", json!(0.3));
    set(&mut v, "/wire/element_lengths", json!([0.2, -0.1, 0.2]));
    expect_invalid(&parse(&v), "wire.element_lengths[1]", &["> 0", "got -0.1"]);
}

#[test]
fn element_lengths_must_not_be_empty() {
    expect_json_invalid(
        "/wire/element_lengths",
        json!([]),
        "wire.element_lengths",
        &["empty"],
    );
}

#[test]
fn element_lengths_must_sum_to_length() {
    let mut v = base_json();
    set(&mut v, "/wire/length", json!(0.3));
    set(
        &mut v,
        "/wire/element_lengths",
        json!([0.1, 0.1, 0.1000001]),
    );
    expect_invalid(
        &parse(&v),
        "wire.element_lengths",
        &["sum to wire.length", "0.3", "1e-9", "0.3000001"],
    );
    // within 1e-9 m is accepted
    set(
        &mut v,
        "/wire/element_lengths",
        json!([0.1, 0.1, 0.1000000005]),
    );
    ok(&v);
}

#[test]
fn max_length_ratio_must_be_in_zero_one() {
    for bad in [0.0, -0.1, 1.5] {
        expect_json_invalid(
            "/wire/max_length_ratio",
            json!(bad),
            "wire.max_length_ratio",
            &["(0, 1]", &format!("got {bad}")],
        );
    }
}

#[test]
fn explicit_mesh_must_respect_an_explicit_max_length_ratio() {
    // 4 elements of 0.143 m in an R = 0.3 m bend: l_e/R = 0.476 > 0.15
    let mut v = base_json();
    set(&mut v, "/wire/elements", json!(4));
    set(&mut v, "/wire/max_length_ratio", json!(0.15));
    expect_invalid(&parse(&v), "wire.elements", &["l_e/R_min", "0.476", "0.15"]);
    // the same for explicit lengths
    let mut v = base_json();
    set(&mut v, "/wire/length", json!(0.3));
    set(&mut v, "/wire/element_lengths", json!([0.25, 0.05]));
    set(&mut v, "/wire/max_length_ratio", json!(0.5));
    expect_invalid(&parse(&v), "wire.element_lengths", &["l_e/R_min", "0.8333"]);
    // and a fine enough mesh passes
    set(&mut v, "/wire/element_lengths", json!([0.15, 0.15]));
    ok(&v);
    // without an explicit ratio an explicit mesh is not checked (the thesis' meshes exceed 0.15)
    let mut v = base_json();
    set(&mut v, "/wire/elements", json!(4));
    ok(&v);
}

#[test]
fn the_element_count_is_bounded() {
    expect_json_invalid(
        "/wire/elements",
        json!(200_000),
        "wire.elements",
        &["limit"],
    );
    expect_json_invalid(
        "/wire/max_length_ratio",
        json!(1e-9),
        "wire.max_length_ratio",
        &["limit"],
    );
}

// ------------------------------------------------------------------------------------------------
// Tube rules.

#[test]
fn tube_inner_radius_must_be_positive() {
    expect_json_invalid(
        "/tube/inner_radius",
        json!(0.0),
        "tube.inner_radius",
        &["> 0", "got 0"],
    );
}

#[test]
fn tube_transition_must_be_positive() {
    expect_json_invalid(
        "/tube/transition",
        json!(-1e-4),
        "tube.transition",
        &["> 0", "got -0.0001"],
    );
}

#[test]
fn tube_wall_stiffness_must_be_positive() {
    expect_json_invalid(
        "/tube/wall_stiffness",
        json!(0.0),
        "tube.wall_stiffness",
        &["> 0"],
    );
}

#[test]
fn tube_wall_damping_must_be_non_negative() {
    expect_json_invalid(
        "/tube/wall_damping",
        json!(-1.0),
        "tube.wall_damping",
        &[">= 0", "got -1"],
    );
    let mut v = base_json();
    set(&mut v, "/tube/wall_damping", json!(0.0));
    ok(&v);
}

#[test]
fn tube_mouth_length_must_be_non_negative_and_fit_twice_in_the_tube() {
    expect_json_invalid(
        "/tube/mouth_length",
        json!(-1e-3),
        "tube.mouth_length",
        &[">= 0", "got -0.001"],
    );
    expect_json_invalid(
        "/tube/mouth_length",
        json!(0.4),
        "tube.mouth_length",
        &["shorter than the tube"],
    );
    let mut v = base_json();
    set(&mut v, "/tube/mouth_length", json!(0.0));
    assert_eq!(ok(&v).tube.unwrap().mouth_length, 0.0);
}

#[test]
fn wire_must_be_thinner_than_the_tube() {
    expect_json_invalid(
        "/wire/diameter",
        json!(4.2e-3),
        "wire.diameter",
        &["wire radius 2.1 mm must be smaller than tube.inner_radius 2.0 mm"],
    );
    // equal is an error too
    expect_json_invalid(
        "/wire/diameter",
        json!(4.0e-3),
        "wire.diameter",
        &["2.0 mm must be smaller"],
    );
}

#[test]
fn tube_segments_must_not_be_empty() {
    expect_json_invalid(
        "/tube/segments",
        json!([]),
        "tube.segments",
        &["must not be empty"],
    );
}

#[test]
fn centerline_errors_name_their_segment() {
    let mut v = base_json();
    set(
        &mut v,
        "/tube/segments/1",
        json!({ "type": "line", "length": -0.2 }),
    );
    let e = validate_json(&v).unwrap_err();
    assert_eq!(e.field(), Some("tube.segments[1]"), "{e}");
    assert!(e.to_string().starts_with("tube.segments[1]"), "{e}");
}

#[test]
fn centerline_tangent_discontinuity_is_reported() {
    // a Bézier whose first control point is not at the end of the entry line
    let mut v = base_json();
    set(
        &mut v,
        "/tube/segments",
        json!([
            { "type": "line", "length": 0.05 },
            { "type": "bezier", "control_points": [[0.0, 0.0, 0.0], [0.6, 0.0, 0.0], [0.0, -0.4, 0.0], [0.6, -0.4, 0.0]] }
        ]),
    );
    let e = validate_json(&v).unwrap_err();
    assert_eq!(e.field(), Some("tube.segments[1]"), "{e}");
}

#[test]
fn radius_of_curvature_must_exceed_the_outer_contact_radius() {
    let mut v = base_json();
    set(&mut v, "/tube/segments/1/radius", json!(2.4e-3));
    expect_invalid(
        &parse(&v),
        "tube.segments[1]",
        &[
            "radius of curvature",
            "2.4 mm",
            "r_b",
            "2.5 mm",
            "not unique",
        ],
    );
    // a Bézier with a kink-like turn: reported on its own index
    let mut v = base_json();
    set(
        &mut v,
        "/tube/segments",
        json!([
            { "type": "line", "length": 0.05 },
            { "type": "bezier", "control_points": [[0.05, 0.0, 0.0], [0.051, 0.0, 0.0], [0.05, -0.001, 0.0], [0.051, -0.001, 0.0]] }
        ]),
    );
    expect_invalid(
        &parse(&v),
        "tube.segments[1]",
        &["radius of curvature", "r_b = "],
    );
}

#[test]
fn the_thesis_bezier_tube_is_accepted() {
    let s = shipped("ch2_insertion_bezier.json");
    let c = &s.tube.as_ref().unwrap().centerline;
    let r = c.min_radius_of_curvature();
    assert!(r > 0.1 && r < 0.12, "R_min = {r}");
}

// ------------------------------------------------------------------------------------------------
// Contact, tip, platform, gravity.

#[test]
fn friction_coefficient_must_be_non_negative() {
    expect_json_invalid(
        "/contact/mu",
        json!(-0.2),
        "contact.mu",
        &[">= 0", "got -0.2"],
    );
}

/// Guards `contact.friction: "coulomb"`: c_v from the velocity tolerance, the tighter Newton
/// tolerance, and `fidelity.quasi_static: "auto"` resolved to off; the regularised law untouched.
#[test]
fn coulomb_friction_takes_c_v_and_newton_tolerance_from_the_velocity_tolerance() {
    let mut v = base_json();
    set(&mut v, "/contact", json!({ "mu": 0.2, "c_v": 50.0 }));
    set(&mut v, "/solver/atol_velocity", json!(2e-5));
    let reg = ok(&v);
    assert_eq!(reg.contact.friction, Friction::Regularised);
    assert_eq!(reg.contact.c_v, 50.0);
    assert_eq!(reg.solver.newton_tolerance, DEFAULT_NEWTON_TOLERANCE);
    assert_eq!(reg.fidelity.quasi_static, Switch::Auto);
    set(&mut v, "/contact/friction", json!("coulomb"));
    let cou = ok(&v);
    assert_eq!(cou.contact.friction, Friction::Coulomb);
    assert!((cou.contact.c_v - 3.0 / 2e-5).abs() < 1e-9 * cou.contact.c_v);
    assert!((cou.solver.newton_tolerance - 0.01 * DEFAULT_NEWTON_TOLERANCE).abs() < 1e-15);
    assert_eq!(cou.fidelity.quasi_static, Switch::Off);
    assert_eq!(cou.contact.mu, 0.2);
}

/// Guards the Newton iteration cap: 8 by default, 16 under `contact.friction: "coulomb"` where the
/// scene gives none, and the scene's own value under either law.
#[test]
fn newton_iterations_default_to_16_with_either_friction_law_and_given_ones_stay() {
    let mut v = base_json();
    set(&mut v, "/contact", json!({ "mu": 0.2 }));
    assert_eq!(ok(&v).solver.max_newton_iterations, 16);
    set(&mut v, "/contact/friction", json!("coulomb"));
    assert_eq!(ok(&v).solver.max_newton_iterations, 16);
    set(&mut v, "/solver/max_newton_iterations", json!(5));
    assert_eq!(ok(&v).solver.max_newton_iterations, 5);
    set(&mut v, "/contact/friction", json!("regularised"));
    assert_eq!(ok(&v).solver.max_newton_iterations, 5);
}

#[test]
fn coulomb_friction_needs_the_line_search_stages_and_a_dynamic_run() {
    for (pointer, value, what) in [
        (
            "/solver/method",
            json!("explicit"),
            "solver.method \"explicit\"",
        ),
        (
            "/solver/stage_solver",
            json!("trust_region"),
            "solver.stage_solver \"trust_region\"",
        ),
        (
            "/fidelity/quasi_static",
            json!("on"),
            "fidelity.quasi_static \"on\"",
        ),
    ] {
        let mut v = base_json();
        set(&mut v, "/contact/friction", json!("coulomb"));
        set(&mut v, pointer, value);
        expect_invalid(&parse(&v), "contact.friction", &[what, "line_search"]);
    }
}

#[test]
fn unknown_friction_law_is_rejected() {
    let mut v = base_json();
    set(&mut v, "/contact/friction", json!("exact"));
    let e = Scene::from_json_str(&v.to_string()).expect_err("unknown law");
    let msg = e.to_string();
    assert!(
        msg.contains("regularised") && msg.contains("coulomb"),
        "{msg}"
    );
}

#[test]
fn velocity_coefficient_must_be_positive() {
    expect_json_invalid("/contact/c_v", json!(0.0), "contact.c_v", &["> 0", "got 0"]);
}

#[test]
fn tip_spring_stiffness_must_be_positive() {
    expect_json_invalid(
        "/tip/spring",
        json!({"stiffness": -120.0, "initial_extension": 0.06}),
        "tip.spring.stiffness",
        &["> 0", "got -120"],
    );
}

#[test]
fn tip_spring_extension_must_be_finite() {
    let mut s = base_scene();
    s.tip.spring = Some(TipSpringSpec {
        stiffness: 120.0,
        initial_extension: f64::NAN,
    });
    expect_invalid(&s, "tip.spring.initial_extension", &["must be finite"]);
    // negative extension (compression) is allowed
    let mut v = base_json();
    set(
        &mut v,
        "/tip/spring",
        json!({"stiffness": 120.0, "initial_extension": -0.01}),
    );
    ok(&v);
}

#[test]
fn tip_mass_must_be_non_negative() {
    expect_json_invalid("/tip/mass", json!(-0.1), "tip.mass", &[">= 0", "got -0.1"]);
}

#[test]
fn tip_inertia_must_be_non_negative() {
    expect_json_invalid(
        "/tip/inertia",
        json!([1e-5, -1e-5, 1e-5]),
        "tip.inertia[1]",
        &[">= 0", "got -0.00001"],
    );
}

#[test]
fn platform_dimensions_must_be_non_zero() {
    expect_json_invalid(
        "/platform/a",
        json!(0.0),
        "platform.a",
        &["non-zero", "Eq. 3.2", "singular"],
    );
    expect_json_invalid(
        "/platform/b",
        json!(0.0),
        "platform.b",
        &["non-zero", "singular"],
    );
    // negative dimensions are fine (A stays invertible)
    let mut v = base_json();
    set(&mut v, "/platform/a", json!(-0.05));
    ok(&v);
}

#[test]
fn vectors_must_be_finite() {
    let mut s = base_scene();
    s.platform.origin[2] = f64::INFINITY;
    expect_invalid(&s, "platform.origin[2]", &["must be finite"]);
    let mut s = base_scene();
    s.gravity[1] = f64::NAN;
    expect_invalid(&s, "gravity[1]", &["must be finite"]);
    let mut s = base_scene();
    s.platform.b = f64::NAN;
    expect_invalid(&s, "platform.b", &["must be finite"]);
    let mut v = base_json();
    set(&mut v, "/gravity", json!([0.0, 0.0, -9.81]));
    assert_eq!(ok(&v).gravity.z, -9.81);
}

// ------------------------------------------------------------------------------------------------
// Solver.

#[test]
fn rtol_must_be_between_zero_and_one() {
    for bad in [0.0, 1.0] {
        expect_json_invalid(
            "/solver/rtol",
            json!(bad),
            "solver.rtol",
            &["0 < rtol < 1", &format!("got {bad}")],
        );
    }
}

/// Guards the absolute tolerances' defaults: absent, they follow rtol (rtol × 1 mm and
/// rtol × 0.1 m/s, so that the FMI master's one tolerance sets the whole error test) down to a
/// floor; given, they stay as given whatever rtol is.
#[test]
fn absent_absolute_tolerances_follow_rtol_and_given_ones_stay() {
    let mut v = base_json();
    set(&mut v, "/solver/rtol", json!(1e-2));
    let s = ok(&v).solver;
    assert!(
        (s.atol_position - 1e-5).abs() < 1e-19,
        "{}",
        s.atol_position
    );
    assert!(
        (s.atol_velocity - 1e-3).abs() < 1e-17,
        "{}",
        s.atol_velocity
    );
    // Down to the floor of rtol 1e-6 (1e-9 m, 1e-7 m/s): a master's tolerance near the
    // round-off does not make the absolute test that tight.
    set(&mut v, "/solver/rtol", json!(1e-10));
    let s = ok(&v).solver;
    assert_eq!((s.atol_position, s.atol_velocity), (1e-9, 1e-7));
    set(&mut v, "/solver/atol_position", json!(2e-7));
    set(&mut v, "/solver/atol_velocity", json!(3e-5));
    let s = ok(&v).solver;
    assert_eq!((s.atol_position, s.atol_velocity), (2e-7, 3e-5));
}

#[test]
fn absolute_tolerances_must_be_positive() {
    expect_json_invalid(
        "/solver/atol_position",
        json!(0.0),
        "solver.atol_position",
        &["> 0"],
    );
    expect_json_invalid(
        "/solver/atol_velocity",
        json!(-1e-5),
        "solver.atol_velocity",
        &["> 0"],
    );
}

#[test]
fn steps_must_be_ordered() {
    expect_json_invalid("/solver/min_step", json!(0.0), "solver.min_step", &["> 0"]);
    expect_json_invalid(
        "/solver/min_step",
        json!(1e-4),
        "solver.min_step",
        &["<= solver.initial_step", "0.0001", "0.00001"],
    );
    expect_json_invalid(
        "/solver/initial_step",
        json!(0.1),
        "solver.initial_step",
        &["<= solver.max_step", "0.1", "0.01"],
    );
    // equality is allowed
    let mut v = base_json();
    set(
        &mut v,
        "/solver",
        json!({"min_step": 1e-3, "initial_step": 1e-3, "max_step": 1e-3}),
    );
    ok(&v);
}

#[test]
fn newton_iterations_must_be_at_least_one() {
    expect_json_invalid(
        "/solver/max_newton_iterations",
        json!(0),
        "solver.max_newton_iterations",
        &[">= 1", "got 0"],
    );
}

#[test]
fn max_steps_must_be_at_least_one() {
    expect_json_invalid(
        "/solver/max_steps",
        json!(0),
        "solver.max_steps",
        &[">= 1", "got 0"],
    );
}

#[test]
fn explicit_method_is_accepted() {
    let mut v = base_json();
    set(&mut v, "/solver/method", json!("explicit"));
    assert_eq!(ok(&v).solver.method, Method::Explicit);
}

// ------------------------------------------------------------------------------------------------
// Inputs.

#[test]
fn duration_must_be_positive() {
    expect_json_invalid(
        "/inputs/duration",
        json!(0.0),
        "inputs.duration",
        &["> 0", "got 0"],
    );
}

#[test]
fn output_interval_must_be_positive() {
    expect_json_invalid(
        "/inputs/output_interval",
        json!(-1e-3),
        "inputs.output_interval",
        &["> 0"],
    );
}

#[test]
fn sine_frequency_must_be_positive() {
    expect_json_invalid(
        "/inputs/translation",
        json!({"type": "sine", "amplitude": 0.02, "frequency": 0.0}),
        "inputs.translation.frequency",
        &["> 0", "got 0"],
    );
}

#[test]
fn cosine_offset_frequency_must_be_positive() {
    expect_json_invalid(
        "/inputs/rotation",
        json!({"type": "cosine_offset", "amplitude": std::f64::consts::TAU, "frequency": -1.0, "start_time": 1.75}),
        "inputs.rotation.frequency",
        &["> 0", "got -1"],
    );
}

#[test]
fn insertion_parameters_are_checked() {
    let ins = |d: f64, v: f64, a: f64| json!({"type": "insertion", "distance": d, "speed": v, "acceleration": a});
    expect_json_invalid(
        "/inputs/translation",
        ins(0.9, 0.0, 0.01),
        "inputs.translation.speed",
        &["> 0"],
    );
    expect_json_invalid(
        "/inputs/translation",
        ins(0.9, 0.01, -0.01),
        "inputs.translation.acceleration",
        &["> 0"],
    );
    expect_json_invalid(
        "/inputs/translation",
        ins(-0.1, 0.01, 0.01),
        "inputs.translation.distance",
        &[">= 0", "got -0.1"],
    );
    let mut v = base_json();
    set(&mut v, "/inputs/translation", ins(0.0, 0.01, 0.01));
    ok(&v);
}

#[test]
fn constant_speed_reversal_period_must_be_non_negative() {
    expect_json_invalid(
        "/inputs/translation",
        json!({"type": "constant_speed", "speed": 0.005, "reversal_period": -1.0}),
        "inputs.translation.reversal_period",
        &[">= 0"],
    );
}

#[test]
fn profile_parameters_must_be_finite_and_sums_are_checked_term_by_term() {
    let mut s = base_scene();
    s.inputs.rotation = Profile::Sum {
        terms: vec![
            Profile::Zero {},
            Profile::Sine {
                amplitude: f64::NAN,
                frequency: 1.0,
                start_time: 0.0,
            },
        ],
    };
    expect_invalid(
        &s,
        "inputs.rotation.terms[1].amplitude",
        &["must be finite"],
    );
    let mut s = base_scene();
    s.inputs.translation = Profile::ConstantSpeed {
        speed: 0.005,
        reversal_period: 1.0,
        start_time: f64::INFINITY,
    };
    expect_invalid(&s, "inputs.translation.start_time", &["must be finite"]);
}

// ------------------------------------------------------------------------------------------------
// Contact points and the enum spellings.

#[test]
fn contact_points_nodes_is_accepted() {
    let mut v = base_json();
    set(&mut v, "/tube/contact_points", json!("nodes"));
    assert_eq!(ok(&v).tube.unwrap().contact_points, ContactPoints::Nodes);
}

#[test]
fn segments_pass_through_unchanged() {
    let scene = base_scene();
    let segs = &scene.tube.as_ref().unwrap().segments;
    assert_eq!(segs[0], SegmentSpec::Line { length: 0.05 });
    let s = scene.validate().unwrap();
    let len = s.tube.unwrap().centerline.length();
    assert!(rel(len, 0.15 + 0.3 * PI / 2.0) < 1e-9, "length {len}");
}

// ------------------------------------------------------------------------------------------------
// Documentation.

/// The ```json blocks of docs/scene.md.
fn doc_examples() -> Vec<String> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/scene.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, "```json") => current = Some(String::new()),
            (Some(_), "```") => blocks.push(current.take().unwrap()),
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    blocks
}

#[test]
fn documented_examples_validate() {
    let blocks = doc_examples();
    assert_eq!(
        blocks.len(),
        2,
        "expected the complete and the minimal example"
    );
    for b in &blocks {
        let scene =
            Scene::from_json_str_named(b, "docs/scene.md").unwrap_or_else(|e| panic!("{e}"));
        scene.validate().unwrap_or_else(|e| panic!("{e}"));
    }
    // The complete example is the default scene with every default written out.
    let mut complete = Scene::from_json_str(&blocks[0]).unwrap();
    let default = Scene::default_scene();
    complete.description = default.description.clone();
    assert_eq!(complete, default);
    // The minimal example: a free wire with the default mesh of 10 elements.
    let minimal = Scene::from_json_str(&blocks[1])
        .unwrap()
        .validate()
        .unwrap();
    assert!(minimal.tube.is_none());
    assert_eq!(minimal.wire.element_lengths.len(), 10);
    assert_eq!(minimal.gravity.z, -9.81);
}

#[test]
fn proximal_end_must_be_on_the_straight_entry() {
    let mut s = Scene::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/ch4_translation.json"),
    )
    .unwrap();
    s.wire.proximal_arclength = 0.1; // inside the arc (entry straight is 0.05 m)
    let e = s.validate().unwrap_err();
    assert_eq!(e.field(), Some("wire.proximal_arclength"));
    assert!(
        e.to_string()
            .contains("first straight segment (s <= 0.05 m)"),
        "{e}"
    );
    s.wire.proximal_arclength = 0.05;
    assert!(s.validate().is_ok());
}

/// Line contact: the number of Gauss points is checked, and it is an error where it does not
/// apply.
#[test]
fn line_contact_quadrature_points_are_validated() {
    use instrument_in_tube::scene::ContactPoints;
    let mut v = base_json();
    set(&mut v, "/tube/contact_points", json!("line"));
    let s = ok(&v);
    assert_eq!(
        s.tube.as_ref().unwrap().contact_points,
        ContactPoints::Line {
            points_per_element: 4
        }
    );
    let mut bad = v.clone();
    set(&mut bad, "/tube/quadrature_points", json!(7));
    expect_invalid(&parse(&bad), "tube.quadrature_points", &["1..=6", "7"]);
    expect_json_invalid(
        "/tube/quadrature_points",
        json!(3),
        "tube.quadrature_points",
        &["line"],
    );
}
