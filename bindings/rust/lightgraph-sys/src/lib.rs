//! Raw bindings of liblightgraph's C API (`include/lightgraph.h`), generated at build time by
//! bindgen. Everything here is `unsafe` and follows the header's rules; the `lightgraph` crate is
//! the safe wrapper.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case, clippy::all)]

include!(concat!(env!("OUT_DIR"), "/bindings.rs"));

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn links_and_reports_the_header_version() {
        let version = unsafe { lg_version() };
        assert_eq!(version as i64, LG_VERSION_MAJOR as i64 * 10000 + LG_VERSION_MINOR as i64 * 100 + LG_VERSION_PATCH as i64);
        let text = unsafe { CStr::from_ptr(lg_version_string()) };
        assert_eq!(text.to_str().unwrap(), format!("{LG_VERSION_MAJOR}.{LG_VERSION_MINOR}.{LG_VERSION_PATCH}"));
    }

    #[test]
    fn status_strings_match_the_constants() {
        let name = unsafe { CStr::from_ptr(lg_status_string(LG_ERROR_NOT_FOUND as lg_status)) };
        assert_eq!(name.to_str().unwrap(), "LG_ERROR_NOT_FOUND");
    }
}
