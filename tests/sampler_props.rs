//! Sampler invariants, with proptest (modest case counts so the file runs in
//! seconds at the test profile's opt-level 2).

use glam::{DVec2, Vec2, Vec4};
use proptest::prelude::*;
use texrast::sampler::{EWA_TEXEL_BUDGET, Jacobian, ReferenceSampler};
use texrast::texture::{TexelDecode, UnormDecode, pack_rgba8};
use texrast::{ColorEncoding, FilterMode, LodModel, Sampler, SamplerDesc, Texture, UvDerivatives, Wrap, WrapMode};

const WRAPS: [WrapMode; 3] = [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror];

fn noise(w: u32, h: u32, seed: u64) -> Texture {
    // A hash of (seed, x, y) per texel (SplitMix64 finaliser).
    let mut t = Texture::from_fn(w, h, ColorEncoding::Linear, |x, y| {
        let mut z = seed ^ ((x as u64) << 32 | y as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        let b = (z ^ (z >> 31)).to_le_bytes();
        [b[0], b[1], b[2], b[3]]
    })
    .unwrap();
    t.build_mips();
    t
}

fn mode() -> impl Strategy<Value = FilterMode> {
    prop::sample::select(FilterMode::all())
}

fn wrap() -> impl Strategy<Value = Wrap> {
    (prop::sample::select(WRAPS.to_vec()), prop::sample::select(WRAPS.to_vec())).prop_map(|(u, v)| Wrap { u, v })
}

fn model() -> impl Strategy<Value = LodModel> {
    prop::sample::select(LodModel::all().to_vec())
}

/// Ordinary and extreme finite coordinates.
fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![-3.0f32..4.0, -1e7f32..1e7, prop::sample::select(vec![1e7f32, -1e7, 0.0, 1.0, 1e30])]
}

/// Derivatives from 1e-30 to 1e30 in uv units, either sign, or zero.
fn deriv() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => (-30.0f32..30.0, any::<bool>()).prop_map(|(e, neg)| if neg { -(10f32.powf(e)) } else { 10f32.powf(e) }),
        1 => Just(0.0f32),
        1 => -0.1f32..0.1,
    ]
}

fn derivs() -> impl Strategy<Value = UvDerivatives> {
    (deriv(), deriv(), deriv(), deriv()).prop_map(|(a, b, c, d)| UvDerivatives::new(a, b, c, d))
}

/// Any float, including NaN and the infinities.
fn wild() -> impl Strategy<Value = f32> {
    prop_oneof![
        prop::sample::select(vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MAX, f32::MIN, 1e-30, 0.0]),
        -4.0f32..4.0,
        any::<f32>(),
    ]
}

fn jacobian() -> impl Strategy<Value = Jacobian> {
    (-50.0f32..50.0, -50.0f32..50.0, -50.0f32..50.0, -50.0f32..50.0)
        .prop_map(|(dudx, dudy, dvdx, dvdy)| Jacobian { dudx, dudy, dvdx, dvdy })
}

fn sampler(mode: FilterMode, wrap: Wrap, model: LodModel) -> Sampler {
    Sampler::new(SamplerDesc { lod_model: model, ..SamplerDesc::new(mode, wrap) }).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Weights sum to one: a constant texture samples to its constant.
    #[test]
    fn constant_texture_samples_constant_for_every_filter_wrap_and_lod(
        rgba in any::<[u8; 4]>(), pot in any::<bool>(), mode in mode(), wrap in wrap(), model in model(),
        u in coord(), v in coord(), d in derivs(),
    ) {
        let (w, h) = if pot { (32, 8) } else { (21, 13) };
        let mut tex = Texture::from_fn(w, h, ColorEncoding::Linear, |_, _| rgba).unwrap();
        tex.build_mips();
        let want = UnormDecode.decode(pack_rgba8(rgba));
        let got = sampler(mode, wrap, model).sample(&tex, Vec2::new(u, v), d).unwrap();
        prop_assert!((got - want).abs().max_element() <= 2e-6, "{mode} {got} vs {want}");
        let reference = ReferenceSampler::new(sampler(mode, wrap, model).desc(), &tex.reference_image());
        let r = reference.sample(DVec2::new(u as f64, v as f64), &d);
        // The reference mips are f32 box sums (NPOT weights like 0.4 round).
        prop_assert!((r - want.as_dvec4()).abs().max_element() <= 1e-6, "reference {mode} {r}");
    }

    /// No NaN out, whatever comes in.
    #[test]
    fn sampler_never_returns_nan_for_nan_or_infinite_input(
        mode in mode(), wrap in wrap(), model in model(),
        u in wild(), v in wild(), a in wild(), b in wild(), c in wild(), dd in wild(),
    ) {
        let tex = noise(16, 8, 1);
        let d = UvDerivatives::new(a, b, c, dd);
        let got = sampler(mode, wrap, model).sample(&tex, Vec2::new(u, v), d).unwrap();
        prop_assert!(got.is_finite() && got.min_element() >= 0.0 && got.max_element() <= 1.0, "{mode} {got}");
        let reference = ReferenceSampler::new(sampler(mode, wrap, model).desc(), &tex.reference_image());
        let r = reference.sample(DVec2::new(u as f64, v as f64), &d);
        prop_assert!(r.is_finite(), "reference {mode} {r}");
    }

    /// Point and bilinear (and the mip modes at LOD 0) return the texel at its centre.
    #[test]
    fn lod0_filters_return_the_exact_texel_at_its_centre(
        pot in any::<bool>(), a in 0u32..64, b in 0u32..64,
        mode in prop::sample::select(vec![FilterMode::Point, FilterMode::Bilinear, FilterMode::MipPoint, FilterMode::Trilinear]),
        wrap in wrap(),
    ) {
        let (w, h) = if pot { (64, 32) } else { (45, 27) };
        let (a, b) = (a % w, b % h);
        let tex = noise(w, h, 7);
        let uv = Vec2::new((a as f32 + 0.5) / w as f32, (b as f32 + 0.5) / h as f32);
        let got = sampler(mode, wrap, LodModel::Blur).sample(&tex, uv, UvDerivatives::default()).unwrap();
        let want = UnormDecode.decode(tex.levels()[0].texel(a, b));
        // POT: u * W is exact in f32; NPOT: (a + 0.5) / W rounds by an ulp.
        let tol = if pot { 0.0 } else { 1e-5 };
        prop_assert!((got - want).abs().max_element() <= tol, "{mode} ({a},{b}): {got} vs {want}");
    }

    /// Level n + 1 is the 2x2 mean of level n on power-of-two sides.
    #[test]
    fn pot_level_is_the_two_by_two_mean_of_the_previous(lw in 0u32..7, lh in 0u32..7, seed in any::<u64>()) {
        let tex = noise(1 << lw, 1 << lh, seed);
        let chain = tex.reference_image().mip_chain();
        for l in 1..chain.len() {
            let (p, n) = (&chain[l - 1], &chain[l]);
            let (fp, fq) = (&tex.levels()[l - 1], &tex.levels()[l]);
            for y in 0..n.size().height() {
                for x in 0..n.size().width() {
                    // A side already at one texel averages that texel with itself.
                    let xs = [2 * x, (2 * x + 1).min(p.size().width() - 1)];
                    let ys = [2 * y, (2 * y + 1).min(p.size().height() - 1)];
                    let mut mean = Vec4::ZERO;
                    let mut mean8 = Vec4::ZERO;
                    for &yy in &ys { for &xx in &xs {
                        mean += p.texel(xx, yy) * 0.25;
                        mean8 += UnormDecode.decode(fp.texel(xx, yy)) * 0.25;
                    }}
                    prop_assert!((n.texel(x, y) - mean).abs().max_element() <= 1e-6);
                    // 8-bit store: each level is within half a step of the exact one.
                    let got8 = UnormDecode.decode(fq.texel(x, y));
                    prop_assert!((got8 - mean8).abs().max_element() <= 1.0 / 255.0 + 1e-6);
                }
            }
        }
    }

    /// Repeat is periodic: shifting uv by whole periods changes nothing.
    #[test]
    fn repeat_is_periodic_in_whole_periods(
        a in 0u32..64, b in 0u32..32, fu in 0.1f32..0.9, fv in 0.1f32..0.9, ku in -3i32..4, kv in -3i32..4,
        mode in prop::sample::select(vec![FilterMode::Point, FilterMode::Bilinear, FilterMode::Trilinear]),
        scale in 0.0f32..8.0,
    ) {
        let tex = noise(64, 32, 3);
        let s = sampler(mode, Wrap::both(WrapMode::Repeat), LodModel::Blur);
        let uv = Vec2::new((a as f32 + fu) / 64.0, (b as f32 + fv) / 32.0);
        let d = UvDerivatives::new(scale / 64.0, 0.3 * scale / 32.0, 0.0, scale / 32.0);
        let base = s.sample(&tex, uv, d).unwrap();
        let moved = s.sample(&tex, uv + Vec2::new(ku as f32, kv as f32), d).unwrap();
        // f32 rounding of u + k moves the texel coordinate by < 1e-5 texels.
        prop_assert!((base - moved).abs().max_element() <= 1e-4, "{mode}: {base} vs {moved}");
    }

    /// Mirror is symmetric: u -> -u (and v -> -v) mirrors the texture.
    #[test]
    fn mirror_is_symmetric_about_zero(
        u in 0.0f32..2.0, v in 0.0f32..2.0, flip_u in any::<bool>(),
        mode in prop::sample::select(vec![FilterMode::Point, FilterMode::Bilinear, FilterMode::Trilinear, FilterMode::Ewa]),
        scale in 0.0f32..8.0,
    ) {
        let tex = noise(32, 32, 5);
        let s = sampler(mode, Wrap::both(WrapMode::Mirror), LodModel::Exact);
        let d = UvDerivatives::new(scale / 32.0, 0.0, 0.2 * scale / 32.0, 0.5 * scale / 32.0);
        // Keep point sampling off texel boundaries.
        prop_assume!(((u * 32.0).fract() - 0.5).abs() < 0.45 && ((v * 32.0).fract() - 0.5).abs() < 0.45);
        let (m, md) = if flip_u {
            (Vec2::new(-u, v), UvDerivatives { duv_dx: d.duv_dx * Vec2::new(-1.0, 1.0), duv_dy: d.duv_dy * Vec2::new(-1.0, 1.0) })
        } else {
            (Vec2::new(u, -v), UvDerivatives { duv_dx: d.duv_dx * Vec2::new(1.0, -1.0), duv_dy: d.duv_dy * Vec2::new(1.0, -1.0) })
        };
        let a = s.sample(&tex, Vec2::new(u, v), d).unwrap();
        let b = s.sample(&tex, m, md).unwrap();
        prop_assert!((a - b).abs().max_element() <= 2e-4, "{mode}: {a} vs {b}");
    }

    /// LOD grows monotonically with the derivative scale, for every model.
    #[test]
    fn lod_grows_monotonically_with_derivative_scale(j in jacobian(), s1 in 1e-3f32..1e3, s2 in 1e-3f32..1e3, model in model()) {
        let (lo, hi) = (s1.min(s2), s1.max(s2));
        let sc = |j: Jacobian, s: f32| Jacobian { dudx: j.dudx * s, dudy: j.dudy * s, dvdx: j.dvdx * s, dvdy: j.dvdy * s };
        let (a, b) = (sc(j, lo).lod(model), sc(j, hi).lod(model));
        prop_assert!(a <= b + 1e-5, "{model}: {a} > {b}");
        // Scaling by 2 adds one level (within f32 rounding) unless degenerate.
        if a.is_finite() {
            let twice = sc(j, 2.0 * lo).lod(model);
            prop_assert!((twice - a - 1.0).abs() < 1e-4, "{model}: {a} -> {twice}");
        }
    }

    /// BLUR and LOCKHEED lie in [sigma1 / sqrt(2), sigma1].
    #[test]
    fn blur_and_lockheed_lie_between_sigma1_over_sqrt2_and_sigma1(j in jacobian()) {
        let (s1, _) = j.singular_values();
        prop_assume!(s1 > 1e-3);
        let l1 = s1.log2();
        for model in [LodModel::Blur, LodModel::Lockheed] {
            let l = j.lod(model) as f64;
            prop_assert!(l >= l1 - 0.5 - 1e-5 && l <= l1 + 1e-5, "{model}: {l} vs log2 sigma1 {l1}");
        }
        prop_assert!((j.lod(LodModel::Exact) as f64 - l1).abs() < 1e-5);
        prop_assert!(j.lod(LodModel::Sharp) <= j.lod(LodModel::Blur));
    }

    /// An isotropic footprint makes every anisotropic mode plain trilinear.
    #[test]
    fn isotropic_footprint_makes_aniso_equal_trilinear(
        u in -1.0f32..2.0, v in -1.0f32..2.0, angle in 0.0f32..6.3, log2s in -3.0f32..7.0,
        model in model(), n in prop::sample::select(vec![2u32, 4, 8, 16]),
    ) {
        let tex = noise(64, 64, 11);
        let s = log2s.exp2() / 64.0;
        let (c, sn) = (angle.cos(), angle.sin());
        let d = UvDerivatives::new(s * c, s * sn, -s * sn, s * c);
        let wrap = Wrap::both(WrapMode::Repeat);
        let tri = sampler(FilterMode::Trilinear, wrap, model).sample(&tex, Vec2::new(u, v), d).unwrap();
        let aniso: FilterMode = format!("aniso{n}").parse().unwrap();
        let an = sampler(aniso, wrap, model).sample(&tex, Vec2::new(u, v), d).unwrap();
        prop_assert!((tri - an).abs().max_element() <= 1e-4, "{model} {aniso}: {tri} vs {an}");
    }

    /// EWA equals a brute-force Gaussian sum over a big texel window.
    #[test]
    fn ewa_matches_a_brute_force_gaussian_sum_over_the_texels(
        u in 0.0f32..1.0, v in 0.0f32..1.0, angle in 0.0f64..3.2, major in 1.5f64..12.0, ratio in 1.6f64..16.0,
    ) {
        // Minor radius below one texel: EWA's level is 0 alone, lambda > 0.
        let minor = major / ratio;
        prop_assume!(minor < 0.95);
        let tex = noise(64, 64, 13);
        let (c, s) = (angle.cos(), angle.sin());
        // J = R diag(major, minor) in texels.
        let j = [[c * major, -s * minor], [s * major, c * minor]];
        let d = UvDerivatives::new((j[0][0] / 64.0) as f32, (j[1][0] / 64.0) as f32, (j[0][1] / 64.0) as f32, (j[1][1] / 64.0) as f32);
        let got = sampler(FilterMode::Ewa, Wrap::both(WrapMode::Repeat), LodModel::Blur).sample(&tex, Vec2::new(u, v), d).unwrap();
        // Sigma = J J^T + I (pbrt's one-texel term); weight exp(-2 r^2) - exp(-2) inside r < 1.
        let sxx = j[0][0] * j[0][0] + j[0][1] * j[0][1] + 1.0;
        let sxy = j[0][0] * j[1][0] + j[0][1] * j[1][1];
        let syy = j[1][0] * j[1][0] + j[1][1] * j[1][1] + 1.0;
        let det = sxx * syy - sxy * sxy;
        let (cx, cy) = (u as f64 * 64.0 - 0.5, v as f64 * 64.0 - 0.5);
        let (mut sum, mut wsum) = ([0.0f64; 4], 0.0);
        for ty in (cy as i64 - 20)..=(cy as i64 + 20) {
            for tx in (cx as i64 - 20)..=(cx as i64 + 20) {
                let (dx, dy) = (tx as f64 - cx, ty as f64 - cy);
                let r2 = (syy * dx * dx - 2.0 * sxy * dx * dy + sxx * dy * dy) / det;
                let w = if r2 < 1.0 { (-2.0 * r2).exp() - (-2.0f64).exp() } else { 0.0 };
                let t = tex.levels()[0].texel(tx.rem_euclid(64) as u32, ty.rem_euclid(64) as u32).to_le_bytes();
                for k in 0..4 { sum[k] += w * t[k] as f64 / 255.0; }
                wsum += w;
            }
        }
        for k in 0..4 {
            let want = sum[k] / wsum;
            // Weight table interpolation and f32 accumulation.
            prop_assert!((got[k] as f64 - want).abs() <= 2e-4, "c{k}: {} vs {want}", got[k]);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// One EWA sample never reads more than EWA_TEXEL_BUDGET texels (square
    /// power-of-two textures, no bias; non-square and biased cases below).
    #[test]
    fn ewa_reads_at_most_its_texel_budget(
        model in model(), uv in (coord(), coord()), d in derivs(),
        a in -2.0f32..2.0, b in -2.0f32..2.0, c in -2.0f32..2.0, e in -2.0f32..2.0, log2s in -2.0f32..12.0,
    ) {
        let tex = noise(256, 256, 17);
        let k = log2s.exp2() / 256.0;
        let inputs = vec![
            (Vec2::new(uv.0, uv.1), d),
            (Vec2::new(uv.0, uv.1), UvDerivatives::new(a * k, b * k, c * k, e * k)),
        ];
        for n in ewa_texels_read(&tex, model, 0.0, inputs) {
            prop_assert!(n <= EWA_TEXEL_BUDGET, "{n} texels");
        }
    }
}

fn ewa_texels_read(tex: &Texture, model: LodModel, bias: f32, inputs: Vec<(Vec2, UvDerivatives)>) -> Vec<usize> {
    let desc = SamplerDesc { lod_model: model, lod_bias: bias, ..SamplerDesc::new(FilterMode::Ewa, Wrap::both(WrapMode::Repeat)) };
    let sampler = Sampler::new(desc).unwrap();
    inputs.into_iter().map(|(uv, d)| sampler.texels_read(tex, uv, d).unwrap().expect("EWA counts its texels")).collect()
}

/// KNOWN BUG (fast path, reported): on a non-square texture the last-level
/// shrink uses min(scale.x, scale.y), so an ellipse along the other axis
/// keeps a huge major radius there and reads far more than the budget.
#[test]
fn ewa_budget_holds_on_a_non_square_texture_at_its_last_level() {
    let tex = noise(300, 77, 17);
    let d = UvDerivatives::new(1.0, 3.1836122e25, 1.0, 1.0);
    let n = ewa_texels_read(&tex, LodModel::Blur, 0.0, vec![(Vec2::ZERO, d)]);
    assert!(n[0] <= EWA_TEXEL_BUDGET, "{} texels", n[0]);
}

/// KNOWN BUG (fast path, reported): a negative LOD bias (or a max_lod clamp)
/// picks a level finer than the footprint without shrinking the ellipse,
/// so the texel count grows as 4^-bias (unbounded with max_lod = 0).
#[test]
fn ewa_budget_holds_with_a_negative_lod_bias() {
    let tex = noise(256, 256, 17);
    let d = UvDerivatives::new(64.0 / 256.0, 0.0, 0.0, 64.0 / 256.0);
    let n = ewa_texels_read(&tex, LodModel::Blur, -4.0, vec![(Vec2::splat(0.5), d)]);
    assert!(n[0] <= EWA_TEXEL_BUDGET, "{} texels", n[0]);
}

#[test]
fn design_check_matrix_gives_blur_1_lockheed_and_sigma1_sqrt2() {
    let j = Jacobian { dudx: 1.0, dudy: 1.0, dvdx: 0.0, dvdy: 0.0 };
    assert!(j.lod(LodModel::Blur).abs() < 1e-6);
    assert!((j.lod(LodModel::Lockheed) - 0.5).abs() < 1e-6);
    assert!((j.singular_values().0 - 2f64.sqrt()).abs() < 1e-12);
    // The reference agrees (on a 1x1 texture, uv derivatives are texels).
    let img = Texture::from_fn(1, 1, ColorEncoding::Linear, |_, _| [0; 4]).unwrap().reference_image();
    let d = UvDerivatives::new(1.0, 0.0, 1.0, 0.0);
    for (model, want) in [(LodModel::Blur, 0.0), (LodModel::Lockheed, 0.5), (LodModel::Exact, 0.5), (LodModel::Sharp, 0.0)] {
        let r = ReferenceSampler::new(&SamplerDesc { lod_model: model, ..SamplerDesc::default() }, &img);
        assert!((r.log2_rho(&d) - want).abs() < 1e-12, "{model}");
    }
}
