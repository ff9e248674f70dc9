//! Every error path returns the right status with a message; callbacks; handles and threads.
mod common;

use common::*;
use lightgraph::*;
use std::sync::{Arc, Mutex};

fn assert_send_sync<T: Send + Sync>() {}

#[test]
fn handles_are_send_and_sync_where_the_c_api_allows() {
    assert_send_sync::<Context>();
    assert_send_sync::<Volume>();
    assert_send_sync::<Light>();
    assert_send_sync::<Scene>();
    assert_send_sync::<Camera>();
    assert_send_sync::<Graph>();
    assert_send_sync::<Msg>();
    assert_send_sync::<Params>();
}

#[test]
fn parameter_errors_name_what_was_wrong() {
    let err = Params::new().unwrap().set("iteration", 3).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("iterations"), "no suggestion in: {}", err.message());
    let err = Params::new().unwrap().set("iterations", "many").unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    let err = Params::new().unwrap().set("intensity", f64::NAN).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);

    let ctx = Context::new().unwrap();
    let out_of_range = Params::new().unwrap().set("resolution", 100000).unwrap();
    let err = Volume::procedural(&ctx, "cloud", Some(&out_of_range)).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("resolution"), "{}", err.message());
    // The phase's asymmetry is an open interval: |g| = 1 is refused, naming the parameter.
    let volume = Volume::procedural(&ctx, "cloud", Some(&Params::new().unwrap().set("resolution", 8).unwrap())).unwrap();
    let forward = Params::new().unwrap().set("anisotropy", 0.85).unwrap();
    Scene::new(&ctx, &volume, &[], Some(&forward)).unwrap();
    let boundary = Params::new().unwrap().set("anisotropy", 1.0).unwrap();
    let err = Scene::new(&ctx, &volume, &[], Some(&boundary)).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("anisotropy"), "{}", err.message());
    // A parameter of another scope is refused by the consumer.
    let wrong_scope = Params::new().unwrap().set("iterations", 3).unwrap();
    let err = Camera::new(&ctx, Some(&wrong_scope)).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("iterations"), "{}", err.message());
}

#[test]
fn file_errors_have_their_status() {
    let ctx = Context::new().unwrap();
    let dir = tmp_dir();
    assert_eq!(Volume::open(&ctx, dir.join("missing.vdb"), None).unwrap_err().status(), Status::Io);
    std::fs::write(dir.join("corrupt.vdb"), b"definitely not an OpenVDB file").unwrap();
    assert_eq!(Volume::open(&ctx, dir.join("corrupt.vdb"), None).unwrap_err().status(), Status::Format);
    let nope = Params::new().unwrap().set("density_grid", "nope").unwrap();
    let err = Volume::open(&ctx, data_file("plume_f050.vdb"), Some(&nope)).unwrap_err();
    assert_eq!(err.status(), Status::NotFound);
    assert!(err.message().contains("nope"));
}

#[test]
fn dense_volumes_check_their_sizes_and_layout() {
    let ctx = Context::new().unwrap();
    let (nx, ny, nz) = (6usize, 3usize, 2usize);
    let mut density = vec![0.0f32; nx * ny * nz];
    density[5 + nx * (0 + ny * 1)] = 1.0; // voxel (5, 0, 1)
    density[1 + nx * (2 + ny * 0)] = 0.5; // voxel (1, 2, 0)
    let volume = Volume::from_dense(&ctx, &density, None, [6, 3, 2], 0.5, [1.0, 2.0, 3.0]).unwrap();
    assert_eq!(volume.active_voxels().unwrap(), 2);
    let (lo, hi) = volume.bounds().unwrap();
    assert_eq!(lo, [1.5, 2.0, 3.0]);
    assert_eq!(hi, [3.5, 3.0, 3.5]);
    assert_eq!(Volume::from_dense(&ctx, &density[1..], None, [6, 3, 2], 0.5, [0.0; 3]).unwrap_err().status(),
               Status::InvalidArgument);
    assert_eq!(Volume::from_dense(&ctx, &density, None, [6, -3, 2], 0.5, [0.0; 3]).unwrap_err().status(),
               Status::InvalidArgument);
    let (index_min, index_dims, matrix) = volume.index_box().unwrap();
    assert_eq!((index_min, index_dims), ([1, 0, 0], [5, 3, 2]));
    assert_eq!((matrix[0], matrix[3], matrix[7], matrix[11]), (0.5, 1.0, 2.0, 3.0));
    let mut back = vec![-1.0f32; nx * ny * nz];
    volume.copy_dense("density", [0, 0, 0], [6, 3, 2], &mut back).unwrap();
    assert_eq!(back, density);
    assert_eq!(volume.copy_dense("density", [0, 0, 0], [6, 3, 2], &mut back[1..]).unwrap_err().status(),
               Status::InvalidArgument);
    let mut bad = density.clone();
    bad[0] = f32::INFINITY;
    assert_eq!(Volume::from_dense(&ctx, &bad, None, [6, 3, 2], 0.5, [0.0; 3]).unwrap_err().status(),
               Status::InvalidArgument);
}

#[test]
fn render_buffer_and_tile_errors() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let mut small = vec![0.0f32; 10];
    let mut buffers = [AovBuffer::packed(Aov::Beauty, &mut small, 8)];
    let tile = Tile { x0: 0, y0: 0, width: 8, height: 8 };
    let err = render_tile(&ctx, &r.scene, &r.camera, None, None, 8, 8, tile, &mut buffers).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("needs"), "{}", err.message());
    let mut data = vec![0.0f32; 4 * 4 * 4];
    let mut buffers = [AovBuffer::packed(Aov::Beauty, &mut data, 4)];
    let outside = Tile { x0: 6, y0: 6, width: 4, height: 4 };
    let err = render_tile(&ctx, &r.scene, &r.camera, None, None, 8, 8, outside, &mut buffers).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    let err = render(&ctx, &r.scene, &r.camera, None, None, 0, 8, &[Aov::Beauty]).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    let mut out = vec![[0.0f32; 3]; 2];
    let err = r.msg.sample_batch(Quantity::Raw, &[[0.0; 3]], &mut out).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
}

#[test]
fn msg_cache_round_trip_and_rebake_with_new_lights() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let path = tmp_dir().join("ms.vdb");
    r.msg.write(&path).unwrap();
    let again = Msg::read(&ctx, &r.scene, &path).unwrap();
    assert_eq!(again.info().unwrap(), r.msg.info().unwrap());
    let points = lattice();
    let (mut a, mut b) = (vec![[0.0f32; 3]; 125], vec![[0.0f32; 3]; 125]);
    r.msg.sample_batch(Quantity::Raw, &points, &mut a).unwrap();
    again.sample_batch(Quantity::Raw, &points, &mut b).unwrap();
    assert_eq!(bits(a.as_flattened()), bits(b.as_flattened()));
    let err = Msg::read(&ctx, &r.scene, data_file("plume_f050.vdb")).unwrap_err();
    assert!(matches!(err.status(), Status::Format | Status::NotFound), "{err}");

    let graph = Graph::new(&ctx, &r.scene, Some(&Params::new().unwrap().set("iterations", 2).unwrap())).unwrap();
    assert_eq!(graph.iterations().unwrap(), 2);
    let stats = graph.stats(0).unwrap();
    assert!(stats.points > 50 && stats.edges > stats.points && stats.spacing > 0.0);
    let base = Msg::bake(&ctx, &graph, None, None).unwrap();
    let (received, diffused) = base.vertex_energy(0).unwrap();
    assert!(received[0] > 0.0 && ((diffused[0] - received[0]) / received[0]).abs() < 1e-4);
    // What the probes measured, and the density response they fitted.
    assert!(base.quality("probes").unwrap() > 1000.0);
    let estimated = base.quality("estimated_error").unwrap();
    assert!((0.0..1.0).contains(&estimated), "{estimated}");
    assert_eq!(base.quality("accuracy").unwrap_err().status(), Status::InvalidArgument);
    let knots = base.density_response().unwrap();
    assert_eq!(knots.len(), 8);
    assert!(knots.windows(2).all(|w| w[1].0 > w[0].0));
    // The probes, kept on request: their fluence and direct light give the reported ms_to_single.
    assert_eq!(base.probes("position").unwrap_err().status(), Status::NotFound);
    let keep = Params::new().unwrap().set("keep_probes", "on").unwrap().set("probes", 1024).unwrap();
    let kept = Msg::bake(&ctx, &graph, None, Some(&keep)).unwrap();
    let (positions, components) = kept.probes("position").unwrap();
    assert_eq!((positions.len(), components), (3 * 1024, 3));
    let luminance = |v: &[f32]| -> f64 {
        v.chunks(3).map(|c| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64).sum()
    };
    let ratio = luminance(&kept.probes("fluence").unwrap().0) / luminance(&kept.probes("direct").unwrap().0);
    let reported = kept.quality("ms_to_single").unwrap();
    assert!((ratio / reported - 1.0).abs() < 1e-4, "{ratio} {reported}");
    assert_eq!(kept.probes("flux").unwrap_err().status(), Status::NotFound);
    assert_eq!(kept.probes("radiance").unwrap_err().status(), Status::InvalidArgument);
}

#[test]
fn host_files_with_the_emission_grid_stay_an_msg_and_a_volume() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let path = tmp_dir().join("host_emission.vdb");
    r.msg.write_with_emission(&path).unwrap();
    let again = Msg::read(&ctx, &r.scene, &path).unwrap();
    assert_eq!(again.info().unwrap(), r.msg.info().unwrap());
    let density = Params::new().unwrap().set("density_grid", "density").unwrap();
    assert!(Volume::open(&ctx, &path, Some(&density)).is_ok());
    // The emission grid is there, and a vec3 grid: not a density.
    let emission = Params::new().unwrap().set("density_grid", "ms_emission").unwrap();
    let err = Volume::open(&ctx, &path, Some(&emission)).unwrap_err();
    assert_eq!(err.status(), Status::Unsupported, "{err}");
}

#[test]
fn split_bakes_merge_bit_identically() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx); // 3 iterations, seed 7
    let mut pieces = Vec::new();
    for (first, count) in [(0, 2), (2, 1)] {
        let params = Params::new().unwrap().set("iterations", count).unwrap().set("first_iteration", first).unwrap()
            .set("seed", 7).unwrap();
        let graph = Graph::new(&ctx, &r.scene, Some(&params)).unwrap();
        let msg = Msg::bake(&ctx, &graph, None, None).unwrap();
        for i in 0..count as usize {
            pieces.push(msg.iteration_vertices(i).unwrap());
        }
    }
    let merged = Msg::from_vertices(&ctx, &r.scene, &pieces, None).unwrap();
    let points = lattice();
    let (mut a, mut b) = (vec![[0.0f32; 3]; 125], vec![[0.0f32; 3]; 125]);
    r.msg.sample_batch(Quantity::Radiance, &points, &mut a).unwrap();
    merged.sample_batch(Quantity::Radiance, &points, &mut b).unwrap();
    assert_eq!(bits(a.as_flattened()), bits(b.as_flattened()));
    assert_eq!(Msg::from_vertices(&ctx, &r.scene, &[], None).unwrap_err().status(), Status::InvalidArgument);
}

#[test]
fn progress_cancels_and_objects_stay_valid() {
    let mut ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let reports = Arc::new(Mutex::new(Vec::new()));
    let sink = reports.clone();
    ctx.set_progress(Some(move |stage: &str, fraction: f64| {
        sink.lock().unwrap().push((stage.to_owned(), fraction));
        Progress::Continue
    }))
    .unwrap();
    let two = Params::new().unwrap().set("iterations", 2).unwrap();
    Graph::new(&ctx, &r.scene, Some(&two)).unwrap();
    assert!(!reports.lock().unwrap().is_empty());

    ctx.set_progress(Some(|_: &str, fraction: f64| if fraction > 0.2 { Progress::Cancel } else { Progress::Continue }))
        .unwrap();
    let many = Params::new().unwrap().set("iterations", 20).unwrap();
    assert_eq!(Graph::new(&ctx, &r.scene, Some(&many)).unwrap_err().status(), Status::Cancelled);
    // A panicking callback cancels instead of unwinding into C.
    ctx.set_progress(Some(|_: &str, _: f64| -> Progress { panic!("callback failure") })).unwrap();
    let err = render(&ctx, &r.scene, &r.camera, None, None, 32, 32, &[Aov::Beauty]).unwrap_err();
    assert_eq!(err.status(), Status::Cancelled);
    ctx.set_progress(None::<fn(&str, f64) -> Progress>).unwrap();
    assert_eq!(Graph::new(&ctx, &r.scene, Some(&two)).unwrap().iterations().unwrap(), 2);
}

#[test]
fn log_messages_reach_the_callback() {
    let mut ctx = Context::new().unwrap();
    let messages = Arc::new(Mutex::new(Vec::new()));
    let sink = messages.clone();
    ctx.set_log(Some(move |level: LogLevel, text: &str| sink.lock().unwrap().push((level, text.to_owned()))), LogLevel::Debug)
        .unwrap();
    Volume::open(&ctx, data_file("plume_f050.vdb"), None).unwrap();
    assert!(messages.lock().unwrap().iter().any(|(_, text)| text.contains("opened")));
}

#[test]
fn memory_limit_refuses_with_the_estimate() {
    let mut ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    ctx.set_memory_limit(1000).unwrap();
    let many = Params::new().unwrap().set("iterations", 50).unwrap();
    let err = Graph::new(&ctx, &r.scene, Some(&many)).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("bytes") || err.message().contains("memory"), "{}", err.message());
}

#[test]
fn registry_lists_every_scope() {
    let entries = registry().unwrap();
    let iterations = entries.iter().find(|e| e.scope == "graph" && e.name == "iterations").unwrap();
    assert_eq!(iterations.kind, ParamType::Int);
    assert_eq!(iterations.min, 1.0);
    let direction = entries.iter().find(|e| e.scope == "light" && e.name == "direction").unwrap();
    assert_eq!(direction.default, [0.0, -1.0, 0.0]);
    assert!(version().starts_with("0."));
}

#[test]
fn clones_share_and_outlive_their_sources() {
    let ctx = Context::new().unwrap();
    let volume = Volume::procedural(&ctx, "cloud", Some(&Params::new().unwrap().set("resolution", 8).unwrap())).unwrap();
    let copy = volume.clone();
    let scene = Scene::new(&ctx, &volume, &[], None).unwrap();
    drop(volume);
    assert!(copy.active_voxels().unwrap() > 0);
    drop(copy);
    let tiny = Params::new().unwrap().set("iterations", 1).unwrap().set("points", 50).unwrap();
    assert_eq!(Graph::new(&ctx, &scene, Some(&tiny)).unwrap().iterations().unwrap(), 1);
}

#[test]
fn colour_config_names_and_refusals() {
    let mut ctx = Context::new().unwrap();
    ctx.set_color_config(None).unwrap();
    let (source, space) = ctx.color_config().unwrap();
    assert_eq!((source.as_str(), space.as_str()), ("built-in", "Linear Rec.709"));
    assert_eq!(ctx.color_names(ColorNames::Displays, None).unwrap(), vec!["sRGB"]);
    assert_eq!(ctx.color_names(ColorNames::Views, Some("sRGB")).unwrap(), vec!["Standard", "Raw"]);
    assert!(ctx.color_names(ColorNames::Spaces, None).unwrap().contains(&"sRGB".to_string()));
    let err = ctx.color_names(ColorNames::Views, Some("P3")).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.message().contains("displays are 'sRGB'"), "{}", err.message());
    let err = ctx.set_color_config(Some("/nonexistent.ocio")).unwrap_err();
    assert_eq!(err.status(), Status::Io);
    // A light colour in a space the config lacks is refused, naming the config's spaces.
    let params = Params::new().unwrap().set("color_space", "ACEScg").unwrap();
    let err = Light::new(&ctx, LightType::Distant, Some(&params)).unwrap_err();
    assert!(err.message().contains("its spaces are 'Linear Rec.709', 'sRGB', 'Raw'"), "{}", err.message());
    let params = params.set("color_space", "lin_srgb").unwrap();
    Light::new(&ctx, LightType::Distant, Some(&params)).unwrap();
}
