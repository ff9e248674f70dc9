//! The context: worker threads, log and progress callbacks, cancellation, the memory limit.
use std::ffi::{c_void, CStr, CString};
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;
use std::sync::Mutex;

use lightgraph_sys as sys;

use crate::error::{check, Error, Result};

/// What `Context::color_names` lists from the OpenColorIO config.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorNames {
    /// Colour spaces, for the `color_space` parameters.
    Spaces,
    /// Displays, for the image parameter `display`.
    Displays,
    /// Views of a display, for `view`.
    Views,
    /// Looks, for `look`.
    Looks,
}

impl ColorNames {
    fn code(self) -> i32 {
        match self {
            ColorNames::Spaces => sys::LG_COLOR_SPACES as i32,
            ColorNames::Displays => sys::LG_COLOR_DISPLAYS as i32,
            ColorNames::Views => sys::LG_COLOR_VIEWS as i32,
            ColorNames::Looks => sys::LG_COLOR_LOOKS as i32,
        }
    }
}

fn c_string(text: &str, what: &str) -> Result<CString> {
    CString::new(text).map_err(|_| Error::invalid(format!("{what} contains a NUL byte")))
}

/// Log levels of the library.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    Debug,
    Info,
    Warning,
    Error,
}

impl LogLevel {
    fn code(self) -> i32 {
        match self {
            LogLevel::Debug => sys::LG_LOG_DEBUG,
            LogLevel::Info => sys::LG_LOG_INFO,
            LogLevel::Warning => sys::LG_LOG_WARNING,
            LogLevel::Error => sys::LG_LOG_ERROR,
        }
    }

    fn from_code(code: i32) -> LogLevel {
        match code {
            sys::LG_LOG_DEBUG => LogLevel::Debug,
            sys::LG_LOG_INFO => LogLevel::Info,
            sys::LG_LOG_WARNING => LogLevel::Warning,
            _ => LogLevel::Error,
        }
    }
}

/// What the progress callback answers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    Continue,
    Cancel,
}

type ProgressFn = dyn FnMut(&str, f64) -> Progress + Send;
type LogFn = dyn FnMut(LogLevel, &str) + Send;

/// The boxed callbacks the C side reaches through its `user` pointer. The library serialises
/// calls but may make them from any thread, hence `Send` closures behind a mutex.
#[derive(Default)]
struct Callbacks {
    progress: Mutex<Option<Box<ProgressFn>>>,
    log: Mutex<Option<Box<LogFn>>>,
}

/// A library context. Calls taking `&Context` may run on several threads at once (share it
/// with `Arc`); changing its settings needs `&mut`, so never happens while it is in use.
pub struct Context {
    raw: *mut sys::lg_context,
    callbacks: Box<Callbacks>,
}

// SAFETY: the C API allows concurrent calls on one context; its setters are only reachable
// through &mut self. The callbacks are Send and behind mutexes.
unsafe impl Send for Context {}
unsafe impl Sync for Context {}

unsafe extern "C" fn progress_trampoline(user: *mut c_void, stage: *const c_char, fraction: f64) -> i32 {
    let callbacks = &*(user as *const Callbacks);
    let stage = CStr::from_ptr(stage).to_string_lossy();
    // A panic must not unwind into C: it cancels the call instead.
    let answer = catch_unwind(AssertUnwindSafe(|| {
        let mut guard = callbacks.progress.lock().unwrap_or_else(|e| e.into_inner());
        guard.as_mut().map_or(Progress::Continue, |f| f(&stage, fraction))
    }));
    match answer {
        Ok(Progress::Continue) => 0,
        _ => 1,
    }
}

unsafe extern "C" fn log_trampoline(user: *mut c_void, level: i32, message: *const c_char) {
    let callbacks = &*(user as *const Callbacks);
    let message = CStr::from_ptr(message).to_string_lossy();
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let mut guard = callbacks.log.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(f) = guard.as_mut() {
            f(LogLevel::from_code(level), &message)
        }
    }));
}

impl Context {
    /// A context using all hardware threads, without callbacks.
    pub fn new() -> Result<Context> {
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_context_create(&mut raw) })?;
        Ok(Context { raw, callbacks: Box::default() })
    }

    /// Worker threads of calls on this context (0 = all hardware threads).
    pub fn set_threads(&mut self, threads: i32) -> Result<()> {
        check(unsafe { sys::lg_context_set_threads(self.raw, threads) })
    }

    /// Bytes a graph, bake, volume or light caches may plan to keep (0 = no limit); above it
    /// they are refused.
    pub fn set_memory_limit(&mut self, bytes: u64) -> Result<()> {
        check(unsafe { sys::lg_context_set_memory_limit(self.raw, bytes) })
    }

    /// Sets (or clears, with None) the progress callback: `(stage, fraction) -> Progress`.
    /// Answering `Progress::Cancel` (or panicking) stops the call with `Status::Cancelled`.
    pub fn set_progress<F>(&mut self, callback: Option<F>) -> Result<()>
    where
        F: FnMut(&str, f64) -> Progress + Send + 'static,
    {
        let enabled = callback.is_some();
        *self.callbacks.progress.lock().unwrap_or_else(|e| e.into_inner()) =
            callback.map(|f| Box::new(f) as Box<ProgressFn>);
        let user = &*self.callbacks as *const Callbacks as *mut c_void;
        let fn_ptr: sys::lg_progress_fn = if enabled { Some(progress_trampoline) } else { None };
        check(unsafe { sys::lg_context_set_progress_callback(self.raw, fn_ptr, user) })
    }

    /// Sets (or clears, with None) the log callback and its minimum level.
    pub fn set_log<F>(&mut self, callback: Option<F>, min_level: LogLevel) -> Result<()>
    where
        F: FnMut(LogLevel, &str) + Send + 'static,
    {
        let enabled = callback.is_some();
        *self.callbacks.log.lock().unwrap_or_else(|e| e.into_inner()) = callback.map(|f| Box::new(f) as Box<LogFn>);
        let user = &*self.callbacks as *const Callbacks as *mut c_void;
        let fn_ptr: sys::lg_log_fn = if enabled { Some(log_trampoline) } else { None };
        check(unsafe { sys::lg_context_set_log_callback(self.raw, fn_ptr, user, min_level.code()) })
    }

    /// Loads the OpenColorIO config colours are managed by (`None`: `$OCIO`, else the built-in
    /// one). Lights and scenes made afterwards convert their colours into its working space
    /// (the config's `scene_linear` role); a scene refuses lights made under another.
    pub fn set_color_config(&mut self, path: Option<&str>) -> Result<()> {
        let path = c_string(path.unwrap_or(""), "the config path")?;
        check(unsafe { sys::lg_context_set_color_config(self.raw, path.as_ptr()) })
    }

    /// Where the colour config came from (its path, or "built-in") and its working space.
    pub fn color_config(&self) -> Result<(String, String)> {
        let (mut source, mut space) = (ptr::null(), ptr::null());
        check(unsafe { sys::lg_context_color_config(self.raw, &mut source, &mut space) })?;
        // SAFETY: both point into the context's config, valid while it lives.
        let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
        Ok((text(source), text(space)))
    }

    /// The config's names of one kind, in its order; `display` picks whose views
    /// `ColorNames::Views` lists (`None`: the default display).
    pub fn color_names(&self, kind: ColorNames, display: Option<&str>) -> Result<Vec<String>> {
        let display = display.map(|d| c_string(d, "the display")).transpose()?;
        let display_ptr = display.as_ref().map_or(ptr::null(), |d| d.as_ptr());
        let mut count = 0usize;
        check(unsafe { sys::lg_color_name_count(self.raw, kind.code(), display_ptr, &mut count) })?;
        (0..count)
            .map(|index| {
                let mut name = ptr::null();
                check(unsafe { sys::lg_color_name(self.raw, kind.code(), display_ptr, index, &mut name) })?;
                // SAFETY: the name lives as long as the context.
                Ok(unsafe { CStr::from_ptr(name) }.to_string_lossy().into_owned())
            })
            .collect()
    }

    pub(crate) fn raw(&self) -> *mut sys::lg_context {
        self.raw
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // Released before `callbacks`: no callback can run once the last reference is gone,
        // and objects never keep a context.
        unsafe { sys::lg_context_release(self.raw) };
    }
}
