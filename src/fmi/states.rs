//! The FMI 2.0 Co-Simulation state machine of an instance (FMI 2.0 §4.2.4, the table of the
//! functions allowed in each state): the states as bit flags, and one table with the mask of the
//! states in which each exported function may be called, as the Reference FMUs keep it. Every
//! exported function of [`super`] names its entry of [`Func`]; nothing else decides whether a call
//! is allowed.

/// The states of an instance (bit flags, so that a mask is a set of states).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ModelState {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    StepFailed = 8,
    Terminated = 16,
    Error = 32,
    Fatal = 64,
}

impl ModelState {
    /// The state's bit.
    pub const fn bit(self) -> u32 {
        self as u32
    }

    /// The state's name as the FMI 2.0 standard spells it (for log messages).
    pub const fn name(self) -> &'static str {
        match self {
            ModelState::Instantiated => "instantiated",
            ModelState::InitializationMode => "initializationMode",
            ModelState::StepComplete => "stepComplete",
            ModelState::StepFailed => "stepFailed",
            ModelState::Terminated => "terminated",
            ModelState::Error => "error",
            ModelState::Fatal => "fatal",
        }
    }
}

pub const INSTANTIATED: u32 = ModelState::Instantiated.bit();
pub const INIT: u32 = ModelState::InitializationMode.bit();
pub const STEP_COMPLETE: u32 = ModelState::StepComplete.bit();
pub const STEP_FAILED: u32 = ModelState::StepFailed.bit();
pub const TERMINATED: u32 = ModelState::Terminated.bit();
pub const ERROR: u32 = ModelState::Error.bit();

/// Every state but fatal.
const ANY: u32 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// From initialization mode on (values exist).
const AFTER_INIT: u32 = INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// Where a step has been attempted.
const STEPPED: u32 = STEP_COMPLETE | STEP_FAILED | TERMINATED;

/// An exported function: its name (the prefix of its log messages) and the states it is allowed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Func {
    pub name: &'static str,
    pub mask: u32,
}

const fn f(name: &'static str, mask: u32) -> Func {
    Func { name, mask }
}

impl Func {
    pub const SET_DEBUG_LOGGING: Func = f("fmi2SetDebugLogging", ANY);
    pub const INSTANTIATE: Func = f("fmi2Instantiate", 0);
    pub const FREE_INSTANCE: Func = f("fmi2FreeInstance", ANY | ModelState::Fatal.bit());
    pub const SETUP_EXPERIMENT: Func = f("fmi2SetupExperiment", INSTANTIATED);
    pub const ENTER_INITIALIZATION_MODE: Func = f("fmi2EnterInitializationMode", INSTANTIATED);
    pub const EXIT_INITIALIZATION_MODE: Func = f("fmi2ExitInitializationMode", INIT);
    pub const TERMINATE: Func = f("fmi2Terminate", STEP_COMPLETE | STEP_FAILED);
    pub const RESET: Func = f("fmi2Reset", ANY);
    pub const GET_REAL: Func = f("fmi2GetReal", AFTER_INIT);
    pub const GET_INTEGER: Func = f("fmi2GetInteger", AFTER_INIT);
    pub const GET_BOOLEAN: Func = f("fmi2GetBoolean", AFTER_INIT);
    pub const GET_STRING: Func = f("fmi2GetString", AFTER_INIT);
    pub const SET_REAL: Func = f("fmi2SetReal", INSTANTIATED | INIT | STEP_COMPLETE);
    pub const SET_INTEGER: Func = f("fmi2SetInteger", INSTANTIATED | INIT | STEP_COMPLETE);
    pub const SET_BOOLEAN: Func = f("fmi2SetBoolean", INSTANTIATED | INIT | STEP_COMPLETE);
    pub const SET_STRING: Func = f("fmi2SetString", INSTANTIATED | INIT);
    pub const GET_FMU_STATE: Func = f("fmi2GetFMUstate", ANY);
    pub const SET_FMU_STATE: Func = f("fmi2SetFMUstate", ANY);
    pub const FREE_FMU_STATE: Func = f("fmi2FreeFMUstate", ANY);
    pub const SERIALIZED_FMU_STATE_SIZE: Func = f("fmi2SerializedFMUstateSize", ANY);
    pub const SERIALIZE_FMU_STATE: Func = f("fmi2SerializeFMUstate", ANY);
    pub const DESERIALIZE_FMU_STATE: Func = f("fmi2DeSerializeFMUstate", ANY);
    pub const GET_DIRECTIONAL_DERIVATIVE: Func = f("fmi2GetDirectionalDerivative", AFTER_INIT);
    pub const SET_REAL_INPUT_DERIVATIVES: Func = f(
        "fmi2SetRealInputDerivatives",
        INSTANTIATED | INIT | STEP_COMPLETE,
    );
    pub const GET_REAL_OUTPUT_DERIVATIVES: Func =
        f("fmi2GetRealOutputDerivatives", STEPPED | ERROR);
    pub const DO_STEP: Func = f("fmi2DoStep", STEP_COMPLETE);
    pub const CANCEL_STEP: Func = f("fmi2CancelStep", STEP_COMPLETE | STEP_FAILED);
    pub const GET_STATUS: Func = f("fmi2GetStatus", STEPPED);
    pub const GET_REAL_STATUS: Func = f("fmi2GetRealStatus", STEPPED);
    pub const GET_INTEGER_STATUS: Func = f("fmi2GetIntegerStatus", STEPPED);
    pub const GET_BOOLEAN_STATUS: Func = f("fmi2GetBooleanStatus", STEPPED);
    pub const GET_STRING_STATUS: Func = f("fmi2GetStringStatus", STEPPED);

    /// Whether the function may be called in state `s`.
    pub const fn allows(self, s: ModelState) -> bool {
        self.mask & s.bit() != 0
    }
}

/// The FMI log categories of the FMU (declared in `modelDescription.xml`, in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// Lifecycle events.
    Events = 0,
    /// Calls that return fmi2Warning.
    StatusWarning = 1,
    /// Calls that return fmi2Discard: why the step could not be completed.
    StatusDiscard = 2,
    /// Calls that return fmi2Error.
    StatusError = 3,
    /// Calls that return fmi2Fatal.
    StatusFatal = 4,
    /// Every message.
    All = 5,
}

impl LogCategory {
    /// Every category, in modelDescription order.
    pub const ALL: [LogCategory; 6] = [
        LogCategory::Events,
        LogCategory::StatusWarning,
        LogCategory::StatusDiscard,
        LogCategory::StatusError,
        LogCategory::StatusFatal,
        LogCategory::All,
    ];

    /// The category's name in the modelDescription.
    pub const fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusDiscard => "logStatusDiscard",
            LogCategory::StatusError => "logStatusError",
            LogCategory::StatusFatal => "logStatusFatal",
            LogCategory::All => "logAll",
        }
    }

    /// The category's description in the modelDescription.
    pub const fn description(self) -> &'static str {
        match self {
            LogCategory::Events => {
                "Lifecycle events: instantiation, initialization, reset, termination, state handling"
            }
            LogCategory::StatusWarning => "Calls that return fmi2Warning, with the reason",
            LogCategory::StatusDiscard => {
                "Calls that return fmi2Discard, with the reason (sent also with logging off)"
            }
            LogCategory::StatusError => {
                "Calls that return fmi2Error, with the reason (sent also with logging off)"
            }
            LogCategory::StatusFatal => {
                "Calls that return fmi2Fatal, with the reason (sent also with logging off)"
            }
            LogCategory::All => "Every message",
        }
    }

    /// The category by its modelDescription name.
    pub fn from_name(name: &str) -> Option<LogCategory> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Whether the reason of a failed call is sent even with logging off, unless the master
    /// switches the category off explicitly (the Reference FMUs report errors the same way).
    pub const fn reports_failure(self) -> bool {
        matches!(
            self,
            LogCategory::StatusDiscard | LogCategory::StatusError | LogCategory::StatusFatal
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categories_are_indexed_in_order() {
        for (k, c) in LogCategory::ALL.into_iter().enumerate() {
            assert_eq!(c as usize, k);
            assert_eq!(LogCategory::from_name(c.name()), Some(c));
        }
    }

    #[test]
    fn masks_follow_the_standard() {
        // A few rows of the FMI 2.0 Co-Simulation state table.
        assert!(Func::SET_FMU_STATE.allows(ModelState::Instantiated));
        assert!(!Func::DO_STEP.allows(ModelState::StepFailed));
        assert!(Func::GET_REAL.allows(ModelState::StepFailed));
        assert!(!Func::GET_REAL.allows(ModelState::Instantiated));
        assert!(Func::RESET.allows(ModelState::Error));
        assert!(!Func::RESET.allows(ModelState::Fatal));
        assert!(!Func::SET_STRING.allows(ModelState::StepComplete));
    }
}
