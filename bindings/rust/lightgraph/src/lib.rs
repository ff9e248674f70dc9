//! Safe Rust binding of liblightgraph: render smoke, clouds, fire and snow (OpenVDB volumes) with
//! single scattering and LightGraph multiple scattering, through the library's public C ABI.
//!
//! Handles are reference counted (`Clone` retains, `Drop` releases) and are `Send + Sync`
//! exactly where the C API makes them thread-safe: volumes, lights, scenes, cameras, graphs and
//! MSGs are immutable once made; a `Context` is shared by `&` across threads for calls, and
//! changed only through `&mut`.
//!
//! ```no_run
//! use lightgraph::*;
//! # fn main() -> Result<()> {
//! let ctx = Context::new()?;
//! let volume = Volume::procedural(&ctx, "cloud", Some(&Params::new()?.set("resolution", 64)?))?;
//! let sun = Light::new(&ctx, LightType::Distant, Some(&Params::new()?.set("intensity", 3.0)?))?;
//! let scene = Scene::new(&ctx, &volume, &[&sun], None)?;
//! let camera = Camera::new(&ctx, Some(&Params::new()?.set("position", [0.0, 0.0, 4.0])?.set("look_at", [0.0; 3])?))?;
//! let graph = Graph::new(&ctx, &scene, Some(&Params::new()?.set("iterations", 25)?))?;
//! let msg = Msg::bake(&ctx, &graph, None, None)?;
//! let mut images = render(&ctx, &scene, &camera, Some(&msg), None, 320, 180, &[Aov::Beauty, Aov::Multiple])?;
//! write_image(&ctx, "cloud.exr", &mut images, None)?;
//! # Ok(()) }
//! ```
mod context;
mod error;
mod multiple;
mod objects;
mod params;
mod render;

pub use context::{ColorNames, Context, LogLevel, Progress};
pub use error::{Error, Result, Status};
pub use multiple::{Graph, IterationStats, Msg, Quantity};
pub use objects::{Camera, Light, LightType, Scene, Volume};
pub use params::{registry, ParamInfo, ParamType, Params, Value};
pub use render::{render, render_tile, write_image, Aov, AovBuffer, Image, Tile};

/// The loaded library's version string, e.g. "0.1.0".
pub fn version() -> &'static str {
    unsafe { std::ffi::CStr::from_ptr(lightgraph_sys::lg_version_string()) }.to_str().unwrap_or("")
}
