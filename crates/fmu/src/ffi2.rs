//! The FMI 2.0 C functions (`fmi2Functions.h`), co-simulation, for the tools that have
//! not moved to FMI 3.0: the same [`Instance`] behind them as behind the FMI 3.0 ones
//! (`ffi`), with FMI 2.0's types — `fmi2Integer` and `fmi2Boolean` C `int`s, the
//! resources given as a `file:` URI, the logger a printf-style variadic callback in a
//! struct of callbacks — and its calling sequence (`fmi2SetupExperiment` before
//! `fmi2EnterInitializationMode`).

#![allow(unsafe_code, clippy::missing_safety_doc, missing_docs)]

use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::ffi::{
    c_str, free_state, get_each, restore_state, save_state, set_each, slice, with, FmuState, Logs, Status, Vr, ERROR,
    FATAL,
};
use crate::{FmuError, Instance as Fmu};

type Component = *mut c_void;
type Environment = *mut c_void;
/// `fmi2CallbackLogger`: printf-style, the message a format.
type Logger = Option<unsafe extern "C" fn(Environment, *const c_char, Status, *const c_char, *const c_char, ...)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Callbacks {
    logger: Logger,
    allocate_memory: *const c_void,
    free_memory: *const c_void,
    step_finished: *const c_void,
    environment: Environment,
}

struct Handle2 {
    fmu: Fmu,
    name: CString,
    logger: Logger,
    env: Environment,
    /// From `fmi2SetupExperiment`, for `fmi2EnterInitializationMode`.
    start: f64,
    stop: Option<f64>,
}

fn log_with(logger: Logger, env: Environment, name: &CString, status: Status, category: &str, message: &str) {
    if let Some(f) = logger {
        let category = CString::new(category).unwrap_or_default();
        // The message is a printf format: a `%` of its own is written `%%`.
        let message = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
        // SAFETY: the importer's logger with its environment and NUL-terminated strings
        // that live across the call (no format arguments: the message has no `%` left).
        unsafe { f(env, name.as_ptr(), status, category.as_ptr(), message.as_ptr()) };
    }
}

impl Logs for Handle2 {
    fn log(&self, status: Status, category: &str, message: &str) {
        log_with(self.logger, self.env, &self.name, status, category, message);
    }
}

/// The folder of a `file:` URI (`file:///a/b`, `file:/a/b`), percent-decoded.
fn resource_dir(uri: &str) -> Result<PathBuf, FmuError> {
    let path = uri
        .strip_prefix("file://")
        .map(|rest| rest.strip_prefix("localhost").unwrap_or(rest))
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(b) => {
                    out.push(b);
                    i += 3;
                    continue;
                }
                None => return Err(FmuError::new(format!("resourceLocation {uri:?}: a bad percent escape"))),
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out)
        .map(PathBuf::from)
        .map_err(|_| FmuError::new(format!("resourceLocation {uri:?} is not UTF-8")))
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    callbacks: *const Callbacks,
    _visible: c_int,
    _logging_on: c_int,
) -> Component {
    let (logger, env) = if callbacks.is_null() {
        (None, std::ptr::null_mut())
    } else {
        // SAFETY: the importer's callback struct, alive while the instance is.
        unsafe { ((*callbacks).logger, (*callbacks).environment) }
    };
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Handle2, (CString, FmuError)> {
        // SAFETY: NUL-terminated strings (or null) from the importer.
        let (name, guid, uri) = unsafe { (c_str(instance_name), c_str(guid), c_str(resource_location)) };
        let name = CString::new(name.unwrap_or_else(|| "jounce".into())).unwrap_or_default();
        let fail = |e: FmuError| (name.clone(), e);
        if fmu_type != 1 {
            return Err(fail(FmuError::new(
                "jounce exports co-simulation FMUs only (fmuType must be fmi2CoSimulation)",
            )));
        }
        let uri =
            uri.ok_or_else(|| fail(FmuError::new("fmuResourceLocation is null: the FMU reads its case there")))?;
        let dir = resource_dir(&uri).map_err(fail)?;
        let fmu = Fmu::new(&dir, guid.as_deref()).map_err(fail)?;
        Ok(Handle2 { fmu, name, logger, env, start: 0.0, stop: None })
    }));
    match made {
        Ok(Ok(h)) => Box::into_raw(Box::new(h)) as Component,
        Ok(Err((name, e))) => {
            log_with(logger, env, &name, ERROR, "logStatusError", &format!("fmi2Instantiate: {e}"));
            std::ptr::null_mut()
        }
        Err(_) => {
            log_with(logger, env, &CString::default(), FATAL, "logStatusFatal", "fmi2Instantiate: internal error");
            std::ptr::null_mut()
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        // SAFETY: a pointer this library made by Box::into_raw, freed once (FMI's contract).
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Handle2) }));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    _logging_on: c_int,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    with::<Handle2>(c, "fmi2SetDebugLogging", |_| Ok(()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: c_int,
    stop_time: f64,
) -> Status {
    with::<Handle2>(c, "fmi2SetupExperiment", |h| {
        h.start = start_time;
        h.stop = (stop_time_defined != 0).then_some(stop_time);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    with::<Handle2>(c, "fmi2EnterInitializationMode", |h| h.fmu.enter_initialization(h.start, h.stop))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    with::<Handle2>(c, "fmi2ExitInitializationMode", |h| h.fmu.exit_initialization())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    with::<Handle2>(c, "fmi2Terminate", |h| h.fmu.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    with::<Handle2>(c, "fmi2Reset", |h| {
        h.fmu.reset();
        h.start = 0.0;
        h.stop = None;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: Component, vrs: *const Vr, n: usize, values: *mut f64) -> Status {
    // SAFETY: the importer's arrays of `n` elements.
    with::<Handle2>(c, "fmi2GetReal", |h| unsafe { get_each(&mut h.fmu, (vrs, n), (values, n), Fmu::get_f64) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: Component, vrs: *const Vr, n: usize, values: *const f64) -> Status {
    // SAFETY: the importer's arrays of `n` elements.
    with::<Handle2>(c, "fmi2SetReal", |h| unsafe { set_each(&mut h.fmu, (vrs, n), (values, n), Fmu::set_f64) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: Component, vrs: *const Vr, n: usize, values: *mut c_int) -> Status {
    // SAFETY: the importer's arrays of `n` elements.
    with::<Handle2>(c, "fmi2GetInteger", |h| unsafe {
        get_each(&mut h.fmu, (vrs, n), (values, n), |f, vr| {
            let i = f.get_i64(vr)?;
            c_int::try_from(i).map_err(|_| FmuError::new(format!("value reference {vr}: {i} exceeds fmi2Integer")))
        })
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: Component, vrs: *const Vr, n: usize, values: *const c_int) -> Status {
    // SAFETY: the importer's arrays of `n` elements.
    with::<Handle2>(c, "fmi2SetInteger", |h| unsafe {
        set_each(&mut h.fmu, (vrs, n), (values, n), |f, vr, v: c_int| f.set_i64(vr, i64::from(v)))
    })
}

/// A get or set of a type this FMU has no variable of.
fn none_of(c: Component, what: &str, ty: &str, vrs: *const Vr, n: usize) -> Status {
    with::<Handle2>(c, what, |h| {
        // SAFETY: the importer's array of `n` elements.
        match unsafe { slice(vrs, n)? }.first() {
            None => Ok(()),
            Some(&vr) => Err(FmuError::new(match h.fmu.variables().get(vr) {
                Some(v) => format!("{:?} (value reference {vr}) is not a {ty} variable", v.name),
                None => format!("no variable has value reference {vr}"),
            })),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: Component, vrs: *const Vr, n: usize, _v: *mut c_int) -> Status {
    none_of(c, "fmi2GetBoolean", "Boolean", vrs, n)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: Component, vrs: *const Vr, n: usize, _v: *const c_int) -> Status {
    none_of(c, "fmi2SetBoolean", "Boolean", vrs, n)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(c: Component, vrs: *const Vr, n: usize, _v: *mut *const c_char) -> Status {
    none_of(c, "fmi2GetString", "String", vrs, n)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(c: Component, vrs: *const Vr, n: usize, _v: *const *const c_char) -> Status {
    none_of(c, "fmi2SetString", "String", vrs, n)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: Component, current: f64, step: f64, _no_set_prior: c_int) -> Status {
    with::<Handle2>(c, "fmi2DoStep", |h| h.fmu.do_step(current, step))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status {
    with::<Handle2>(c, "fmi2GetRealStatus", |h| {
        // fmi2LastSuccessfulTime.
        if kind != 2 || value.is_null() {
            return Err(FmuError::new(format!("status kind {kind}: only fmi2LastSuccessfulTime (2) is a Real status")));
        }
        // SAFETY: the importer's out-parameter.
        unsafe { *value = h.fmu.time() };
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status {
    // SAFETY: the importer's out-parameter.
    with::<Handle2>(c, "fmi2GetFMUstate", |h| unsafe { save_state(&h.fmu, state) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status {
    // SAFETY: a state of this library's.
    with::<Handle2>(c, "fmi2SetFMUstate", |h| unsafe { restore_state(&mut h.fmu, state) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status {
    with::<Handle2>(c, "fmi2FreeFMUstate", |_| {
        // SAFETY: the importer's pointer to a state of this library's.
        unsafe { free_state(state) };
        Ok(())
    })
}

fn unsupported(c: Component, what: &str) -> Status {
    with::<Handle2>(c, what, |_| {
        Err(FmuError::new(
            "not supported: this FMU is FMI 2.0 co-simulation without serialised states, derivatives, input \
             interpolation or asynchronous steps (its modelDescription.xml declares what it does)",
        ))
    })
}

macro_rules! unsupported2 {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Component $(, $arg: $ty)*) -> Status {
            $(let _ = $arg;)*
            unsupported(c, stringify!($name))
        }
    )*};
}

unsupported2! {
    fmi2SerializedFMUstateSize(_state: FmuState, _size: *mut usize);
    fmi2SerializeFMUstate(_state: FmuState, _bytes: *mut c_char, _size: usize);
    fmi2DeSerializeFMUstate(_bytes: *const c_char, _size: usize, _state: *mut FmuState);
    fmi2GetDirectionalDerivative(_unknowns: *const Vr, _n_unknowns: usize, _knowns: *const Vr, _n_knowns: usize,
        _dv_known: *const f64, _dv_unknown: *mut f64);
    fmi2SetRealInputDerivatives(_vrs: *const Vr, _n: usize, _orders: *const c_int, _values: *const f64);
    fmi2GetRealOutputDerivatives(_vrs: *const Vr, _n: usize, _orders: *const c_int, _values: *mut f64);
    fmi2CancelStep();
    fmi2GetStatus(_kind: c_int, _value: *mut c_int);
    fmi2GetIntegerStatus(_kind: c_int, _value: *mut c_int);
    fmi2GetBooleanStatus(_kind: c_int, _value: *mut c_int);
    fmi2GetStringStatus(_kind: c_int, _value: *mut *const c_char);
}

#[cfg(test)]
mod tests {
    use super::resource_dir;

    #[test]
    fn a_resource_uri_is_a_folder() {
        for (uri, dir) in [
            ("file:///tmp/fmu/resources", "/tmp/fmu/resources"),
            ("file://localhost/tmp/fmu/resources/", "/tmp/fmu/resources/"),
            ("file:/tmp/a%20b/resources", "/tmp/a b/resources"),
            ("/tmp/plain", "/tmp/plain"),
        ] {
            assert_eq!(resource_dir(uri).unwrap().to_str().unwrap(), dir, "{uri}");
        }
        for bad in ["file:///tmp/%zz", "file:///tmp/%2"] {
            assert!(resource_dir(bad).unwrap_err().to_string().contains("percent"), "{bad}");
        }
    }
}
