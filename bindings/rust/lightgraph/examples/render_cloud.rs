//! Renders the procedural cloud with multiple scattering to an EXR with AOVs.
//! Usage: cargo run --example render_cloud -- [OUTPUT.exr] [ITERATIONS]
use lightgraph::*;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let output = args.next().unwrap_or_else(|| "cloud.exr".to_owned());
    let iterations: i64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(25);

    let mut ctx = Context::new()?;
    ctx.set_progress(Some(|stage: &str, fraction: f64| {
        eprint!("\r{stage:>14} {:3.0}%", 100.0 * fraction);
        Progress::Continue
    }))?;
    let volume = Volume::procedural(&ctx, "cloud", Some(&Params::new()?.set("resolution", 96)?))?;
    let sun = Light::new(
        &ctx,
        LightType::Distant,
        Some(&Params::new()?.set("direction", [0.4, -1.0, -0.3])?.set("intensity", 3.0)?),
    )?;
    let sky = Light::new(&ctx, LightType::Environment, Some(&Params::new()?.set("color", [0.3, 0.45, 0.7])?))?;
    let scene = Scene::new(&ctx, &volume, &[&sun, &sky], None)?;
    let camera = Camera::new(
        &ctx,
        Some(&Params::new()?.set("position", [0.0, 0.4, 4.0])?.set("look_at", [0.0, 0.0, 0.0])?.set("fov", 40.0)?),
    )?;
    let graph = Graph::new(&ctx, &scene, Some(&Params::new()?.set("iterations", iterations)?))?;
    let msg = Msg::bake(&ctx, &graph, None, None)?;
    let mut images = render(
        &ctx,
        &scene,
        &camera,
        Some(&msg),
        Some(&Params::new()?.set("samples", 4)?),
        480,
        270,
        &[Aov::Beauty, Aov::Single, Aov::Multiple],
    )?;
    write_image(&ctx, &output, &mut images, None)?;
    eprintln!("\nwrote {output}");
    Ok(())
}
