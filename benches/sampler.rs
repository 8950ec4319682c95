//! Sampler throughput (samples/s) per filter, magnified and minified, over a
//! 512x512 RGBA8 noise texture; and mip-chain build time (POT and NPOT).
//! Inputs are seeded; batches of 64K samples go through `Sampler::sample_batch`.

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

fn filters(c: &mut Criterion) {
    let mut tex = noise(512, 512);
    tex.build_mips();
    let cases = [("magnified", 0.5f32, 1u64), ("minified", 4.0, 2)];
    let data: Vec<_> = cases.iter().map(|&(name, t, seed)| (name, inputs(t, seed))).collect();
    let mut out = vec![Vec4::ZERO; BATCH];
    for mode in FilterMode::all() {
        let sampler =
            Sampler::new(SamplerDesc::new(mode, Wrap::both(WrapMode::Repeat))).expect("valid sampler");
        let mut g = c.benchmark_group(format!("sample/{mode}"));
        g.throughput(Throughput::Elements(BATCH as u64));
        g.sample_size(20).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
        for (name, (uvs, ds)) in &data {
            g.bench_function(BenchmarkId::from_parameter(name), |b| {
                b.iter(|| {
                    sampler
                        .sample_batch(black_box(&tex), black_box(uvs), black_box(ds), &mut out)
                        .expect("sampling succeeds");
                    black_box(&out);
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
