//! Rejected calls leave the instance as it was (as the Reference FMUs do): a fixed parameter set
//! after initialisation, a NaN input, a wrong communication point, a call in the wrong state, an
//! Enumeration value that is not an item, and a batch with one bad value each return fmi2Error
//! with a message, and the run goes on bit for bit as if the call had not been made. A Discard
//! leaves the instance at its last good point, from where fmi2SetFMUstate restarts it. A reduction
//! set `on` that cannot apply is an error at fmi2ExitInitializationMode that names the condition,
//! and the instance stays in initialization mode to be corrected.

use fmi_sys::fmi2::*;
use instrument_in_tube::fmi::model_description::GUID;
use instrument_in_tube::fmi::variables as vars;
use instrument_in_tube::fmi::*;
use std::ffi::CString;
use std::path::Path;
use std::ptr::null_mut;

mod common;
use common::{instantiate_logging, messages, quick_discard_scene};

fn set_real(c: fmi2Component, vr: u32, v: f64) -> fmi2Status {
    unsafe { fmi2SetReal(c, &vr, 1, &v) }
}

fn set_int(c: fmi2Component, vr: u32, v: i32) -> fmi2Status {
    unsafe { fmi2SetInteger(c, &vr, 1, &v) }
}

fn get(c: fmi2Component, vr: u32) -> f64 {
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut v) }, fmi2Status_fmi2OK);
    v
}

fn enter(c: fmi2Component, scene: Option<&str>) {
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        if let Some(s) = scene {
            let s = CString::new(s).unwrap();
            let p = s.as_ptr();
            assert_eq!(
                fmi2SetString(c, &vars::VR_SCENE_FILE, 1, &p),
                fmi2Status_fmi2OK
            );
        }
    }
}

fn ready(name: &str) -> fmi2Component {
    ready_with(name, None)
}

fn ready_with(name: &str, scene: Option<&str>) -> fmi2Component {
    let c = instantiate_logging(name, GUID, true);
    enter(c, scene);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2Status_fmi2OK);
    c
}

/// Step k of a 20 mm, 1 Hz sine at 1 ms; returns (x_out, F_in).
fn step(c: fmi2Component, k: usize) -> (f64, f64) {
    let t = k as f64 * 1e-3;
    assert_eq!(
        set_real(
            c,
            vars::VR_X_IN,
            0.02 * (2.0 * std::f64::consts::PI * t).sin()
        ),
        fmi2Status_fmi2OK
    );
    assert_eq!(
        unsafe { fmi2DoStep(c, t, 1e-3, 1) },
        fmi2Status_fmi2OK,
        "step {k}"
    );
    (get(c, vars::VR_X_OUT), get(c, vars::VR_F_IN))
}

fn logged(name: &str, what: &str) -> bool {
    messages(name).iter().any(|m| m.contains(what))
}

#[test]
fn rejected_calls_leave_the_instance_as_it_was() {
    let reference = ready("reference");
    let c = ready("rejected");
    let mut same = Vec::new();
    for k in 0..40 {
        let a = step(reference, k);
        if k == 10 {
            let x_before = get(c, vars::VR_X_IN);
            unsafe {
                // A fixed parameter after initialisation.
                assert_eq!(set_real(c, vars::VR_MU, 0.5), fmi2Status_fmi2Error);
                assert_eq!(set_int(c, vars::VR_QUASI_STATIC, 2), fmi2Status_fmi2Error);
                // A NaN input, and a batch whose second value is NaN: neither value is taken.
                assert_eq!(set_real(c, vars::VR_X_IN, f64::NAN), fmi2Status_fmi2Error);
                let vrs = [vars::VR_X_IN, vars::VR_THETA_IN];
                let vals = [0.5, f64::NAN];
                assert_eq!(
                    fmi2SetReal(c, vrs.as_ptr(), 2, vals.as_ptr()),
                    fmi2Status_fmi2Error
                );
                assert_eq!(get(c, vars::VR_X_IN), x_before);
                // A wrong communication point and a non-positive step.
                assert_eq!(fmi2DoStep(c, 0.5, 1e-3, 1), fmi2Status_fmi2Error);
                assert_eq!(fmi2DoStep(c, 0.01, 0.0, 1), fmi2Status_fmi2Error);
                // A call in the wrong state (the scene file only before initialisation).
                let s = CString::new("ch4_rotation.json").unwrap();
                let p = s.as_ptr();
                assert_eq!(
                    fmi2SetString(c, &vars::VR_SCENE_FILE, 1, &p),
                    fmi2Status_fmi2Error
                );
                assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2Error);
                // An unknown value reference.
                assert_eq!(set_real(c, 9999, 1.0), fmi2Status_fmi2Error);
            }
        }
        same.push(a == step(c, k));
    }
    assert!(same.iter().all(|&s| s), "the runs differ: {same:?}");
    for what in [
        "fmi2SetReal: parameter mu is fixed",
        "fmi2SetInteger: parameter quasi_static is fixed",
        "x_in = NaN is not finite",
        "theta_in = NaN is not finite",
        "does not match the instance's time",
        "communication step size 0 must be > 0",
        "fmi2SetString: must not be called in state stepComplete",
        "fmi2ExitInitializationMode: must not be called in state stepComplete",
        "unknown Real value reference 9999",
    ] {
        assert!(
            logged("rejected", what),
            "no message {what:?}: {:?}",
            messages("rejected")
        );
    }
    unsafe {
        fmi2FreeInstance(reference);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_bad_enumeration_value_names_the_items_and_changes_nothing() {
    let c = instantiate_logging("enum", GUID, true);
    enter(c, None);
    assert_eq!(set_int(c, vars::VR_PLANAR, 7), fmi2Status_fmi2Error);
    assert!(logged(
        "enum",
        "planar = 7 is not an item of Fidelity: 1 (auto), 2 (on), 3 (off)"
    ));
    assert_eq!(
        set_int(c, vars::VR_INPUT_INTERPOLATION, 0),
        fmi2Status_fmi2Error
    );
    assert_eq!(
        set_real(c, vars::VR_INPUT_SMOOTHING, 0.0),
        fmi2Status_fmi2Error
    );
    let mut v = 0;
    assert_eq!(
        unsafe { fmi2GetInteger(c, &vars::VR_PLANAR, 1, &mut v) },
        fmi2Status_fmi2OK
    );
    assert_eq!(v, vars::FIDELITY_AUTO);
    assert_eq!(
        set_int(c, vars::VR_PLANAR, vars::FIDELITY_OFF),
        fmi2Status_fmi2OK
    );
    assert_eq!(
        unsafe { fmi2GetInteger(c, &vars::VR_PLANAR, 1, &mut v) },
        fmi2Status_fmi2OK
    );
    assert_eq!(v, vars::FIDELITY_OFF);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2Status_fmi2OK);
    unsafe { fmi2FreeInstance(c) };
}

/// Writes `base` (a file of `scenes/`) edited by `edit` to a temporary directory, enters
/// initialization with it in instance `name`, sets the fidelity `vr` to `on` and checks that
/// fmi2ExitInitializationMode refuses it with a message containing `message`. Returns the instance
/// (still in initialization mode) and the directory to remove.
fn on_refused_at_initialisation(
    name: &str,
    base: &str,
    edit: impl FnOnce(&mut serde_json::Value),
    vr: u32,
    message: &str,
) -> (fmi2Component, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("iit_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join(base);
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(base),
    )
    .unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut json);
    std::fs::write(&scene, json.to_string()).unwrap();
    let c = instantiate_logging(name, GUID, true);
    enter(c, Some(scene.to_str().unwrap()));
    assert_eq!(set_int(c, vr, vars::FIDELITY_ON), fmi2Status_fmi2OK);
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(c) },
        fmi2Status_fmi2Error
    );
    assert!(logged(name, message), "{:?}", messages(name));
    (c, dir)
}

#[test]
fn an_on_that_cannot_apply_is_an_error_at_initialisation_and_can_be_corrected() {
    // The chapter-4 rotation scene (a tube in the XY plane) with gravity out of that plane.
    let (c, dir) = on_refused_at_initialisation(
        "planar_on",
        "ch4_rotation.json",
        |json| json["gravity"] = serde_json::json!([0.0, 0.0, -9.81]),
        vars::VR_PLANAR,
        "fidelity.planar is \"on\" but the scene is not planar: gravity",
    );
    // Still in initialization mode: correct the parameter and go on.
    assert_eq!(
        set_int(c, vars::VR_PLANAR, vars::FIDELITY_AUTO),
        fmi2Status_fmi2OK
    );
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2Status_fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, 1) }, fmi2Status_fmi2OK);
    unsafe { fmi2FreeInstance(c) };
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_discard_is_restarted_by_rollback() {
    let scene = quick_discard_scene("discard_rollback");
    let c = ready_with("discard_rollback", scene.to_str());
    for k in 0..12 {
        step(c, k);
    }
    let mut st: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut st) }, fmi2Status_fmi2OK);
    let (x, f) = (get(c, vars::VR_X_OUT), get(c, vars::VR_F_IN));
    // A 10 m jump of the proximal end: the integrator gives up.
    assert_eq!(set_real(c, vars::VR_X_IN, 10.0), fmi2Status_fmi2OK);
    assert_eq!(
        unsafe { fmi2DoStep(c, 0.012, 1e-3, 1) },
        fmi2Status_fmi2Discard
    );
    // The outputs are those of the last good point; rolled back, the run goes on as before.
    assert_eq!((get(c, vars::VR_X_OUT), get(c, vars::VR_F_IN)), (x, f));
    assert_eq!(unsafe { fmi2SetFMUstate(c, st) }, fmi2Status_fmi2OK);
    let other = ready_with("discard_reference", scene.to_str());
    let rest: Vec<_> = (0..30).map(|k| step(other, k)).collect();
    for (k, want) in rest.iter().enumerate().skip(12) {
        assert_eq!(step(c, k), *want, "step {k} after the rollback");
    }
    unsafe {
        fmi2FreeFMUstate(c, &mut st);
        fmi2FreeInstance(c);
        fmi2FreeInstance(other);
    }
    let _ = std::fs::remove_file(scene);
}

#[test]
fn quasi_static_on_with_the_explicit_reference_is_an_error_naming_the_condition() {
    let (c, dir) = on_refused_at_initialisation(
        "qs_on",
        "free_wire_gravity.json",
        |json| json["solver"]["method"] = serde_json::json!("explicit"),
        vars::VR_QUASI_STATIC,
        "fidelity.quasi_static \"on\" needs solver.method \"implicit\"",
    );
    unsafe { fmi2FreeInstance(c) };
    let _ = std::fs::remove_dir_all(&dir);
}
