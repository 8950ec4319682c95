//! The README's library example (kept in sync: tests/readme_example.rs runs it).
#![allow(dead_code)]
use texrast::*;

pub fn main() -> Result<()> {
    let mut texture = texture::load_png("assets/peers/textures/grid300x200.png", ColorEncoding::Linear)?;
    texture.build_mips(); // only the mip modes need it
    let file = scene_file::load_scene(std::path::Path::new("assets/peers/floor_grid.json"))?;
    let renderer = Renderer::new(0)?; // 0 = one thread per core
    let aniso16 = FilterMode::Aniso(sampler::MaxAnisotropy::new(16)?);
    let image = renderer.render(&file.scene, &texture, &RenderOptions::with_mode(aniso16))?;
    image.save_png("floor.png")?;

    // The sampler on its own: one kernel chosen per batch, no per-texel match.
    let sampler = Sampler::new(SamplerDesc::new(FilterMode::Trilinear, Wrap::both(WrapMode::Repeat)))?;
    let uv = glam::Vec2::new(0.3, 0.7);
    let colour = sampler.sample(&texture, uv, UvDerivatives::new(0.01, 0.0, 0.0, 0.01))?;
    println!("{colour}");
    Ok(())
}
