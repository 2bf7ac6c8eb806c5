//! The FMI boundary called in-process as a master would: lifecycle, independence of instances,
//! state rollback and serialization (bit for bit, also into a freshly instantiated instance),
//! reset, strings, the declared output dependencies, failure reasons reaching the logger with
//! logging off, and every kind of misuse giving an error status and a log message without a crash.

use fmi_sys::fmi2::*;
use instrument_in_tube::fmi::model_description::GUID;
use instrument_in_tube::fmi::variables as vars;
use instrument_in_tube::fmi::*;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

mod common;
use common::{instantiate_logging, messages, messages_at, quick_discard_scene, serialize};

fn instantiate(name: &str, guid: &str) -> fmi2Component {
    instantiate_logging(name, guid, true)
}

fn set_real(c: fmi2Component, vr: u32, v: f64) -> fmi2Status {
    unsafe { fmi2SetReal(c, &vr, 1, &v) }
}

fn get_reals(c: fmi2Component, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    assert_eq!(
        unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
        fmi2Status_fmi2OK
    );
    out
}

fn init(c: fmi2Component, scene: Option<&str>) -> fmi2Status {
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        if let Some(s) = scene {
            let s = CString::new(s).unwrap();
            let vr = vars::VR_SCENE_FILE;
            let p = s.as_ptr();
            assert_eq!(fmi2SetString(c, &vr, 1, &p), fmi2Status_fmi2OK);
        }
        fmi2ExitInitializationMode(c)
    }
}

const OUT: &[u32] = &[
    vars::VR_X_OUT,
    vars::VR_F_IN,
    vars::VR_F_OUT,
    vars::VR_THETA_OUT,
    vars::VR_F_CELL_1,
    vars::VR_FRICTION_ENERGY,
];

/// Steps k0..k1 of a 20 mm, 1 Hz sine with step h; returns the outputs after each step.
fn run(c: fmi2Component, k0: usize, k1: usize, h: f64) -> Vec<Vec<f64>> {
    (k0..k1)
        .map(|k| {
            let t = k as f64 * h;
            assert_eq!(
                set_real(
                    c,
                    vars::VR_X_IN,
                    0.02 * (2.0 * std::f64::consts::PI * t).sin()
                ),
                fmi2Status_fmi2OK
            );
            assert_eq!(
                unsafe { fmi2DoStep(c, t, h, 1) },
                fmi2Status_fmi2OK,
                "step {k}"
            );
            get_reals(c, OUT)
        })
        .collect()
}

#[test]
fn whole_lifecycle_of_one_instance() {
    let c = instantiate("life", GUID);
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, null()), fmi2Status_fmi2OK);
        assert_eq!(init(c, None), fmi2Status_fmi2OK);
        let out = run(c, 0, 100, 1e-3);
        assert!(out.iter().flatten().all(|v| v.is_finite()));
        // The tip follows the input and the proximal force is a few newtons (spring 120 N/m, 60 mm).
        let last = out.last().unwrap();
        assert!(
            last[0] > 0.5 * 0.02 * (2.0 * std::f64::consts::PI * 0.1).sin(),
            "x_out {}",
            last[0]
        );
        assert!(last[1] > 1.0 && last[1] < 20.0, "F_in {}", last[1]);
        let mut n = 0;
        assert_eq!(
            fmi2GetInteger(c, &vars::VR_CONTACT_COUNT, 1, &mut n),
            fmi2Status_fmi2OK
        );
        assert!(n > 0);
        let mut t = 0.0;
        assert_eq!(
            fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            fmi2Status_fmi2OK
        );
        assert!((t - 0.1).abs() < 1e-12);
        assert_eq!(fmi2Terminate(c), fmi2Status_fmi2OK);
        fmi2FreeInstance(c);
    }
    assert!(messages("life")
        .iter()
        .any(|m| m.contains("static equilibrium")));
}

#[test]
fn two_instances_side_by_side_match_one_alone() {
    let a = instantiate("alone", GUID);
    assert_eq!(init(a, None), fmi2Status_fmi2OK);
    let alone = run(a, 0, 60, 1e-3);
    let (b, c) = (instantiate("b", GUID), instantiate("c", GUID));
    assert_eq!(init(b, None), fmi2Status_fmi2OK);
    assert_eq!(init(c, None), fmi2Status_fmi2OK);
    let mut ob = Vec::new();
    let mut oc = Vec::new();
    for k in 0..60 {
        ob.extend(run(b, k, k + 1, 1e-3));
        oc.extend(run(c, k, k + 1, 1e-3));
    }
    assert_eq!(alone, ob);
    assert_eq!(alone, oc);
    unsafe {
        fmi2FreeInstance(a);
        fmi2FreeInstance(b);
        fmi2FreeInstance(c);
    }
}

#[test]
fn state_rollback_and_serialization_reproduce_outputs_bit_for_bit() {
    let c = instantiate("rollback", GUID);
    assert_eq!(init(c, None), fmi2Status_fmi2OK);
    run(c, 0, 30, 1e-3);
    unsafe {
        let mut st: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut st), fmi2Status_fmi2OK);
        let first = run(c, 30, 60, 1e-3);
        assert_eq!(fmi2SetFMUstate(c, st), fmi2Status_fmi2OK);
        let again = run(c, 30, 60, 1e-3);
        assert_eq!(first, again, "get/set state rollback");
        // Serialize, then restore into a fresh, initialised instance.
        let mut buf = serialize(c, st);
        let size = buf.len();
        let d = instantiate("rollback2", GUID);
        assert_eq!(init(d, None), fmi2Status_fmi2OK);
        let mut st2: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, buf.as_ptr(), size, &mut st2),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(d, st2), fmi2Status_fmi2OK);
        let restored = run(d, 30, 60, 1e-3);
        assert_eq!(first, restored, "serialize/deserialize");
        // A corrupted version tag is rejected with a message.
        buf[4] = 99;
        let mut st3: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, buf.as_ptr(), size, &mut st3),
            fmi2Status_fmi2Error
        );
        assert!(messages("rollback2").iter().any(|m| m.contains("version")));
        fmi2FreeFMUstate(c, &mut st);
        fmi2FreeFMUstate(d, &mut st2);
        fmi2FreeInstance(c);
        fmi2FreeInstance(d);
    }
}

#[test]
fn reset_returns_to_a_fresh_instance() {
    let c = instantiate("reset", GUID);
    assert_eq!(init(c, None), fmi2Status_fmi2OK);
    let first = run(c, 0, 40, 1e-3);
    unsafe {
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
    }
    assert_eq!(init(c, None), fmi2Status_fmi2OK);
    let second = run(c, 0, 40, 1e-3);
    assert_eq!(first, second);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn misuse_gives_an_error_status_and_a_message() {
    unsafe {
        // Wrong GUID: no instance, and the logger says why.
        let bad = instantiate("guid", "{00000000-0000-0000-0000-000000000000}");
        assert!(bad.is_null());
        assert!(messages("guid").iter().any(|m| m.contains("wrong GUID")));
        // Null component.
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 1e-3, 1), fmi2Status_fmi2Error);

        // Out of order: a step before initialisation.
        let c = instantiate("order", GUID);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), fmi2Status_fmi2Error);
        assert!(messages("order")
            .iter()
            .any(|m| m.contains("must not be called")));
        fmi2FreeInstance(c);

        let c = instantiate("misuse", GUID);
        assert_eq!(init(c, None), fmi2Status_fmi2OK);
        // Null pointers.
        assert_eq!(fmi2GetReal(c, null(), 1, null_mut()), fmi2Status_fmi2Error);
        assert!(messages("misuse").iter().any(|m| m.contains("null")));
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
        assert_eq!(init(c, None), fmi2Status_fmi2OK);
        // Unknown value reference.
        let vr = 9999u32;
        let mut v = 0.0;
        assert_eq!(fmi2GetReal(c, &vr, 1, &mut v), fmi2Status_fmi2Error);
        assert!(messages("misuse")
            .iter()
            .any(|m| m.contains("unknown Real value reference 9999")));
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
        assert_eq!(init(c, None), fmi2Status_fmi2OK);
        // Wrong communication point, and a non-positive step.
        assert_eq!(fmi2DoStep(c, 0.5, 1e-3, 1), fmi2Status_fmi2Error);
        assert!(messages("misuse")
            .iter()
            .any(|m| m.contains("does not match")));
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
        assert_eq!(init(c, None), fmi2Status_fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, -1e-3, 1), fmi2Status_fmi2Error);
        // A rejected call leaves the instance as it was: the right step goes on.
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), fmi2Status_fmi2OK);
        fmi2FreeInstance(c);

        // A bad scene file: the error names the file and the problem.
        let c = instantiate("scene", GUID);
        assert_eq!(init(c, Some("does_not_exist.json")), fmi2Status_fmi2Error);
        assert!(messages("scene")
            .iter()
            .any(|m| m.contains("does_not_exist.json")));
        fmi2FreeInstance(c);

        // A parameter that does not apply to the scene.
        let c = instantiate("param", GUID);
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        let s = CString::new("ch2_insertion_bezier.json").unwrap();
        let p = s.as_ptr();
        assert_eq!(
            fmi2SetString(c, &vars::VR_SCENE_FILE, 1, &p),
            fmi2Status_fmi2OK
        );
        assert_eq!(set_real(c, vars::VR_BEND_RADIUS, 0.4), fmi2Status_fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2Error);
        assert!(messages("param")
            .iter()
            .any(|m| m.contains("bend_radius applies only to a single-bend tube")));
        fmi2FreeInstance(c);

        let version = CStr::from_ptr(fmi2GetVersion()).to_str().unwrap();
        assert_eq!(version, "2.0");
    }
}

#[test]
fn parameters_override_the_scene() {
    // μ = 0: no friction, so F_in ≈ F_out in slow motion.
    let c = instantiate("mu0", GUID);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
    }
    assert_eq!(set_real(c, vars::VR_MU, 0.0), fmi2Status_fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2Status_fmi2OK);
    let out = run(c, 0, 50, 2e-3);
    let last = out.last().unwrap();
    assert!(
        (last[1] - last[2]).abs() < 0.02 * last[2],
        "F_in {} F_out {}",
        last[1],
        last[2]
    );
    assert_eq!(last[5], 0.0, "no friction work");
    unsafe { fmi2FreeInstance(c) };
}

/// Every output value reference (Real and Integer) of the table.
fn all_outputs(c: fmi2Component) -> (Vec<f64>, i32) {
    let reals: Vec<u32> = vars::VARIABLES
        .iter()
        .filter(|v| v.causality == vars::Causality::Output && v.var_type == vars::VarType::Real)
        .map(|v| v.vr)
        .collect();
    let mut n = 0;
    assert_eq!(
        unsafe { fmi2GetInteger(c, &vars::VR_CONTACT_COUNT, 1, &mut n) },
        fmi2Status_fmi2OK
    );
    (get_reals(c, &reals), n)
}

#[test]
fn get_string_returns_pointers_valid_together() {
    let c = instantiate("strings", GUID);
    assert_eq!(
        init(c, Some("ch4_capstan_long_entry.json")),
        fmi2Status_fmi2OK
    );
    unsafe {
        let vrs = [vars::VR_SCENE_FILE, vars::VR_SCENE_FILE];
        let mut out = [null(); 2];
        assert_eq!(
            fmi2GetString(c, vrs.as_ptr(), 2, out.as_mut_ptr()),
            fmi2Status_fmi2OK
        );
        // Both pointers are readable after the call (the first one used to be freed by the second
        // pass of the loop).
        for p in out {
            assert!(!p.is_null());
            assert_eq!(
                CStr::from_ptr(p).to_str(),
                Ok("ch4_capstan_long_entry.json")
            );
        }
        // An unknown String value reference is an error with a message.
        let bad = [vars::VR_SCENE_FILE, vars::VR_MU];
        assert_eq!(
            fmi2GetString(c, bad.as_ptr(), 2, out.as_mut_ptr()),
            fmi2Status_fmi2Error
        );
        assert!(messages("strings")
            .iter()
            .any(|m| m == "fmi2GetString: unknown String value reference 100"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_state_set_into_a_freshly_instantiated_instance_continues_bit_for_bit() {
    let a = instantiate("fresh_src", GUID);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(a, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(a), fmi2Status_fmi2OK);
    }
    // A parameter away from its start value: the state must carry it.
    assert_eq!(set_real(a, vars::VR_MU, 0.3), fmi2Status_fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(a) }, fmi2Status_fmi2OK);
    run(a, 0, 30, 1e-3);
    unsafe {
        let mut st: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(a, &mut st), fmi2Status_fmi2OK);
        let buf = serialize(a, st);
        let size = buf.len();
        let first = run(a, 30, 60, 1e-3);

        // A fresh instance: instantiated only, no experiment set up, no initialization.
        let b = instantiate_logging("fresh_dst", GUID, false);
        let mut st2: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b, buf.as_ptr(), size, &mut st2),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(b, st2), fmi2Status_fmi2OK);
        let mut mu = 0.0;
        assert_eq!(fmi2GetReal(b, &vars::VR_MU, 1, &mut mu), fmi2Status_fmi2OK);
        assert_eq!(mu, 0.3);
        let restored = run(b, 30, 60, 1e-3);
        assert_eq!(first, restored, "fresh instance after fmi2SetFMUstate");
        // And a state saved before initialization takes an initialised instance back there.
        let c = instantiate("fresh_early", GUID);
        let mut early: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut early), fmi2Status_fmi2OK);
        assert_eq!(fmi2SetFMUstate(a, early), fmi2Status_fmi2OK);
        assert_eq!(init(a, None), fmi2Status_fmi2OK);
        for (x, s) in [(&mut st, a), (&mut st2, b), (&mut early, c)] {
            assert_eq!(fmi2FreeFMUstate(s, x), fmi2Status_fmi2OK);
            assert!(x.is_null());
        }
        fmi2FreeInstance(a);
        fmi2FreeInstance(b);
        fmi2FreeInstance(c);
    }
}

#[test]
fn changing_an_input_without_a_step_changes_no_output() {
    // ModelStructure declares dependencies="" for every output; this is what proves it.
    let c = instantiate("feedthrough", GUID);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
    }
    // In initialization mode: the initial unknowns do not depend on the inputs either.
    assert_eq!(set_real(c, vars::VR_X_IN, 0.004), fmi2Status_fmi2OK);
    assert_eq!(set_real(c, vars::VR_THETA_IN, 0.3), fmi2Status_fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2Status_fmi2OK);
    let reference = instantiate("feedthrough_ref", GUID);
    assert_eq!(init(reference, None), fmi2Status_fmi2OK);
    assert_eq!(all_outputs(c), all_outputs(reference));
    run(c, 0, 25, 1e-3);
    let before = all_outputs(c);
    assert!(before.0.iter().any(|v| *v != 0.0));
    unsafe {
        let vrs = [vars::VR_X_IN, vars::VR_THETA_IN];
        let vals = [0.05, -1.0];
        assert_eq!(
            fmi2SetReal(c, vrs.as_ptr(), 2, vals.as_ptr()),
            fmi2Status_fmi2OK
        );
        let orders = [1, 2];
        assert_eq!(
            fmi2SetRealInputDerivatives(c, vrs.as_ptr(), 2, orders.as_ptr(), vals.as_ptr()),
            fmi2Status_fmi2OK
        );
    }
    assert_eq!(all_outputs(c), before, "an output changed without a step");
    // The step then does see the new input.
    assert_eq!(unsafe { fmi2DoStep(c, 0.025, 1e-3, 1) }, fmi2Status_fmi2OK);
    assert_ne!(all_outputs(c), before);
    unsafe {
        fmi2FreeInstance(c);
        fmi2FreeInstance(reference);
    }
}

/// No message repeats its function prefix or shows Rust debug formatting.
fn assert_clean(msgs: &[String]) {
    for m in msgs {
        let prefix = m.split(':').next().unwrap_or("");
        assert!(
            !m[prefix.len()..].contains(&format!("{prefix}:")),
            "doubled prefix: {m}"
        );
        for debug in ["Some(", "None", "Err(", "Ok(", "\\\"", "\"/"] {
            assert!(!m.contains(debug), "Rust debug text {debug:?} in: {m}");
        }
    }
}

#[test]
fn a_discard_reason_reaches_the_logger_with_logging_off() {
    let c = instantiate_logging("discard", GUID, false);
    let scene = quick_discard_scene("discard");
    assert_eq!(init(c, scene.to_str()), fmi2Status_fmi2OK);
    run(c, 0, 12, 1e-3);
    // A 10 m jump of the proximal end within 1 ms: the integrator gives up.
    assert_eq!(set_real(c, vars::VR_X_IN, 10.0), fmi2Status_fmi2OK);
    assert_eq!(
        unsafe { fmi2DoStep(c, 0.012, 1e-3, 1) },
        fmi2Status_fmi2Discard
    );
    let discards = messages_at("discard", log::Level::Trace);
    assert_eq!(discards.len(), 1, "{discards:?}");
    assert!(
        discards[0].starts_with("fmi2DoStep: step from t = 0.012"),
        "{}",
        discards[0]
    );
    // The outputs of the last good step are still there, and a refused call repeats the reason.
    let mut t = 0.0;
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            fmi2Status_fmi2OK
        );
    }
    assert!((t - 0.012).abs() < 1e-12);
    assert!(all_outputs(c).0.iter().all(|v| v.is_finite()));
    assert_eq!(set_real(c, vars::VR_X_IN, 0.0), fmi2Status_fmi2Error);
    let errors = messages_at("discard", log::Level::Error);
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].starts_with("fmi2SetReal: must not be called in state stepFailed (the last fmi2DoStep returned fmi2Discard: step from t = 0.012"),
        "{}",
        errors[0]
    );
    // Nothing but the failures was sent (logging is off).
    assert_eq!(messages("discard").len(), 2);
    assert_clean(&messages("discard"));
    unsafe { fmi2FreeInstance(c) };
    let _ = std::fs::remove_file(scene);
}

#[test]
fn messages_have_one_prefix_and_no_debug_text() {
    let c = instantiate("clean", GUID);
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, null()), fmi2Status_fmi2OK);
        assert_eq!(set_real(c, vars::VR_X_OUT, 1.0), fmi2Status_fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
        assert_eq!(set_real(c, vars::VR_MU, f64::NAN), fmi2Status_fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
        let vr = 7u32;
        let b = 1;
        assert_eq!(fmi2SetBoolean(c, &vr, 1, &b), fmi2Status_fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2Status_fmi2OK);
        assert_eq!(init(c, None), fmi2Status_fmi2OK);
        let mut v = 0;
        assert_eq!(fmi2GetBoolean(c, &vr, 1, &mut v), fmi2Status_fmi2Error);
        fmi2FreeInstance(c);
    }
    let msgs = messages("clean");
    for expected in [
        "fmi2SetReal: x_out is an output and cannot be set",
        "fmi2SetReal: mu = NaN is not finite",
        "fmi2SetBoolean: unknown Boolean value reference 7 (the model has no Boolean variables)",
        "fmi2GetBoolean: unknown Boolean value reference 7 (the model has no Boolean variables)",
    ] {
        assert!(
            msgs.iter().any(|m| m == expected),
            "{expected} not in {msgs:?}"
        );
    }
    assert!(msgs
        .iter()
        .any(|m| m.starts_with("fmi2Instantiate: resources /")));
    assert_clean(&msgs);
}

/// Guards the master's tolerance setting the whole error test: `fmi2SetupExperiment`'s tolerance
/// 1e-2 gives the outputs, bit for bit, of the default scene with rtol 1e-2 and the absolute
/// tolerances that rtol implies written out (rtol × 1 mm, rtol × 0.1 m/s), and not those of rtol
/// 1e-2 at the absolute tolerances of the default rtol.
#[test]
fn the_masters_tolerance_sets_the_absolute_tolerances_too() {
    use instrument_in_tube::scene::{Scene, ATOL_POSITION_PER_RTOL, ATOL_VELOCITY_PER_RTOL};
    let run_with = |tolerance: Option<f64>, scene: Option<&str>| {
        let c = instantiate("tolerance", GUID);
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(
                    c,
                    i32::from(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    0.0,
                    0,
                    0.0
                ),
                fmi2Status_fmi2OK
            );
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
            if let Some(s) = scene {
                let s = CString::new(s).unwrap();
                let (vr, p) = (vars::VR_SCENE_FILE, s.as_ptr());
                assert_eq!(fmi2SetString(c, &vr, 1, &p), fmi2Status_fmi2OK);
            }
            assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
        }
        let out = run(c, 0, 100, 1e-3);
        unsafe { fmi2FreeInstance(c) };
        out
    };
    let rtol = 1e-2;
    let scene_file = |name: &str, atol: (f64, f64)| {
        let mut s = Scene::default_scene();
        s.solver.rtol = rtol;
        (s.solver.atol_position, s.solver.atol_velocity) = (Some(atol.0), Some(atol.1));
        let path = std::env::temp_dir().join(format!(
            "fmi_boundary_tolerance_{name}_{}.json",
            std::process::id()
        ));
        std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
        path.to_string_lossy().into_owned()
    };
    let implied = scene_file(
        "implied",
        (rtol * ATOL_POSITION_PER_RTOL, rtol * ATOL_VELOCITY_PER_RTOL),
    );
    let fixed = scene_file("fixed", (1e-7, 1e-5));
    let master = run_with(Some(rtol), None);
    assert_eq!(master, run_with(None, Some(&implied)));
    assert_ne!(master, run_with(None, Some(&fixed)));
    for p in [implied, fixed] {
        let _ = std::fs::remove_file(p);
    }
}
