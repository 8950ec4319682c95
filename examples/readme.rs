//! The README's library example (kept in sync: tests/readme_example.rs runs
//! it, and .ci/run builds it as a crate outside the repository).
#![allow(dead_code)]
use std::path::Path;
use std::process::ExitCode;
use texrast::*;

pub fn main() -> ExitCode {
    // A scene file (docs/scene-format.md), e.g. texrast's assets/peers/floor_grid.json.
    let Some(scene) = std::env::args().nth(1) else {
        eprintln!("usage: floor SCENE.json");
        return ExitCode::from(2);
    };
    match run(Path::new(&scene), Path::new("floor.png")) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}"); // e.g. "the scene's texture (field `texture`) ...: cannot be read: ..."
            ExitCode::FAILURE
        }
    }
}

pub fn run(scene: &Path, out: &Path) -> Result<()> {
    let file = scene_file::load_scene(scene)?;
    // The texture path inside the scene is relative to the scene file; load_texture resolves it.
    let mut texture = file.load_texture(ColorEncoding::Linear)?;
    texture.build_mips(); // only the mip modes need it
    let renderer = Renderer::new(0)?; // 0 = one thread per core
    let aniso16 = FilterMode::Aniso(MaxAnisotropy::new(16)?);
    let image = renderer.render(&file.scene, &texture, &RenderOptions::with_mode(aniso16))?;
    image.save_png(out)?;

    // The sampler on its own: one kernel chosen per batch, no per-texel match.
    let sampler = Sampler::new(SamplerDesc::new(FilterMode::Trilinear, Wrap::both(WrapMode::Repeat)))?;
    let colour = sampler.sample(&texture, glam::Vec2::new(0.3, 0.7), UvDerivatives::new(0.01, 0.0, 0.0, 0.01))?;
    println!("{}: {}x{}, colour at (0.3, 0.7) {colour}", out.display(), image.width(), image.height());
    Ok(())
}
