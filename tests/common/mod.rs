//! Shared by the FMI boundary tests (`tests/fmi_boundary.rs`, `tests/fmi_fuzz.rs`): a host's
//! callbacks whose logger captures every message (through fmi-sys's logger and the `log` crate),
//! instantiation, and serializing an FMU state.

#![allow(dead_code)]

use fmi_sys::fmi2::*;
use instrument_in_tube::fmi::{fmi2Instantiate, fmi2SerializeFMUstate, fmi2SerializedFMUstateSize};
use std::ffi::CString;
use std::ptr::null_mut;
use std::sync::{Mutex, OnceLock};

/// Log messages captured from the FMU's logger: instance name, message, level (fmi-sys maps
/// fmi2Discard to Trace, fmi2Error and fmi2Fatal to Error, fmi2OK to Info).
static LOG: Mutex<Vec<(String, String, log::Level)>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOG.lock()
            .unwrap()
            .push((r.target().to_owned(), r.args().to_string(), r.level()));
    }
    fn flush(&self) {}
}

fn install_logger() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Every message logged for the instance `name`.
pub fn messages(name: &str) -> Vec<String> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(n, _, _)| n == name)
        .map(|(_, m, _)| m.clone())
        .collect()
}

/// The messages of the instance `name` at `level`.
pub fn messages_at(name: &str, level: log::Level) -> Vec<String> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(n, _, l)| n == name && *l == level)
        .map(|(_, m, _)| m.clone())
        .collect()
}

/// The host's callbacks: fmi-sys's logger, no memory functions.
pub fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// The resources folder of the tests: the repository's `scenes/`.
pub fn resources_uri() -> CString {
    CString::new(format!("file://{}/scenes/", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// fmi2Instantiate as a Co-Simulation master; null if the FMU refuses.
pub fn instantiate_logging(name: &str, guid: &str, logging_on: bool) -> fmi2Component {
    install_logger();
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    let res = resources_uri();
    let cb = Box::leak(Box::new(callbacks()));
    // SAFETY: NUL-terminated strings alive for the call; the callbacks live for the whole test.
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            res.as_ptr(),
            cb,
            0,
            logging_on as fmi2Boolean,
        )
    }
}

/// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate of a state of `c`.
pub fn serialize(c: fmi2Component, st: fmi2FMUstate) -> Vec<fmi2Byte> {
    let mut size = 0usize;
    // SAFETY: `c` is a live component and `st` one of its states; the buffer has `size` bytes.
    unsafe {
        assert_eq!(
            fmi2SerializedFMUstateSize(c, st, &mut size),
            fmi2Status_fmi2OK
        );
        let mut buf = vec![0 as fmi2Byte; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, st, buf.as_mut_ptr(), size),
            fmi2Status_fmi2OK
        );
        buf
    }
}

/// Writes the default scene with `solver.min_step` = 1e-6 s to a file of its own and returns its
/// path: a scene on which an input the wire cannot follow (a 10 m jump of the proximal end within
/// one 1 ms step) makes the integrator give up within milliseconds, where the default 1e-12 s
/// would first halve the step for seconds. The run is otherwise the default scene's: its steps
/// stay far above 1e-6 s on a 20 mm, 1 Hz sine.
pub fn quick_discard_scene(name: &str) -> std::path::PathBuf {
    let mut scene: serde_json::Value =
        serde_json::from_str(instrument_in_tube::scene::DEFAULT_SCENE_JSON).unwrap();
    scene["solver"]["min_step"] = serde_json::json!(1e-6);
    let path = std::env::temp_dir().join(format!("iit_{name}_{}.json", std::process::id()));
    std::fs::write(&path, scene.to_string()).unwrap();
    path
}
