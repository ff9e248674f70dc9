//! Rendering through the binding equals the C API's result bit for bit, for any tiling and from
//! several Rust threads at once.
mod common;

use common::*;
use lightgraph::*;

#[test]
fn frame_is_bit_identical_to_the_c_api() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let expected = c_output();
    let images = render(&ctx, &r.scene, &r.camera, Some(&r.msg), Some(&render_params()), WIDTH, HEIGHT,
                        &[Aov::Beauty, Aov::Single, Aov::Multiple]).unwrap();
    assert_eq!(bits(&images[0].data), bits(&expected.beauty));
    assert_eq!(bits(&images[1].data), bits(&expected.single));
    assert_eq!(bits(&images[2].data), bits(&expected.multiple));
    assert!(images[2].data.iter().any(|&v| v > 0.0), "the multiple-scattering AOV is not empty");
}

#[test]
fn msg_lookup_is_bit_identical_to_the_c_api() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let points = lattice();
    let mut out = vec![[0.0f32; 3]; points.len()];
    r.msg.sample_batch(Quantity::Radiance, &points, &mut out).unwrap();
    assert_eq!(bits(out.as_flattened()), bits(&c_output().samples));
    // The scalar lookup at the same (f32) point agrees with the batch.
    let p = points[62];
    let one = r.msg.sample(Quantity::Radiance, [p[0] as f64, p[1] as f64, p[2] as f64]).unwrap();
    assert_eq!(bits(&one), bits(&out[62]));
}

#[test]
fn threads_rendering_rows_of_one_scene_get_the_serial_result() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let params = render_params();
    let mut frame = vec![0.0f32; WIDTH * HEIGHT * 4];
    let rows: Vec<(usize, &mut [f32])> = frame.chunks_mut(WIDTH * 4).enumerate().collect();
    let mut groups: Vec<Vec<(usize, &mut [f32])>> = (0..4).map(|_| Vec::new()).collect();
    for (index, row) in rows {
        groups[index % 4].push((index, row));
    }
    std::thread::scope(|s| {
        for group in groups {
            let (ctx, r, params) = (&ctx, &r, &params);
            s.spawn(move || {
                for (y, row) in group {
                    let mut buffers = [AovBuffer::packed(Aov::Beauty, row, WIDTH)];
                    let tile = Tile { x0: 0, y0: y as i32, width: WIDTH as i32, height: 1 };
                    render_tile(ctx, &r.scene, &r.camera, Some(&r.msg), Some(params), WIDTH as i32, HEIGHT as i32,
                                tile, &mut buffers).unwrap();
                }
            });
        }
    });
    assert_eq!(bits(&frame), bits(&c_output().beauty));
}

#[test]
fn threads_sampling_one_msg_get_the_serial_result() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let points: Vec<[f32; 3]> = (0..5000)
        .map(|i| {
            let t = i as f32 / 5000.0;
            [2.0 * t - 1.0, (7.0 * t).sin() * 0.8, (13.0 * t).cos() * 0.8]
        })
        .collect();
    let mut serial = vec![[0.0f32; 3]; points.len()];
    r.msg.sample_batch(Quantity::Emission, &points, &mut serial).unwrap();
    let msg = r.msg.clone(); // a second reference, moved to the threads
    std::thread::scope(|s| {
        for _ in 0..4 {
            let (msg, points, serial) = (&msg, &points, &serial);
            s.spawn(move || {
                let mut out = vec![[0.0f32; 3]; points.len()];
                msg.sample_batch(Quantity::Emission, points, &mut out).unwrap();
                assert_eq!(bits(out.as_flattened()), bits(serial.as_flattened()));
            });
        }
    });
}

#[test]
fn tiles_with_padded_strides_equal_the_frame() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let expected = c_output();
    // Single scattering into 5-float pixels of a whole-frame buffer, in 4 tiles, last first.
    let stride = 5;
    let mut frame = vec![-1.0f32; WIDTH * HEIGHT * stride];
    let tiles = [(0, 0), (20, 0), (0, 12), (20, 12)];
    for &(x0, y0) in tiles.iter().rev() {
        let start = (y0 * WIDTH + x0) * stride;
        let mut buffers = [AovBuffer { aov: Aov::Single, data: &mut frame[start..], pixel_stride: stride, row_stride: WIDTH * stride }];
        let tile = Tile { x0: x0 as i32, y0: y0 as i32, width: 20, height: 12 };
        render_tile(&ctx, &r.scene, &r.camera, Some(&r.msg), Some(&render_params()), WIDTH as i32, HEIGHT as i32, tile,
                    &mut buffers).unwrap();
    }
    for p in 0..WIDTH * HEIGHT {
        assert_eq!(bits(&frame[p * stride..p * stride + 3]), bits(&expected.single[p * 3..p * 3 + 3]));
        assert_eq!(&frame[p * stride + 3..p * stride + 5], &[-1.0, -1.0]);
    }
}

#[test]
fn images_are_written() {
    let ctx = Context::new().unwrap();
    let r = reference_scene(&ctx);
    let mut images = render(&ctx, &r.scene, &r.camera, Some(&r.msg), None, 16, 8, &[Aov::Beauty, Aov::Multiple]).unwrap();
    let dir = tmp_dir();
    write_image(&ctx, dir.join("frame.exr"), &mut images, None).unwrap();
    write_image(&ctx, dir.join("frame.png"), &mut images[..1], None).unwrap();
    assert!(std::fs::metadata(dir.join("frame.exr")).unwrap().len() > 100);
    assert!(std::fs::metadata(dir.join("frame.png")).unwrap().len() > 50);
    let err = write_image(&ctx, dir.join("frame.png"), &mut images[1..], None).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
}

#[test]
fn light_caches_written_and_read_render_the_same_frame() {
    let ctx = Context::new().unwrap();
    let first = reference_scene(&ctx);
    let path = tmp_dir().join("light_caches.vdb");
    first.scene.write_light_caches(&ctx, Some(&render_params()), &path).unwrap();
    let second = reference_scene(&ctx); // the same scene, built again: no caches yet
    second.scene.read_light_caches(&ctx, &path).unwrap();
    let a = render(&ctx, &first.scene, &first.camera, None, Some(&render_params()), WIDTH, HEIGHT, &[Aov::Beauty]).unwrap();
    let b = render(&ctx, &second.scene, &second.camera, None, Some(&render_params()), WIDTH, HEIGHT, &[Aov::Beauty]).unwrap();
    assert_eq!(bits(&a[0].data), bits(&b[0].data));
    let smaller = Volume::procedural(&ctx, "cloud", Some(&Params::new().unwrap().set("resolution", 24).unwrap())).unwrap();
    let other = Scene::new(&ctx, &smaller, &[], None).unwrap();
    let err = other.read_light_caches(&ctx, &path).unwrap_err();
    assert_eq!(err.status(), Status::InvalidArgument);
    assert!(err.to_string().contains("set of lights") || err.to_string().contains("density grid"), "{err}");
}
