//! The FMI 2.0 Co-Simulation boundary of `InstrumentInTube`: every common and co-simulation
//! function, exported with the C types of `fmi-sys` (each signature is checked at compile time
//! against its `fmi2…TYPE` alias).
//!
//! The layer is thin, after the Reference FMUs and rustls-ffi: every body runs inside
//! `catch_unwind` (a panic becomes fmi2Fatal with a log message and never crosses the C boundary);
//! every pointer is null-checked before a slice, a `CStr` or a reference is built from it; whether a
//! call is allowed in the current state is decided by one table ([`states::Func`]); a call that
//! returns fmi2Error (a bad value, a call in the wrong state, a fixed parameter set after
//! initialisation, a wrong communication point) is rejected and leaves the instance as it was, so
//! the master can go on; fmi2Discard leaves the instance at the last good communication point in
//! the stepFailed state (fmi2SetFMUstate rolls it back); a Fatal makes it unusable; the instance is owned through `Box::into_raw` at instantiate and `Box::from_raw`
//! exactly once at free, an FMU state likewise at get/deserialize and free. No global state:
//! instances are independent.
//!
//! Messages: every message names the function once (`fmi2DoStep: step from t = …`). The reasons
//! of fmi2Discard, fmi2Error and fmi2Fatal are sent to the logger even with logging off, under
//! `logStatusDiscard`, `logStatusError` and `logStatusFatal`, unless the master switches those
//! categories off explicitly with fmi2SetDebugLogging; every other message only with logging on
//! and its category (or `logAll`) enabled.

pub mod input_motion;
pub mod instance;
pub mod model_description;
pub mod states;
pub mod variables;

use fmi_sys::fmi2::*;
use instance::{Failure, FmiResult, Instance, InstanceState};
pub use states::{Func, LogCategory, ModelState};
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// What the host gave us, and the instance.
struct Component {
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name_c: CString,
    logging_on: bool,
    /// Enabled log categories, indexed by [`LogCategory`].
    categories: [bool; LogCategory::ALL.len()],
    /// Storage of the strings returned by the last fmi2GetString (valid until the next call).
    strings: Vec<CString>,
    inst: Instance,
}

/// Sends one message through the host's logger. The text is pre-formatted: '%' is escaped because
/// the logger treats it as a printf format, and a NUL would cut it short.
fn send(
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: &CStr,
    status: fmi2Status,
    category: LogCategory,
    msg: &str,
) {
    let Some(logger) = logger else { return };
    let text = CString::new(msg.replace('%', "%%").replace('\0', " ")).unwrap_or_default();
    let cat = CString::new(category.name()).unwrap_or_default();
    // SAFETY: `logger` is the host's callback, which the standard requires to stay valid for the
    // instance's life; every pointer passed is a NUL-terminated string alive for the call, and the
    // `...` arguments are empty because the text has no conversion left ('%' escaped).
    unsafe { logger(env, name.as_ptr(), status, cat.as_ptr(), text.as_ptr()) };
}

impl Component {
    /// Whether a message of `category` is sent.
    fn enabled(&self, category: LogCategory) -> bool {
        if category.reports_failure() {
            self.categories[category as usize]
        } else {
            self.logging_on
                && (self.categories[category as usize]
                    || self.categories[LogCategory::All as usize])
        }
    }

    fn log(&self, status: fmi2Status, category: LogCategory, msg: &str) {
        if self.enabled(category) {
            send(self.logger, self.env, &self.name_c, status, category, msg);
        }
    }

    /// Maps a result onto a status: logs the reason under `func`'s name, and moves the state.
    fn finish(&mut self, func: Func, r: FmiResult) -> fmi2Status {
        let (status, category, state) = match &r {
            Ok(()) => return OK,
            Err(Failure::Discard(_)) => {
                (DISCARD, LogCategory::StatusDiscard, ModelState::StepFailed)
            }
            // A rejected call leaves the instance as it was (the Reference FMUs do the same).
            Err(Failure::Error(_)) => (ERR, LogCategory::StatusError, self.inst.model_state),
            Err(Failure::Fatal(_)) => (FATAL, LogCategory::StatusFatal, ModelState::Fatal),
        };
        let msg = r.err().map(|f| f.message().to_owned()).unwrap_or_default();
        self.log(status, category, &format!("{}: {msg}", func.name));
        if self.inst.model_state != ModelState::Fatal {
            self.inst.model_state = state;
        }
        status
    }

    fn error(&mut self, func: Func, msg: impl Into<String>) -> fmi2Status {
        self.finish(func, Err(Failure::Error(msg.into())))
    }

    /// Checks that `func` is allowed in the current state; a refused call is an error.
    fn allowed(&mut self, func: Func) -> bool {
        let st = self.inst.model_state;
        if func.allows(st) {
            return true;
        }
        let mut msg = format!("must not be called in state {}", st.name());
        if let (ModelState::StepFailed, Some(why)) = (st, &self.inst.last_discard) {
            msg.push_str(&format!(
                " (the last fmi2DoStep returned fmi2Discard: {why}; get the outputs, fmi2SetFMUstate, fmi2Terminate or fmi2Reset)"
            ));
        }
        if st == ModelState::Fatal {
            self.log(
                FATAL,
                LogCategory::StatusFatal,
                &format!("{}: {msg}", func.name),
            );
            return false;
        }
        self.error(func, msg);
        false
    }
}

/// The message of a caught panic.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the component behind `c` if `func` is allowed in its state, catching panics; a null
/// `c` is an error without a log (there is no logger to reach).
///
/// # Safety
/// `c` is null or a component returned by [`fmi2Instantiate`] and not yet freed, not used by
/// another thread during the call (FMI 2.0 §2.1.5).
unsafe fn with_component(
    c: fmi2Component,
    func: Func,
    f: impl FnOnce(&mut Component) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return ERR;
    }
    // SAFETY: non-null components come from fmi2Instantiate (Box::into_raw of a Component) and
    // live until fmi2FreeInstance; the caller guarantees exclusive use for the call.
    let comp = unsafe { &mut *(c as *mut Component) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        if !comp.allowed(func) {
            return ERR;
        }
        f(comp)
    }));
    result.unwrap_or_else(|p| {
        comp.inst.model_state = ModelState::Fatal;
        comp.log(
            FATAL,
            LogCategory::StatusFatal,
            &format!(
                "{}: internal error (panic: {})",
                func.name,
                panic_message(&*p)
            ),
        );
        FATAL
    })
}

/// A slice from a C array; None if the pointer is null while the length is not zero.
///
/// # Safety
/// A non-null `p` points to `n` initialised values that outlive `'a` and are not written meanwhile.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null, and the caller guarantees n readable values.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice from a C array; None if the pointer is null while the length is not zero.
///
/// # Safety
/// A non-null `p` points to `n` writable values that outlive `'a` and are not aliased meanwhile.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null, and the caller guarantees n writable, unaliased values.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A UTF-8 C string; None if null or not UTF-8.
///
/// # Safety
/// A non-null `p` points to a NUL-terminated string that outlives `'a`.
unsafe fn str_arg<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's guarantee.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// Writes through an out-parameter; false if it is null.
///
/// # Safety
/// A non-null `p` points to writable storage for a `T` (the previous value is not dropped).
unsafe fn write_out<T>(p: *mut T, v: T) -> bool {
    if p.is_null() {
        return false;
    }
    // SAFETY: non-null and writable by the caller's guarantee; `T` is a plain C value.
    unsafe { p.write(v) };
    true
}

/// The FMU state behind a handle; None if null.
///
/// # Safety
/// A non-null `s` was returned by fmi2GetFMUstate or fmi2DeSerializeFMUstate of this FMU and not
/// yet freed.
unsafe fn state_ref<'a>(s: fmi2FMUstate) -> Option<&'a mut InstanceState> {
    // SAFETY: such handles are Box::into_raw of an InstanceState, alive until fmi2FreeFMUstate.
    unsafe { (s as *mut InstanceState).as_mut() }
}

/// Hands an FMU state to the host: into `*out` if that already holds one of ours (overwritten in
/// place), else as a new `Box::into_raw` handle.
///
/// # Safety
/// `out` is non-null and writable; `*out` is null or a live handle of this FMU.
unsafe fn hand_out_state(out: *mut fmi2FMUstate, st: InstanceState) {
    // SAFETY: `out` is non-null and readable/writable (caller).
    let handle = unsafe { *out };
    // SAFETY: a non-null `*out` is a live handle of this FMU (caller).
    match unsafe { state_ref(handle) } {
        Some(old) => *old = st,
        // SAFETY: `out` is writable (caller); the new handle is freed by fmi2FreeFMUstate.
        None => unsafe { *out = Box::into_raw(Box::new(st)) as fmi2FMUstate },
    }
}

/// Resource location URI → folder: `file:/path`, `file:///path`, `file://localhost/path`,
/// percent-decoded, trailing slash optional. None for other schemes.
pub fn resource_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        // authority: empty or localhost
        if let Some(r2) = r.strip_prefix("localhost") {
            r2
        } else if r.starts_with('/') {
            r
        } else {
            return None;
        }
    } else {
        rest
    };
    if !rest.starts_with('/') {
        return None;
    }
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            if i + 2 >= bytes.len() {
                return None;
            }
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).ok()?;
    let trimmed = s.trim_end_matches('/');
    Some(PathBuf::from(if trimmed.is_empty() {
        "/"
    } else {
        trimmed
    }))
}

// ---------------------------------------------------------------------------------------------
// Inquire version numbers and set debug logging
// ---------------------------------------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

/// # Safety
/// `c` is a live component; `categories` points to `n` C strings (or is null with n = 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let func = Func::SET_DEBUG_LOGGING;
    let body = |comp: &mut Component| {
        let on = logging_on != 0;
        // SAFETY: `categories` holds n C strings (caller).
        let Some(cats) = (unsafe { slice(categories, n) }) else {
            return comp.error(func, "categories is null");
        };
        if cats.is_empty() {
            // All categories; switching logging off keeps the failure reasons (they are off only
            // when named explicitly).
            comp.logging_on = on;
            for c in LogCategory::ALL {
                if on || !c.reports_failure() {
                    comp.categories[c as usize] = on;
                }
            }
            return OK;
        }
        let mut categories = comp.categories;
        for &cat in cats {
            // SAFETY: each entry is a NUL-terminated string (caller).
            let Some(name) = (unsafe { str_arg(cat) }) else {
                return comp.error(func, "a category is null or not UTF-8");
            };
            match LogCategory::from_name(name) {
                Some(k) => categories[k as usize] = on,
                None => return comp.error(func, format!("unknown log category {name}")),
            }
        }
        comp.logging_on = on;
        comp.categories = categories;
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction
// ---------------------------------------------------------------------------------------------

/// # Safety
/// Strings are null or NUL-terminated; `functions` is null or points to valid callbacks.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let func = Func::INSTANTIATE;
    let r = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-null `functions` points to a valid struct (caller); it is copied.
        let callbacks = unsafe { functions.as_ref() }.copied();
        let logger = callbacks.and_then(|f| f.logger);
        let env = callbacks.map_or(std::ptr::null_mut(), |f| f.componentEnvironment);
        // SAFETY: the strings are null or NUL-terminated (caller).
        let (name, guid, resources) = unsafe {
            (
                str_arg(instance_name),
                str_arg(guid),
                str_arg(resource_location),
            )
        };
        let name_c = CString::new(name.unwrap_or("")).unwrap_or_default();
        let early_error = |msg: &str| {
            let text = format!("{}: {msg}", func.name);
            send(logger, env, &name_c, ERR, LogCategory::StatusError, &text);
            std::ptr::null_mut::<c_void>()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return early_error("instanceName must be a non-empty UTF-8 string");
        };
        if callbacks.is_none() {
            return early_error("functions is null");
        }
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return early_error("InstrumentInTube supports Co-Simulation only");
        }
        match guid {
            Some(g) if g == model_description::GUID => {}
            Some(g) => {
                return early_error(&format!(
                    "wrong GUID {g}, expected {}",
                    model_description::GUID
                ))
            }
            None => return early_error("GUID is null"),
        }
        let resources = resources.filter(|s| !s.is_empty()).and_then(resource_path);
        let on = logging_on != 0;
        let mut categories = [on; LogCategory::ALL.len()];
        for c in LogCategory::ALL.into_iter().filter(|c| c.reports_failure()) {
            categories[c as usize] = true;
        }
        let comp = Box::new(Component {
            logger,
            env,
            name_c: name_c.clone(),
            logging_on: on,
            categories,
            strings: Vec::new(),
            inst: Instance::new(name.to_owned(), resources),
        });
        let where_ = comp
            .inst
            .resources
            .as_ref()
            .map_or("none given".to_owned(), |p| p.display().to_string());
        comp.log(
            OK,
            LogCategory::Events,
            &format!("{}: resources {where_}", func.name),
        );
        // Ownership passes to the host until fmi2FreeInstance.
        Box::into_raw(comp) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is null or a component from fmi2Instantiate that has not been freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in fmi2Instantiate; the host frees it exactly once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }));
}

// ---------------------------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------------------------

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let func = Func::SETUP_EXPERIMENT;
    let body = |comp: &mut Component| {
        let stop_ok = stop_time_defined == 0 || (stop_time.is_finite() && stop_time >= start_time);
        if !start_time.is_finite() || !stop_ok {
            return comp.error(
                func,
                format!("invalid start/stop time {start_time} s / {stop_time} s"),
            );
        }
        comp.inst.setup.start_time = start_time;
        comp.inst.time = start_time;
        comp.inst.setup.stop_time = (stop_time_defined != 0).then_some(stop_time);
        if tolerance_defined != 0 && tolerance > 0.0 && tolerance < 1.0 && !comp.inst.rtol_was_set()
        {
            // The master's tolerance sets rtol unless the rtol parameter was set explicitly.
            let r = comp.inst.set_real(variables::VR_RTOL, tolerance);
            return comp.finish(func, r);
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    let body = |comp: &mut Component| {
        comp.inst.model_state = ModelState::InitializationMode;
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, Func::ENTER_INITIALIZATION_MODE, body) }
}

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    let func = Func::EXIT_INITIALIZATION_MODE;
    let body = |comp: &mut Component| {
        let r = comp.inst.initialize();
        if r.is_ok() {
            comp.inst.model_state = ModelState::StepComplete;
            let msg = format!(
                "{}: static equilibrium reached; {}",
                func.name,
                comp.inst.mode_summary()
            );
            comp.log(OK, LogCategory::Events, &msg);
        }
        comp.finish(func, r)
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    let body = |comp: &mut Component| {
        comp.inst.model_state = ModelState::Terminated;
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, Func::TERMINATE, body) }
}

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    let body = |comp: &mut Component| {
        comp.inst.reset();
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, Func::RESET, body) }
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------------

/// Runs `get` for each value reference into the host's array.
///
/// # Safety
/// `vr` and `value` point to `n` elements (or are null); `c` is a live component.
unsafe fn get_values<T: Copy>(
    c: fmi2Component,
    func: Func,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut T,
    get: impl Fn(&Instance, u32) -> FmiResult<T>,
) -> fmi2Status {
    let body = |comp: &mut Component| {
        // SAFETY: the arrays hold n elements each and do not overlap (caller).
        let (Some(vrs), Some(out)) = (unsafe { slice(vr, n) }, unsafe { slice_mut(value, n) })
        else {
            return comp.error(func, "the value reference or value array is null");
        };
        for (v, o) in vrs.iter().zip(out.iter_mut()) {
            match get(&comp.inst, *v) {
                Ok(x) => *o = x,
                Err(e) => return comp.finish(func, Err(e)),
            }
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// Runs `set` for each value reference from the host's array.
///
/// # Safety
/// `vr` and `value` point to `n` elements (or are null); `c` is a live component.
unsafe fn set_values<T: Copy>(
    c: fmi2Component,
    func: Func,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const T,
    set: impl Fn(&mut Instance, u32, T) -> FmiResult,
) -> fmi2Status {
    let body = |comp: &mut Component| {
        // SAFETY: the arrays hold n elements each (caller).
        let (Some(vrs), Some(vals)) = (unsafe { slice(vr, n) }, unsafe { slice(value, n) }) else {
            return comp.error(func, "the value reference or value array is null");
        };
        // All or nothing: a rejected value undoes the ones set before it in the same call.
        let before = (comp.inst.inputs, comp.inst.setup.clone());
        for (v, x) in vrs.iter().zip(vals.iter()) {
            if let Err(e) = set(&mut comp.inst, *v, *x) {
                (comp.inst.inputs, comp.inst.setup) = before;
                return comp.finish(func, Err(e));
            }
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { get_values(c, Func::GET_REAL, vr, n, value, Instance::get_real) }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { get_values(c, Func::GET_INTEGER, vr, n, value, Instance::get_integer) }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        get_values(c, Func::GET_BOOLEAN, vr, n, value, |_, v| {
            Err(Failure::Error(format!(
                "unknown Boolean value reference {v} (the model has no Boolean variables)"
            )))
        })
    }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements. The returned strings stay
/// valid until the next call of fmi2GetString on this instance (or its free).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let func = Func::GET_STRING;
    let body = |comp: &mut Component| {
        // SAFETY: the arrays hold n elements each and do not overlap (caller).
        let (Some(vrs), Some(out)) = (unsafe { slice(vr, n) }, unsafe { slice_mut(value, n) })
        else {
            return comp.error(func, "the value reference or value array is null");
        };
        // All strings of the call are kept together: asking for the same value reference
        // twice gives two pointers that both stay valid.
        let mut strings = Vec::with_capacity(n);
        for v in vrs {
            match comp.inst.get_string(*v) {
                Ok(s) => strings.push(CString::new(s.replace('\0', " ")).unwrap_or_default()),
                Err(e) => return comp.finish(func, Err(e)),
            }
        }
        for (o, s) in out.iter_mut().zip(&strings) {
            // The CString's heap buffer does not move when the Vec is moved below.
            *o = s.as_ptr();
        }
        comp.strings = strings;
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { set_values(c, Func::SET_REAL, vr, n, value, Instance::set_real) }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe { set_values(c, Func::SET_INTEGER, vr, n, value, Instance::set_integer) }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        set_values(c, Func::SET_BOOLEAN, vr, n, value, |_, v, _| {
            Err(Failure::Error(format!(
                "unknown Boolean value reference {v} (the model has no Boolean variables)"
            )))
        })
    }
}

/// # Safety
/// `c` is a live component; `vr` and `value` point to `n` elements, the strings NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let set = |inst: &mut Instance, v: u32, s: fmi2String| {
        // SAFETY: each string is null or NUL-terminated (caller).
        let text = unsafe { str_arg(s) }
            .ok_or_else(|| Failure::Error("a string is null or not UTF-8".into()))?;
        inst.set_string(v, text)
    };
    // SAFETY: forwarded from the caller.
    unsafe { set_values(c, Func::SET_STRING, vr, n, value, set) }
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

/// # Safety
/// `c` is a live component; `state` points to writable storage for one handle, holding null or a
/// live FMU state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let func = Func::GET_FMU_STATE;
    let body = |comp: &mut Component| {
        if state.is_null() {
            return comp.error(func, "the FMUstate pointer is null");
        }
        // SAFETY: `state` is non-null, writable, and holds null or one of our handles (caller).
        unsafe { hand_out_state(state, comp.inst.save()) };
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `state` is null or a live FMU state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    let func = Func::SET_FMU_STATE;
    let body = |comp: &mut Component| {
        // SAFETY: null or a live handle of this FMU (caller).
        let Some(st) = (unsafe { state_ref(state) }) else {
            return comp.error(func, "the FMUstate is null");
        };
        let r = comp.inst.restore(st);
        if r.is_ok() {
            let msg = format!(
                "{}: state at t = {} s restored ({})",
                func.name,
                st.time,
                st.model_state.name()
            );
            comp.log(OK, LogCategory::Events, &msg);
        }
        comp.finish(func, r)
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `state` is null or points to null or a live FMU state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |_comp: &mut Component| {
        if state.is_null() {
            return OK;
        }
        // SAFETY: `state` is non-null and readable (caller).
        let handle = unsafe { *state };
        if !handle.is_null() {
            // SAFETY: a live handle is Box::into_raw of an InstanceState (fmi2GetFMUstate or
            // fmi2DeSerializeFMUstate); it is freed here once and the host's copy nulled.
            drop(unsafe { Box::from_raw(handle as *mut InstanceState) });
            // SAFETY: `state` is writable (caller).
            unsafe { *state = std::ptr::null_mut() };
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, Func::FREE_FMU_STATE, body) }
}

/// # Safety
/// `c` is a live component; `state` is null or a live FMU state; `size` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let func = Func::SERIALIZED_FMU_STATE_SIZE;
    let body = |comp: &mut Component| {
        // SAFETY: null or a live handle of this FMU (caller).
        let Some(st) = (unsafe { state_ref(state) }) else {
            return comp.error(func, "the FMUstate is null");
        };
        // SAFETY: `size` is null or writable (caller).
        if !unsafe { write_out(size, st.to_bytes().len()) } {
            return comp.error(func, "the size pointer is null");
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `state` is null or a live FMU state; `bytes` is null or writable for
/// `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let func = Func::SERIALIZE_FMU_STATE;
    let body = |comp: &mut Component| {
        // SAFETY: null or a live handle of this FMU (caller).
        let Some(st) = (unsafe { state_ref(state) }) else {
            return comp.error(func, "the FMUstate is null");
        };
        let data = st.to_bytes();
        // SAFETY: `bytes` is null or writable for `size` bytes (caller).
        let Some(out) = (unsafe { slice_mut(bytes as *mut u8, size) }) else {
            return comp.error(func, "the byte buffer is null");
        };
        if out.len() != data.len() {
            return comp.error(
                func,
                format!(
                    "the buffer has {} bytes, the state needs {} (fmi2SerializedFMUstateSize)",
                    out.len(),
                    data.len()
                ),
            );
        }
        out.copy_from_slice(&data);
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `bytes` is null or readable for `size` bytes; `state` is null or
/// points to null or a live FMU state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let func = Func::DESERIALIZE_FMU_STATE;
    let body = |comp: &mut Component| {
        // SAFETY: `bytes` is null or readable for `size` bytes (caller).
        let Some(data) = (unsafe { slice(bytes as *const u8, size) }) else {
            return comp.error(func, "the byte buffer is null");
        };
        if state.is_null() {
            return comp.error(func, "the FMUstate pointer is null");
        }
        match InstanceState::from_bytes(data) {
            Ok(st) => {
                // SAFETY: `state` is non-null, writable, and holds null or one of our
                // handles (caller).
                unsafe { hand_out_state(state, st) };
                OK
            }
            Err(m) => comp.error(func, m),
        }
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component (the arrays are not read: no directional derivatives are provided).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vu: *const fmi2ValueReference,
    _nu: usize,
    _vk: *const fmi2ValueReference,
    _nk: usize,
    _dvk: *const fmi2Real,
    _dvu: *mut fmi2Real,
) -> fmi2Status {
    let func = Func::GET_DIRECTIONAL_DERIVATIVE;
    let body = |comp: &mut Component| {
        comp.error(
            func,
            "directional derivatives are not provided (providesDirectionalDerivative = false)",
        )
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

// ---------------------------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------------------------

/// # Safety
/// `c` is a live component; the arrays point to `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let func = Func::SET_REAL_INPUT_DERIVATIVES;
    let body = |comp: &mut Component| {
        // SAFETY: the arrays hold n elements each (caller).
        let arrays = unsafe { (slice(vr, n), slice(order, n), slice(value, n)) };
        let (Some(vrs), Some(orders), Some(vals)) = arrays else {
            return comp.error(func, "an array is null");
        };
        let before = comp.inst.inputs;
        for k in 0..n {
            if let Err(e) = comp.inst.set_input_derivative(vrs[k], orders[k], vals[k]) {
                comp.inst.inputs = before;
                return comp.finish(func, Err(e));
            }
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component (the arrays are not read: maxOutputDerivativeOrder = 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    let func = Func::GET_REAL_OUTPUT_DERIVATIVES;
    let body = |comp: &mut Component| {
        if n == 0 {
            return OK;
        }
        comp.error(
            func,
            "output derivatives are not provided (maxOutputDerivativeOrder = 0)",
        )
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    let func = Func::DO_STEP;
    let body = |comp: &mut Component| {
        let r = comp.inst.do_step(current, h);
        comp.finish(func, r)
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    let func = Func::CANCEL_STEP;
    let body = |comp: &mut Component| {
        comp.error(
            func,
            "fmi2DoStep is synchronous: there is no step to cancel",
        )
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    let func = Func::GET_STATUS;
    let body = |comp: &mut Component| {
        if value.is_null() {
            return comp.error(func, "the value pointer is null");
        }
        comp.error(
            func,
            "no asynchronous steps: fmi2DoStep never returns fmi2Pending",
        )
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let func = Func::GET_REAL_STATUS;
    let body = |comp: &mut Component| {
        if s != fmi2StatusKind_fmi2LastSuccessfulTime {
            return comp.error(func, format!("status kind {s} is not a Real status"));
        }
        // SAFETY: `value` is null or writable (caller).
        if !unsafe { write_out(value, comp.inst.last_successful_time) } {
            return comp.error(func, "the value pointer is null");
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component (`value` is not written: there is no Integer status).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    let func = Func::GET_INTEGER_STATUS;
    let body = |comp: &mut Component| {
        comp.error(func, format!("status kind {s} is not an Integer status"))
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component; `value` is null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let func = Func::GET_BOOLEAN_STATUS;
    let body = |comp: &mut Component| {
        if s != fmi2StatusKind_fmi2Terminated {
            return comp.error(func, format!("status kind {s} is not a Boolean status"));
        }
        // The FMU never asks to terminate the simulation.
        // SAFETY: `value` is null or writable (caller).
        if !unsafe { write_out(value, 0) } {
            return comp.error(func, "the value pointer is null");
        }
        OK
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

/// # Safety
/// `c` is a live component (`value` is not written: there is no pending step).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    let func = Func::GET_STRING_STATUS;
    let body = |comp: &mut Component| {
        comp.error(
            func,
            format!("status kind {s} is not a String status (no pending steps)"),
        )
    };
    // SAFETY: `c` is a live component (caller).
    unsafe { with_component(c, func, body) }
}

// Compile-time signature checks against the standard's function types.
const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_are_decoded() {
        for (uri, path) in [
            ("file:/tmp/res", "/tmp/res"),
            ("file:///tmp/res/", "/tmp/res"),
            ("file://localhost/tmp/a%20b/", "/tmp/a b"),
            ("file:/tmp/%C3%A9t%C3%A9", "/tmp/été"),
        ] {
            assert_eq!(resource_path(uri), Some(PathBuf::from(path)), "{uri}");
        }
        assert_eq!(resource_path("http://x/y"), None);
        assert_eq!(resource_path("file://otherhost/y"), None);
        assert_eq!(resource_path("file:/tmp/%G0"), None);
    }
}
