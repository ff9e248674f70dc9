//! Parameter dictionaries (`lg_params`), built with a builder, and the registry.
use std::ffi::{CStr, CString};
use std::ptr;

use lightgraph_sys as sys;

use crate::error::{check, Error, Result};

/// A parameter value. `From` conversions let `set` take plain numbers, arrays and strings.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Int(i64),
    Float(f64),
    Float3([f64; 3]),
    String(String),
}

impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value::Int(v)
    }
}
impl From<i32> for Value {
    fn from(v: i32) -> Self {
        Value::Int(v.into())
    }
}
impl From<u32> for Value {
    fn from(v: u32) -> Self {
        Value::Int(v.into())
    }
}
impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Float(v)
    }
}
impl From<f32> for Value {
    fn from(v: f32) -> Self {
        Value::Float(v.into())
    }
}
impl From<[f64; 3]> for Value {
    fn from(v: [f64; 3]) -> Self {
        Value::Float3(v)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::String(v.to_owned())
    }
}
impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::String(v)
    }
}

/// A dictionary of named parameters, validated against the library's registry: an unknown
/// name or a wrong type fails in `set`, a value out of range fails in the call that consumes it.
///
/// ```no_run
/// # fn main() -> lightgraph::Result<()> {
/// let params = lightgraph::Params::new()?.set("iterations", 25)?.set("seed", 3)?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct Params {
    raw: *mut sys::lg_params,
}

// SAFETY: an lg_params is plain data owned by this value; mutation needs &mut self.
unsafe impl Send for Params {}
unsafe impl Sync for Params {}

impl Params {
    /// An empty dictionary.
    pub fn new() -> Result<Params> {
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_params_create(&mut raw) })?;
        Ok(Params { raw })
    }

    /// Sets `name` (builder style).
    pub fn set(mut self, name: &str, value: impl Into<Value>) -> Result<Params> {
        self.insert(name, value)?;
        Ok(self)
    }

    /// Sets `name` in place.
    pub fn insert(&mut self, name: &str, value: impl Into<Value>) -> Result<()> {
        let key = c_string(name, "parameter name")?;
        let status = match value.into() {
            Value::Int(v) => unsafe { sys::lg_params_set_int(self.raw, key.as_ptr(), v) },
            Value::Float(v) => unsafe { sys::lg_params_set_float(self.raw, key.as_ptr(), v) },
            Value::Float3([x, y, z]) => unsafe { sys::lg_params_set_float3(self.raw, key.as_ptr(), x, y, z) },
            Value::String(v) => {
                let text = c_string(&v, name)?;
                unsafe { sys::lg_params_set_string(self.raw, key.as_ptr(), text.as_ptr()) }
            }
        };
        check(status)
    }

    /// Removes `name` (no-op if absent).
    pub fn remove(&mut self, name: &str) -> Result<()> {
        let key = c_string(name, "parameter name")?;
        check(unsafe { sys::lg_params_unset(self.raw, key.as_ptr()) })
    }

    pub(crate) fn raw(&self) -> *const sys::lg_params {
        self.raw
    }
}

impl Drop for Params {
    fn drop(&mut self) {
        unsafe { sys::lg_params_destroy(self.raw) };
    }
}

pub(crate) fn raw_or_null(params: Option<&Params>) -> *const sys::lg_params {
    params.map_or(ptr::null(), Params::raw)
}

pub(crate) fn c_string(text: &str, what: &str) -> Result<CString> {
    CString::new(text).map_err(|_| Error::invalid(format!("{what} contains a NUL byte")))
}

/// The type of a registry entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    Int,
    Float,
    Float3,
    String,
}

/// One entry of the parameter registry.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamInfo {
    pub scope: &'static str,
    pub name: &'static str,
    pub kind: ParamType,
    /// Numbers: int and float use `[0]`; strings have `default_string`.
    pub default: [f64; 3],
    pub default_string: &'static str,
    pub min: f64,
    pub max: f64,
    pub doc: &'static str,
}

fn static_str(p: *const std::os::raw::c_char) -> &'static str {
    if p.is_null() {
        ""
    } else {
        // SAFETY: registry strings are static in the library.
        unsafe { CStr::from_ptr(p) }.to_str().unwrap_or("")
    }
}

/// Every parameter the library knows, in registry order.
pub fn registry() -> Result<Vec<ParamInfo>> {
    let mut count = 0usize;
    check(unsafe { sys::lg_param_count(&mut count) })?;
    (0..count)
        .map(|index| {
            let (mut scope, mut name, mut doc, mut text) = (ptr::null(), ptr::null(), ptr::null(), ptr::null());
            let mut kind: sys::lg_param_type = 0;
            let (mut min, mut max) = (0.0, 0.0);
            let mut default = [0.0f64; 3];
            unsafe {
                check(sys::lg_param_describe(index, &mut scope, &mut name, &mut kind, &mut doc))?;
                check(sys::lg_param_bounds(index, &mut min, &mut max))?;
                check(sys::lg_param_default(index, default.as_mut_ptr(), &mut text))?;
            }
            let kind = match kind {
                sys::LG_PARAM_INT => ParamType::Int,
                sys::LG_PARAM_FLOAT => ParamType::Float,
                sys::LG_PARAM_FLOAT3 => ParamType::Float3,
                _ => ParamType::String,
            };
            Ok(ParamInfo {
                scope: static_str(scope),
                name: static_str(name),
                kind,
                default,
                default_string: static_str(text),
                min,
                max,
                doc: static_str(doc),
            })
        })
        .collect()
}
