//! Multiple scattering: graphs (create-graph), MSGs (bake-MSG), the emission lookup and cache.
use std::path::Path;
use std::ptr;

use lightgraph_sys as sys;

use crate::context::Context;
use crate::error::{check, Error, Result};
use crate::objects::{c_path, handle, Scene};
use crate::params::{c_string, raw_or_null, Params};

handle!(
    /// The random graphs of a scene's volume with their least-occluded paths (no light).
    Graph, sys::lg_graph, sys::lg_graph_retain, sys::lg_graph_release
);

/// Statistics of one graph iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationStats {
    pub points: u64,
    pub edges: u64,
    pub components: u64,
    /// Final minimum distance between points, world units.
    pub spacing: f64,
}

impl Graph {
    /// Builds the graphs of `scene` (parameters of scope "graph": iterations, points, seed, ...).
    pub fn new(context: &Context, scene: &Scene, params: Option<&Params>) -> Result<Graph> {
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_graph_create(context.raw(), scene.raw(), raw_or_null(params), &mut raw) })?;
        Ok(Graph::from_raw(raw))
    }

    pub fn iterations(&self) -> Result<usize> {
        let mut out = 0;
        check(unsafe { sys::lg_graph_iteration_count(self.raw(), &mut out) })?;
        Ok(out)
    }

    pub fn stats(&self, iteration: usize) -> Result<IterationStats> {
        let mut s = IterationStats { points: 0, edges: 0, components: 0, spacing: 0.0 };
        check(unsafe {
            sys::lg_graph_iteration_stats(self.raw(), iteration, &mut s.points, &mut s.edges, &mut s.components, &mut s.spacing)
        })?;
        Ok(s)
    }

    /// CPU seconds of "points", "edges" or "paths", summed over iterations.
    pub fn stage_seconds(&self, stage: &str) -> Result<f64> {
        let stage = c_string(stage, "stage")?;
        let mut out = 0.0;
        check(unsafe { sys::lg_graph_stage_seconds(self.raw(), stage.as_ptr(), &mut out) })?;
        Ok(out)
    }

    pub fn retained_bytes(&self) -> Result<u64> {
        let mut out = 0;
        check(unsafe { sys::lg_graph_retained_bytes(self.raw(), &mut out) })?;
        Ok(out)
    }

    /// Writes one iteration as ASCII PLY (with `msg`, each vertex's light too).
    pub fn write_ply(&self, path: impl AsRef<Path>, iteration: usize, msg: Option<&Msg>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        let msg = msg.map_or(ptr::null(), |m| m.raw() as *const sys::lg_msg);
        check(unsafe { sys::lg_graph_write_ply(self.raw(), msg, iteration, path.as_ptr()) })
    }
}

handle!(
    /// A multiple-scattering grid: baked from a graph or read from a file.
    Msg, sys::lg_msg, sys::lg_msg_retain, sys::lg_msg_release
);

/// What a lookup returns (see `lg_msg_quantity` in the header).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The grid's diffused light, trilinear.
    Raw,
    /// The source radiance our renderer adds along camera rays.
    Radiance,
    /// The same as an emission coefficient per unit length (for hosts such as Cycles).
    Emission,
}

impl Quantity {
    fn code(self) -> sys::lg_msg_quantity {
        match self {
            Quantity::Raw => sys::LG_MSG_RAW,
            Quantity::Radiance => sys::LG_MSG_RADIANCE,
            Quantity::Emission => sys::LG_MSG_EMISSION,
        }
    }
}

impl Msg {
    /// Bakes from `graph` lit by `scene`'s lights (None: the graph's scene); parameters of scope "msg".
    pub fn bake(context: &Context, graph: &Graph, scene: Option<&Scene>, params: Option<&Params>) -> Result<Msg> {
        let scene = scene.map_or(ptr::null(), |s| s.raw() as *const sys::lg_scene);
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_msg_bake(context.raw(), graph.raw(), scene, raw_or_null(params), &mut raw) })?;
        Ok(Msg::from_raw(raw))
    }

    /// Reads an MSG written by `write` for a scene over the same volume.
    pub fn read(context: &Context, scene: &Scene, path: impl AsRef<Path>) -> Result<Msg> {
        let path = c_path(path.as_ref())?;
        let mut raw = ptr::null_mut();
        check(unsafe { sys::lg_msg_read(context.raw(), scene.raw(), path.as_ptr(), &mut raw) })?;
        Ok(Msg::from_raw(raw))
    }

    /// Writes a .vdb with a vec3 grid "ms" and LightGraph metadata.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::lg_msg_write(self.raw(), path.as_ptr()) })
    }

    /// Writes the "ms" grid together with the volume's density (and emission) grids: one .vdb a
    /// host such as Cycles loads as a volume with the attribute "ms".
    pub fn write_with_volume(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::lg_msg_write_with_volume(self.raw(), path.as_ptr()) })
    }

    /// Like `write_with_volume`, plus the grid "ms_emission": the `Emission` lookup at the
    /// density's active voxels, for a host's shader to read as emission per unit length.
    pub fn write_with_emission(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = c_path(path.as_ref())?;
        check(unsafe { sys::lg_msg_write_with_emission(self.raw(), path.as_ptr()) })
    }

    /// The vertices of one iteration after diffusion: (positions, diffused light), for merging
    /// a bake split across processes (see `from_vertices`).
    pub fn iteration_vertices(&self, iteration: usize) -> Result<(Vec<[f64; 3]>, Vec<[f32; 3]>)> {
        let mut count = 0usize;
        check(unsafe { sys::lg_msg_iteration_vertices(self.raw(), iteration, &mut count, ptr::null_mut(), ptr::null_mut()) })?;
        let (mut positions, mut diffused) = (vec![[0.0f64; 3]; count], vec![[0.0f32; 3]; count]);
        check(unsafe {
            sys::lg_msg_iteration_vertices(
                self.raw(),
                iteration,
                &mut count,
                positions.as_flattened_mut().as_mut_ptr(),
                diffused.as_flattened_mut().as_mut_ptr(),
            )
        })?;
        Ok((positions, diffused))
    }

    /// Rasterises per-iteration vertex results, in global iteration order, into one MSG:
    /// bit-identical to baking all those iterations at once (graph parameter first_iteration
    /// keys the pieces). Parameters of scope "msg".
    pub fn from_vertices(
        context: &Context,
        scene: &Scene,
        iterations: &[(Vec<[f64; 3]>, Vec<[f32; 3]>)],
        params: Option<&Params>,
    ) -> Result<Msg> {
        if iterations.iter().any(|(p, d)| p.len() != d.len()) {
            return Err(Error::invalid("an iteration has different numbers of positions and values"));
        }
        let counts: Vec<u64> = iterations.iter().map(|(p, _)| p.len() as u64).collect();
        let positions: Vec<f64> = iterations.iter().flat_map(|(p, _)| p.as_flattened().iter().copied()).collect();
        let diffused: Vec<f32> = iterations.iter().flat_map(|(_, d)| d.as_flattened().iter().copied()).collect();
        let mut raw = ptr::null_mut();
        check(unsafe {
            sys::lg_msg_from_vertices(
                context.raw(),
                scene.raw(),
                counts.len(),
                counts.as_ptr(),
                positions.as_ptr(),
                diffused.as_ptr(),
                raw_or_null(params),
                &mut raw,
            )
        })?;
        Ok(Msg::from_raw(raw))
    }

    /// (voxel size, active voxels).
    pub fn info(&self) -> Result<(f64, u64)> {
        let (mut voxel, mut active) = (0.0, 0);
        check(unsafe { sys::lg_msg_info(self.raw(), &mut voxel, &mut active) })?;
        Ok((voxel, active))
    }

    /// A figure the bake's path-traced probes measured ("estimated_error", "energy_error",
    /// "graph_ratio", "graph_error", "ms_to_single", "probes", "skipped", "seconds"; see
    /// `lg_msg_quality`).
    pub fn quality(&self, figure: &str) -> Result<f64> {
        let figure = c_string(figure, "figure")?;
        let mut out = 0.0;
        check(unsafe { sys::lg_msg_quality(self.raw(), figure.as_ptr(), &mut out) })?;
        Ok(out)
    }

    /// The probes' density response g as knots (ln density, factor); empty means g = 1.
    pub fn density_response(&self) -> Result<Vec<(f32, f32)>> {
        let mut count = 0usize;
        check(unsafe { sys::lg_msg_density_response(self.raw(), &mut count, std::ptr::null_mut(), std::ptr::null_mut()) })?;
        let (mut xs, mut fs) = (vec![0.0f32; count], vec![0.0f32; count]);
        check(unsafe { sys::lg_msg_density_response(self.raw(), &mut count, xs.as_mut_ptr(), fs.as_mut_ptr()) })?;
        Ok(xs.into_iter().zip(fs).take(count).collect())
    }

    /// One field of the bake's probes (baked with `keep_probes` "on"; `lg_msg_probes` names the
    /// fields): `count` rows of `components` floats, row after row, as (values, components).
    /// Status::NotFound when the MSG kept none, or for a flux field of an isotropic bake.
    pub fn probes(&self, field: &str) -> Result<(Vec<f32>, usize)> {
        let name = c_string(field, "field")?;
        let (mut count, mut components) = (0usize, 0usize);
        check(unsafe { sys::lg_msg_probes(self.raw(), name.as_ptr(), &mut count, &mut components, ptr::null_mut()) })?;
        let mut values = vec![0.0f32; count * components];
        if !values.is_empty() {
            check(unsafe { sys::lg_msg_probes(self.raw(), name.as_ptr(), &mut count, &mut components, values.as_mut_ptr()) })?;
        }
        Ok((values, components))
    }

    /// (received, diffused) light summed over one iteration's vertices.
    pub fn vertex_energy(&self, iteration: usize) -> Result<([f64; 3], [f64; 3])> {
        let (mut received, mut diffused) = ([0.0; 3], [0.0; 3]);
        check(unsafe { sys::lg_msg_vertex_energy(self.raw(), iteration, received.as_mut_ptr(), diffused.as_mut_ptr()) })?;
        Ok((received, diffused))
    }

    /// Looks up one world point. Thread-safe.
    pub fn sample(&self, quantity: Quantity, position: [f64; 3]) -> Result<[f32; 3]> {
        let mut rgb = [0.0f32; 3];
        check(unsafe { sys::lg_msg_sample(self.raw(), quantity.code(), position.as_ptr(), rgb.as_mut_ptr()) })?;
        Ok(rgb)
    }

    /// Looks up `positions.len()` points into `out` (same length). Thread-safe; equals `sample`
    /// at the same (f32) points.
    pub fn sample_batch(&self, quantity: Quantity, positions: &[[f32; 3]], out: &mut [[f32; 3]]) -> Result<()> {
        if positions.len() != out.len() {
            return Err(Error::invalid(format!("{} positions but {} outputs", positions.len(), out.len())));
        }
        self.sample_strided(quantity, positions.as_flattened(), 3, out.as_flattened_mut(), 3)
    }

    /// Strided form: point k is `positions[k*position_stride..][..3]`, its RGB goes to
    /// `out[k*out_stride..][..3]` (strides in floats, >= 3).
    pub fn sample_strided(
        &self,
        quantity: Quantity,
        positions: &[f32],
        position_stride: usize,
        out: &mut [f32],
        out_stride: usize,
    ) -> Result<()> {
        if position_stride < 3 || out_stride < 3 {
            return Err(Error::invalid("strides must be at least 3 floats"));
        }
        let count = if positions.len() < 3 { 0 } else { (positions.len() - 3) / position_stride + 1 };
        let needed = if count == 0 { 0 } else { (count - 1) * out_stride + 3 };
        if out.len() < needed {
            return Err(Error::invalid(format!("out holds {} floats, {count} points need {needed}", out.len())));
        }
        if count == 0 {
            return Ok(());
        }
        check(unsafe {
            sys::lg_msg_sample_batch(
                self.raw(),
                quantity.code(),
                count,
                positions.as_ptr(),
                position_stride as i64,
                out.as_mut_ptr(),
                out_stride as i64,
            )
        })
    }
}
