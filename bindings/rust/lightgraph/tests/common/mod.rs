//! The reference scene of tests/bindings/reference_render.c, built through the binding, and
//! that program's raw output.
#![allow(dead_code)]
use lightgraph::*;

pub const WIDTH: usize = 40;
pub const HEIGHT: usize = 24;

pub struct Reference {
    pub scene: Scene,
    pub camera: Camera,
    pub msg: Msg,
}

pub fn reference_scene(ctx: &Context) -> Reference {
    let volume = Volume::procedural(ctx, "cloud", Some(&Params::new().unwrap().set("resolution", 32).unwrap())).unwrap();
    let light_params = Params::new()
        .and_then(|p| p.set("direction", [0.3, -1.0, 0.2]))
        .and_then(|p| p.set("color", [1.0, 0.9, 0.8]))
        .and_then(|p| p.set("intensity", 3.0))
        .unwrap();
    let light = Light::new(ctx, LightType::Distant, Some(&light_params)).unwrap();
    let scene = Scene::new(ctx, &volume, &[&light], None).unwrap();
    let camera_params = Params::new()
        .and_then(|p| p.set("position", [0.0, 0.3, 4.0]))
        .and_then(|p| p.set("look_at", [0.0, 0.0, 0.0]))
        .and_then(|p| p.set("fov", 35.0))
        .unwrap();
    let camera = Camera::new(ctx, Some(&camera_params)).unwrap();
    let graph_params = Params::new().and_then(|p| p.set("iterations", 3)).and_then(|p| p.set("seed", 7)).unwrap();
    let graph = Graph::new(ctx, &scene, Some(&graph_params)).unwrap();
    let msg = Msg::bake(ctx, &graph, None, None).unwrap();
    Reference { scene, camera, msg }
}

pub fn render_params() -> Params {
    Params::new().and_then(|p| p.set("samples", 2)).and_then(|p| p.set("seed", 5)).unwrap()
}

/// The 5^3 lookup points, i fastest, computed as the C program does.
pub fn lattice() -> Vec<[f32; 3]> {
    let mut points = Vec::with_capacity(125);
    for k in 0..5 {
        for j in 0..5 {
            for i in 0..5 {
                points.push([(-0.8 + 0.4 * i as f64) as f32, (-0.8 + 0.4 * j as f64) as f32, (-0.8 + 0.4 * k as f64) as f32]);
            }
        }
    }
    points
}

pub struct COutput {
    pub beauty: Vec<f32>,
    pub single: Vec<f32>,
    pub multiple: Vec<f32>,
    pub samples: Vec<f32>,
}

pub fn c_output() -> COutput {
    let path = std::env::var("LG_BINDING_REFERENCE")
        .expect("LG_BINDING_REFERENCE must name reference_render's output (run through ctest)");
    let bytes = std::fs::read(&path).expect("cannot read the C reference");
    let floats: Vec<f32> = bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let sizes = [WIDTH * HEIGHT * 4, WIDTH * HEIGHT * 3, WIDTH * HEIGHT * 3, 125 * 3];
    assert_eq!(floats.len(), sizes.iter().sum::<usize>());
    let (beauty, rest) = floats.split_at(sizes[0]);
    let (single, rest) = rest.split_at(sizes[1]);
    let (multiple, samples) = rest.split_at(sizes[2]);
    COutput { beauty: beauty.to_vec(), single: single.to_vec(), multiple: multiple.to_vec(), samples: samples.to_vec() }
}

pub fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

pub fn data_file(name: &str) -> std::path::PathBuf {
    let dir = std::env::var("LG_TEST_DATA").unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../../../../shared/data").to_owned());
    let path = std::path::Path::new(&dir).join(name);
    assert!(path.is_file(), "missing shared test volume {}", path.display());
    path
}

pub fn tmp_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lightgraph-rust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
