//! Bump-mapped frame times against the same scene without bump: the
//! report's emboss floor (128-texel bricks and their heights) and EMBM
//! plane (64-texel water, its du/dv waves and a 128 x 64 sky), 320 x 240
//! as docs/peers.md compares them with llvmpipe, in point, bilinear,
//! trilinear and aniso16, one thread, with each instruction set this CPU
//! has forced. Criterion's ratios within one run are the comparison
//! (docs/perf.md).
//!
//! `cargo bench --bench bump`; `cargo test --benches` renders each case
//! once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use texrast::bump::{BumpMaps, Material};
use texrast::scenes::{
    brick_height_map, brick_texture, bump_embm_params, bump_embm_scene, bump_emboss_params, bump_emboss_scene, sky_texture,
    water_texture, wave_dudv_map,
};
use texrast::{FilterMode, InstructionSet, RenderOptions, Renderer, Scene};

const MODES: [&str; 4] = ["point", "bilinear", "trilinear", "aniso16"];

fn bench_scene(c: &mut Criterion, r: &Renderer, scene: &Scene, materials: &[(&str, Material<'_>)]) {
    let mut g = c.benchmark_group(format!("bump/{}_{}x{}", scene.name(), scene.width(), scene.height()));
    g.throughput(Throughput::Elements(u64::from(scene.width()) * u64::from(scene.height())));
    g.sample_size(10).measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(300));
    for name in MODES {
        let mode: FilterMode = name.parse().expect("mode name");
        for isa in InstructionSet::CONCRETE.into_iter().filter(|s| s.is_available()) {
            let opts = RenderOptions { isa, ..RenderOptions::with_mode(mode) };
            for (name, material) in materials {
                let mut image = r.render(scene, *material, &opts).expect("render");
                g.bench_function(BenchmarkId::new(format!("{mode}/{name}"), isa), |b| {
                    b.iter(|| {
                        r.render_into(black_box(scene), *material, black_box(&opts), &mut image).expect("render");
                        black_box(image.as_bytes()[0])
                    })
                });
            }
        }
    }
    g.finish();
}

fn bump(c: &mut Criterion) {
    let r = Renderer::new(1).expect("renderer");
    let mut bricks = brick_texture(128).expect("bricks");
    let mut height = brick_height_map(128).expect("heights");
    let (mut water, mut sky) = (water_texture(64).expect("water"), sky_texture(128, 64).expect("sky"));
    let mut dudv = wave_dudv_map(64).expect("du/dv");
    bricks.build_mips();
    height.build_mips();
    water.build_mips();
    sky.build_mips();
    dudv.build_mips();
    let emboss = Material::bumped(&bricks, BumpMaps::Emboss(&height, bump_emboss_params().expect("emboss")));
    let embm = Material::bumped(&water, BumpMaps::Embm(&dudv, &sky, bump_embm_params().expect("embm")));
    bench_scene(c, &r, &bump_emboss_scene(320, 240).expect("scene"), &[("plain", (&bricks).into()), ("emboss", emboss)]);
    bench_scene(c, &r, &bump_embm_scene(320, 240).expect("scene"), &[("plain", (&water).into()), ("embm", embm)]);
}

criterion_group!(benches, bump);
criterion_main!(benches);
