//! Random screen-space derivatives with a chosen footprint, shared by the
//! sampler tests (include with `#[path]` next to `rng.rs`).

use super::rng::Rng;
use glam::Vec2;
use texrast::UvDerivatives;

/// Random derivatives whose major radius is `2^log2_major` level-0 texels
/// per pixel and whose anisotropy is `2^[0, max_log2_ratio]`, rotated.
pub fn random_derivs(rng: &mut Rng, size: Vec2, log2_major: (f64, f64), max_log2_ratio: f64) -> UvDerivatives {
    let major = rng.range(log2_major.0, log2_major.1).exp2();
    let minor = major / rng.range(0.0, max_log2_ratio).exp2();
    let (t, p) = (rng.range(0.0, std::f64::consts::TAU), rng.range(0.0, std::f64::consts::TAU));
    let (ct, st, cp, sp) = (t.cos(), t.sin(), p.cos(), p.sin());
    // J = R(t) diag(major, minor) R(p), in texels; then to uv units.
    let j = [
        [ct * major * cp - st * minor * sp, -ct * major * sp - st * minor * cp],
        [st * major * cp + ct * minor * sp, -st * major * sp + ct * minor * cp],
    ];
    UvDerivatives::new(
        (j[0][0] / size.x as f64) as f32,
        (j[1][0] / size.y as f64) as f32,
        (j[0][1] / size.x as f64) as f32,
        (j[1][1] / size.y as f64) as f32,
    )
}

