//! Whole-frame render throughput (pixels/s, Throughput::Elements = width *
//! height) per scene, filter and thread count: the grazing plane (1024x768,
//! 10 degrees), the tunnel (1024x768, 5760 triangles) and the peers' floor
//! (640x480), each with point, bilinear, trilinear, aniso16 and ewa, on
//! renderers of 1 and 2 threads built outside the timing loop. The texture
//! is a 256x256 grid with its mip chain.
//!
//! Then the grazing plane's and the floor's point, trilinear and aniso16
//! on each instruction set this CPU runs (`paths/`), one thread.
//!
//! `cargo bench --bench raster` takes a few minutes (10 samples, 2 s each);
//! `cargo test --benches` renders each case once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use texrast::scenes::{floor_plane, grazing_plane, grid_texture, tunnel};
use texrast::{FilterMode, InstructionSet, RenderOptions, Renderer, Scene, Wrap, WrapMode};

const MODES: [&str; 5] = ["point", "bilinear", "trilinear", "aniso16", "ewa"];
const THREADS: [usize; 2] = [1, 2];

fn scenes() -> Vec<Scene> {
    vec![
        grazing_plane(1024, 768, 10.0, 8.0, Wrap::both(WrapMode::Repeat)).expect("grazing plane"),
        tunnel(1024, 768, 96, 30, 40.0).expect("tunnel"),
        floor_plane(640, 480, 25.0, 0.5).expect("floor"),
    ]
}

fn raster(c: &mut Criterion) {
    let mut texture = grid_texture(256, 256).expect("grid texture");
    texture.build_mips();
    let renderers: Vec<Renderer> = THREADS.iter().map(|&t| Renderer::new(t).expect("renderer")).collect();
    let modes: Vec<FilterMode> = MODES.iter().map(|m| m.parse().expect("mode name")).collect();
    for scene in scenes() {
        let mut g = c.benchmark_group(format!("render/{}_{}x{}", scene.name(), scene.width(), scene.height()));
        g.throughput(Throughput::Elements(u64::from(scene.width()) * u64::from(scene.height())));
        g.sample_size(10).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
        for &mode in &modes {
            let opts = RenderOptions::with_mode(mode);
            for r in &renderers {
                // Frames redraw one image, as the render command's do.
                let mut image = r.render(&scene, &texture, &opts).expect("render");
                g.bench_function(BenchmarkId::new(mode.to_string(), format!("{}t", r.threads())), |b| {
                    b.iter(|| {
                        r.render_into(black_box(&scene), black_box(&texture), black_box(&opts), &mut image)
                            .expect("render");
                        black_box(image.as_bytes()[0])
                    })
                });
            }
        }
        g.finish();
    }
    vector_paths(c, &texture, &renderers[0]);
}

/// The grazing plane's and the floor's point, trilinear and aniso16
/// frames on each instruction set the CPU runs (forced through
/// `RenderOptions::isa`), one thread; the sets it lacks are skipped by name.
fn vector_paths(c: &mut Criterion, texture: &texrast::Texture, r: &Renderer) {
    let all = scenes();
    for scene in [&all[0], &all[2]] {
        let mut g = c.benchmark_group(format!("paths/{}_{}x{}", scene.name(), scene.width(), scene.height()));
        g.throughput(Throughput::Elements(u64::from(scene.width()) * u64::from(scene.height())));
        g.sample_size(10).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
        for mode in ["point", "trilinear", "aniso16"] {
            for isa in InstructionSet::CONCRETE {
                if !isa.is_available() {
                    eprintln!("paths/{}: {isa} skipped (this CPU lacks it)", scene.name());
                    continue;
                }
                let opts = RenderOptions { isa, ..RenderOptions::with_mode(mode.parse().expect("mode name")) };
                let mut image = r.render(scene, texture, &opts).expect("render");
                g.bench_function(BenchmarkId::new(mode, isa.to_string()), |b| {
                    b.iter(|| {
                        r.render_into(black_box(scene), black_box(texture), black_box(&opts), &mut image)
                            .expect("render");
                        black_box(image.as_bytes()[0])
                    })
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, raster);
criterion_main!(benches);
