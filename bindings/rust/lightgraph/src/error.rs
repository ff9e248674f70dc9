//! Errors: the library's status code with the message of `lg_last_error()`.
use std::ffi::CStr;
use std::fmt;

use lightgraph_sys as sys;

/// What kind of failure a call reported (the C API's `lg_status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// NULL pointer, bad parameter name, type or value, bad size.
    InvalidArgument,
    /// An allocation failed.
    OutOfMemory,
    /// A file could not be opened, read or written.
    Io,
    /// A file is not of the expected format, or is corrupt.
    Format,
    /// A named grid or entry does not exist.
    NotFound,
    /// Valid input this version cannot handle.
    Unsupported,
    /// The progress callback asked to stop.
    Cancelled,
    /// A bug in the library: please report it with the message.
    Internal,
    /// A status this binding does not know (a newer library).
    Other(i32),
}

impl Status {
    fn from_code(code: sys::lg_status) -> Status {
        match code {
            sys::LG_ERROR_INVALID_ARGUMENT => Status::InvalidArgument,
            sys::LG_ERROR_OUT_OF_MEMORY => Status::OutOfMemory,
            sys::LG_ERROR_IO => Status::Io,
            sys::LG_ERROR_FORMAT => Status::Format,
            sys::LG_ERROR_NOT_FOUND => Status::NotFound,
            sys::LG_ERROR_UNSUPPORTED => Status::Unsupported,
            sys::LG_ERROR_CANCELLED => Status::Cancelled,
            sys::LG_ERROR_INTERNAL => Status::Internal,
            other => Status::Other(other),
        }
    }
}

/// A failed call: its status and a message naming what was wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    status: Status,
    message: String,
}

impl Error {
    /// An error raised by this binding before calling the library.
    pub(crate) fn new(status: Status, message: impl Into<String>) -> Error {
        Error { status, message: message.into() }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Error {
        Error::new(Status::InvalidArgument, message)
    }

    /// The status of the failed call.
    pub fn status(&self) -> Status {
        self.status
    }

    /// The library's message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {}", self.status, self.message)
    }
}

impl std::error::Error for Error {}

/// `Result` with this crate's error.
pub type Result<T> = std::result::Result<T, Error>;

/// Turns a status into a result, reading the calling thread's last error on failure (which
/// must happen before any other call on this thread: it is done here, at once).
pub(crate) fn check(code: sys::lg_status) -> Result<()> {
    if code == sys::LG_OK {
        return Ok(());
    }
    // SAFETY: lg_last_error never returns NULL and the string lives until the next call.
    let message = unsafe { CStr::from_ptr(sys::lg_last_error()) }.to_string_lossy().into_owned();
    Err(Error::new(Status::from_code(code), message))
}
