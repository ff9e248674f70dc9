//! Volumes, lights, scenes and cameras: immutable, reference counted, shareable across threads.
use std::ffi::CStr;
use std::path::Path;
use std::ptr;

use lightgraph_sys as sys;

use crate::context::Context;
use crate::error::{check, Error, Result};
use crate::params::{c_string, raw_or_null, Params};

/// Declares an owning wrapper of a reference-counted handle: Clone retains, Drop releases.
macro_rules! handle {
    ($(#[$doc:meta])* $name:ident, $raw:ty, $retain:path, $release:path) => {
        $(#[$doc])*
        pub struct $name {
            raw: *mut $raw,
        }

        // SAFETY: the C API documents these objects as immutable once created and usable by
        // any number of threads at once; reference counting is atomic.
        unsafe impl Send for $name {}
        unsafe impl Sync for $name {}

        impl $name {
            /// Takes ownership of one reference (the handle a create call returned).
            pub(crate) fn from_raw(raw: *mut $raw) -> Self {
                debug_assert!(!raw.is_null());
                $name { raw }
            }

            pub(crate) fn raw(&self) -> *mut $raw {
                self.raw
            }
        }

        impl Clone for $name {
            fn clone(&self) -> Self {
                unsafe { $retain(self.raw) };
                $name { raw: self.raw }
            }
        }

        impl Drop for $name {
            fn drop(&mut self) {
                unsafe { $release(self.raw) };
            }
        }

        impl std::fmt::Debug for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}({:p})", stringify!($name), self.raw)
            }
        }
    };
}
pub(crate) use handle;

pub(crate) fn c_path(path: &Path) -> Result<std::ffi::CString> {
    use std::os::unix::ffi::OsStrExt;
    std::ffi::CString::new(path.as_os_str().as_bytes())
        .map_err(|_| Error::invalid(format!("path {} contains a NUL byte", path.display())))
}

handle!(
    /// A density volume with an optional emission grid.
    Volume, sys::lg_volume, sys::lg_volume_retain, sys::lg_volume_release
);

impl Volume {
    /// Opens an OpenVDB file (parameters of scope "volume": density_grid, emission_grid).
    pub fn open(context: &Context, path: impl AsRef<Path>, params: Option<&Params>) -> Result<Volume> {
        let path = c_path(path.as_ref())?;
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_volume_open(context.raw(), path.as_ptr(), raw_or_null(params), &mut raw) })?;
        Ok(Volume::from_raw(raw))
    }

    /// A volume from dense arrays of `dims[0] * dims[1] * dims[2]` values, x fastest:
    /// value(i, j, k) = data[i + nx * (j + ny * k)], centred at origin + voxel_size * (i, j, k).
    pub fn from_dense(
        context: &Context,
        density: &[f32],
        emission: Option<&[f32]>,
        dims: [i32; 3],
        voxel_size: f64,
        origin: [f64; 3],
    ) -> Result<Volume> {
        let count = dims.iter().map(|&d| usize::try_from(d).unwrap_or(0)).product::<usize>();
        if count == 0 {
            return Err(Error::invalid(format!("dimensions {dims:?} must be positive")));
        }
        if density.len() != count {
            return Err(Error::invalid(format!("density has {} values, dimensions {dims:?} need {count}", density.len())));
        }
        if let Some(emission) = emission {
            if emission.len() != count {
                return Err(Error::invalid(format!("emission has {} values, density {count}", emission.len())));
            }
        }
        let mut raw = ptr::null_mut();
        check(unsafe {
            sys::lg_volume_create_dense(
                context.raw(),
                density.as_ptr(),
                emission.map_or(ptr::null(), <[f32]>::as_ptr),
                dims[0],
                dims[1],
                dims[2],
                voxel_size,
                origin.as_ptr(),
                &mut raw,
            )
        })?;
        Ok(Volume::from_raw(raw))
    }

    /// A built-in procedural volume ("cloud"; parameters of scope "procedural").
    pub fn procedural(context: &Context, kind: &str, params: Option<&Params>) -> Result<Volume> {
        let kind = c_string(kind, "kind")?;
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_volume_create_procedural(context.raw(), kind.as_ptr(), raw_or_null(params), &mut raw) })?;
        Ok(Volume::from_raw(raw))
    }

    /// Writes the grids to an OpenVDB file that `open` reads back.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::lg_volume_write(self.raw, path.as_ptr()) })
    }

    /// World-space (min, max) of the active voxel centres.
    pub fn bounds(&self) -> Result<([f64; 3], [f64; 3])> {
        let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
        check(unsafe { sys::lg_volume_bounds(self.raw, lo.as_mut_ptr(), hi.as_mut_ptr()) })?;
        Ok((lo, hi))
    }

    pub fn voxel_size(&self) -> Result<f64> {
        let mut out = 0.0;
        check(unsafe { sys::lg_volume_voxel_size(self.raw, &mut out) })?;
        Ok(out)
    }

    pub fn active_voxels(&self) -> Result<u64> {
        let mut out = 0;
        check(unsafe { sys::lg_volume_active_voxels(self.raw, &mut out) })?;
        Ok(out)
    }

    /// (index_min, dims, index_to_world): the active density voxels' box on the grid's index
    /// lattice and the row-major 4x4 affine map from index space to world.
    pub fn index_box(&self) -> Result<([i32; 3], [i32; 3], [f64; 16])> {
        let (mut lo, mut dims, mut matrix) = ([0i32; 3], [0i32; 3], [0.0f64; 16]);
        check(unsafe { sys::lg_volume_index_box(self.raw, lo.as_mut_ptr(), dims.as_mut_ptr(), matrix.as_mut_ptr()) })?;
        Ok((lo, dims, matrix))
    }

    /// Raw values of `grid` ("density" or "emission") over the index box [min, min + dims),
    /// x fastest, into `out` (exactly dims[0] * dims[1] * dims[2] values).
    pub fn copy_dense(&self, grid: &str, index_min: [i32; 3], dims: [i32; 3], out: &mut [f32]) -> Result<()> {
        let grid = c_string(grid, "grid")?;
        check(unsafe {
            sys::lg_volume_copy_dense(self.raw, grid.as_ptr(), index_min.as_ptr(), dims.as_ptr(), out.as_mut_ptr(), out.len())
        })
    }

    pub fn has_emission(&self) -> Result<bool> {
        let mut out = 0;
        check(unsafe { sys::lg_volume_has_emission(self.raw, &mut out) })?;
        Ok(out != 0)
    }
}

handle!(
    /// A distant, point or environment light.
    Light, sys::lg_light, sys::lg_light_retain, sys::lg_light_release
);

/// The kinds of light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightType {
    /// direction (of travel), color, intensity (irradiance)
    Distant,
    /// position, color, intensity (radiant intensity)
    Point,
    /// map (lat-long image, "" for constant), color, intensity, rotation, samples
    Environment,
}

impl Light {
    /// A light of `kind` (parameters of scope "light" for that kind).
    pub fn new(context: &Context, kind: LightType, params: Option<&Params>) -> Result<Light> {
        let name: &CStr = match kind {
            LightType::Distant => c"distant",
            LightType::Point => c"point",
            LightType::Environment => c"environment",
        };
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_light_create(context.raw(), name.as_ptr(), raw_or_null(params), &mut raw) })?;
        Ok(Light::from_raw(raw))
    }
}

handle!(
    /// A volume, its shading and its lights.
    Scene, sys::lg_scene, sys::lg_scene_retain, sys::lg_scene_release
);

impl Scene {
    /// A scene (shading parameters of scope "shading").
    pub fn new(context: &Context, volume: &Volume, lights: &[&Light], params: Option<&Params>) -> Result<Scene> {
        let raw_lights: Vec<*mut sys::lg_light> = lights.iter().map(|light| light.raw()).collect();
        let mut raw = ptr::null_mut();
        check(unsafe {
            sys::lg_scene_create(
                context.raw(),
                volume.raw(),
                if raw_lights.is_empty() { ptr::null() } else { raw_lights.as_ptr() },
                raw_lights.len(),
                raw_or_null(params),
                &mut raw,
            )
        })?;
        Ok(Scene::from_raw(raw))
    }

    /// Writes the light caches renders with `params` (scope "render"; `None` for the defaults)
    /// read for this scene, building them first if no render or bake has, so that another
    /// process reads them with [`Scene::read_light_caches`] instead of building its own.
    pub fn write_light_caches(&self, context: &Context, params: Option<&Params>, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::lg_scene_write_light_caches(context.raw(), self.raw, raw_or_null(params), path.as_ptr()) })
    }

    /// Reads light caches written for this scene; refused, saying what differs, when they were
    /// built for another density grid, other lights or another shadow medium.
    pub fn read_light_caches(&self, context: &Context, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::lg_scene_read_light_caches(context.raw(), self.raw, path.as_ptr()) })
    }
}

handle!(
    /// A perspective pinhole camera.
    Camera, sys::lg_camera, sys::lg_camera_retain, sys::lg_camera_release
);

impl Camera {
    /// A camera (parameters of scope "camera": position, look_at/up or rotation, fov or focal_length).
    pub fn new(context: &Context, params: Option<&Params>) -> Result<Camera> {
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_camera_create(context.raw(), raw_or_null(params), &mut raw) })?;
        Ok(Camera::from_raw(raw))
    }
}
