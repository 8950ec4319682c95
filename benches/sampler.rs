//! Sampler throughput (samples/s) per filter over a 512x512 RGBA8 noise
//! texture, and mip-chain build time (POT and NPOT). Inputs are seeded
//! batches of 64K samples: `magnified` and `minified` are random uvs (every
//! sample a cache miss; neighbours share no level), `scanline` walks rows
//! the way a rasterized span does (4 texels per pixel along the row, so
//! neighbours share their levels). Two paths: `f32/...` is
//! `Sampler::sample_batch` (linear f32 out), `rgba8/...` is
//! `Sampler::sample_batch_rgba8`, the renderer's fixed-point path.
//! `python3 tools/bench_table.py` turns the results into docs/perf.md.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec2, Vec4};
use std::hint::black_box;
use std::time::Duration;
use texrast::{ColorEncoding, FilterMode, Sampler, SamplerDesc, Texture, UvDerivatives, Wrap, WrapMode};

const BATCH: usize = 64 * 1024;

#[path = "../tests/common/rng.rs"]
mod rng;
use rng::Rng;

fn noise(w: u32, h: u32) -> Texture {
    let mut rng = Rng(42);
    let bytes: Vec<u8> = (0..w * h * 4).map(|_| rng.next_u64() as u8).collect();
    Texture::from_rgba8(w, h, &bytes, ColorEncoding::Linear).expect("valid texture")
}

/// Coherent-ish inputs: uvs in [0, 1), derivatives of `texels` texels per
/// pixel (major) with anisotropy up to 4, in uv units of a 512 texture.
fn inputs(texels: f32, seed: u64) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let mut rng = Rng(seed);
    let uvs = (0..BATCH).map(|_| Vec2::new(rng.f32(), rng.f32())).collect();
    let ds = (0..BATCH)
        .map(|_| {
            let a = rng.f32() * std::f32::consts::TAU;
            let ratio = 1.0 + 3.0 * rng.f32();
            let major = texels * (0.75 + 0.5 * rng.f32()) / 512.0;
            let (c, s) = (a.cos(), a.sin());
            UvDerivatives::new(major * c, major * s, -major / ratio * s, major / ratio * c)
        })
        .collect();
    (uvs, ds)
}

/// Rows of 64 samples like rasterized spans: along each row u advances by
/// `texels` texels per sample at a random angle, with the matching
/// derivatives (anisotropy 2), so groups of four share their levels.
fn scanline_inputs(texels: f32, seed: u64) -> (Vec<Vec2>, Vec<UvDerivatives>) {
    let mut rng = Rng(seed);
    let (mut uvs, mut ds) = (Vec::with_capacity(BATCH), Vec::with_capacity(BATCH));
    while uvs.len() < BATCH {
        let start = Vec2::new(rng.f32(), rng.f32());
        let a = rng.f32() * std::f32::consts::TAU;
        let step = Vec2::new(a.cos(), a.sin()) * (texels / 512.0);
        let d = UvDerivatives { duv_dx: step, duv_dy: step.perp() * 0.5 };
        for k in 0..64 {
            uvs.push(start + step * k as f32);
            ds.push(d);
        }
    }
    uvs.truncate(BATCH);
    ds.truncate(BATCH);
    (uvs, ds)
}

fn filters(c: &mut Criterion) {
    let mut tex = noise(512, 512);
    tex.build_mips();
    let cases = [("magnified", inputs(0.5, 1)), ("minified", inputs(4.0, 2)), ("scanline", scanline_inputs(4.0, 3))];
    let mut out = vec![Vec4::ZERO; BATCH];
    let mut out8 = vec![0u32; BATCH];
    for mode in FilterMode::all() {
        let sampler =
            Sampler::new(SamplerDesc::new(mode, Wrap::both(WrapMode::Repeat))).expect("valid sampler");
        let mut g = c.benchmark_group(format!("sample/{mode}"));
        g.throughput(Throughput::Elements(BATCH as u64));
        g.sample_size(20).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
        for (name, (uvs, ds)) in &cases {
            g.bench_function(BenchmarkId::new("f32", name), |b| {
                b.iter(|| {
                    sampler
                        .sample_batch(black_box(&tex), black_box(uvs), black_box(ds), &mut out)
                        .expect("sampling succeeds");
                    black_box(&out);
                })
            });
            g.bench_function(BenchmarkId::new("rgba8", name), |b| {
                b.iter(|| {
                    sampler
                        .sample_batch_rgba8(black_box(&tex), black_box(uvs), black_box(ds), &mut out8)
                        .expect("sampling succeeds");
                    black_box(&out8);
                })
            });
        }
        g.finish();
    }
}

fn mips(c: &mut Criterion) {
    let mut g = c.benchmark_group("build_mips");
    g.sample_size(20).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    for (w, h) in [(512u32, 512u32), (300, 200)] {
        let base = noise(w, h);
        g.throughput(Throughput::Elements(w as u64 * h as u64));
        g.bench_function(BenchmarkId::from_parameter(format!("{w}x{h}")), |b| {
            b.iter_batched(
                || base.clone(),
                |mut t| {
                    t.build_mips();
                    black_box(t)
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, filters, mips);
criterion_main!(benches);
