//! Anti-aliasing frame times against `none` (trilinear, 256x256 grid
//! texture with its chain): the edge scene (silhouettes, slivers, a depth
//! crossing) and the tunnel (5760 triangles, edges in every tile), both
//! 1024x768, every method, renderers of 1 and 2 threads. Criterion's
//! ratios within one run are the comparison (docs/perf.md).
//!
//! `cargo bench --bench antialiasing`; `cargo test --benches` renders each
//! case once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use texrast::scenes::{edge_scene, grid_texture, tunnel};
use texrast::{AaMode, FilterMode, RenderOptions, Renderer};

const METHODS: [&str; 12] = [
    "none", "ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "msaa4", "msaa8", "msaa16", "mask16", "accum:8", "edge", "accum:1",
];

fn antialiasing(c: &mut Criterion) {
    let mut texture = grid_texture(256, 256).expect("grid texture");
    texture.build_mips();
    let renderers: Vec<Renderer> = [1, 2].iter().map(|&t| Renderer::new(t).expect("renderer")).collect();
    let scenes = [edge_scene(1024, 768).expect("edge scene"), tunnel(1024, 768, 96, 30, 40.0).expect("tunnel")];
    for scene in &scenes {
        let mut g = c.benchmark_group(format!("aa/{}_{}x{}", scene.name(), scene.width(), scene.height()));
        g.throughput(Throughput::Elements(u64::from(scene.width()) * u64::from(scene.height())));
        g.sample_size(10).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
        for name in METHODS {
            let aa: AaMode = name.parse().expect("aa name");
            let opts = RenderOptions { aa, ..RenderOptions::with_mode(FilterMode::Trilinear) };
            for r in &renderers {
                let mut image = r.render(scene, &texture, &opts).expect("render");
                g.bench_function(BenchmarkId::new(name, format!("{}t", r.threads())), |b| {
                    b.iter(|| {
                        r.render_into(black_box(scene), black_box(&texture), black_box(&opts), &mut image)
                            .expect("render");
                        black_box(image.as_bytes()[0])
                    })
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, antialiasing);
criterion_main!(benches);
