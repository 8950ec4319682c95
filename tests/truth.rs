//! Behaviour of the ground truth and the metrics (src/reference).

use texrast::reference::{
    PSNR_CAP_DB, Truth, TruthOptions, compare, difference_image, psnr, render_truth, truth_rmse,
};
use texrast::scene::{Scene, Triangle, Vertex};
use texrast::texture::LinearImage;
use texrast::{ColorEncoding, Texture, Wrap, WrapMode};

fn v(a: [f64; 6]) -> Vertex {
    Vertex::from_array(a)
}

/// Two triangles covering clip rectangle `[x0, x1] x [y0, y1]` at depth `z`,
/// w = 1, uv `[u0, u1] x [v0, v1]` (v down, so v0 at the top).
fn quad(x: [f64; 2], y: [f64; 2], z: f64, u: [f64; 2], vv: [f64; 2]) -> Vec<Triangle> {
    let tl = v([x[0], y[1], z, 1.0, u[0], vv[0]]);
    let tr = v([x[1], y[1], z, 1.0, u[1], vv[0]]);
    let br = v([x[1], y[0], z, 1.0, u[1], vv[1]]);
    let bl = v([x[0], y[0], z, 1.0, u[0], vv[1]]);
    vec![[tl, tr, br], [tl, br, bl]]
}

fn texture(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> LinearImage {
    Texture::from_fn(w, h, ColorEncoding::Linear, f)
        .unwrap()
        .reference_image()
}

/// A deterministic high-contrast "random" texture (worst case for sampling).
fn noise(x: u32, y: u32) -> [u8; 4] {
    let h = (x.wrapping_mul(73_856_093) ^ y.wrapping_mul(19_349_663)).wrapping_mul(2_654_435_761);
    [(h >> 24) as u8, (h >> 16) as u8, (h >> 8) as u8, 255]
}

/// The texture filtered by [1, 6, 1] / 8 on each axis, indices wrapped.
fn filtered_161(img: &LinearImage, wrap: Wrap, i: u32, j: u32) -> [f64; 3] {
    let (w, h) = (img.size().width(), img.size().height());
    let k = [(-1i64, 1.0 / 8.0), (0, 6.0 / 8.0), (1, 1.0 / 8.0)];
    let mut out = [0.0; 3];
    for (dy, wy) in k {
        for (dx, wx) in k {
            let x = texrast::sampler::wrap_index_i64(wrap.u, i as i64 + dx, w);
            let y = texrast::sampler::wrap_index_i64(wrap.v, j as i64 + dy, h);
            let t = img.texel(x, y);
            for c in 0..3 {
                out[c] += wx * wy * t[c] as f64;
            }
        }
    }
    out
}

/// Max and RMS error in 8-bit units of a truth against an expected RGB image.
fn errors(t: &Truth, want: impl Fn(u32, u32) -> [f64; 3]) -> (f64, f64) {
    let (mut max, mut sq) = (0.0f64, 0.0f64);
    for j in 0..t.height() {
        for i in 0..t.width() {
            let (p, e) = (t.pixel(i, j), want(i, j));
            for c in 0..3 {
                let d = 255.0 * (p[c] - e[c]);
                max = max.max(d.abs());
                sq += d * d;
            }
        }
    }
    (max, (sq / (t.width() * t.height() * 3) as f64).sqrt())
}

#[test]
fn one_texel_per_pixel_is_the_texture_filtered_by_1_6_1() {
    // The numbers of peers/examples/texel_grid.json, with a noise texture.
    let img = texture(256, 192, noise);
    let wrap = Wrap::both(WrapMode::Clamp);
    let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.5, [0.0, 1.0], [0.0, 1.0]);
    let scene = Scene::new("texel_grid", 256, 192, wrap, [0.0, 0.0, 0.0, 1.0], tris).unwrap();
    let t = render_truth(&scene, &img, &TruthOptions::default()).unwrap();
    let (max, rms) = errors(&t, |i, j| filtered_161(&img, wrap, i, j));
    // Default tolerance 0.5: every pixel's standard error is <= 0.5 units.
    assert!(
        rms < 0.25 && max < 2.0,
        "rms {rms} max {max} residual {}",
        t.residual()
    );
    assert!(t.residual() < 0.5, "{}", t.residual());

    // Repeat and mirror borders on a smaller target, with a tighter run.
    let img = texture(24, 16, noise);
    let opts = TruthOptions {
        tolerance: 0.1,
        ..Default::default()
    };
    for mode in [WrapMode::Repeat, WrapMode::Mirror] {
        let wrap = Wrap::both(mode);
        let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.5, [0.0, 1.0], [0.0, 1.0]);
        let scene = Scene::new("texel_grid", 24, 16, wrap, [0.0; 4], tris).unwrap();
        let t = render_truth(&scene, &img, &opts).unwrap();
        let (max, rms) = errors(&t, |i, j| filtered_161(&img, wrap, i, j));
        assert!(rms < 0.1 && max < 0.5, "{mode}: rms {rms} max {max}");
    }
}

/// A floor receding to the horizon: rows of pixels from magnified to
/// hundreds of texels per pixel, and a near-plane crossing.
fn floor(width: u32, height: u32, uv_offset: f64, far: f64) -> Vec<Triangle> {
    // Eye at the origin looking down -z, floor at y = -1 from z = +1 (behind
    // the eye) to z = -far; GL perspective with fovy 60 degrees, near 0.1.
    let (n, f) = (0.1, 1000.0);
    let fy = 1.0 / (30f64.to_radians()).tan();
    let fx = fy * height as f64 / width as f64;
    let clip = |x: f64, y: f64, z: f64, u: f64, vv: f64| {
        v([
            fx * x,
            fy * y,
            (f + n) / (n - f) * z + 2.0 * f * n / (n - f),
            -z,
            u + uv_offset,
            vv + uv_offset,
        ])
    };
    let (a, b, c, d) = (
        clip(-8.0, -1.0, 1.0, 0.0, 0.0),
        clip(8.0, -1.0, 1.0, 4.0, 0.0),
        clip(8.0, -1.0, -far, 4.0, far / 4.0),
        clip(-8.0, -1.0, -far, 0.0, far / 4.0),
    );
    vec![[a, b, c], [a, c, d]]
}

#[test]
fn constant_texture_gives_a_constant_truth() {
    let img = texture(7, 5, |_, _| [200, 10, 99, 77]);
    let t0 = img.texel(0, 0);
    let want = [t0.x as f64, t0.y as f64, t0.z as f64];
    let wrap = Wrap::both(WrapMode::Repeat);
    // A perspective floor (covers the bottom half) over a full-screen quad
    // behind it: every pixel sees the texture, whatever triangle.
    let mut tris = quad([-2.0, 2.0], [-2.0, 2.0], 0.999, [0.0, 3.0], [0.0, 3.0]);
    tris.extend(floor(40, 30, 0.0, 200.0));
    let scene = Scene::new("constant", 40, 30, wrap, [1.0, 0.0, 0.0, 1.0], tris).unwrap();
    let t = render_truth(&scene, &img, &TruthOptions::default()).unwrap();
    let (max, _) = errors(&t, |_, _| want);
    assert!(max < 1e-9, "max {max}");
    assert!(t.residual() < 1e-9);
}

#[test]
fn checkerboard_minified_over_whole_periods_is_half_grey() {
    // 16x16 texture, 4x4-texel checks: one period is 1 uv unit. 32 pixels
    // span 32 periods per axis, so each pixel averages exactly one period
    // (16 texels per pixel), whose bilinear mean is exactly 0.5.
    let img = texture(16, 16, |x, y| {
        if (x / 4 + y / 4) % 2 == 0 {
            [255; 4]
        } else {
            [0, 0, 0, 255]
        }
    });
    let wrap = Wrap::both(WrapMode::Repeat);
    let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.0, [0.0, 32.0], [0.0, 32.0]);
    let scene = Scene::new("checker", 32, 32, wrap, [0.0; 4], tris).unwrap();
    let t = render_truth(&scene, &img, &TruthOptions::default()).unwrap();
    let (max, rms) = errors(&t, |_, _| [0.5; 3]);
    // Per pixel the stop rule bounds the standard error by 0.5 units; allow
    // 4 standard errors for the worst of 1024 pixels.
    assert!(max < 2.0 && rms < 0.5, "max {max} rms {rms}");
}

#[test]
fn residual_shrinks_with_refinement_and_bounds_the_error() {
    let img = texture(32, 32, noise);
    let wrap = Wrap::both(WrapMode::Repeat);
    let scene = Scene::new(
        "floor",
        48,
        32,
        wrap,
        [0.1, 0.2, 0.3, 1.0],
        floor(48, 32, 0.0, 300.0),
    )
    .unwrap();
    let run = |tolerance: f64, samples_per_texel: f64| {
        let opts = TruthOptions {
            tolerance,
            samples_per_texel,
            max_grid: 512,
            ..Default::default()
        };
        render_truth(&scene, &img, &opts).unwrap()
    };
    let coarse = run(8.0, 0.25);
    let mid = run(2.0, 0.5);
    let fine = run(0.5, 1.0);
    assert!(
        coarse.residual() > mid.residual() && mid.residual() > fine.residual(),
        "{} {} {}",
        coarse.residual(),
        mid.residual(),
        fine.residual()
    );
    assert!(fine.stats().total_samples > mid.stats().total_samples);
    // A much denser run (4x the samples per axis at the start, 16x tighter).
    let dense = run(0.125, 4.0);
    for t in [&mid, &fine] {
        let e = truth_rmse(t, &dense).unwrap();
        assert!(
            e <= 2.0 * t.residual(),
            "error {e} vs residual {}",
            t.residual()
        );
    }
}

#[test]
fn uv_offset_of_1e7_periods_renders_like_0() {
    let img = texture(16, 16, noise);
    for mode in [WrapMode::Repeat, WrapMode::Mirror] {
        let wrap = Wrap::both(mode);
        let s0 = Scene::new("f", 24, 16, wrap, [0.0; 4], floor(24, 16, 0.0, 50.0)).unwrap();
        let s1 = Scene::new("f", 24, 16, wrap, [0.0; 4], floor(24, 16, 2e7, 50.0)).unwrap();
        let opts = TruthOptions::default();
        let (a, b) = (
            render_truth(&s0, &img, &opts).unwrap(),
            render_truth(&s1, &img, &opts).unwrap(),
        );
        let e = truth_rmse(&a, &b).unwrap();
        assert!(e < 0.05, "{mode}: {e}");
    }
}

/// Texture 4x1 = red, red, green, green (clamp): u = 0.125 reads pure red,
/// u = 0.875 pure green.
fn red_green() -> LinearImage {
    texture(4, 1, |x, _| {
        if x < 2 {
            [255, 0, 0, 255]
        } else {
            [0, 255, 0, 255]
        }
    })
}

#[test]
fn depth_test_less_in_drawing_order() {
    let img = red_green();
    let wrap = Wrap::both(WrapMode::Clamp);
    let red = |z| quad([-2.0, 2.0], [-2.0, 2.0], z, [0.125, 0.125], [0.5, 0.5]);
    let green = |z| quad([-2.0, 2.0], [-2.0, 2.0], z, [0.875, 0.875], [0.5, 0.5]);
    let render = |tris: Vec<Vec<Triangle>>| {
        let s = Scene::new("d", 8, 8, wrap, [0.0, 0.0, 1.0, 1.0], tris.concat()).unwrap();
        render_truth(&s, &img, &TruthOptions::default()).unwrap()
    };
    let is = |t: &Truth, want: [f64; 3]| errors(t, |_, _| want).0 < 1e-9;
    const R: [f64; 3] = [1.0, 0.0, 0.0];
    const G: [f64; 3] = [0.0, 1.0, 0.0];
    // Nearer wins, whatever the order.
    assert!(is(&render(vec![red(0.2), green(0.5)]), R));
    assert!(is(&render(vec![green(0.5), red(0.2)]), R));
    // Equal depth: the first drawn wins (LESS).
    assert!(is(&render(vec![red(0.3), green(0.3)]), R));
    assert!(is(&render(vec![green(0.3), red(0.3)]), G));
    // Beyond the far plane (z > w) nothing draws: the clear colour.
    assert!(is(&render(vec![red(1.5)]), [0.0, 0.0, 1.0]));
}

#[test]
fn near_plane_crossing_triangle_renders_only_its_visible_part() {
    let img = texture(2, 2, |_, _| [255, 0, 0, 255]);
    let wrap = Wrap::both(WrapMode::Repeat);
    // Two vertices in front (w = 1, z = 0), one behind the eye (w = -1).
    let (w, h) = (32u32, 32u32);
    let tri: Triangle = [
        v([-0.5, -0.5, 0.0, 1.0, 0.0, 0.0]),
        v([0.5, -0.5, 0.0, 1.0, 1.0, 0.0]),
        v([0.0, 1.0, 0.0, -1.0, 0.5, 1.0]),
    ];
    let s = Scene::new("near", w, h, wrap, [0.0, 0.0, 1.0, 1.0], vec![tri]).unwrap();
    let t = render_truth(&s, &img, &TruthOptions::default()).unwrap();
    assert!(t.pixels().iter().flatten().all(|x| x.is_finite()));
    // Independent expectation, by hand: P = alpha a + beta b + gamma c has
    // z = 0 and w = 1 - 2 gamma, so the visible part is gamma < 1/2. With
    // s = 1 - 2 gamma in (0, 1], it projects to y = 0.25 / s - 0.75 and
    // |x| <= 0.25 / s + 0.25, i.e. the unbounded wedge y >= -0.5,
    // |x| <= y + 1 (NDC). Projecting c naively to (0, -1) would instead
    // draw the region below y = -0.5.
    let ndc = |i: f64, j: f64| (2.0 * i / w as f64 - 1.0, 1.0 - 2.0 * j / h as f64);
    let inside = |x: f64, y: f64| y >= -0.5 && x.abs() <= y + 1.0;
    let (mut full_in, mut full_out) = (0, 0);
    for j in 0..h {
        for i in 0..w {
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .map(|(a, b)| ndc(i as f64 + a, j as f64 + b));
            let n_in = corners.iter().filter(|&&(x, y)| inside(x, y)).count();
            let p = t.pixel(i, j);
            if n_in == 4 {
                full_in += 1;
                assert!(
                    (p[0] - 1.0).abs() < 1e-9 && p[2].abs() < 1e-9,
                    "({i},{j}) {p:?}"
                );
            } else if n_in == 0 {
                full_out += 1;
                assert!(
                    p[0].abs() < 1e-9 && (p[2] - 1.0).abs() < 1e-9,
                    "({i},{j}) {p:?}"
                );
            }
        }
    }
    assert!(full_in > 300 && full_out > 200, "{full_in} {full_out}");
    // Entirely behind the eye: nothing at all.
    let behind: Triangle = tri.map(|mut x| {
        x.clip[3] = -1.0;
        x
    });
    let s = Scene::new("behind", 8, 8, wrap, [0.0, 0.0, 1.0, 1.0], vec![behind]).unwrap();
    let t = render_truth(&s, &img, &TruthOptions::default()).unwrap();
    assert!(t.pixels().iter().all(|p| p[2] == 1.0 && p[0] == 0.0));
}

#[test]
fn metrics_on_known_inputs() {
    // No triangles: the truth is the clear colour 0.5 exactly.
    let img = texture(1, 1, |_, _| [0; 4]);
    let s = Scene::new(
        "m",
        4,
        3,
        Wrap::both(WrapMode::Clamp),
        [0.5, 0.5, 0.5, 1.0],
        vec![],
    )
    .unwrap();
    let t = render_truth(&s, &img, &TruthOptions::default()).unwrap();
    assert_eq!(t.residual(), 0.0);
    assert_eq!(t.stats().empty_pixels, 12);
    // A constant offset: out = 131 against 127.5 is 3.5 units everywhere.
    let out = [131u8, 131, 131, 255].repeat(12);
    let m = compare(&out, &t).unwrap();
    assert!(
        (m.rmse - 3.5).abs() < 1e-12 && (m.max_abs - 3.5).abs() < 1e-12,
        "{m:?}"
    );
    assert!((m.psnr - 20.0 * (255.0f64 / 3.5).log10()).abs() < 1e-12);
    // Quantised truth is 128 (0.5 units off); one value raised to 140 is
    // 12.5 off: RMSE = sqrt((12.5^2 + 35 * 0.5^2) / 36).
    let mut out = t.to_rgba8();
    assert_eq!(out[..4], [128, 128, 128, 255]);
    out[5] = 140;
    let m = compare(&out, &t).unwrap();
    assert!(
        (m.rmse - ((12.5f64 * 12.5 + 35.0 * 0.25) / 36.0).sqrt()).abs() < 1e-12,
        "{m:?}"
    );
    assert_eq!(m.max_abs, 12.5);
    // PSNR cap.
    assert_eq!(psnr(0.0), PSNR_CAP_DB);
    assert_eq!(psnr(1e-9), PSNR_CAP_DB);
    assert!((psnr(255.0)).abs() < 1e-12);
    // Wrong size is an error; the difference image amplifies.
    assert!(compare(&out[..8], &t).is_err());
    let d = difference_image(&out, &t, 4.0).unwrap();
    assert_eq!(d.get_pixel(1, 0).0, [2, 50, 2, 255]);
    assert_eq!(truth_rmse(&t, &t).unwrap(), 0.0);
}

#[test]
fn save_png_writes_the_quantised_image() {
    let img = red_green();
    let s = Scene::new(
        "p",
        8,
        4,
        Wrap::both(WrapMode::Clamp),
        [0.0, 0.0, 1.0, 1.0],
        vec![],
    )
    .unwrap();
    let t = render_truth(&s, &img, &TruthOptions::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("texrast_truth_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.png");
    t.save_png(&path).unwrap();
    let back = image::open(&path).unwrap().to_rgba8();
    assert_eq!(back.as_raw(), &t.to_rgba8());
    std::fs::remove_dir_all(&dir).ok();
}

#[cfg(feature = "flip")]
#[test]
fn flip_is_zero_for_the_truth_itself_and_grows_with_error() {
    let img = texture(16, 16, noise);
    let wrap = Wrap::both(WrapMode::Repeat);
    let s = Scene::new("f", 32, 24, wrap, [0.0; 4], floor(32, 24, 0.0, 50.0)).unwrap();
    let t = render_truth(&s, &img, &TruthOptions::default()).unwrap();
    let same = texrast::reference::flip::flip(&t.to_rgba8(), &t, 67.0).unwrap();
    let noisy: Vec<u8> = t
        .to_rgba8()
        .iter()
        .enumerate()
        .map(|(k, &b)| b.wrapping_add((k % 7) as u8 * 9))
        .collect();
    let off = texrast::reference::flip::flip(&noisy, &t, 67.0).unwrap();
    // The truth itself differs from its quantised copy only by rounding
    // (amplified in the dark by the sRGB encoding).
    assert!(
        same.mean < 0.02 && off.mean > same.mean + 0.1,
        "{} {}",
        same.mean,
        off.mean
    );
}

/// Timing on the public floor scene and a 1024x768 plane (run with
/// `cargo test --test truth -- --ignored --nocapture`); skipped when the
/// peers' examples are not next to the project.
#[test]
#[ignore]
fn timing_floor_grid_and_plane() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/peers/examples");
    let path = dir.join("floor_grid.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        eprintln!("skipped: {} not found", path.display());
        return;
    };
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    let num = |x: &serde_json::Value| x.as_f64().unwrap();
    let tris: Vec<Triangle> = j["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let vs: Vec<Vertex> = t
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    let a: Vec<f64> = p.as_array().unwrap().iter().map(num).collect();
                    v([a[0], a[1], a[2], a[3], a[4], a[5]])
                })
                .collect();
            [vs[0], vs[1], vs[2]]
        })
        .collect();
    let clear: Vec<f32> = j["clear"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| num(x) as f32)
        .collect();
    let wrap = Wrap::both(WrapMode::Repeat);
    let scene = Scene::new(
        "floor_grid",
        640,
        480,
        wrap,
        [clear[0], clear[1], clear[2], clear[3]],
        tris,
    )
    .unwrap();
    let tex =
        texrast::texture::load_png(dir.join("textures/grid300x200.png"), ColorEncoding::Linear)
            .unwrap()
            .reference_image();
    let report = |name: &str, t: &Truth| {
        let s = t.stats();
        eprintln!(
            "{name}: {:.2} s, residual {:.4}, samples {:.1} M ({:.0}/px, max {}), capped {}, empty {}",
            s.elapsed.as_secs_f64(),
            t.residual(),
            s.total_samples as f64 / 1e6,
            s.total_samples as f64 / t.pixels().len() as f64,
            s.max_samples_per_pixel,
            s.capped_pixels,
            s.empty_pixels
        );
    };
    let t = render_truth(&scene, &tex, &TruthOptions::default()).unwrap();
    report("floor_grid 640x480", &t);
    t.save_png(std::env::temp_dir().join("truth_floor_grid.png"))
        .unwrap();

    let checker = texture(512, 512, |x, y| {
        if (x / 32 + y / 32) % 2 == 0 {
            [230, 230, 230, 255]
        } else {
            [20, 40, 160, 255]
        }
    });
    let scene = Scene::new(
        "plane",
        1024,
        768,
        wrap,
        [0.2, 0.3, 0.5, 1.0],
        floor(1024, 768, 0.0, 400.0),
    )
    .unwrap();
    let t = render_truth(&scene, &checker, &TruthOptions::default()).unwrap();
    report("plane 1024x768", &t);
    t.save_png(std::env::temp_dir().join("truth_plane.png"))
        .unwrap();
}

// ---- Bump-mapped materials (docs/scene-format.md, "Bump mapping") ----

use texrast::reference::{TruthMaterial, render_truth_material};
use texrast::{BumpMaps, DudvMap, Embm, Emboss, HeightMap, Material};

fn colour_texture(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Texture {
    Texture::from_fn(w, h, ColorEncoding::Linear, f).unwrap()
}

/// Options that sample every pixel exactly on the probe (4x4) and one 8x8
/// level, whatever the colours: two materials see the same samples.
fn fixed_grid() -> TruthOptions {
    TruthOptions {
        min_grid: 4,
        max_grid: 8,
        ..Default::default()
    }
}

/// Max absolute difference over RGBA between two truths (linear units).
fn max_diff(a: &Truth, b: &Truth, f: impl Fn([f64; 4]) -> [f64; 4]) -> f64 {
    a.pixels()
        .iter()
        .zip(b.pixels())
        .flat_map(|(p, q)| {
            let q = f(*q);
            (0..4).map(move |c| (p[c] - q[c]).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn constant_height_is_the_plain_truth_times_the_flat_intensity() {
    let base = colour_texture(16, 16, noise);
    let height = HeightMap::from_unorm16(8, 8, &[23_456; 64]).unwrap();
    let emboss = Emboss::new(4.0, [0.4, -0.3, 0.87], 0.15).unwrap();
    let k = emboss.ambient + (1.0 - emboss.ambient) * emboss.light[2];
    let material = Material::bumped(&base, BumpMaps::Emboss(&height, emboss));
    let truth_material = TruthMaterial::new(&material).unwrap();
    for mode in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
        let wrap = Wrap::both(mode);
        // A perspective floor over a quad, so coverage and clear vary too.
        let mut tris = quad([-2.0, 2.0], [-2.0, 2.0], 0.999, [0.0, 3.0], [0.0, 3.0]);
        tris.extend(floor(24, 20, 0.0, 60.0));
        let scene = Scene::new("flat", 24, 20, wrap, [0.2, 0.4, 0.6, 1.0], tris).unwrap();
        let opts = fixed_grid();
        let plain = render_truth(&scene, &base.reference_image(), &opts).unwrap();
        let bumped = render_truth_material(&scene, &truth_material, &opts).unwrap();
        assert_eq!(plain.samples(), bumped.samples());
        let d = max_diff(&bumped, &plain, |p| [p[0] * k, p[1] * k, p[2] * k, p[3]]);
        assert!(d < 1e-9, "{mode}: {d}");
    }
    // With the default criterion the images agree within a fraction of a
    // step (the bumped colours converge on their own).
    let wrap = Wrap::both(WrapMode::Repeat);
    let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.5, [0.0, 1.5], [0.0, 1.5]);
    let scene = Scene::new("flat", 24, 24, wrap, [0.0; 4], tris).unwrap();
    let opts = TruthOptions::default();
    let plain = render_truth(&scene, &base.reference_image(), &opts).unwrap();
    let bumped = render_truth_material(&scene, &truth_material, &opts).unwrap();
    let d = max_diff(&bumped, &plain, |p| [p[0] * k, p[1] * k, p[2] * k, p[3]]);
    assert!(255.0 * d < 1.0, "{}", 255.0 * d);
}

#[test]
fn linear_height_ramp_gives_the_analytic_intensity_inside() {
    // h = (kx x + ky y) / 65535 on texel (x, y): the bilinear field is that
    // plane inside the texel centres, so x_gradient = -2 kx / 65535 and
    // y_gradient = -2 ky / 65535 wherever the +-1 texel steps stay inside.
    let (w, h) = (32u32, 32u32);
    let (kx, ky) = (1200.0f64, -600.0f64);
    let q: Vec<u16> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (kx * x as f64 + ky * y as f64 + 20_000.0) as u16))
        .collect();
    assert!(
        q.iter().all(|&x| x > 0 && x < u16::MAX),
        "the ramp must not saturate"
    );
    let height = HeightMap::from_unorm16(w, h, &q).unwrap();
    let base = colour_texture(4, 4, |_, _| [200, 120, 40, 180]);
    let (scale, ambient, light): (f64, f64, [f64; 3]) = (6.0, 0.2, [0.4, -0.3, 0.87]);
    let emboss = Emboss::new(scale, light, ambient).unwrap();
    let material =
        TruthMaterial::new(&Material::bumped(&base, BumpMaps::Emboss(&height, emboss))).unwrap();
    // Independent of Emboss::intensity: the formulas by hand.
    let (gx, gy) = (-2.0 * kx / 65535.0, -2.0 * ky / 65535.0);
    let n = [scale * gx, scale * gy, 1.0];
    let len = (n[0] * n[0] + n[1] * n[1] + 1.0).sqrt();
    let l = {
        let ll = (light[0] * light[0] + light[1] * light[1] + light[2] * light[2]).sqrt();
        light.map(|c| c / ll)
    };
    let dot = (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]) / len;
    let intensity = ambient + (1.0 - ambient) * dot.max(0.0);
    assert!(intensity < 0.95 && intensity > 0.3, "{intensity}");
    let b = base.reference_image().texel(0, 0);
    let want = [
        b.x as f64 * intensity,
        b.y as f64 * intensity,
        b.z as f64 * intensity,
        b.w as f64,
    ];
    // One texel per pixel: pixel i covers texel-space x in [i - 0.5, i +
    // 0.5] (centre-relative), so i in 2..=29 keeps x +- 1 in [0, 31].
    for mode in [WrapMode::Clamp, WrapMode::Repeat] {
        let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.5, [0.0, 1.0], [0.0, 1.0]);
        let scene = Scene::new("ramp", w, h, Wrap::both(mode), [0.0; 4], tris).unwrap();
        let t = render_truth_material(&scene, &material, &TruthOptions::default()).unwrap();
        for j in 2..=29 {
            for i in 2..=29 {
                let p = t.pixel(i, j);
                for c in 0..4 {
                    assert!(
                        (p[c] - want[c]).abs() < 1e-6,
                        "{mode} ({i},{j}) {p:?} {want:?}"
                    );
                }
            }
        }
        // At the clamped border the gradient halves or vanishes: brighter
        // or darker, but not the interior value.
        if mode == WrapMode::Clamp {
            assert!((t.pixel(0, 15)[0] - want[0]).abs() > 1e-3);
        }
    }
}

/// A full-screen quad with uv `[0, 1.25]^2` and environment coordinates
/// `st(u, v)` per vertex.
fn env_scene(wrap: Wrap, st: impl Fn([f64; 2]) -> [f64; 2]) -> (Scene, Scene) {
    let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.5, [0.0, 1.25], [0.0, 1.25]);
    let env: Vec<[[f64; 2]; 3]> = tris.iter().map(|t| t.map(|v| st(v.uv))).collect();
    // The same quad with (s, t) as its uv: its plain truth is env(s, t).
    let as_uv: Vec<Triangle> = tris
        .iter()
        .map(|t| {
            t.map(|mut v| {
                v.uv = st(v.uv);
                v
            })
        })
        .collect();
    let scene = Scene::new("embm", 20, 20, wrap, [0.0; 4], tris)
        .unwrap()
        .with_env_coords(env)
        .unwrap();
    let env_scene = Scene::new("env", 20, 20, wrap, [0.0; 4], as_uv).unwrap();
    (scene, env_scene)
}

#[test]
fn zero_dudv_blends_the_base_with_the_unmoved_environment() {
    let base = colour_texture(8, 8, noise);
    let env = colour_texture(16, 12, |x, y| noise(x + 100, y + 7));
    let st = |uv: [f64; 2]| [0.7 * uv[1] + 0.3, 0.9 * uv[0] - 0.2];
    for (lum, l_q, factor) in [
        (None, 0u16, 1.0),
        (Some([0.5, 0.25]), 200, 0.5 * 200.0 / 255.0 + 0.25),
    ] {
        // q = 128 at 8 bits is signed (128 - 128) / 127 = 0.
        let dudv = DudvMap::from_channels(4, 4, 8, &[[128, 128, l_q]; 16], lum.is_some()).unwrap();
        let params = Embm::new([[0.05, 0.02], [-0.03, 0.05]], 0.6, lum).unwrap();
        let material = TruthMaterial::new(&Material::bumped(
            &base,
            BumpMaps::Embm(&dudv, &env, params),
        ))
        .unwrap();
        for mode in [WrapMode::Repeat, WrapMode::Mirror, WrapMode::Clamp] {
            let wrap = Wrap::both(mode);
            let (scene, on_env) = env_scene(wrap, st);
            let opts = fixed_grid();
            let t = render_truth_material(&scene, &material, &opts).unwrap();
            let b = render_truth(&scene, &base.reference_image(), &opts).unwrap();
            let e = render_truth(&on_env, &env.reference_image(), &opts).unwrap();
            let r = params.reflect;
            for (k, p) in t.pixels().iter().enumerate() {
                let (b, e) = (b.pixels()[k], e.pixels()[k]);
                for c in 0..3 {
                    let want = b[c] * (1.0 - r) + e[c] * factor * r;
                    assert!((p[c] - want).abs() < 1e-6, "{mode} {lum:?} {k}: {p:?}");
                }
                assert_eq!(p[3], b[3]);
            }
        }
    }
}

#[test]
fn full_scale_dudv_moves_the_environment_by_the_matrix() {
    // q = 255 at 8 bits is d = +1 on both: s' = s + m00 + m01, t' = t +
    // m10 + m11.
    let base = colour_texture(8, 8, noise);
    let env = colour_texture(16, 16, |x, y| noise(x + 3, y + 50));
    let m = [[0.05, 0.02], [-0.03, 0.07]];
    let dudv = DudvMap::from_channels(2, 2, 8, &[[255, 255, 0]; 4], false).unwrap();
    let params = Embm::new(m, 1.0, None).unwrap();
    let material = TruthMaterial::new(&Material::bumped(
        &base,
        BumpMaps::Embm(&dudv, &env, params),
    ))
    .unwrap();
    let wrap = Wrap::both(WrapMode::Repeat);
    let (scene, _) = env_scene(wrap, |uv| [uv[0] * 0.8, uv[1] * 1.1 + 0.1]);
    let (_, moved) = env_scene(wrap, |uv| {
        [
            uv[0] * 0.8 + m[0][0] + m[0][1],
            uv[1] * 1.1 + 0.1 + m[1][0] + m[1][1],
        ]
    });
    let opts = fixed_grid();
    let t = render_truth_material(&scene, &material, &opts).unwrap();
    let e = render_truth(&moved, &env.reference_image(), &opts).unwrap();
    let b = render_truth(&scene, &base.reference_image(), &opts).unwrap();
    let d = max_diff(&t, &e, |p| p);
    // Alpha is the base's; the colour is the moved environment alone.
    let rgb = t
        .pixels()
        .iter()
        .zip(e.pixels())
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f64::max);
    assert!(rgb < 1e-9, "{rgb} (rgba {d})");
    assert!(t.pixels().iter().zip(b.pixels()).all(|(p, q)| p[3] == q[3]));
    // Environment coordinates are rebased by whole periods like uv.
    let (far, _) = env_scene(wrap, |uv| [uv[0] * 0.8 + 1e6, uv[1] * 1.1 + 0.1 - 3e6]);
    let a = render_truth_material(&far, &material, &opts).unwrap();
    let e = truth_rmse(&a, &t).unwrap();
    assert!(e < 0.05, "{e}");
}

#[test]
fn embm_needs_environment_coordinates() {
    let base = colour_texture(4, 4, noise);
    let env = colour_texture(4, 4, noise);
    let dudv = DudvMap::from_channels(2, 2, 8, &[[128, 128, 0]; 4], false).unwrap();
    let params = Embm::new([[0.1, 0.0], [0.0, 0.1]], 0.5, None).unwrap();
    let material = TruthMaterial::new(&Material::bumped(
        &base,
        BumpMaps::Embm(&dudv, &env, params),
    ))
    .unwrap();
    let tris = quad([-1.0, 1.0], [-1.0, 1.0], 0.5, [0.0, 1.0], [0.0, 1.0]);
    let scene = Scene::new("no_env", 8, 8, Wrap::both(WrapMode::Repeat), [0.0; 4], tris).unwrap();
    let err = render_truth_material(&scene, &material, &TruthOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("environment coordinates"), "{err}");
    // Emboss and plain materials do not need them.
    let height = HeightMap::from_unorm8(2, 2, &[9; 4]).unwrap();
    let emboss = Emboss::new(1.0, [0.0, 0.0, 1.0], 0.1).unwrap();
    let m =
        TruthMaterial::new(&Material::bumped(&base, BumpMaps::Emboss(&height, emboss))).unwrap();
    assert!(render_truth_material(&scene, &m, &TruthOptions::default()).is_ok());
    // Luminance scaling on a du/dv map that did not keep L is an error.
    let params = Embm::new([[0.1, 0.0], [0.0, 0.1]], 0.5, Some([1.0, 0.0])).unwrap();
    let bad = TruthMaterial::new(&Material::bumped(
        &base,
        BumpMaps::Embm(&dudv, &env, params),
    ));
    assert!(bad.is_err());
}

#[test]
fn plain_material_is_render_truth_bit_for_bit() {
    let base = colour_texture(16, 16, noise);
    let img = base.reference_image();
    let wrap = Wrap::both(WrapMode::Repeat);
    let scene = Scene::new(
        "f",
        24,
        16,
        wrap,
        [0.1, 0.2, 0.3, 1.0],
        floor(24, 16, 0.0, 80.0),
    )
    .unwrap();
    for box_strata in [false, true] {
        let opts = TruthOptions {
            box_strata,
            ..Default::default()
        };
        let a = render_truth(&scene, &img, &opts).unwrap();
        let b = render_truth_material(
            &scene,
            &TruthMaterial::new(&Material::from(&base)).unwrap(),
            &opts,
        )
        .unwrap();
        assert_eq!(a.pixels(), b.pixels());
        assert_eq!(a.samples(), b.samples());
        assert_eq!(a.residual(), b.residual());
    }
}
