//! Prints the instruction set texrast's fast paths run on here: the widest
//! this CPU has, as detected at run time, and the one a batch actually ran
//! on. `tools/dependent_isa.sh` builds the same program in a crate that
//! depends on texrast with default flags and checks the two agree.
//!
//! ```text
//! cargo run --release --example isa
//! ```

use texrast::{ColorEncoding, FilterMode, InstructionSet, Sampler, SamplerDesc, Texture, UvDerivatives, Wrap, WrapMode};

fn main() -> Result<(), texrast::Error> {
    let mut texture = Texture::from_fn(8, 8, ColorEncoding::Linear, |x, y| [(x * 32) as u8, (y * 32) as u8, 0, 255])?;
    texture.build_mips();
    let sampler = Sampler::new(SamplerDesc::new(FilterMode::Trilinear, Wrap::both(WrapMode::Repeat)))?;
    let uvs = [glam::Vec2::new(0.3, 0.6); 64];
    let ds = [UvDerivatives::new(0.2, 0.0, 0.0, 0.2); 64];
    let mut out = [0u32; 64];
    let ran = sampler.sample_batch_rgba8(&texture, &uvs, &ds, &mut out)?;
    println!("detected {} ran {ran}", InstructionSet::detect());
    Ok(())
}
