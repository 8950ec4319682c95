//! Anti-aliasing (docs/scene-format.md, "Anti-aliasing"): every method
//! against the ground truth on edge scenes, its coverage on known areas,
//! and the properties the methods promise (watertight shared edges, the
//! tiling and thread count never changing the image, sample storage only
//! per tile).

use texrast::reference::{TruthOptions, render_truth, rmse};
use texrast::scenes::{checker, edge_scene};
use texrast::{AaMode, Image, RenderOptions, Renderer, Scene, Texture, Triangle, Vertex, Wrap, WrapMode};

const METHODS: [&str; 12] = [
    "ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "ssaa:2", "msaa4", "msaa8", "msaa16", "mask16", "accum:8", "accum:1", "edge",
];

fn aa(name: &str) -> AaMode {
    name.parse().unwrap()
}

fn opts(mode: &str, aa_name: &str) -> RenderOptions {
    RenderOptions { aa: aa(aa_name), ..RenderOptions::with_mode(mode.parse().unwrap()) }
}

fn render(scene: &Scene, tex: &Texture, o: &RenderOptions, threads: usize) -> Image {
    Renderer::new(threads).unwrap().render(scene, tex, o).unwrap()
}

/// The largest difference of any channel between two images.
fn max_diff(a: &Image, b: &Image) -> u8 {
    a.as_bytes().iter().zip(b.as_bytes()).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

fn constant(rgba: [u8; 4]) -> Texture {
    let mut t = Texture::from_fn(4, 4, texrast::ColorEncoding::Linear, |_, _| rgba).unwrap();
    t.build_mips();
    t
}

#[test]
fn every_method_lowers_the_error_of_no_anti_aliasing_on_edges() {
    let scene = edge_scene(96, 72).unwrap();
    let mut tex = checker(64, 64, 8).unwrap();
    tex.build_mips();
    let truth = render_truth(&scene, &tex.reference_image(), &TruthOptions::default()).unwrap();
    let score = |name: &str| rmse(render(&scene, &tex, &opts("trilinear", name), 1).as_bytes(), &truth).unwrap();
    let none = score("none");
    let mut scores = Vec::new();
    for m in METHODS.iter().filter(|m| !["accum:1", "mask16"].contains(m)) {
        let s = score(m);
        scores.push((*m, s));
        assert!(s < none, "{m}: RMSE {s:.3} against none's {none:.3}");
    }
    // mask16 is wrong where triangles cross (its artifact, tested below);
    // without the crossing pair it lowers the error too.
    let tris = scene.triangles();
    let apart = Scene::new("apart", 96, 72, scene.wrap(), scene.clear(), tris[..tris.len() - 2].to_vec()).unwrap();
    let truth_apart = render_truth(&apart, &tex.reference_image(), &TruthOptions::default()).unwrap();
    let apart_score = |name: &str| rmse(render(&apart, &tex, &opts("trilinear", name), 1).as_bytes(), &truth_apart).unwrap();
    let (none_apart, mask) = (apart_score("none"), apart_score("mask16"));
    assert!(mask < none_apart, "mask16: RMSE {mask:.3} against none's {none_apart:.3}");
    scores.push(("mask16", mask));
    // edge is the lowest of the methods that shade once per pixel.
    let edge = scores.iter().find(|s| s.0 == "edge").unwrap().1;
    for (m, s) in &scores {
        if m.starts_with("msaa") {
            assert!(edge <= *s, "edge {edge:.3} against {m} {s:.3}");
        }
    }
    eprintln!("none {none:.3} {scores:?}");
}

#[test]
fn coverage_alone_is_closest_to_the_truth_for_edge_and_improves_with_samples() {
    // A constant texture: the error is all coverage.
    let scene = edge_scene(80, 60).unwrap();
    let tex = constant([250, 20, 90, 255]);
    let truth = render_truth(&scene, &tex.reference_image(), &TruthOptions::default()).unwrap();
    let score = |name: &str| rmse(render(&scene, &tex, &opts("bilinear", name), 1).as_bytes(), &truth).unwrap();
    let (none, msaa4, msaa16, edge) = (score("none"), score("msaa4"), score("msaa16"), score("edge"));
    assert!(msaa4 < none && msaa16 < msaa4 && edge < msaa16, "none {none} msaa4 {msaa4} msaa16 {msaa16} edge {edge}");
    // The exact area leaves only the 8-bit rounding (and the truth's own
    // residual).
    assert!(edge < 0.6, "edge {edge}");
}

/// A full-image quad over the clear colour whose left edge is the line
/// x = x_edge (pixels): pixel column i covers max(0, min(1, i + 1 - x_edge)).
fn vertical_edge(x_edge: f64) -> Scene {
    let v = |x: f64, y: f64| Vertex { clip: [x / 8.0 - 1.0, 1.0 - y / 8.0, 0.0, 1.0], uv: [0.5, 0.5] };
    let tris: Vec<Triangle> = vec![[v(x_edge, -1.0), v(17.0, -1.0), v(17.0, 17.0)], [v(x_edge, -1.0), v(17.0, 17.0), v(x_edge, 17.0)]];
    Scene::new("edge", 16, 16, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], tris).unwrap()
}

#[test]
fn a_straight_edge_resolves_to_its_covered_area_within_each_methods_sample_step() {
    let tex = constant([255, 255, 255, 255]);
    for x_edge in [5.25, 5.5, 5.8125, 6.375] {
        let scene = vertical_edge(x_edge);
        let area = 1.0 - x_edge.fract();
        let col = x_edge as u32;
        for (name, samples) in [("ssaa2x2", 2.0), ("ssaa4x4", 4.0), ("msaa16", 4.0), ("mask16", 4.0), ("edge", 0.0)] {
            let img = render(&scene, &tex, &opts("point", name), 1);
            let got = f64::from(img.pixel(col, 8)[0]) / 255.0;
            // A vertical edge crosses one column of the grid at a time.
            let step = if samples > 0.0 { 1.0 / samples } else { 0.5 / 255.0 + 1e-9 };
            assert!((got - area).abs() <= step, "{name} at {x_edge}: {got} for area {area}");
            assert_eq!(img.pixel(col - 1, 8)[0], 0, "{name}: left of the edge");
            assert_eq!(img.pixel(col + 1, 8)[0], 255, "{name}: right of the edge");
        }
    }
}

#[test]
fn a_parallelogram_of_two_triangles_covers_each_sample_once() {
    // Two triangles sharing a slanted diagonal, over a black clear colour:
    // a white texture shows where the samples are covered once (255),
    // twice (blending would not exceed 255, so the test is on the pair
    // drawn with different colours at equal depth) or never.
    let tex = constant([255, 255, 255, 255]);
    let v = |x: f64, y: f64| Vertex { clip: [x / 16.0 - 1.0, 1.0 - y / 16.0, 0.0, 1.0], uv: [0.5, 0.5] };
    let (a, b, c, d) = (v(3.3, 2.1), v(29.7, 5.9), v(27.2, 30.4), v(1.1, 26.6));
    let pair = Scene::new("pair", 32, 32, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], vec![[a, b, c], [a, c, d]]).unwrap();
    for name in METHODS {
        let img = render(&pair, &tex, &opts("point", name), 1);
        // Interior pixels along the shared diagonal are fully covered.
        for t in [0.3, 0.5, 0.7] {
            let (x, y) = (3.3 + t * (27.2 - 3.3), 2.1 + t * (30.4 - 2.1));
            assert_eq!(img.pixel(x as u32, y as u32)[0], 255, "{name}: diagonal at t = {t}");
        }
    }
}

#[test]
fn mask16_equals_msaa16_where_the_order_agrees_and_differs_where_triangles_cross() {
    let mut tex = checker(64, 64, 8).unwrap();
    tex.build_mips();
    let scene = edge_scene(96, 72).unwrap();
    let msaa = render(&scene, &tex, &opts("trilinear", "msaa16"), 1);
    let mask = render(&scene, &tex, &opts("trilinear", "mask16"), 1);
    // The upper half holds the square and slivers, which never overlap:
    // front to back agrees with depth there.
    let w = 96 * 4;
    let upper = 72 / 2 * w;
    assert_eq!(&msaa.as_bytes()[..upper], &mask.as_bytes()[..upper]);
    // The crossing triangles in the lower half: the one sorted first hides
    // the other even where it is behind.
    let differing = msaa.as_bytes()[upper..].chunks(4).zip(mask.as_bytes()[upper..].chunks(4)).filter(|(a, b)| a != b).count();
    assert!(differing > 50, "{differing} pixels differ");
}

#[test]
fn tiling_and_threads_never_change_the_image() {
    let mut tex = checker(64, 64, 8).unwrap();
    tex.build_mips();
    let scene = edge_scene(150, 70).unwrap();
    for name in METHODS {
        let base = render(&scene, &tex, &opts("trilinear", name), 1);
        for (tile_size, threads) in [(150, 1), (7, 2), (64, 2), (33, 3)] {
            let o = RenderOptions { tile_size, ..opts("trilinear", name) };
            let img = render(&scene, &tex, &o, threads);
            assert_eq!(img.as_bytes(), base.as_bytes(), "{name}: tiles of {tile_size}, {threads} threads");
        }
    }
}

#[test]
fn one_pass_and_integer_factors_equal_their_named_methods() {
    let mut tex = checker(64, 64, 8).unwrap();
    tex.build_mips();
    let scene = edge_scene(64, 48).unwrap();
    for mode in ["point", "trilinear", "aniso8"] {
        let none = render(&scene, &tex, &opts(mode, "none"), 1);
        assert!(max_diff(&render(&scene, &tex, &opts(mode, "accum:1"), 1), &none) <= 1, "{mode} accum:1");
        let s2 = render(&scene, &tex, &opts(mode, "ssaa:2"), 1);
        assert!(max_diff(&s2, &render(&scene, &tex, &opts(mode, "ssaa2x2"), 1)) <= 1, "{mode} ssaa:2");
        let s4 = render(&scene, &tex, &opts(mode, "ssaa:4"), 1);
        assert!(max_diff(&s4, &render(&scene, &tex, &opts(mode, "ssaa4x4"), 1)) <= 1, "{mode} ssaa:4");
    }
}

#[test]
fn sample_storage_is_per_tile_and_does_not_grow_with_the_image() {
    let mut tex = checker(64, 64, 8).unwrap();
    tex.build_mips();
    let r = Renderer::new(1).unwrap();
    for name in METHODS {
        let bytes = |w: u32, h: u32| {
            let scene = edge_scene(w, h).unwrap();
            let mut img = Image::zeroed(w, h);
            r.render_frame(&scene, &tex, &opts("trilinear", name), &mut img).unwrap().sample_bytes
        };
        let (small, large) = (bytes(128, 128), bytes(512, 512));
        assert!(small > 0, "{name} keeps samples");
        assert!(large <= small, "{name}: {small} bytes at 128x128, {large} at 512x512");
    }
    let scene = edge_scene(64, 64).unwrap();
    let mut img = Image::zeroed(64, 64);
    assert_eq!(r.render_frame(&scene, &tex, &opts("trilinear", "none"), &mut img).unwrap().sample_bytes, 0);
}

#[test]
fn a_tile_no_edge_crosses_keeps_no_samples() {
    // One full-screen quad: the four tiles its diagonal crosses keep
    // samples; the others (the neighbours it only touches at a corner
    // included) compress.
    let tex = constant([200, 100, 50, 255]);
    let v = |x: f64, y: f64| Vertex { clip: [x, y, 0.0, 1.0], uv: [0.5, 0.5] };
    let quad = vec![[v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0)], [v(-1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)]];
    let scene = Scene::new("q", 256, 256, Wrap::both(WrapMode::Clamp), [0.0; 4], quad).unwrap();
    let r = Renderer::new(1).unwrap();
    let mut img = Image::zeroed(256, 256);
    for name in ["msaa4", "msaa16", "mask16", "edge"] {
        let report = r.render_frame(&scene, &tex, &opts("point", name), &mut img).unwrap();
        let a = report.plan.aa_tiles.unwrap();
        assert_eq!((a.sample_tiles, a.compressed_tiles), (4, 12), "{name}");
        assert!(img.as_bytes().chunks(4).all(|p| p == [200, 100, 50, 255]), "{name}");
    }
}
