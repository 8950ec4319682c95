//! The fast f32 sampler (RGBA8 levels from `Texture::build_mips`) against
//! the f64 `ReferenceSampler` (unquantised f32 mips of
//! `Texture::reference_image`), for every mode, wrap, LOD model, POT and
//! NPOT sizes, linear and sRGB, magnified and minified, seeded random input.
//!
//! Tolerances, absolute per linear channel:
//!
//! | modes | linear texels | sRGB texels | reason |
//! |---|---|---|---|
//! | point, bilinear | 2e-5 | 2e-5 | level 0 decodes the same bytes in both stores; f32 lerps and the f32 sRGB table round at ~1e-7 |
//! | mip_*, trilinear, anisoN | 0.5/255 + 2e-5 | 1.15/255 + 2e-5 | levels >= 1 are rounded to 8 bits in the fast store (<= 0.5/255 in the stored encoding; the sRGB EOTF's slope is <= 2.4/1.055 = 2.28, so <= 1.14/255 linear); filters are convex combinations so the bound carries over |
//! | ewa | + 1e-4 on the above | + 1e-4 | also the fast path's 256-entry weight table with linear interpolation (error <= (1/255)^2 / 2 * 4 relative) and r^2 rounded to f32 |
//!
//! A half-texel shift or a level off by one breaks these bounds on most
//! samples of a noise texture (`tolerances_reject_a_half_texel_shift_and_a_wrong_level`).
//!
//! Discrete choices (a nearest texel, the nearest level, the probe count)
//! can flip when the f32 and f64 inputs straddle a boundary; a sample that
//! misses is accepted only if the reference matches it after a tiny
//! perturbation (1e-4 texel of uv, 1e-4 relative per derivative column),
//! and such samples must stay below 1%.

use glam::{DVec2, DVec4, Vec2, Vec4};
use texrast::sampler::ReferenceSampler;
use texrast::texture::{LinearImage, decode_channel_f64};
use texrast::{ColorEncoding, FilterMode, LodModel, Sampler, SamplerDesc, Texture, UvDerivatives, Wrap, WrapMode};

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;
#[path = "common/derivs.rs"]
mod derivs;
use derivs::random_derivs;

fn noise_texture(w: u32, h: u32, encoding: ColorEncoding, seed: u64) -> Texture {
    let mut rng = Rng(seed);
    let bytes: Vec<u8> = (0..w * h * 4).map(|_| rng.next_u64() as u8).collect();
    let mut t = Texture::from_rgba8(w, h, &bytes, encoding).unwrap();
    t.build_mips();
    t
}

fn tolerance(mode: FilterMode, encoding: ColorEncoding) -> f64 {
    let quant = match encoding {
        ColorEncoding::Linear => 0.5 / 255.0,
        ColorEncoding::Srgb => 1.15 / 255.0,
        ColorEncoding::Pair16 => 0.5 / 65535.0,
    };
    match mode {
        FilterMode::Point | FilterMode::Bilinear => 2e-5,
        FilterMode::Ewa => quant + 2e-5 + 1e-4,
        _ => quant + 2e-5,
    }
}

fn err(a: Vec4, b: DVec4) -> f64 {
    (a.as_dvec4() - b).abs().max_element()
}

/// True when the reference matches `got` at the input or a tiny perturbation of it.
fn matches_nearby(r: &ReferenceSampler, got: Vec4, uv: Vec2, d: UvDerivatives, size: Vec2, tol: f64) -> bool {
    let eps = 1e-4;
    let du = DVec2::new(eps / size.x as f64, eps / size.y as f64);
    for sx in [1.0, 1.0 + eps, 1.0 - eps] {
        for sy in [1.0, 1.0 + eps, 1.0 - eps] {
            let dd = UvDerivatives { duv_dx: d.duv_dx * sx as f32, duv_dy: d.duv_dy * sy as f32 };
            for ox in [-1.0, 0.0, 1.0] {
                for oy in [-1.0, 0.0, 1.0] {
                    let p = uv.as_dvec2() + du * DVec2::new(ox, oy);
                    if err(got, r.sample(p, &dd)) <= tol {
                        return true;
                    }
                }
            }
        }
    }
    false
}

struct Outcome {
    samples: usize,
    near_boundary: usize,
    worst: f64,
}

/// Samples `n` random inputs of each footprint class and checks every one.
fn compare(tex: &Texture, reference: &LinearImage, desc: SamplerDesc, n: usize, seed: u64) -> Outcome {
    let size = Vec2::new(tex.size().width() as f32, tex.size().height() as f32);
    let sampler = Sampler::new(desc).unwrap();
    let r = ReferenceSampler::new(&desc, reference);
    let tol = tolerance(desc.mode, tex.encoding());
    let mut rng = Rng(seed);
    let mut uvs = Vec::new();
    let mut ds = Vec::new();
    for k in 0..n {
        // Clamp axes see [-0.5, 1.5] (edges and beyond); periodic axes [-2, 3].
        uvs.push(Vec2::new(rng.range(-2.0, 3.0) as f32, rng.range(-2.0, 3.0) as f32));
        ds.push(match k % 3 {
            0 => random_derivs(&mut rng, size, (-4.0, -0.05), 3.0), // magnified
            1 => random_derivs(&mut rng, size, (0.05, 7.0), 1.0),   // minified, near isotropic
            _ => random_derivs(&mut rng, size, (0.05, 7.0), 5.0),   // minified, anisotropic
        });
    }
    let mut out = vec![Vec4::ZERO; n];
    sampler.sample_batch(tex, &uvs, &ds, &mut out).unwrap();
    let mut o = Outcome { samples: n, near_boundary: 0, worst: 0.0 };
    for i in 0..n {
        let e = err(out[i], r.sample(uvs[i].as_dvec2(), &ds[i]));
        if e > tol {
            assert!(
                matches_nearby(&r, out[i], uvs[i], ds[i], size, tol),
                "{} {:?} {} {}x{} {:?}: uv {:?} d {:?}: fast {:?} vs ref {:?} (err {e:.3e} > tol {tol:.3e})",
                desc.mode,
                desc.wrap,
                desc.lod_model,
                size.x,
                size.y,
                tex.encoding(),
                uvs[i],
                ds[i],
                out[i],
                r.sample(uvs[i].as_dvec2(), &ds[i]),
            );
            o.near_boundary += 1;
        } else {
            o.worst = o.worst.max(e);
        }
    }
    o
}

fn wraps() -> [Wrap; 5] {
    use WrapMode::*;
    [
        Wrap::both(Repeat),
        Wrap::both(Clamp),
        Wrap::both(Mirror),
        Wrap { u: Repeat, v: Mirror },
        Wrap { u: Clamp, v: Repeat },
    ]
}

fn textures() -> Vec<Texture> {
    let mut v = Vec::new();
    for (i, enc) in [ColorEncoding::Linear, ColorEncoding::Srgb].into_iter().enumerate() {
        v.push(noise_texture(64, 64, enc, 1 + i as u64));
        v.push(noise_texture(37, 23, enc, 3 + i as u64));
        v.push(noise_texture(16, 128, enc, 5 + i as u64));
    }
    v
}

fn check_modes(modes: &[FilterMode], n: usize) {
    let mut total = Outcome { samples: 0, near_boundary: 0, worst: 0.0 };
    for (ti, tex) in textures().iter().enumerate() {
        let reference = tex.reference_image();
        for mode in modes {
            for (wi, wrap) in wraps().into_iter().enumerate() {
                for (mi, model) in LodModel::all().into_iter().enumerate() {
                    let desc = SamplerDesc { lod_model: model, ..SamplerDesc::new(*mode, wrap) };
                    let seed = 1000 * ti as u64 + 100 * wi as u64 + 10 * mi as u64;
                    let o = compare(tex, &reference, desc, n, seed);
                    total.samples += o.samples;
                    total.near_boundary += o.near_boundary;
                    total.worst = total.worst.max(o.worst);
                }
            }
        }
    }
    eprintln!(
        "{modes:?}: {} samples, {} near a boundary, worst {:.3e}",
        total.samples, total.near_boundary, total.worst
    );
    assert!(
        total.near_boundary * 100 <= total.samples,
        "{} of {} samples needed a perturbation",
        total.near_boundary,
        total.samples
    );
}

#[test]
fn point_and_bilinear_match_the_reference() {
    check_modes(&[FilterMode::Point, FilterMode::Bilinear], 150);
}

#[test]
fn mip_point_and_mip_bilinear_match_the_reference() {
    check_modes(&[FilterMode::MipPoint, FilterMode::MipBilinear], 150);
}

#[test]
fn mip_linear_and_trilinear_match_the_reference() {
    check_modes(&[FilterMode::MipLinear, FilterMode::Trilinear], 150);
}

#[test]
fn anisotropic_modes_match_the_reference() {
    let modes: Vec<FilterMode> = FilterMode::all().into_iter().filter(|m| matches!(m, FilterMode::Aniso(_))).collect();
    check_modes(&modes, 90);
}

#[test]
fn ewa_matches_the_reference() {
    check_modes(&[FilterMode::Ewa], 90);
}

#[test]
fn lod_bias_and_clamps_match_the_reference() {
    for tex in textures().iter().take(2) {
        let reference = tex.reference_image();
        for mode in [FilterMode::MipPoint, FilterMode::Trilinear, "aniso8".parse().unwrap(), FilterMode::Ewa] {
            for (bias, min_lod, max_lod) in [(0.7, -1000.0, 1000.0), (-0.6, -1000.0, 1000.0), (0.0, 0.5, 2.5)] {
                let desc = SamplerDesc {
                    lod_bias: bias,
                    min_lod,
                    max_lod,
                    lod_model: LodModel::Exact,
                    ..SamplerDesc::new(mode, Wrap::both(WrapMode::Repeat))
                };
                let o = compare(tex, &reference, desc, 150, 77);
                assert!(o.near_boundary * 50 <= o.samples, "{mode} bias {bias}: {}", o.near_boundary);
            }
        }
    }
}

#[test]
fn tolerances_reject_a_half_texel_shift_and_a_wrong_level() {
    let tex = noise_texture(64, 64, ColorEncoding::Linear, 9);
    let reference = tex.reference_image();
    let size = Vec2::splat(64.0);
    let mut rng = Rng(5);
    let desc = SamplerDesc::new(FilterMode::Trilinear, Wrap::both(WrapMode::Repeat));
    let sampler = Sampler::new(desc).unwrap();
    let r = ReferenceSampler::new(&desc, &reference);
    let biased = ReferenceSampler::new(&SamplerDesc { lod_bias: 1.0, ..desc }, &reference);
    let tol = tolerance(desc.mode, ColorEncoding::Linear);
    let (mut shifted_fail, mut level_fail, n) = (0, 0, 300);
    for _ in 0..n {
        let uv = Vec2::new(rng.f64() as f32, rng.f64() as f32);
        let d = random_derivs(&mut rng, size, (0.5, 3.0), 0.5);
        let got = sampler.sample(&tex, uv, d).unwrap();
        assert!(err(got, r.sample(uv.as_dvec2(), &d)) <= tol);
        if err(got, r.sample(uv.as_dvec2() + DVec2::splat(0.5 / 64.0), &d)) > tol {
            shifted_fail += 1;
        }
        if err(got, biased.sample(uv.as_dvec2(), &d)) > tol {
            level_fail += 1;
        }
    }
    assert!(shifted_fail * 10 >= n * 9, "half-texel shift caught on {shifted_fail}/{n}");
    assert!(level_fail * 10 >= n * 9, "wrong level caught on {level_fail}/{n}");
}

#[test]
fn rgba8_levels_stay_within_half_a_step_of_the_f32_reference_levels() {
    for tex in textures() {
        let chain = tex.reference_image().mip_chain();
        assert_eq!(chain.len(), tex.levels().len());
        for (l, (fast, reference)) in tex.levels().iter().zip(&chain).enumerate() {
            assert_eq!((fast.width(), fast.height()), (reference.size().width(), reference.size().height()));
            let mut worst = 0.0f64;
            for y in 0..fast.height() {
                for x in 0..fast.width() {
                    let bytes = fast.texel(x, y).to_le_bytes();
                    let want = reference.texel(x, y).as_dvec4().to_array();
                    for c in 0..4 {
                        let enc = tex.encoding();
                        let got = decode_channel_f64(enc, c, bytes[c]);
                        // The stored byte is the nearest one in the encoded domain.
                        let encoded = match enc {
                            ColorEncoding::Srgb if c < 3 => texrast::texture::linear_to_srgb(want[c]),
                            _ => want[c],
                        };
                        assert!(
                            (bytes[c] as f64 - encoded * 255.0).abs() <= 0.5 + 1e-4,
                            "level {l} ({x},{y}) c{c}: byte {} for {}",
                            bytes[c],
                            encoded * 255.0
                        );
                        worst = worst.max((got - want[c]).abs());
                    }
                }
            }
            let bound = if l == 0 { 1e-6 } else { tolerance(FilterMode::Trilinear, tex.encoding()) };
            assert!(worst <= bound, "level {l}: {worst:.3e} > {bound:.3e}");
        }
    }
}
