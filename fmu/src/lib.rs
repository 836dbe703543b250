//! # tvc-plant: the TVC plant as an FMI 3.0 co-simulation FMU
//!
//! The FMI 3.0 C functions, written by hand over the core's engine: the `fmi-export` crate
//! (0.3) builds its variables from one struct field each and its packaging needs
//! `cargo install cargo-fmi`; this FMU's variables are the engine's own telemetry table with
//! units and descriptions, an enumerated structural parameter and an internal step, and
//! the co-simulation interface is some forty short functions. `cargo fmu` (the bundler,
//! `src/bin/bundle.rs`) zips the library with the `modelDescription.xml` that
//! [`description::model_description`] writes from the same table.
//!
//! The C boundary is the one place the workspace allows `unsafe`: every pointer the
//! importer hands in is checked for null and read for the length it gives, and no panic
//! crosses it (each call runs under `catch_unwind` and a panic becomes `fmi3Fatal`).

// The FMI C ABI takes raw pointers; each use is bounded by the counts the standard gives.
#![allow(unsafe_code)]

pub mod description;
pub mod instance;
pub mod variables;

use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::description::INSTANTIATION_TOKEN;
use crate::instance::{Instance, Mode};

/// `fmi3Status`.
pub type Status = i32;
/// `fmi3OK`.
pub const OK: Status = 0;
/// `fmi3Error`.
pub const ERROR: Status = 3;
/// `fmi3Fatal`.
pub const FATAL: Status = 4;

/// `fmi3LogMessageCallback`.
pub type Logger = Option<unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char)>;

/// An instance with the importer's logger.
struct Handle {
    name: CString,
    env: *mut c_void,
    logger: Logger,
    logging: bool,
    inner: Instance,
}

impl Handle {
    fn log(&self, status: Status, message: &str) {
        if let Some(f) = self.logger {
            let category = if status >= ERROR { c"logStatusError" } else { c"logEvents" };
            let text = CString::new(format!("{}: {message}", self.name.to_string_lossy()).replace('\0', " "))
                .unwrap_or_default();
            // SAFETY: the importer's callback, with its own environment and NUL-terminated strings.
            unsafe { f(self.env, status, category.as_ptr(), text.as_ptr()) };
        }
    }
}

/// Run `f` on the instance: a refusal is logged and returned as `fmi3Error`, a panic as
/// `fmi3Fatal`.
fn with(instance: *mut c_void, f: impl FnOnce(&mut Instance) -> Result<(), String>) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null instance is one `fmi3InstantiateCoSimulation` returned, not freed.
    let h = unsafe { &mut *instance.cast::<Handle>() };
    match catch_unwind(AssertUnwindSafe(|| f(&mut h.inner))) {
        Ok(Ok(())) => OK,
        Ok(Err(why)) => {
            h.log(ERROR, &why);
            ERROR
        }
        Err(_) => {
            h.inner.mode = Mode::Terminated;
            h.log(FATAL, "internal error (a panic in the engine); the instance is unusable");
            FATAL
        }
    }
}

/// The slice of `n` elements at `p` (empty when `n` is 0, whatever `p` is).
///
/// # Safety
/// `p` points to `n` readable elements when `n > 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err("a null array".into());
    }
    // SAFETY: the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// `p` points to `n` writable elements when `n > 0`.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err("a null array".into());
    }
    // SAFETY: the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

fn counts(nvr: usize, n: usize) -> Result<(), String> {
    if nvr == n { Ok(()) } else { Err(format!("{nvr} value references but {n} values (no arrays here)")) }
}

/// FMI 3.0 `fmi3GetVersion`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// FMI 3.0's contract for `fmi3SetDebugLogging`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: *mut c_void,
    on: bool,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: an instance this library made.
    unsafe { (*instance.cast::<Handle>()).logging = on };
    OK
}

/// # Safety
/// FMI 3.0's contract for `fmi3InstantiateCoSimulation`: NUL-terminated strings or null.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    name: *const c_char,
    token: *const c_char,
    _resources: *const c_char,
    _visible: bool,
    logging: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const u32,
    _n_required: usize,
    env: *mut c_void,
    logger: Logger,
    _intermediate_update: *const c_void,
) -> *mut c_void {
    // SAFETY: the importer's NUL-terminated strings.
    let text = |p: *const c_char| (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
    let name = CString::new(text(name).unwrap_or_else(|| "tvc-plant".into())).unwrap_or_default();
    let h = Handle { name, env, logger, logging, inner: Instance::default() };
    if text(token).as_deref() != Some(INSTANTIATION_TOKEN) {
        h.log(ERROR, "the instantiation token is not this FMU's: its modelDescription.xml and binary differ");
        return std::ptr::null_mut();
    }
    Box::into_raw(Box::new(h)).cast()
}

/// # Safety
/// `instance` is null or one this library made and not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: made by Box::into_raw in fmi3InstantiateCoSimulation.
        drop(unsafe { Box::from_raw(instance.cast::<Handle>()) });
    }
}

/// FMI 3.0 `fmi3EnterInitializationMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Status {
    with(instance, |i| i.enter_initialization(start_time))
}

/// FMI 3.0 `fmi3ExitInitializationMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> Status {
    with(instance, Instance::exit_initialization)
}

/// FMI 3.0 `fmi3EnterStepMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterStepMode(instance: *mut c_void) -> Status {
    with(instance, |i| if i.mode == Mode::Step { Ok(()) } else { Err("not initialized".into()) })
}

/// FMI 3.0 `fmi3Terminate`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3Terminate(instance: *mut c_void) -> Status {
    with(instance, |i| {
        i.terminate();
        Ok(())
    })
}

/// FMI 3.0 `fmi3Reset`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3Reset(instance: *mut c_void) -> Status {
    with(instance, |i| {
        i.reset();
        Ok(())
    })
}

/// # Safety
/// FMI 3.0's contract for `fmi3DoStep`: the out-pointers are writable or null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    t: f64,
    h: f64,
    _no_set_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    let mut reached = t;
    let status = with(instance, |i| {
        reached = i.do_step(t, h)?;
        Ok(())
    });
    // SAFETY: the importer's out-pointers, each checked for null.
    unsafe {
        for (p, v) in [(event_handling_needed, false), (early_return, false), (terminate, status != OK)] {
            if !p.is_null() {
                *p = v;
            }
        }
        if !last_successful_time.is_null() {
            *last_successful_time = reached;
        }
    }
    status
}

/// The body of every getter: the importer's arrays checked, then each value reference's
/// value from `get`.
///
/// # Safety
/// `vr` and `values` hold `nvr` and `n` elements.
unsafe fn get_each<T>(
    instance: *mut c_void,
    (vr, nvr): (*const u32, usize),
    (values, n): (*mut T, usize),
    get: impl Fn(&mut Instance, u32) -> Result<T, String>,
) -> Status {
    with(instance, |i| {
        counts(nvr, n)?;
        // SAFETY: the importer's arrays of the lengths it gives.
        let (vr, values) = unsafe { (slice(vr, nvr)?, slice_mut(values, n)?) };
        for (r, v) in vr.iter().zip(values) {
            *v = get(i, *r)?;
        }
        Ok(())
    })
}

/// The body of every setter: the importer's arrays checked, then each value given to `set`.
///
/// # Safety
/// `vr` and `values` hold `nvr` and `n` elements.
unsafe fn set_each<T: Copy>(
    instance: *mut c_void,
    (vr, nvr): (*const u32, usize),
    (values, n): (*const T, usize),
    set: impl Fn(&mut Instance, u32, T) -> Result<(), String>,
) -> Status {
    with(instance, |i| {
        counts(nvr, n)?;
        // SAFETY: the importer's arrays of the lengths it gives.
        let (vr, values) = unsafe { (slice(vr, nvr)?, slice(values, n)?) };
        vr.iter().zip(values).try_for_each(|(r, v)| set(i, *r, *v))
    })
}

/// A getter and a setter of one FMI type, `$get` reading each value with `$read`, `$set`
/// writing each with `$write`.
macro_rules! accessors {
    ($get:ident, $set:ident, $t:ty, $read:expr, $write:expr) => {
        #[doc = concat!("FMI 3.0 `", stringify!($get), "`.")]
        ///
        /// # Safety
        /// `vr` and `values` hold `nvr` and `n` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            instance: *mut c_void,
            vr: *const u32,
            nvr: usize,
            values: *mut $t,
            n: usize,
        ) -> Status {
            // SAFETY: the importer's arrays, as the standard bounds them.
            unsafe { get_each(instance, (vr, nvr), (values, n), $read) }
        }

        #[doc = concat!("FMI 3.0 `", stringify!($set), "`.")]
        ///
        /// # Safety
        /// `vr` and `values` hold `nvr` and `n` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            instance: *mut c_void,
            vr: *const u32,
            nvr: usize,
            values: *const $t,
            n: usize,
        ) -> Status {
            // SAFETY: the importer's arrays, as the standard bounds them.
            unsafe { set_each(instance, (vr, nvr), (values, n), $write) }
        }
    };
}

accessors!(fmi3GetFloat64, fmi3SetFloat64, f64, |i, r| i.get_f64(r), |i, r, v| i.set_f64(r, v));
// The integers go through `i64` (Int32 variables, enumerations as Int64, Booleans).
accessors!(
    fmi3GetInt32,
    fmi3SetInt32,
    i32,
    |i, r| i32::try_from(i.get_int(r)?).map_err(|e| e.to_string()),
    |i, r, v| i.set_int(r, i64::from(v))
);
accessors!(fmi3GetInt64, fmi3SetInt64, i64, |i, r| i.get_int(r), |i, r, v| i.set_int(r, v));
accessors!(fmi3GetBoolean, fmi3SetBoolean, bool, |i, r| Ok(i.get_int(r)? != 0), |i, r, v| i.set_int(r, i64::from(v)));

/// The getters and setters of types this FMU has no variable of: an error naming the type.
macro_rules! none_of {
    ($($get:ident, $set:ident, $t:ty, $what:literal;)*) => {$(
        #[doc = concat!("FMI 3.0 `", stringify!($get), "`.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $get(instance: *mut c_void, _vr: *const u32, nvr: usize, _values: *mut $t, _n: usize) -> Status {
            with(instance, |_| if nvr == 0 { Ok(()) } else { Err(concat!("this FMU has no ", $what, " variable").into()) })
        }
        #[doc = concat!("FMI 3.0 `", stringify!($set), "`.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $set(instance: *mut c_void, _vr: *const u32, nvr: usize, _values: *const $t, _n: usize) -> Status {
            with(instance, |_| if nvr == 0 { Ok(()) } else { Err(concat!("this FMU has no ", $what, " variable").into()) })
        }
    )*};
}

none_of! {
    fmi3GetFloat32, fmi3SetFloat32, f32, "Float32";
    fmi3GetInt8, fmi3SetInt8, i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32";
    fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64";
    fmi3GetString, fmi3SetString, *const c_char, "String";
}

/// The rest of FMI 3.0's common and co-simulation functions: capabilities the model
/// description does not declare (binaries, clocks, FMU state, derivatives, event mode).
/// Each answers `fmi3Error` with a message, as the standard asks of an undeclared one.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $t:ty),*) $what:literal;)*) => {$(
        #[doc = concat!("FMI 3.0 `", stringify!($name), "`.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $name(instance: *mut c_void, $($arg: $t),*) -> Status {
            $(let _ = $arg;)*
            with(instance, |_| Err(concat!($what, " is not supported by this FMU").into()))
        }
    )*};
}

unsupported! {
    fmi3GetBinary(a: *const u32, b: usize, c: *mut usize, d: *mut *const u8, e: usize) "Binary";
    fmi3SetBinary(a: *const u32, b: usize, c: *const usize, d: *const *const u8, e: usize) "Binary";
    fmi3GetClock(a: *const u32, b: usize, c: *mut bool) "a clock";
    fmi3SetClock(a: *const u32, b: usize, c: *const bool) "a clock";
    fmi3GetNumberOfVariableDependencies(a: u32, b: *mut usize) "dependency information";
    fmi3GetVariableDependencies(a: u32, b: *mut usize, c: *mut u32, d: *mut usize, e: *mut i32, f: usize) "dependency information";
    fmi3GetFMUState(a: *mut *mut c_void) "getting the FMU state";
    fmi3SetFMUState(a: *mut c_void) "setting the FMU state";
    fmi3FreeFMUState(a: *mut *mut c_void) "the FMU state";
    fmi3SerializedFMUStateSize(a: *mut c_void, b: *mut usize) "serializing the FMU state";
    fmi3SerializeFMUState(a: *mut c_void, b: *mut u8, c: usize) "serializing the FMU state";
    fmi3DeserializeFMUState(a: *const u8, b: usize, c: *mut *mut c_void) "serializing the FMU state";
    fmi3GetDirectionalDerivative(a: *const u32, b: usize, c: *const u32, d: usize, e: *const f64, f: usize, g: *mut f64, h: usize) "a directional derivative";
    fmi3GetAdjointDerivative(a: *const u32, b: usize, c: *const u32, d: usize, e: *const f64, f: usize, g: *mut f64, h: usize) "an adjoint derivative";
    fmi3EnterConfigurationMode() "configuration mode";
    fmi3ExitConfigurationMode() "configuration mode";
    fmi3GetIntervalDecimal(a: *const u32, b: usize, c: *mut f64, d: *mut i32) "a clock";
    fmi3GetIntervalFraction(a: *const u32, b: usize, c: *mut u64, d: *mut u64, e: *mut i32) "a clock";
    fmi3GetShiftDecimal(a: *const u32, b: usize, c: *mut f64) "a clock";
    fmi3GetShiftFraction(a: *const u32, b: usize, c: *mut u64, d: *mut u64) "a clock";
    fmi3SetIntervalDecimal(a: *const u32, b: usize, c: *const f64) "a clock";
    fmi3SetIntervalFraction(a: *const u32, b: usize, c: *const u64, d: *const u64) "a clock";
    fmi3SetShiftDecimal(a: *const u32, b: usize, c: *const f64) "a clock";
    fmi3SetShiftFraction(a: *const u32, b: usize, c: *const u64, d: *const u64) "a clock";
    fmi3EvaluateDiscreteStates() "event mode";
    fmi3UpdateDiscreteStates(a: *mut bool, b: *mut bool, c: *mut bool, d: *mut bool, e: *mut bool, f: *mut f64) "event mode";
    fmi3EnterEventMode() "event mode";
    fmi3GetOutputDerivatives(a: *const u32, b: usize, c: *const i32, d: *mut f64, e: usize) "output derivatives";
    fmi3ActivateModelPartition(a: u32, b: f64) "scheduled execution";
    fmi3EnterContinuousTimeMode() "model exchange";
    fmi3CompletedIntegratorStep(a: bool, b: *mut bool, c: *mut bool) "model exchange";
    fmi3SetTime(a: f64) "model exchange";
    fmi3SetContinuousStates(a: *const f64, b: usize) "model exchange";
    fmi3GetContinuousStateDerivatives(a: *mut f64, b: usize) "model exchange";
    fmi3GetEventIndicators(a: *mut f64, b: usize) "model exchange";
    fmi3GetContinuousStates(a: *mut f64, b: usize) "model exchange";
    fmi3GetNominalsOfContinuousStates(a: *mut f64, b: usize) "model exchange";
    fmi3GetNumberOfEventIndicators(a: *mut usize) "model exchange";
    fmi3GetNumberOfContinuousStates(a: *mut usize) "model exchange";
}

/// FMI 3.0 `fmi3InstantiateModelExchange`: this FMU is for co-simulation only (null).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3InstantiateModelExchange(
    _name: *const c_char,
    _token: *const c_char,
    _resources: *const c_char,
    _visible: bool,
    _logging: bool,
    _env: *mut c_void,
    _logger: Logger,
) -> *mut c_void {
    std::ptr::null_mut()
}

/// FMI 3.0 `fmi3InstantiateScheduledExecution`: this FMU is for co-simulation only (null).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    _name: *const c_char,
    _token: *const c_char,
    _resources: *const c_char,
    _visible: bool,
    _logging: bool,
    _env: *mut c_void,
    _logger: Logger,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> *mut c_void {
    std::ptr::null_mut()
}
