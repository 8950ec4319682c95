//! The renderer's RGBA8 fast path (`Sampler::sample_batch_rgba8`, which
//! runs `SampleKernel::shade_run` over the batch) against:
//!
//! 1. itself one sample at a time: a batch of length 1 always takes the
//!    scalar path (the wide loops only see whole groups of four or eight),
//!    so equality proves the SSE4.1 groups of four, the AVX2 groups of
//!    eight and the run loops bit-identical to the scalar fixed-point
//!    filter (each vector path forced in turn);
//! 2. the f32 path (`Sampler::sample_batch`) quantised by SCENES.md's rule:
//!    the 15-bit fixed-point arithmetic on UNORM textures stays within one
//!    output step of it, and sRGB textures (float path) and EWA (no fixed
//!    path) match it exactly;
//! 3. the f64 `ReferenceSampler`, with the tolerances of
//!    tests/sampler_reference.rs plus one output step.
//!
//! Every test covers every mode, POT and NPOT textures, linear and sRGB
//! noise, five wrap pairs and the four LOD models.

use glam::{DVec2, Vec2, Vec4};
use texrast::framebuffer::pack_unorm8;
use texrast::sampler::ReferenceSampler;
use texrast::texture::LinearImage;
use texrast::{
    ColorEncoding, FilterMode, InstructionSet, LodModel, Sampler, SamplerDesc, Texture, UvDerivatives, Wrap, WrapMode,
};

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

/// POT 64x64 and NPOT 37x23 noise, linear and sRGB.
fn textures() -> Vec<Texture> {
    let mut v = Vec::new();
    for (i, enc) in [ColorEncoding::Linear, ColorEncoding::Srgb].into_iter().enumerate() {
        v.push(noise_texture(64, 64, enc, 11 + i as u64));
        v.push(noise_texture(37, 23, enc, 13 + i as u64));
    }
    v
}

/// The three uniform pairs and two mixed ones.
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

/// `(lod_bias, min_lod, max_lod)`: the defaults, a positive and a negative
/// bias, and a clamp that cuts both ends of the chain.
const LOD_SETTINGS: [(f32, f32, f32); 4] =
    [(0.0, -1000.0, 1000.0), (0.7, -1000.0, 1000.0), (-0.6, -1000.0, 1000.0), (0.0, 0.5, 2.5)];

fn size_of(tex: &Texture) -> Vec2 {
    Vec2::new(tex.size().width() as f32, tex.size().height() as f32)
}

fn last_level(tex: &Texture) -> usize {
    tex.levels().len() - 1
}

fn pick<T: Copy>(rng: &mut Rng, values: &[T]) -> T {
    values[(rng.next_u64() % values.len() as u64) as usize]
}

fn random_uv(rng: &mut Rng) -> Vec2 {
    // Clamp axes see [-0.5, 1.5] (edges and beyond); periodic axes [-2, 3].
    Vec2::new(rng.range(-2.0, 3.0) as f32, rng.range(-2.0, 3.0) as f32)
}

/// Coordinates far outside one period, and the non-finite ones.
const EXTREME_UV: [f32; 11] = [1e4, -1e4, 1e7, -1e7, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.0, -0.0, 1.0, 3e38];

/// Derivative components (uv units): zero, denormal, tiny, huge, non-finite.
const EXTREME_D: [f32; 12] =
    [0.0, -0.0, 1e-45, 1e-40, 1e-30, 1e6, -1e6, 1e30, f32::MAX, f32::NAN, f32::INFINITY, f32::NEG_INFINITY];

/// A uv whose components are each extreme or ordinary.
fn extreme_uv(rng: &mut Rng) -> Vec2 {
    let mut c = || if rng.next_u64().is_multiple_of(3) { rng.range(-2.0, 3.0) as f32 } else { pick(rng, &EXTREME_UV) };
    Vec2::new(c(), c())
}

/// Derivatives whose components are each extreme or ordinary.
fn extreme_derivs(rng: &mut Rng, size: Vec2) -> UvDerivatives {
    let ordinary = random_derivs(rng, size, (-3.0, 6.0), 3.0);
    let o = [ordinary.duv_dx.x, ordinary.duv_dx.y, ordinary.duv_dy.x, ordinary.duv_dy.y];
    let c: [f32; 4] = std::array::from_fn(|i| if rng.next_u64().is_multiple_of(2) { o[i] } else { pick(rng, &EXTREME_D) });
    UvDerivatives::new(c[0], c[1], c[2], c[3])
}

/// Number of groups of each kind in a coherent batch.
const GROUPS_PER_KIND: usize = 6;

/// A batch whose groups of four take the four-wide trilinear path by
/// construction (for the default LOD settings; `census` checks it):
/// - magnified: one shared footprint of 1/16..0.7 texel;
/// - one level pair, shared: one footprint of 2..6 texels, anisotropy <= 2^0.5
///   (so even SHARP's minor radius gives lambda > 0.5);
/// - one level pair, distinct: four different isotropic footprints (every
///   model gives rho = the radius) with lambda in `[k + 0.1, k + 0.9]` for
///   one k, so the vector LOD is exercised lane by lane;
/// - beyond the last level: one shared footprint of 2^12..2^20 texels.
///
/// Then three more samples, so the run ends in a scalar remainder.
fn coherent_batch(rng: &mut Rng, size: Vec2, last: usize) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let (mut uvs, mut ds) = (Vec::new(), Vec::new());
    let kind = |rng: &mut Rng, kind: usize, n: usize| -> Vec<UvDerivatives> {
        match kind {
            0 => vec![random_derivs(rng, size, (-4.0, -0.5), 2.0); n],
            1 => vec![random_derivs(rng, size, (1.0, 6f64.log2()), 0.5); n],
            2 => {
                let k = (1 + rng.next_u64() % (last as u64 - 2)) as f64;
                (0..n).map(|_| random_derivs(rng, size, (k + 0.1, k + 0.9), 0.0)).collect()
            }
            _ => vec![random_derivs(rng, size, (12.0, 20.0), 3.0); n],
        }
    };
    // Sixteen pixels per kind, so groups of sixteen (the AVX-512 path) and
    // of eight (AVX2) are as uniform as the groups of four; then one
    // sixteen and one eight whose halves are each uniform but differ
    // (magnified, then beyond the last level).
    let mut groups: Vec<Vec<UvDerivatives>> = (0..4 * GROUPS_PER_KIND).map(|g| kind(rng, g % 4, 16)).collect();
    groups.push([kind(rng, 0, 8), kind(rng, 3, 8)].concat());
    groups.push([kind(rng, 0, 4), kind(rng, 3, 4)].concat());
    for d in groups.into_iter().flatten() {
        uvs.push(random_uv(rng));
        ds.push(d);
    }
    for _ in 0..3 {
        uvs.push(random_uv(rng));
        ds.push(random_derivs(rng, size, (-3.0, 8.0), 3.0));
    }
    (uvs, ds)
}

/// A grazing span: runs of sixteen pixels sharing one strongly
/// anisotropic footprint inside the chain (many probes on two levels) at
/// neighbouring coordinates, so whole vector groups take the probes one
/// pixel per lane (anisotropic/lines.rs and lines16.rs), with a run of
/// mixed probe counts and one of one-probe pixels among them.
fn line_batch(rng: &mut Rng, size: Vec2) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let (mut uvs, mut ds) = (Vec::new(), Vec::new());
    for run in 0..6 {
        let d = random_derivs(rng, size, (1.5, 4.0), if run == 5 { 0.0 } else { 4.0 });
        let start = random_uv(rng);
        for j in 0..16 {
            uvs.push(start + Vec2::new(j as f32 / size.x, 0.25 * j as f32 / size.y));
            ds.push(if run == 4 && j % 3 == 0 { random_derivs(rng, size, (1.5, 4.0), 2.0) } else { d });
        }
    }
    (uvs, ds)
}

/// Independent samples over magnification to far beyond the last level.
fn random_batch(rng: &mut Rng, size: Vec2, n: usize) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let uvs = (0..n).map(|_| random_uv(rng)).collect();
    let ds = (0..n).map(|_| random_derivs(rng, size, (-5.0, 14.0), 5.0)).collect();
    (uvs, ds)
}

/// Extreme inputs: groups of four sharing one (extreme) footprint with
/// extreme coordinates lane by lane, then samples extreme in everything.
fn extreme_batch(rng: &mut Rng, size: Vec2) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let (mut uvs, mut ds) = (Vec::new(), Vec::new());
    // Every extreme component in every position of a shared footprint.
    for (k, &e) in EXTREME_D.iter().enumerate() {
        let mut c = [1.0 / size.x, 0.0, 0.0, 1.0 / size.y];
        c[k % 4] = e;
        let shared = [UvDerivatives::new(c[0], c[1], c[2], c[3]), UvDerivatives::new(e, e, e, e)];
        for d in shared {
            for _ in 0..4 {
                uvs.push(extreme_uv(rng));
                ds.push(d);
            }
        }
    }
    // Ordinary footprints with extreme coordinates, shared per group.
    for _ in 0..8 {
        let d = random_derivs(rng, size, (-3.0, 8.0), 3.0);
        for _ in 0..4 {
            uvs.push(extreme_uv(rng));
            ds.push(d);
        }
    }
    for _ in 0..45 {
        uvs.push(extreme_uv(rng));
        ds.push(extreme_derivs(rng, size));
    }
    (uvs, ds)
}

/// The fast path on the sampler's instruction set, which must be the one
/// that ran (a forced set is never silently replaced).
fn rgba8(sampler: &Sampler, tex: &Texture, uvs: &[Vec2], ds: &[UvDerivatives]) -> Vec<u32> {
    let mut out = vec![0u32; uvs.len()];
    let ran = sampler.sample_batch_rgba8(tex, uvs, ds, &mut out).unwrap();
    assert_eq!(ran, sampler.desc().isa.resolved().unwrap(), "the batch ran on another set than asked");
    out
}

/// The instruction sets this CPU runs; the others are reported as skipped
/// by name (and must be refused, never substituted).
fn available_sets() -> Vec<InstructionSet> {
    InstructionSet::CONCRETE
        .into_iter()
        .filter(|&set| {
            let ok = set.is_available();
            if !ok {
                eprintln!("skipped: {set} (this CPU lacks it)");
                let tex = Texture::from_fn(2, 2, ColorEncoding::Linear, |_, _| [0; 4]).unwrap();
                let desc = SamplerDesc { isa: set, ..SamplerDesc::default() };
                let mut out = [0u32];
                let err = Sampler::new(desc).unwrap().sample_batch_rgba8(&tex, &[Vec2::ZERO], &[UvDerivatives::default()], &mut out);
                assert!(err.unwrap_err().to_string().contains(&set.to_string()));
            }
            ok
        })
        .collect()
}

fn float_quantised(sampler: &Sampler, tex: &Texture, uvs: &[Vec2], ds: &[UvDerivatives]) -> Vec<u32> {
    let mut out = vec![Vec4::ZERO; uvs.len()];
    sampler.sample_batch(tex, uvs, ds, &mut out).unwrap();
    out.into_iter().map(pack_unorm8).collect()
}

fn bytes(p: u32) -> [u8; 4] {
    p.to_le_bytes()
}

/// The largest per-channel difference of two packed texels.
fn max_step(a: u32, b: u32) -> u8 {
    bytes(a).iter().zip(bytes(b)).map(|(x, y)| x.abs_diff(y)).max().unwrap_or(0)
}

fn describe(desc: &SamplerDesc, tex: &Texture) -> String {
    format!(
        "{} {:?} {} bias {} lod [{}, {}] {}x{} {:?}",
        desc.mode,
        desc.wrap,
        desc.lod_model,
        desc.lod_bias,
        desc.min_lod,
        desc.max_lod,
        tex.size().width(),
        tex.size().height(),
        tex.encoding()
    )
}

/// How the groups of four of a batch fall into the trilinear run's cases,
/// by the rule of `MipKernel::trilinear_run_wide` on the scalar LOD.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
struct Census {
    /// Every lane has lambda <= 0 (level 0 for all four).
    magnified: usize,
    /// Every lane has lambda in `(k, k + 1)` for one `k < last`.
    one_pair: usize,
    /// Every lane is at (or clamped to) the last level.
    last_level: usize,
    /// None of these: the group takes the scalar filter lane by lane.
    mixed: usize,
}

fn census(sampler: &Sampler, tex: &Texture, ds: &[UvDerivatives]) -> Census {
    let lod = sampler.lod_params();
    let size = size_of(tex);
    let last = last_level(tex) as f32;
    let mut c = Census::default();
    for g in ds.chunks_exact(4) {
        let lam: Vec<f32> = g.iter().map(|d| lod.lambda_texels(d.to_texels(size))).collect();
        if lam.iter().all(|&l| l <= 0.0) {
            c.magnified += 1;
            continue;
        }
        let lam: Vec<f32> = lam.iter().map(|l| l.min(last)).collect();
        let lvl = lam[0].floor();
        if !lam.iter().all(|&l| l > 0.0 && l.floor() == lvl) {
            c.mixed += 1;
        } else if lvl >= last {
            c.last_level += 1;
        } else {
            c.one_pair += 1;
        }
    }
    c
}

/// Every vector path (SSE4.1 groups of four; AVX2 groups of eight and
/// AVX-512 probe groups of sixteen where the CPU has them) against single
/// calls.
#[test]
fn four_eight_and_sixteen_wide_groups_match_single_pixel_calls_bit_for_bit() {
    for path in available_sets() {
        eprintln!("instruction set {path}");
        groups_match_single_calls(path);
    }
}

fn groups_match_single_calls(path: InstructionSet) {
    let mut mismatches = Vec::new();
    let mut compared = 0usize;
    let mut wide = Census::default();
    for (ti, tex) in textures().iter().enumerate() {
        let size = size_of(tex);
        for mode in FilterMode::all() {
            for (wi, wrap) in wraps().into_iter().enumerate() {
                for (mi, model) in LodModel::all().into_iter().enumerate() {
                    for (li, &(lod_bias, min_lod, max_lod)) in LOD_SETTINGS.iter().enumerate() {
                        let desc = SamplerDesc {
                            lod_model: model,
                            lod_bias,
                            min_lod,
                            max_lod,
                            isa: path,
                            ..SamplerDesc::new(mode, wrap)
                        };
                        let sampler = Sampler::new(desc).unwrap();
                        let mut rng = Rng(10_000 * ti as u64 + 1000 * wi as u64 + 100 * mi as u64 + 10 * li as u64);
                        let coherent = coherent_batch(&mut rng, size, last_level(tex));
                        if mode == FilterMode::Trilinear && li == 0 {
                            // Every group of the coherent batch takes a wide case, as built.
                            let c = census(&sampler, tex, &coherent.1);
                            let want = Census {
                                magnified: 4 * GROUPS_PER_KIND + 3,
                                one_pair: 8 * GROUPS_PER_KIND,
                                last_level: 4 * GROUPS_PER_KIND + 3,
                                mixed: 0,
                            };
                            assert_eq!(c, want, "{}", describe(&desc, tex));
                        }
                        let batches = [coherent, random_batch(&mut rng, size, 67), extreme_batch(&mut rng, size)];
                        for (uvs, ds) in &batches {
                            if mode == FilterMode::Trilinear {
                                let c = census(&sampler, tex, ds);
                                wide.magnified += c.magnified;
                                wide.one_pair += c.one_pair;
                                wide.last_level += c.last_level;
                                wide.mixed += c.mixed;
                            }
                            let batch = rgba8(&sampler, tex, uvs, ds);
                            for i in 0..uvs.len() {
                                let single = rgba8(&sampler, tex, &uvs[i..=i], &ds[i..=i])[0];
                                compared += 1;
                                if batch[i] != single {
                                    mismatches.push(format!(
                                        "{path:?} {}: sample {i} (group lane {}) uv {:?} d {:?}: batch {:08x} vs single {:08x}",
                                        describe(&desc, tex),
                                        i % 4,
                                        uvs[i],
                                        ds[i],
                                        batch[i],
                                        single
                                    ));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    eprintln!("{compared} samples compared; trilinear groups: {wide:?}");
    // The random and extreme batches also reach the scalar fallback inside
    // the four-wide loop (groups whose lanes straddle levels).
    assert!(wide.mixed > 0 && wide.magnified > 0 && wide.one_pair > 0 && wide.last_level > 0, "{wide:?}");
    assert!(
        mismatches.is_empty(),
        "{} of {compared} samples differ between the batch and single calls; first ones:\n{}",
        mismatches.len(),
        mismatches[..mismatches.len().min(20)].join("\n")
    );
}

/// Footprints for the anisotropic probes: major radius 2^-2..2^10 texels,
/// anisotropy up to 2^4.5 (so 1 to 16 probes, eta often fractional).
fn anisotropic_batch(rng: &mut Rng, size: Vec2, n: usize) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let uvs = (0..n).map(|_| random_uv(rng)).collect();
    let ds = (0..n).map(|_| random_derivs(rng, size, (-2.0, 10.0), 4.5)).collect();
    (uvs, ds)
}

/// Each vector path against the scalar form of the same arithmetic
/// (`sample_batch_rgba8_scalar`): every mode (the anisotropic probes four
/// and eight at a time included, which a batch of one does not isolate),
/// wrap pair, LOD model and setting, texture, on coherent, random, extreme
/// and strongly anisotropic batches.
#[test]
fn vector_paths_equal_the_scalar_fixed_path_bit_for_bit() {
    let mut mismatches = Vec::new();
    let mut compared = 0usize;
    let sets = available_sets();
    for &path in &sets {
        for (ti, tex) in textures().iter().enumerate() {
            let size = size_of(tex);
            for mode in FilterMode::all() {
                for (wi, wrap) in wraps().into_iter().enumerate() {
                    for model in LodModel::all() {
                        for &(lod_bias, min_lod, max_lod) in &LOD_SETTINGS {
                            let desc = SamplerDesc {
                                lod_model: model,
                                lod_bias,
                                min_lod,
                                max_lod,
                                isa: path,
                                ..SamplerDesc::new(mode, wrap)
                            };
                            let sampler = Sampler::new(desc).unwrap();
                            let mut rng = Rng(7_000 * ti as u64 + 97 * wi as u64 + model as u64);
                            let batches = [
                                coherent_batch(&mut rng, size, last_level(tex)),
                                random_batch(&mut rng, size, 67),
                                extreme_batch(&mut rng, size),
                                anisotropic_batch(&mut rng, size, 64),
                                line_batch(&mut rng, size),
                            ];
                            for (uvs, ds) in &batches {
                                let fast = rgba8(&sampler, tex, uvs, ds);
                                let mut scalar = vec![0u32; uvs.len()];
                                sampler.sample_batch_rgba8_scalar(tex, uvs, ds, &mut scalar).unwrap();
                                compared += uvs.len();
                                for (i, (f, r)) in fast.iter().zip(&scalar).enumerate() {
                                    if f != r {
                                        mismatches.push(format!(
                                            "{path:?} {}: sample {i} uv {:?} d {:?}: fast {f:08x} vs scalar {r:08x}",
                                            describe(&desc, tex),
                                            uvs[i],
                                            ds[i]
                                        ));
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    eprintln!("{compared} samples compared with the scalar path on {sets:?}");
    assert!(
        mismatches.is_empty(),
        "{} of {compared} samples differ from the scalar path; first ones:\n{}",
        mismatches.len(),
        mismatches[..mismatches.len().min(20)].join("\n")
    );
}

/// Samples of a fast-vs-float comparison.
#[derive(Debug, Default, Clone, Copy)]
struct Diff {
    samples: usize,
    differing: usize,
    worst: u8,
}

/// Whether f32 places aniso's probes around `uv` finer than the
/// fixed-point probe line does (1/256 texel): below 2^14 texels from the
/// origin. Farther out the f32 path's `uv + span * s` rounds the probes
/// together (at |u| = 1e7 all of them onto one texel), while the line,
/// moved by whole periods and stepped exactly, keeps them apart; the two
/// are not comparable there, and the f64 reference test judges the line.
fn f32_resolves_probes(uv: Vec2, size: Vec2) -> bool {
    (uv * size).abs().max_element() < 16384.0
}

#[test]
fn fixed_point_is_within_one_step_of_the_float_path() {
    // Per mode, over every texture, wrap and LOD model; UNORM and sRGB apart.
    let modes = FilterMode::all();
    let mut unorm = vec![Diff::default(); modes.len()];
    let mut srgb = vec![Diff::default(); modes.len()];
    let mut first_bad: Vec<String> = Vec::new();
    for (ti, tex) in textures().iter().enumerate() {
        let size = size_of(tex);
        for (k, &mode) in modes.iter().enumerate() {
            for (wi, wrap) in wraps().into_iter().enumerate() {
                for (mi, model) in LodModel::all().into_iter().enumerate() {
                    let desc = SamplerDesc { lod_model: model, ..SamplerDesc::new(mode, wrap) };
                    let sampler = Sampler::new(desc).unwrap();
                    let mut rng = Rng(7 + 10_000 * ti as u64 + 1000 * wi as u64 + 100 * mi as u64 + k as u64);
                    let batches = [
                        coherent_batch(&mut rng, size, last_level(tex)),
                        random_batch(&mut rng, size, 96),
                        extreme_batch(&mut rng, size),
                    ];
                    for (uvs, ds) in &batches {
                        let fast = rgba8(&sampler, tex, uvs, ds);
                        let float = float_quantised(&sampler, tex, uvs, ds);
                        let linear = tex.encoding() == ColorEncoding::Linear;
                        let d = if linear { &mut unorm[k] } else { &mut srgb[k] };
                        for i in 0..uvs.len() {
                            if matches!(mode, FilterMode::Aniso(_)) && !f32_resolves_probes(uvs[i], size) {
                                continue;
                            }
                            let step = max_step(fast[i], float[i]);
                            d.samples += 1;
                            d.differing += (step > 0) as usize;
                            d.worst = d.worst.max(step);
                            let allowed = if linear && mode != FilterMode::Ewa { 1 } else { 0 };
                            if step > allowed && first_bad.len() < 20 {
                                first_bad.push(format!(
                                    "{}: uv {:?} d {:?}: rgba8 {:08x} vs quantised f32 {:08x}",
                                    describe(&desc, tex),
                                    uvs[i],
                                    ds[i],
                                    fast[i],
                                    float[i]
                                ));
                            }
                        }
                    }
                }
            }
        }
    }
    for (k, mode) in modes.iter().enumerate() {
        let (u, s) = (unorm[k], srgb[k]);
        eprintln!(
            "{mode}: unorm {}/{} differ ({:.3}%), worst {}; srgb {}/{} differ",
            u.differing,
            u.samples,
            100.0 * u.differing as f64 / u.samples as f64,
            u.worst,
            s.differing,
            s.samples
        );
    }
    assert!(first_bad.is_empty(), "{}", first_bad.join("\n"));
    for (k, &mode) in modes.iter().enumerate() {
        let (u, s) = (unorm[k], srgb[k]);
        // sRGB textures take the f32 path and quantise it: identical.
        assert_eq!(s.differing, 0, "{mode} srgb");
        match mode {
            // EWA has no fixed-point path; a UNORM byte decodes to k/255 and
            // quantises back to k, so point's stored texel is exact too.
            FilterMode::Ewa | FilterMode::Point => assert_eq!(u.differing, 0, "{mode} unorm"),
            _ => {
                assert!(u.worst <= 1, "{mode}: {u:?}");
                // A step flips only when the f32 value lies within the
                // fixed path's error of a rounding boundary: ~1/100 step
                // per lerp, and for aniso's fixed-point probe lines also
                // the probe position, rounded to 1/128 texel. Measured:
                // bilinear 1.3%, the mip modes 0.6-0.9%, aniso 3.4-3.7%
                // (point and mip_point are exact).
                let bound = if matches!(mode, FilterMode::Aniso(_)) { 20 } else { 50 };
                assert!(u.differing * bound < u.samples, "{mode}: {u:?} (bound {}%)", 100 / bound);
            }
        }
    }
}

/// The reference tolerance of tests/sampler_reference.rs, absolute per
/// linear channel (its table gives the reasons): 2e-5 for point and
/// bilinear; plus 0.5/255 (UNORM) or 1.15/255 (sRGB) for the 8-bit stored
/// levels of the mip modes; plus 1e-4 more for EWA's weight table.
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

/// SCENES.md's rule `floor(clamp(x, 0, 1) * 255 + 0.5)` in f64.
fn quantise(x: f64) -> i32 {
    (x.clamp(0.0, 1.0) * 255.0 + 0.5).floor() as i32
}

/// The largest channel distance in steps between `got` and the reference
/// value `r` quantised.
fn steps_from_reference(got: u32, r: glam::DVec4) -> i32 {
    let want = r.to_array().map(quantise);
    bytes(got).iter().zip(want).map(|(&g, w)| (g as i32 - w).abs()).max().unwrap_or(0)
}

/// True when the reference at a tiny perturbation of the input (1e-4
/// texel of uv, 1e-4 relative per derivative column, as in
/// tests/sampler_reference.rs) is within `bound` steps of `got`.
fn matches_nearby(r: &ReferenceSampler, got: u32, uv: Vec2, d: UvDerivatives, size: Vec2, bound: f64) -> bool {
    let eps = 1e-4;
    let du = DVec2::new(eps / size.x as f64, eps / size.y as f64);
    for sx in [1.0, 1.0 + eps, 1.0 - eps] {
        for sy in [1.0, 1.0 + eps, 1.0 - eps] {
            let dd = UvDerivatives { duv_dx: d.duv_dx * sx as f32, duv_dy: d.duv_dy * sy as f32 };
            for ox in [-1.0, 0.0, 1.0] {
                for oy in [-1.0, 0.0, 1.0] {
                    let p = uv.as_dvec2() + du * DVec2::new(ox, oy);
                    if steps_from_reference(got, r.sample(p, &dd)) as f64 <= bound {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// Inputs of the three classes tests/sampler_reference.rs draws
/// (magnified, minified near-isotropic, minified anisotropic), the first
/// half in groups of four sharing a footprint so the four-wide trilinear
/// path is compared too.
fn reference_inputs(rng: &mut Rng, size: Vec2, n: usize) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let (mut uvs, mut ds) = (Vec::new(), Vec::new());
    let class = |rng: &mut Rng, k: usize| match k % 3 {
        0 => random_derivs(rng, size, (-4.0, -0.05), 3.0),
        1 => random_derivs(rng, size, (0.05, 7.0), 1.0),
        _ => random_derivs(rng, size, (0.05, 7.0), 5.0),
    };
    for g in 0..n / 8 {
        let d = class(rng, g);
        for _ in 0..4 {
            uvs.push(random_uv(rng));
            ds.push(d);
        }
    }
    // The class drawn per sample, so about a fifth of these groups of four
    // are minified in every lane but straddle levels.
    for _ in uvs.len()..n {
        uvs.push(random_uv(rng));
        let k = (rng.next_u64() % 3) as usize;
        ds.push(class(rng, k));
    }
    (uvs, ds)
}

#[test]
fn fast_path_agrees_with_the_f64_reference() {
    // Bound, in output steps against the quantised reference: the
    // reference tolerance (255 * tol steps) plus one step. With exact
    // rounding the distance is at most 255 * tol + 1 (half a step from each
    // quantisation) plus the fixed-point error (a few hundredths of a
    // step), and no 255 * tol + 1 here is within that of an integer, so the
    // integer distance obeys the bound.
    let (mut samples, mut near_boundary, mut worst) = (0usize, 0usize, 0i32);
    for (ti, tex) in textures().iter().enumerate() {
        let size = size_of(tex);
        let reference: LinearImage = tex.reference_image();
        for (k, mode) in FilterMode::all().into_iter().enumerate() {
            let bound = 255.0 * tolerance(mode, tex.encoding()) + 1.0;
            for (wi, wrap) in wraps().into_iter().enumerate() {
                for (mi, model) in LodModel::all().into_iter().enumerate() {
                    let desc = SamplerDesc { lod_model: model, ..SamplerDesc::new(mode, wrap) };
                    let sampler = Sampler::new(desc).unwrap();
                    let r = ReferenceSampler::new(&desc, &reference);
                    let mut rng = Rng(3 + 10_000 * ti as u64 + 1000 * wi as u64 + 100 * mi as u64 + k as u64);
                    let (uvs, ds) = reference_inputs(&mut rng, size, 48);
                    let fast = rgba8(&sampler, tex, &uvs, &ds);
                    for i in 0..uvs.len() {
                        let want = r.sample(uvs[i].as_dvec2(), &ds[i]);
                        let steps = steps_from_reference(fast[i], want);
                        samples += 1;
                        if steps as f64 <= bound {
                            worst = worst.max(steps);
                            continue;
                        }
                        assert!(
                            matches_nearby(&r, fast[i], uvs[i], ds[i], size, bound),
                            "{}: uv {:?} d {:?}: rgba8 {:08x} vs reference {:?} ({steps} steps > {bound:.3})",
                            describe(&desc, tex),
                            uvs[i],
                            ds[i],
                            fast[i],
                            want
                        );
                        near_boundary += 1;
                    }
                }
            }
        }
    }
    eprintln!("{samples} samples, {near_boundary} near a boundary, worst {worst} steps");
    assert!(near_boundary * 100 <= samples, "{near_boundary} of {samples} samples needed a perturbation");
}

/// Whole renders on every vector path give the same bytes, for every
/// mode on a grazing plane (groups at every level, level pairs changing
/// along rows) and a tunnel (depth tiles, many small triangles).
#[test]
fn renders_are_the_same_on_every_vector_path() {
    use texrast::scenes::{checker, grazing_plane, grid_texture, tunnel};
    use texrast::{RenderOptions, Renderer};
    let mut plane_tex = checker(256, 256, 32).unwrap();
    plane_tex.build_mips();
    let mut tunnel_tex = grid_texture(300, 200).unwrap();
    tunnel_tex.build_mips();
    let scenes = [
        (grazing_plane(160, 120, 12.0, 3.0, Wrap::both(WrapMode::Repeat)).unwrap(), &plane_tex),
        (tunnel(160, 120, 24, 10, 20.0).unwrap(), &tunnel_tex),
    ];
    let renderer = Renderer::new(1).unwrap();
    let render_all = |isa| {
        let mut images = Vec::new();
        for (scene, tex) in &scenes {
            for mode in FilterMode::all() {
                let image = renderer.render(scene, tex, &RenderOptions { isa, ..RenderOptions::with_mode(mode) }).unwrap();
                images.push((scene.name().to_string(), mode, image.as_bytes().to_vec()));
            }
        }
        images
    };
    let portable = render_all(InstructionSet::Portable);
    for path in available_sets().into_iter().skip(1).chain([InstructionSet::Auto]) {
        for ((name, mode, a), (_, _, b)) in portable.iter().zip(&render_all(path)) {
            let differing = a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p != q).count();
            assert_eq!(differing, 0, "{name} {mode}: {differing} pixels differ between portable and {path}");
        }
    }
    // A set the CPU lacks is refused by name, not rendered on another.
    for isa in InstructionSet::CONCRETE.into_iter().filter(|s| !s.is_available()) {
        let err = renderer.render(&scenes[0].0, &plane_tex, &RenderOptions { isa, ..RenderOptions::default() });
        assert!(err.unwrap_err().to_string().contains(&isa.to_string()));
    }
}

/// Every vector path is chosen at run time, so the build's target CPU
/// cannot change which code runs: no `cfg(target_feature = ...)` (or
/// `cfg!`) anywhere in the library, and no target CPU or features in the
/// repository's build flags. This is what lets CI skip a second build of
/// the suite with `-C target-cpu=x86-64-v3`: there is no branch it would
/// reach that the default build does not.
#[test]
fn no_code_depends_on_the_build_target_cpu() {
    fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                rust_files(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    assert!(files.len() > 20, "the walk found the library's sources");
    let mut found = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let squeezed: String = code.chars().filter(|c| !c.is_whitespace()).collect();
            if squeezed.contains("target_feature=") {
                found.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "compile-time instruction-set branches:\n{}", found.join("\n"));
    let config = std::fs::read_to_string(root.join(".cargo/config.toml")).unwrap_or_default();
    for line in config.lines().filter(|l| !l.trim_start().starts_with('#')) {
        assert!(
            !line.contains("target-cpu") && !line.contains("target-feature"),
            ".cargo/config.toml sets build flags a dependent crate would not get: {line}"
        );
    }
}
