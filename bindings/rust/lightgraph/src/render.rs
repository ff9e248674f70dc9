//! Rendering tiles into caller slices, whole frames into images, and writing images.
use std::path::Path;
use std::ptr;

use lightgraph_sys as sys;

use crate::context::Context;
use crate::error::{check, Error, Result};
use crate::multiple::Msg;
use crate::objects::{c_path, Camera, Scene};
use crate::params::{raw_or_null, Params};

/// The renderer's outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// RGBA: all light, alpha = 1 - mean transmittance.
    Beauty,
    /// RGB single scattering.
    Single,
    /// RGB multiple scattering.
    Multiple,
    /// RGB emission.
    Emission,
}

impl Aov {
    fn code(self) -> sys::lg_aov {
        match self {
            Aov::Beauty => sys::LG_AOV_BEAUTY,
            Aov::Single => sys::LG_AOV_SINGLE,
            Aov::Multiple => sys::LG_AOV_MULTIPLE,
            Aov::Emission => sys::LG_AOV_EMISSION,
        }
    }

    /// Float channels per pixel (4 for beauty, else 3), from the library.
    pub fn channels(self) -> usize {
        unsafe { sys::lg_aov_channels(self.code()) as usize }
    }
}

/// A rectangle of pixels of a `width` x `height` image (row 0 at the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub x0: i32,
    pub y0: i32,
    pub width: i32,
    pub height: i32,
}

/// A caller-owned buffer for one AOV of a tile: pixel (x, y) of the tile starts at
/// `data[y * row_stride + x * pixel_stride]` (strides in floats).
#[derive(Debug)]
pub struct AovBuffer<'a> {
    pub aov: Aov,
    pub data: &'a mut [f32],
    pub pixel_stride: usize,
    pub row_stride: usize,
}

impl<'a> AovBuffer<'a> {
    /// A tightly packed buffer (pixel stride = channels, row stride = width × channels).
    pub fn packed(aov: Aov, data: &'a mut [f32], width: usize) -> AovBuffer<'a> {
        let channels = aov.channels();
        AovBuffer { aov, data, pixel_stride: channels, row_stride: width * channels }
    }

    fn check_fits(&self, width: usize, height: usize) -> Result<()> {
        let channels = self.aov.channels();
        if self.pixel_stride < channels || self.row_stride < width.saturating_sub(1) * self.pixel_stride + channels {
            return Err(Error::invalid(format!("{:?} buffer strides too small for {channels} channels", self.aov)));
        }
        let needed = if width == 0 || height == 0 {
            0
        } else {
            (height - 1) * self.row_stride + (width - 1) * self.pixel_stride + channels
        };
        if self.data.len() < needed {
            return Err(Error::invalid(format!(
                "{:?} buffer holds {} floats, a {width}x{height} region needs {needed}",
                self.aov,
                self.data.len()
            )));
        }
        Ok(())
    }
}

fn raw_buffers(buffers: &mut [AovBuffer<'_>], width: usize, height: usize) -> Result<Vec<sys::lg_aov_buffer>> {
    buffers
        .iter_mut()
        .map(|b| {
            b.check_fits(width, height)?;
            Ok(sys::lg_aov_buffer {
                aov: b.aov.code(),
                reserved: 0,
                data: b.data.as_mut_ptr(),
                pixel_stride: b.pixel_stride as i64,
                row_stride: b.row_stride as i64,
            })
        })
        .collect()
}

/// Renders `tile` of a `width` x `height` image into `buffers`. Bit-identical for any tiling,
/// tile order and thread count; tiles of one scene may be rendered from several threads.
#[allow(clippy::too_many_arguments)]
pub fn render_tile(
    context: &Context,
    scene: &Scene,
    camera: &Camera,
    msg: Option<&Msg>,
    params: Option<&Params>,
    width: i32,
    height: i32,
    tile: Tile,
    buffers: &mut [AovBuffer<'_>],
) -> Result<()> {
    if tile.width < 0 || tile.height < 0 {
        return Err(Error::invalid(format!("tile size {}x{} is negative", tile.width, tile.height)));
    }
    let raw = raw_buffers(buffers, tile.width as usize, tile.height as usize)?;
    check(unsafe {
        sys::lg_render_tile(
            context.raw(),
            scene.raw(),
            camera.raw(),
            msg.map_or(ptr::null(), |m| m.raw() as *const sys::lg_msg),
            raw_or_null(params),
            width,
            height,
            tile.x0,
            tile.y0,
            tile.width,
            tile.height,
            raw.as_ptr(),
            raw.len(),
        )
    })
}

/// A whole-frame AOV, tightly packed, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub aov: Aov,
    pub width: usize,
    pub height: usize,
    pub data: Vec<f32>,
}

impl Image {
    /// A zeroed image.
    pub fn new(aov: Aov, width: usize, height: usize) -> Image {
        Image { aov, width, height, data: vec![0.0; width * height * aov.channels()] }
    }

    /// The pixel at (x, y).
    pub fn pixel(&self, x: usize, y: usize) -> &[f32] {
        let c = self.aov.channels();
        &self.data[(y * self.width + x) * c..][..c]
    }
}

/// Renders whole frames of `aovs`.
pub fn render(
    context: &Context,
    scene: &Scene,
    camera: &Camera,
    msg: Option<&Msg>,
    params: Option<&Params>,
    width: usize,
    height: usize,
    aovs: &[Aov],
) -> Result<Vec<Image>> {
    let (w, h) = (i32::try_from(width), i32::try_from(height));
    let (Ok(w), Ok(h)) = (w, h) else {
        return Err(Error::invalid(format!("image size {width}x{height} is too large")));
    };
    let mut images: Vec<Image> = aovs.iter().map(|&aov| Image::new(aov, width, height)).collect();
    let mut buffers: Vec<AovBuffer<'_>> =
        images.iter_mut().map(|image| AovBuffer::packed(image.aov, &mut image.data, width)).collect();
    render_tile(context, scene, camera, msg, params, w, h, Tile { x0: 0, y0: 0, width: w, height: h }, &mut buffers)?;
    drop(buffers);
    Ok(images)
}

/// Writes whole-frame images: .exr with every AOV as a layer; .png/.jpg the beauty AOV through
/// OpenColorIO (parameters of scope "image").
pub fn write_image(context: &Context, path: impl AsRef<Path>, images: &mut [Image], params: Option<&Params>) -> Result<()> {
    let Some(first) = images.first() else {
        return Err(Error::invalid("write_image needs at least one image"));
    };
    let (width, height) = (first.width, first.height);
    if images.iter().any(|image| image.width != width || image.height != height) {
        return Err(Error::invalid("images of different sizes"));
    }
    let path = c_path(path.as_ref())?;
    let mut buffers: Vec<AovBuffer<'_>> =
        images.iter_mut().map(|image| AovBuffer::packed(image.aov, &mut image.data, width)).collect();
    let raw = raw_buffers(&mut buffers, width, height)?;
    check(unsafe {
        sys::lg_image_write(context.raw(), path.as_ptr(), width as i32, height as i32, raw.as_ptr(), raw.len(), raw_or_null(params))
    })
}
