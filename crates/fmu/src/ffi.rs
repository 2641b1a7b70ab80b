//! The FMI 3.0 C functions (`fmi3Functions.h`), co-simulation: each a shell around
//! [`Instance`] that checks its pointers, catches any panic (a panic must not unwind
//! into the importer: it becomes `fmi3Fatal`), and reports a refusal as `fmi3Error` with
//! the reason through the importer's logger. Every function of the standard is
//! exported — an importer may resolve them all (fmpy does) — and those of interfaces
//! this FMU does not declare (model exchange, scheduled execution, clocks, serialised
//! states, directional derivatives) return `fmi3Error` saying so.
//!
//! The types are written out from the standard's headers (`fmi3PlatformTypes.h`):
//! `fmi3Boolean` is C's `bool`, `fmi3ValueReference` a `uint32_t`, `fmi3Status` an
//! `int` enumeration, instances and states opaque pointers.

#![allow(unsafe_code, clippy::missing_safety_doc, missing_docs)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::instance::StepState;
use crate::{FmuError, Instance as Fmu};

type Instance = *mut c_void;
type Environment = *mut c_void;
pub(crate) type FmuState = *mut c_void;
pub(crate) type Status = c_int;
pub(crate) type Vr = u32;
type LogMessage = Option<unsafe extern "C" fn(Environment, Status, *const c_char, *const c_char)>;

pub(crate) const OK: Status = 0;
pub(crate) const ERROR: Status = 3;
pub(crate) const FATAL: Status = 4;

/// What an instance pointer points to.
struct Handle {
    fmu: Fmu,
    name: String,
    env: Environment,
    log: LogMessage,
    logging: bool,
}

/// An instance behind a C pointer that reports through its importer's logger (FMI 3.0's
/// or FMI 2.0's callback).
pub(crate) trait Logs {
    /// Sends `message` about instance `name` with `status` to the importer.
    fn log(&self, status: Status, category: &str, message: &str);
}

impl Logs for Handle {
    fn log(&self, status: Status, category: &str, message: &str) {
        log_to(self.log, self.env, status, category, &format!("{}: {message}", self.name));
    }
}

fn log_to(log: LogMessage, env: Environment, status: Status, category: &str, message: &str) {
    if let Some(f) = log {
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer's callback, given the environment it passed, with two
        // NUL-terminated strings that live across the call.
        unsafe { f(env, status, category.as_ptr(), message.as_ptr()) };
    }
}

/// Runs `f` on the instance behind `instance`, the status its result's; a null pointer
/// or a panic is `Fatal` (the panic's message logged where the logger is known). The
/// statuses are numbered alike in FMI 2.0 and 3.0.
pub(crate) fn with<H: Logs>(
    instance: *mut c_void,
    what: &str,
    f: impl FnOnce(&mut H) -> Result<(), FmuError>,
) -> Status {
    if instance.is_null() {
        return FATAL;
    }
    // SAFETY: a non-null instance is a pointer this library returned from its
    // instantiate function as a `Box<H>` and the importer has not freed (FMI's contract).
    let handle = unsafe { &mut *(instance as *mut H) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *handle))) {
        Ok(Ok(())) => OK,
        Ok(Err(e)) => {
            handle.log(ERROR, "logStatusError", &format!("{what}: {e}"));
            ERROR
        }
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            handle.log(FATAL, "logStatusFatal", &format!("{what}: internal error: {msg}"));
            FATAL
        }
    }
}

/// A slice from an importer's pointer and count (a null pointer with count 0 is empty).
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], FmuError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FmuError::new("a null array with a non-zero length"));
    }
    // SAFETY: the importer passes `n` valid elements at `p` (FMI's contract).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], FmuError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FmuError::new("a null array with a non-zero length"));
    }
    // SAFETY: as `slice`, and the importer does not alias the array during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

pub(crate) fn scalars(nvr: usize, nvalues: usize) -> Result<(), FmuError> {
    if nvr != nvalues {
        return Err(FmuError::new(format!(
            "{nvr} value references and {nvalues} values: every variable of this FMU is a scalar"
        )));
    }
    Ok(())
}

pub(crate) unsafe fn c_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: a NUL-terminated string from the importer.
    Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// Each variable of `vrs` read by `get` into `values` (the importer's arrays).
pub(crate) unsafe fn get_each<T>(
    fmu: &mut Fmu,
    (vrs, n_vrs): (*const Vr, usize),
    (values, n_values): (*mut T, usize),
    get: impl Fn(&mut Fmu, Vr) -> Result<T, FmuError>,
) -> Result<(), FmuError> {
    scalars(n_vrs, n_values)?;
    // SAFETY: the importer's arrays of the lengths it gives.
    let (vrs, values) = unsafe { (slice(vrs, n_vrs)?, slice_mut(values, n_values)?) };
    for (v, &vr) in values.iter_mut().zip(vrs) {
        *v = get(fmu, vr)?;
    }
    Ok(())
}

/// Each variable of `vrs` set by `set` from `values` (the importer's arrays).
pub(crate) unsafe fn set_each<T: Copy>(
    fmu: &mut Fmu,
    (vrs, n_vrs): (*const Vr, usize),
    (values, n_values): (*const T, usize),
    set: impl Fn(&mut Fmu, Vr, T) -> Result<(), FmuError>,
) -> Result<(), FmuError> {
    scalars(n_vrs, n_values)?;
    // SAFETY: the importer's arrays of the lengths it gives.
    let (vrs, values) = unsafe { (slice(vrs, n_vrs)?, slice(values, n_values)?) };
    for (&v, &vr) in values.iter().zip(vrs) {
        set(fmu, vr, v)?;
    }
    Ok(())
}

/// `fmi*GetFMUState`: the instance's state saved into `*state` (a new one where it is
/// null, else the one there overwritten).
pub(crate) unsafe fn save_state(fmu: &Fmu, state: *mut FmuState) -> Result<(), FmuError> {
    if state.is_null() {
        return Err(FmuError::new("FMUState is a null pointer"));
    }
    let saved = fmu.save()?;
    // SAFETY: the importer's out-parameter; a state it passes back is one this library
    // made (or null for a new one).
    unsafe {
        let old = *state as *mut StepState;
        if old.is_null() {
            *state = Box::into_raw(Box::new(saved)) as FmuState;
        } else {
            *old = saved;
        }
    }
    Ok(())
}

/// `fmi*SetFMUState`.
pub(crate) unsafe fn restore_state(fmu: &mut Fmu, state: FmuState) -> Result<(), FmuError> {
    if state.is_null() {
        return Err(FmuError::new("FMUState is a null pointer"));
    }
    // SAFETY: a state this library made by save_state and has not freed.
    fmu.restore(unsafe { &*(state as *const StepState) })
}

/// `fmi*FreeFMUState`: `*state` freed and set to null.
pub(crate) unsafe fn free_state(state: *mut FmuState) {
    if !state.is_null() {
        // SAFETY: the importer's pointer to a state this library made, freed once.
        unsafe {
            if !(*state).is_null() {
                drop(Box::from_raw(*state as *mut StepState));
            }
            *state = std::ptr::null_mut();
        }
    }
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: Instance,
    logging_on: bool,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    with::<Handle>(instance, "fmi3SetDebugLogging", |h| {
        h.logging = logging_on;
        Ok(())
    })
}

#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const Vr,
    _n_required_intermediate: usize,
    env: Environment,
    log: LogMessage,
    _intermediate_update: *const c_void,
) -> Instance {
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Handle, (String, FmuError)> {
        // SAFETY: NUL-terminated strings (or null) from the importer.
        let (name, token, dir) = unsafe { (c_str(instance_name), c_str(token), c_str(resource_path)) };
        let name = name.unwrap_or_else(|| "jounce".into());
        let dir =
            dir.ok_or_else(|| (name.clone(), FmuError::new("resourcePath is null: the FMU reads its case there")))?;
        // FMI 3.0 passes a file-system path; an FMI 2.0-style URI is accepted too.
        let dir = PathBuf::from(dir.strip_prefix("file://").unwrap_or(&dir));
        let fmu = Fmu::new(&dir, token.as_deref()).map_err(|e| (name.clone(), e))?;
        Ok(Handle { fmu, name, env, log, logging: logging_on })
    }));
    match made {
        Ok(Ok(h)) => Box::into_raw(Box::new(h)) as Instance,
        Ok(Err((name, e))) => {
            log_to(log, env, ERROR, "logStatusError", &format!("{name}: fmi3InstantiateCoSimulation: {e}"));
            std::ptr::null_mut()
        }
        Err(_) => {
            log_to(log, env, FATAL, "logStatusFatal", "fmi3InstantiateCoSimulation: internal error");
            std::ptr::null_mut()
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: Environment,
    log: LogMessage,
) -> Instance {
    log_to(log, env, ERROR, "logStatusError", "jounce exports co-simulation FMUs only (no model exchange)");
    std::ptr::null_mut()
}

#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: Environment,
    log: LogMessage,
    _clock_update: *const c_void,
    _lock: *const c_void,
    _unlock: *const c_void,
) -> Instance {
    log_to(log, env, ERROR, "logStatusError", "jounce exports co-simulation FMUs only (no scheduled execution)");
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: Instance) {
    if !instance.is_null() {
        // SAFETY: a pointer this library made by Box::into_raw, freed once (FMI's contract).
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(instance as *mut Handle) }));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: Instance,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Status {
    with::<Handle>(instance, "fmi3EnterInitializationMode", |h| {
        h.fmu.enter_initialization(start_time, stop_time_defined.then_some(stop_time))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: Instance) -> Status {
    with::<Handle>(instance, "fmi3ExitInitializationMode", |h| h.fmu.exit_initialization())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: Instance) -> Status {
    with::<Handle>(instance, "fmi3Terminate", |h| h.fmu.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: Instance) -> Status {
    with::<Handle>(instance, "fmi3Reset", |h| {
        h.fmu.reset();
        if h.logging {
            h.log(OK, "logEvents", "reset to its start values");
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    // SAFETY: the importer's arrays.
    with::<Handle>(instance, "fmi3GetFloat64", |h| unsafe {
        get_each(&mut h.fmu, (vrs, n_vrs), (values, n_values), Fmu::get_f64)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    // SAFETY: the importer's arrays.
    with::<Handle>(instance, "fmi3SetFloat64", |h| unsafe {
        set_each(&mut h.fmu, (vrs, n_vrs), (values, n_values), Fmu::set_f64)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    values: *mut i64,
    n_values: usize,
) -> Status {
    // SAFETY: the importer's arrays.
    with::<Handle>(instance, "fmi3GetInt64", |h| unsafe {
        get_each(&mut h.fmu, (vrs, n_vrs), (values, n_values), |f, vr| f.get_i64(vr))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    values: *const i64,
    n_values: usize,
) -> Status {
    // SAFETY: the importer's arrays.
    with::<Handle>(instance, "fmi3SetInt64", |h| unsafe {
        set_each(&mut h.fmu, (vrs, n_vrs), (values, n_values), Fmu::set_i64)
    })
}

/// A get or set of a type this FMU has no variable of: fine for no variables, else an
/// error naming the first.
fn no_variable_of(instance: Instance, what: &str, ty: &str, vrs: *const Vr, n_vrs: usize) -> Status {
    with::<Handle>(instance, what, |h| {
        // SAFETY: the importer's array of the length it gives.
        let vrs = unsafe { slice(vrs, n_vrs)? };
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => Err(FmuError::new(match h.fmu.variables().get(vr) {
                Some(v) => format!("{:?} (value reference {vr}) is not a {ty} variable", v.name),
                None => format!("no variable has value reference {vr}"),
            })),
        }
    })
}

macro_rules! typed_access {
    ($($get:ident, $set:ident, $ty:ty, $name:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: Instance, vrs: *const Vr, n_vrs: usize, _values: *mut $ty, _n_values: usize,
        ) -> Status {
            no_variable_of(instance, stringify!($get), $name, vrs, n_vrs)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: Instance, vrs: *const Vr, n_vrs: usize, _values: *const $ty, _n_values: usize,
        ) -> Status {
            no_variable_of(instance, stringify!($set), $name, vrs, n_vrs)
        }
    )*};
}

typed_access! {
    fmi3GetFloat32, fmi3SetFloat32, f32, "Float32";
    fmi3GetInt8, fmi3SetInt8, i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16";
    fmi3GetInt32, fmi3SetInt32, i32, "Int32";
    fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32";
    fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64";
    fmi3GetBoolean, fmi3SetBoolean, bool, "Boolean";
    fmi3GetString, fmi3SetString, *const c_char, "String";
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    _sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> Status {
    no_variable_of(instance, "fmi3GetBinary", "Binary", vrs, n_vrs)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    _sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> Status {
    no_variable_of(instance, "fmi3SetBinary", "Binary", vrs, n_vrs)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(instance: Instance, vrs: *const Vr, n_vrs: usize, _values: *mut bool) -> Status {
    no_variable_of(instance, "fmi3GetClock", "Clock", vrs, n_vrs)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: Instance,
    vrs: *const Vr,
    n_vrs: usize,
    _values: *const bool,
) -> Status {
    no_variable_of(instance, "fmi3SetClock", "Clock", vrs, n_vrs)
}

#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Instance,
    current: f64,
    step: f64,
    _no_set_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    with::<Handle>(instance, "fmi3DoStep", |h| {
        let result = h.fmu.do_step(current, step);
        let t = h.fmu.time();
        // SAFETY: the importer's out-parameters, each written where it is not null.
        unsafe {
            for p in [event_handling_needed, early_return] {
                if !p.is_null() {
                    *p = false;
                }
            }
            if !terminate_simulation.is_null() {
                *terminate_simulation = result.is_err();
            }
            if !last_successful_time.is_null() {
                *last_successful_time = t;
            }
        }
        result
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: Instance) -> Status {
    with::<Handle>(instance, "fmi3EnterStepMode", |h| match h.fmu.mode() {
        crate::Mode::Step => Ok(()),
        m => Err(FmuError::new(format!("fmi3EnterStepMode in {m:?} mode: this FMU has no event mode"))),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: Instance, state: *mut FmuState) -> Status {
    // SAFETY: the importer's out-parameter.
    with::<Handle>(instance, "fmi3GetFMUState", |h| unsafe { save_state(&h.fmu, state) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: Instance, state: FmuState) -> Status {
    // SAFETY: a state of this library's.
    with::<Handle>(instance, "fmi3SetFMUState", |h| unsafe { restore_state(&mut h.fmu, state) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: Instance, state: *mut FmuState) -> Status {
    with::<Handle>(instance, "fmi3FreeFMUState", |_| {
        // SAFETY: the importer's pointer to a state of this library's.
        unsafe { free_state(state) };
        Ok(())
    })
}

/// A function of an interface or capability this FMU does not declare.
fn unsupported(instance: Instance, what: &str) -> Status {
    with::<Handle>(instance, what, |_| {
        Err(FmuError::new(
            "not supported: this FMU is FMI 3.0 co-simulation without event mode, clocks, serialised states or \
             derivatives (its modelDescription.xml declares what it does)",
        ))
    })
}

macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: Instance $(, $arg: $ty)*) -> Status {
            $(let _ = $arg;)*
            unsupported(instance, stringify!($name))
        }
    )*};
}

unsupported! {
    fmi3EnterEventMode();
    fmi3GetNumberOfVariableDependencies(_vr: Vr, _n: *mut usize);
    fmi3GetVariableDependencies(_dependent: Vr, _element_indices: *mut usize, _independents: *mut Vr,
        _independent_indices: *mut usize, _kinds: *mut c_int, _n: usize);
    fmi3SerializedFMUStateSize(_state: FmuState, _size: *mut usize);
    fmi3SerializeFMUState(_state: FmuState, _bytes: *mut u8, _size: usize);
    fmi3DeserializeFMUState(_bytes: *const u8, _size: usize, _state: *mut FmuState);
    fmi3GetDirectionalDerivative(_unknowns: *const Vr, _n_unknowns: usize, _knowns: *const Vr, _n_knowns: usize,
        _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize);
    fmi3GetAdjointDerivative(_unknowns: *const Vr, _n_unknowns: usize, _knowns: *const Vr, _n_knowns: usize,
        _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize);
    fmi3EnterConfigurationMode();
    fmi3ExitConfigurationMode();
    fmi3GetIntervalDecimal(_vrs: *const Vr, _n: usize, _intervals: *mut f64, _qualifiers: *mut c_int);
    fmi3GetIntervalFraction(_vrs: *const Vr, _n: usize, _counters: *mut u64, _resolutions: *mut u64,
        _qualifiers: *mut c_int);
    fmi3GetShiftDecimal(_vrs: *const Vr, _n: usize, _shifts: *mut f64);
    fmi3GetShiftFraction(_vrs: *const Vr, _n: usize, _counters: *mut u64, _resolutions: *mut u64);
    fmi3SetIntervalDecimal(_vrs: *const Vr, _n: usize, _intervals: *const f64);
    fmi3SetIntervalFraction(_vrs: *const Vr, _n: usize, _counters: *const u64, _resolutions: *const u64);
    fmi3SetShiftDecimal(_vrs: *const Vr, _n: usize, _shifts: *const f64);
    fmi3SetShiftFraction(_vrs: *const Vr, _n: usize, _counters: *const u64, _resolutions: *const u64);
    fmi3EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates(_need_update: *mut bool, _terminate: *mut bool, _nominals_changed: *mut bool,
        _values_changed: *mut bool, _next_defined: *mut bool, _next: *mut f64);
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(_no_set_state_prior: bool, _enter_event_mode: *mut bool, _terminate: *mut bool);
    fmi3SetTime(_time: f64);
    fmi3SetContinuousStates(_x: *const f64, _n: usize);
    fmi3GetContinuousStateDerivatives(_dx: *mut f64, _n: usize);
    fmi3GetEventIndicators(_z: *mut f64, _n: usize);
    fmi3GetContinuousStates(_x: *mut f64, _n: usize);
    fmi3GetNominalsOfContinuousStates(_nominals: *mut f64, _n: usize);
    fmi3GetNumberOfEventIndicators(_n: *mut usize);
    fmi3GetNumberOfContinuousStates(_n: *mut usize);
    fmi3GetOutputDerivatives(_vrs: *const Vr, _n_vrs: usize, _orders: *const i32, _values: *mut f64, _n_values: usize);
    fmi3ActivateModelPartition(_clock: Vr, _time: f64);
}
