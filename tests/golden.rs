//! Golden images: scenes of our own, rendered in the filters and settings
//! that take different code paths, against PNGs committed in
//! tests/golden/, within the tolerance table of [`tolerance`].
//!
//! A change that moves pixels on purpose rewrites them:
//! `BLESS=1 cargo test --test golden` (then look at the new PNGs and
//! commit them with the change). A failing case writes what it rendered to
//! target/golden-actual/ for a side-by-side look.

use std::path::{Path, PathBuf};
use texrast::sampler::MaxAnisotropy;
use texrast::scenes::{checker, grazing_plane, grid_texture, rgba8_bytes, tunnel};
use texrast::{
    ColorEncoding, FilterMode, Interpolation, LodGranularity, LodModel, RenderOptions, Renderer, Scene, Texture, Wrap,
    WrapMode,
};

const W: u32 = 160;
const H: u32 = 120;

/// How far a render may be from its golden image: at most `fraction` of
/// the pixels differ, each by at most `steps` in every channel.
#[derive(Debug, Clone, Copy)]
struct Tolerance {
    steps: u8,
    fraction: f64,
}

/// The tolerance table. The RGBA8 path on UNORM textures is integer
/// arithmetic after IEEE f32 setup (no libm, no FMA contraction, every
/// vector path bit-identical to the scalar one: tests/fast_path.rs), so
/// it must reproduce its goldens exactly on any x86-64 or other target.
/// sRGB textures and EWA go through f32 decode and weights computed with
/// libm's `powf`/`exp` at setup, whose last bit may differ between
/// platforms' libm: one step on at most 0.5% of the pixels.
fn tolerance(case: &Case) -> Tolerance {
    let float = case.encoding == ColorEncoding::Srgb || case.opts.mode == FilterMode::Ewa;
    if float { Tolerance { steps: 1, fraction: 0.005 } } else { Tolerance { steps: 0, fraction: 0.0 } }
}

struct Case {
    name: String,
    scene: Scene,
    texture: Texture,
    encoding: ColorEncoding,
    opts: RenderOptions,
}

fn aniso(n: u32) -> FilterMode {
    FilterMode::Aniso(MaxAnisotropy::new(n).unwrap())
}

fn plane_texture(encoding: ColorEncoding) -> Texture {
    let linear = checker(256, 256, 32).unwrap();
    let mut t = Texture::from_rgba8(256, 256, &rgba8_bytes(&linear), encoding).unwrap();
    t.build_mips();
    t
}

fn cases() -> Vec<Case> {
    let repeat = Wrap::both(WrapMode::Repeat);
    let plane = grazing_plane(W, H, 20.0, 0.75, repeat).unwrap();
    let mirror_clamp = grazing_plane(W, H, 20.0, 0.75, Wrap { u: WrapMode::Mirror, v: WrapMode::Clamp }).unwrap();
    let tube = tunnel(W, H, 24, 10, 20.0).unwrap();
    let mut grid = grid_texture(300, 200).unwrap();
    grid.build_mips();
    let mut cases = Vec::new();
    let mut add = |name: &str, scene: &Scene, texture: &Texture, opts: RenderOptions| {
        let encoding = texture.encoding();
        cases.push(Case { name: name.to_string(), scene: scene.clone(), texture: texture.clone(), encoding, opts });
    };
    let unorm = plane_texture(ColorEncoding::Linear);
    // Every filter on the grazing plane: magnified near, every level and
    // level pair along the rows, anisotropy up to the cap.
    for mode in FilterMode::all() {
        add(&format!("plane_{mode}"), &plane, &unorm, RenderOptions::with_mode(mode));
    }
    let with = |mode, f: &dyn Fn(&mut RenderOptions)| {
        let mut o = RenderOptions::with_mode(mode);
        f(&mut o);
        o
    };
    add("plane_trilinear_affine", &plane, &unorm, with(FilterMode::Trilinear, &|o| o.interp = Interpolation::Affine));
    add("plane_trilinear_quad", &plane, &unorm, with(FilterMode::Trilinear, &|o| o.granularity = LodGranularity::Quad));
    add(
        "plane_trilinear_triangle",
        &plane,
        &unorm,
        with(FilterMode::Trilinear, &|o| o.granularity = LodGranularity::Triangle),
    );
    add("plane_trilinear_sharp", &plane, &unorm, with(FilterMode::Trilinear, &|o| o.lod_model = LodModel::Sharp));
    add("plane_aniso16_quad", &plane, &unorm, with(aniso(16), &|o| o.granularity = LodGranularity::Quad));
    add("plane_trilinear_lockheed", &plane, &unorm, with(FilterMode::Trilinear, &|o| o.lod_model = LodModel::Lockheed));
    add("plane_trilinear_srgb", &plane, &plane_texture(ColorEncoding::Srgb), RenderOptions::with_mode(FilterMode::Trilinear));
    // Mixed wraps (the draw-time wrap type) and NPOT mips with depth.
    add("mirror_clamp_trilinear", &mirror_clamp, &unorm, RenderOptions::with_mode(FilterMode::Trilinear));
    add("mirror_clamp_aniso8", &mirror_clamp, &unorm, RenderOptions::with_mode(aniso(8)));
    add("tunnel_trilinear", &tube, &grid, RenderOptions::with_mode(FilterMode::Trilinear));
    add("tunnel_aniso16", &tube, &grid, RenderOptions::with_mode(aniso(16)));
    cases
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Pixels that differ, and the largest channel difference.
fn difference(a: &[u8], b: &[u8]) -> (usize, u8) {
    let mut differing = 0;
    let mut worst = 0;
    for (p, q) in a.chunks(4).zip(b.chunks(4)) {
        let d = p.iter().zip(q).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        differing += (d > 0) as usize;
        worst = worst.max(d);
    }
    (differing, worst)
}

#[test]
fn renders_match_their_golden_images_within_the_tolerance_table() {
    let bless = std::env::var_os("BLESS").is_some_and(|v| v == "1");
    let renderer = Renderer::new(2).unwrap();
    let mut failures = Vec::new();
    let cases = cases();
    for case in &cases {
        let image = renderer.render(&case.scene, &case.texture, &case.opts).unwrap();
        let path = golden_dir().join(format!("{}.png", case.name));
        if bless {
            std::fs::create_dir_all(golden_dir()).unwrap();
            image.save_png(&path).unwrap();
            continue;
        }
        let golden = match image::open(&path) {
            Ok(g) => g.to_rgba8(),
            Err(e) => {
                failures.push(format!("{}: no golden image ({e}); run BLESS=1 cargo test --test golden", case.name));
                continue;
            }
        };
        assert_eq!((golden.width(), golden.height()), (W, H), "{}", case.name);
        let (differing, worst) = difference(image.as_bytes(), golden.as_raw());
        let tol = tolerance(case);
        let allowed = (tol.fraction * (W * H) as f64) as usize;
        if worst > tol.steps || differing > allowed {
            let actual = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden-actual");
            std::fs::create_dir_all(&actual).unwrap();
            image.save_png(actual.join(format!("{}.png", case.name))).unwrap();
            failures.push(format!(
                "{}: {differing} pixels differ (allowed {allowed}), worst {worst} steps (allowed {})",
                case.name, tol.steps
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(cases.len() >= 20, "the table lost cases: {}", cases.len());
}

#[test]
fn a_changed_pixel_is_caught_by_the_exact_tolerance() {
    // The comparison itself: one channel one step off in one pixel.
    let a = vec![10u8; 4 * 6];
    let mut b = a.clone();
    b[9] = 11;
    assert_eq!(difference(&a, &b), (1, 1));
    assert_eq!(difference(&a, &a), (0, 0));
}
