//! Property tests of the FMI boundary with hostile input: random, truncated and bit-flipped byte
//! strings fed to fmi2DeSerializeFMUstate (also behind a valid header and checksum, so that the
//! decoder itself is exercised), and random call sequences through the exported functions. The
//! host must never crash: every call answers with a status, every non-OK status comes with a
//! message through the logger, no panic reaches the boundary (it would be logged as an internal
//! error), and no value that leaves the FMU is non-finite.

use fmi_sys::fmi2::*;
use instrument_in_tube::fmi::model_description::GUID;
use instrument_in_tube::fmi::variables as vars;
use instrument_in_tube::fmi::*;
use proptest::prelude::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

mod common;
use common::{instantiate_logging, messages, serialize};

/// A fresh, uniquely named instance (logging off: only failure reasons are sent).
fn instantiate() -> (fmi2Component, String) {
    static N: AtomicUsize = AtomicUsize::new(0);
    let name = format!("fuzz{}", N.fetch_add(1, Ordering::Relaxed));
    let c = instantiate_logging(&name, GUID, false);
    assert!(!c.is_null());
    (c, name)
}

/// Runs one FMI call and checks the boundary's promise: a non-OK status has a new message, and no
/// message reports a panic.
fn checked(name: &str, what: &str, call: impl FnOnce() -> fmi2Status) -> fmi2Status {
    let before = messages(name).len();
    let s = call();
    let msgs = messages(name);
    assert!(
        (fmi2Status_fmi2OK..=fmi2Status_fmi2Pending).contains(&s),
        "{what}: status {s}"
    );
    if s != fmi2Status_fmi2OK {
        assert!(msgs.len() > before, "{what}: status {s} without a message");
    }
    for m in &msgs[before..] {
        assert!(!m.contains("panic"), "{what}: {m}");
        assert!(!m.is_empty(), "{what}: empty message");
    }
    s
}

/// An initialised instance after a few steps of a sine, and its serialized state.
fn stepped_state() -> &'static Vec<u8> {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let (c, _) = instantiate();
        // SAFETY: `c` is a live component; every pointer refers to live locals.
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
                fmi2Status_fmi2OK
            );
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
            assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
            for k in 0..15 {
                let t = k as f64 * 1e-3;
                let x = 0.02 * (2.0 * std::f64::consts::PI * t).sin();
                assert_eq!(fmi2SetReal(c, &vars::VR_X_IN, 1, &x), fmi2Status_fmi2OK);
                assert_eq!(fmi2DoStep(c, t, 1e-3, 1), fmi2Status_fmi2OK);
            }
            let mut st: fmi2FMUstate = null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut st), fmi2Status_fmi2OK);
            let buf = serialize(c, st);
            fmi2FreeFMUstate(c, &mut st);
            fmi2FreeInstance(c);
            buf.into_iter().map(|b| b as u8).collect()
        }
    })
}

/// Recomputes the trailing CRC-32, so that a mutation reaches the decoder.
fn reseal(mut b: Vec<u8>) -> Vec<u8> {
    if b.len() >= 4 {
        let n = b.len() - 4;
        let crc = crc32fast::hash(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
    }
    b
}

/// Deserializes `bytes` into a fresh instance; when that succeeds, sets the state and takes a
/// step, reading every output. Returns the deserialization status.
fn feed(bytes: &[u8]) -> fmi2Status {
    let (c, name) = instantiate();
    let mut st: fmi2FMUstate = null_mut();
    let p = bytes.as_ptr() as *const fmi2Byte;
    // SAFETY: `c` is live, `p` readable for bytes.len() bytes, `st` a writable handle.
    let s = checked(&name, "deserialize", || unsafe {
        fmi2DeSerializeFMUstate(c, p, bytes.len(), &mut st)
    });
    if s == fmi2Status_fmi2OK {
        // SAFETY: `st` is a handle from fmi2DeSerializeFMUstate.
        let set = checked(&name, "set state", || unsafe { fmi2SetFMUstate(c, st) });
        if set == fmi2Status_fmi2OK {
            let mut t = 0.0;
            // SAFETY: `t` is writable.
            unsafe { fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
            // SAFETY: `c` is live.
            checked(&name, "step", || unsafe { fmi2DoStep(c, t, 1e-3, 1) });
            read_all(c, &name);
        }
        // SAFETY: `st` is our handle, freed once.
        unsafe { fmi2FreeFMUstate(c, &mut st) };
    }
    // SAFETY: `c` is live and freed once.
    unsafe { fmi2FreeInstance(c) };
    s
}

/// Reads every Real and Integer variable: each value that comes out is finite.
fn read_all(c: fmi2Component, name: &str) {
    for v in vars::VARIABLES {
        match v.var_type {
            vars::VarType::Real => {
                let mut x = 0.0;
                // SAFETY: `c` is live, `x` writable.
                let s = checked(name, v.name, || unsafe { fmi2GetReal(c, &v.vr, 1, &mut x) });
                if s == fmi2Status_fmi2OK {
                    assert!(x.is_finite(), "{} = {x}", v.name);
                }
            }
            vars::VarType::Integer | vars::VarType::Enumeration(_) => {
                let mut n = 0;
                // SAFETY: `c` is live, `n` writable.
                checked(name, v.name, || unsafe {
                    fmi2GetInteger(c, &v.vr, 1, &mut n)
                });
            }
            vars::VarType::String => {}
        }
    }
}

#[test]
fn a_valid_state_deserializes_and_continues() {
    assert_eq!(feed(stepped_state()), fmi2Status_fmi2OK);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_are_refused_with_a_message(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        prop_assert_eq!(feed(&bytes), fmi2Status_fmi2Error);
    }

    #[test]
    fn truncated_states_are_refused(cut in 0usize..100_000) {
        let full = stepped_state();
        let n = cut % full.len();
        prop_assert_eq!(feed(&full[..n]), fmi2Status_fmi2Error);
    }

    #[test]
    fn bit_flips_are_refused(flips in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..8), 1..6)) {
        let mut b = stepped_state().clone();
        for (i, bit) in &flips {
            let k = i.index(b.len());
            b[k] ^= 1 << bit;
        }
        prop_assert_eq!(feed(&b), fmi2Status_fmi2Error);
    }

    /// Behind a valid header and checksum, random payloads and bit-flipped real ones reach the
    /// decoder and the checks; whatever they decode to, the instance answers with a status (and a
    /// message when it is not OK) and nothing non-finite leaves it.
    #[test]
    fn resealed_mutations_reach_the_decoder(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..8), 0..4),
        random in proptest::collection::vec(any::<u8>(), 0..256),
        use_random in any::<bool>(),
    ) {
        let real = stepped_state();
        let mut b = if use_random {
            let mut b = real[..8].to_vec();
            b.extend_from_slice(&random);
            b.extend_from_slice(&[0; 4]);
            b
        } else {
            real.clone()
        };
        let payload = 8..b.len() - 4;
        // An empty random payload has no bit to flip (an Index into nothing panics).
        for (i, bit) in flips.iter().filter(|_| !payload.is_empty()) {
            let k = payload.start + i.index(payload.len());
            b[k] ^= 1 << bit;
        }
        feed(&reseal(b));
    }
}

/// One call of a random sequence.
#[derive(Debug, Clone)]
enum Call {
    Setup(f64),
    EnterInit,
    ExitInit,
    Step(f64),
    StepAt(f64, f64),
    SetReal(u32, f64),
    SetDerivative(u32, i32, f64),
    GetReal(u32),
    GetInteger(u32),
    GetString(u32),
    SetString(u32, &'static str),
    SaveState,
    RestoreState,
    SerializeRoundTrip,
    FreeState,
    Logging(bool),
    Terminate,
    Reset,
    Cancel,
}

fn vr() -> impl Strategy<Value = u32> {
    prop_oneof![
        3 => proptest::sample::select(vars::VARIABLES.iter().map(|v| v.vr).collect::<Vec<_>>()),
        1 => any::<u32>(),
    ]
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -0.05f64..0.05,
        1 => proptest::sample::select(vec![0.0, 1.0, -1.0, 1e3, 1e-12, f64::NAN, f64::INFINITY, -f64::INFINITY]),
        1 => any::<f64>(),
    ]
}

fn call() -> impl Strategy<Value = Call> {
    prop_oneof![
        1 => proptest::sample::select(vec![0.0, 0.5, -1.0, f64::NAN]).prop_map(Call::Setup),
        1 => Just(Call::EnterInit),
        1 => Just(Call::ExitInit),
        3 => proptest::sample::select(vec![1e-3, 2e-3, 5e-3, 0.0, -1e-3]).prop_map(Call::Step),
        1 => (real(), 1e-4f64..5e-3).prop_map(|(t, h)| Call::StepAt(t, h)),
        3 => (vr(), real()).prop_map(|(v, x)| Call::SetReal(v, x)),
        1 => (vr(), -1i32..4, real()).prop_map(|(v, o, x)| Call::SetDerivative(v, o, x)),
        2 => vr().prop_map(Call::GetReal),
        1 => vr().prop_map(Call::GetInteger),
        1 => vr().prop_map(Call::GetString),
        1 => (vr(), proptest::sample::select(vec!["", "ch4_capstan_long_entry.json", "missing.json", "../Cargo.toml"]))
            .prop_map(|(v, s)| Call::SetString(v, s)),
        1 => Just(Call::SaveState),
        1 => Just(Call::RestoreState),
        1 => Just(Call::SerializeRoundTrip),
        1 => Just(Call::FreeState),
        1 => any::<bool>().prop_map(Call::Logging),
        1 => Just(Call::Terminate),
        1 => Just(Call::Reset),
        1 => Just(Call::Cancel),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_call_sequences_always_answer_with_a_status(
        calls in proptest::collection::vec(call(), 1..24),
        initialised in any::<bool>(),
    ) {
        let (c, name) = instantiate();
        if initialised {
            // Half of the sequences start from a running simulation.
            // SAFETY: `c` is a live component.
            unsafe {
                prop_assert_eq!(fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
                prop_assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
            }
        }
        let mut saved: fmi2FMUstate = null_mut();
        let mut time = 0.0;
        for (k, op) in calls.iter().enumerate() {
            let what = format!("call {k} {op:?}");
            // SAFETY (all arms): `c` is a live component; every pointer refers to live locals or
            // to `saved`, a handle of this FMU or null.
            let s = checked(&name, &what, || unsafe {
                match op {
                    Call::Setup(t0) => fmi2SetupExperiment(c, 1, 1e-4, *t0, 0, 0.0),
                    Call::EnterInit => fmi2EnterInitializationMode(c),
                    Call::ExitInit => fmi2ExitInitializationMode(c),
                    Call::Step(h) => fmi2DoStep(c, time, *h, 0),
                    Call::StepAt(t, h) => fmi2DoStep(c, *t, *h, 0),
                    Call::SetReal(v, x) => fmi2SetReal(c, v, 1, x),
                    Call::SetDerivative(v, o, x) => fmi2SetRealInputDerivatives(c, v, 1, o, x),
                    Call::GetReal(v) => {
                        let mut x = 0.0;
                        let s = fmi2GetReal(c, v, 1, &mut x);
                        assert!(s != fmi2Status_fmi2OK || x.is_finite());
                        s
                    }
                    Call::GetInteger(v) => {
                        let mut n = 0;
                        fmi2GetInteger(c, v, 1, &mut n)
                    }
                    Call::GetString(v) => {
                        let mut p: fmi2String = null();
                        let s = fmi2GetString(c, v, 1, &mut p);
                        assert!(s != fmi2Status_fmi2OK || !p.is_null());
                        s
                    }
                    Call::SetString(v, text) => {
                        let t = CString::new(*text).unwrap();
                        let p = t.as_ptr();
                        fmi2SetString(c, v, 1, &p)
                    }
                    Call::SaveState => fmi2GetFMUstate(c, &mut saved),
                    Call::RestoreState => {
                        if saved.is_null() { skipped() } else { fmi2SetFMUstate(c, saved) }
                    }
                    Call::SerializeRoundTrip => {
                        if saved.is_null() {
                            return skipped();
                        }
                        let mut size = 0;
                        let s = fmi2SerializedFMUstateSize(c, saved, &mut size);
                        if s != fmi2Status_fmi2OK {
                            return s;
                        }
                        let mut buf = vec![0 as fmi2Byte; size];
                        let s = fmi2SerializeFMUstate(c, saved, buf.as_mut_ptr(), size);
                        if s != fmi2Status_fmi2OK {
                            return s;
                        }
                        fmi2DeSerializeFMUstate(c, buf.as_ptr(), size, &mut saved)
                    }
                    Call::FreeState => fmi2FreeFMUstate(c, &mut saved),
                    Call::Logging(on) => fmi2SetDebugLogging(c, *on as fmi2Boolean, 0, null()),
                    Call::Terminate => fmi2Terminate(c),
                    Call::Reset => fmi2Reset(c),
                    Call::Cancel => fmi2CancelStep(c),
                }
            });
            let mut t = 0.0;
            // SAFETY: `c` is live, `t` writable.
            if unsafe { fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) } == fmi2Status_fmi2OK {
                time = t;
            }
            let _ = s;
        }
        read_all(c, &name);
        // SAFETY: `saved` is null or our handle; `c` is freed once.
        unsafe {
            fmi2FreeFMUstate(c, &mut saved);
            fmi2FreeInstance(c);
        }
    }
}

/// Stands for a call that was skipped (nothing to restore yet).
fn skipped() -> fmi2Status {
    fmi2Status_fmi2OK
}
