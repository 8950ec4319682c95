//! Extreme cases of issue #5, each with its measured error and the bound it
//! must meet. Shared by `tests/extreme.rs` (which asserts every check) and
//! `examples/stability.rs` (which tables them into STABILITY.md).
//!
//! Expectations are independent of the renderer's own setup code:
//! - texture coordinates: 2D homogeneous rasterisation (Olano and Greer
//!   1997) of the ORIGINAL, unclipped clip-space triangle in f64, read back
//!   through a texture whose texel (a, b) stores (a, b) in red and green;
//! - coverage: exact integer edge tests (i128) with the top-left rule on the
//!   snapped 1/256-pixel vertices, or the homogeneous test with a jitter
//!   margin of 1/256 pixel where snapping makes a pixel ambiguous;
//! - filtering: the f64 `ReferenceSampler`.
#![allow(dead_code, clippy::neg_cmp_op_on_partial_ord)]

use glam::{DVec2, DVec3, Vec2, Vec4};
use texrast::sampler::{Jacobian, MaxAnisotropy, ReferenceSampler};
use texrast::*;

/// One asserted check: what, measured value, bound (pass iff measured <= bound).
#[derive(Debug, Clone)]
pub struct Check {
    /// What is measured, with its unit.
    pub what: String,
    /// The measured value.
    pub measured: f64,
    /// The bound it must not exceed.
    pub bound: f64,
}

/// A case's result: its checks and a free-text detail line.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    /// The checks.
    pub checks: Vec<Check>,
    /// Extra context (sizes, angles reached).
    pub detail: String,
}

impl Outcome {
    fn check(&mut self, what: impl Into<String>, measured: f64, bound: f64) {
        self.checks.push(Check { what: what.into(), measured, bound });
    }
    /// Panics with every failed check.
    pub fn assert_ok(&self, name: &str) {
        let bad: Vec<String> = self
            .checks
            .iter()
            .filter(|c| !(c.measured <= c.bound))
            .map(|c| format!("{}: measured {} > bound {}", c.what, c.measured, c.bound))
            .collect();
        assert!(bad.is_empty(), "{name}: {bad:?} ({})", self.detail);
    }
}

/// An extreme case.
pub struct Case {
    /// Stable identifier (test name suffix and table key).
    pub name: &'static str,
    /// What keeps it stable in the code.
    pub stable_by: &'static str,
    /// Needs a lot of memory or time (run serially, maybe ignored).
    pub heavy: bool,
    /// Runs the case.
    pub run: fn() -> Outcome,
}

/// Every case, in table order.
pub fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "grazing_plane_89_99_deg",
            stable_by: "uv/w planes fitted in f64 at unsnapped positions, anchored at a vertex; uv rebased per triangle before f32",
            heavy: false,
            run: grazing_plane,
        },
        Case {
            name: "near_plane_crossing_w_negative_and_near_zero",
            stable_by: "homogeneous Sutherland-Hodgman clip in f64 against near/far and w >= 0 before any divide; intersection from the inside vertex",
            heavy: false,
            run: near_plane_crossing,
        },
        Case {
            name: "tiny_and_huge_w",
            stable_by: "f64 clip/setup; each triangle's clip coordinates scaled by one power of two (exact) so 1/w never overflows",
            heavy: false,
            run: tiny_and_huge_w,
        },
        Case {
            name: "sliver_triangles_area_1e-6",
            stable_by: "exact i64 edge functions on 8-bit fixed point, top-left rule, spans solved per edge with exact integer division",
            heavy: false,
            run: slivers,
        },
        Case {
            name: "sub_pixel_triangles",
            stable_by: "same exact fixed-point coverage; bounding box from snapped vertices, no area or size shortcut",
            heavy: false,
            run: sub_pixel,
        },
        Case {
            name: "degenerate_collinear_and_repeated_vertices",
            stable_by: "zero snapped area (exact i64) or zero f64 area drops the triangle before planes are fitted (no 0/0)",
            heavy: false,
            run: degenerate,
        },
        Case {
            name: "watertight_fan_and_strip",
            stable_by: "shared edges evaluate identical integer edge functions; top-left rule counts each sample once",
            heavy: false,
            run: watertight,
        },
        Case {
            name: "coordinates_1e7_pixels_outside",
            stable_by: "guard-band clip |x|,|y| <= G w keeps |px| <= 2^21, so fixed-point products stay below 2^61",
            heavy: false,
            run: far_outside,
        },
        Case {
            name: "huge_target_8192x8192",
            stable_by: "64x64 tiles, usize pixel indexing, exact spans",
            heavy: true,
            run: huge_target,
        },
        Case {
            name: "tiny_textures_1x1_1xn_nx1",
            stable_by: "integer wrap on indices; level sizes max(1, n >> l); 1-texel axes filter to a constant",
            heavy: false,
            run: tiny_textures,
        },
        Case {
            name: "npot_textures",
            stable_by: "box mip filter with exact footprints (weights sum to 1); integer wrap in i64 on odd sizes",
            heavy: false,
            run: npot_textures,
        },
        Case {
            name: "texture_16384x16384",
            stable_by: "RGBA8 store (1 GiB, chain +1.3 GiB; build_mips streams level 0 rows, peak f32 is level 1 (1 GiB)); usize texel offsets",
            heavy: true,
            run: texture_16384,
        },
        Case {
            name: "uv_offset_1e4_to_1e7_periods",
            stable_by: "uv kept in f64 until rebased per triangle by whole periods (1 repeat, 2 mirror)",
            heavy: false,
            run: uv_offset,
        },
        Case {
            name: "uv_error_vs_coordinate_magnitude",
            stable_by: "per-triangle rebasing: the f32 uv error depends on the triangle's uv extent, not its offset",
            heavy: false,
            run: uv_error_vs_magnitude,
        },
        Case {
            name: "lod_far_below_zero_and_beyond_last_level",
            stable_by: "LOD clamped to [0, levels-1] before any float-to-int conversion; log2(0) = -inf is magnification",
            heavy: false,
            run: lod_extremes,
        },
        Case {
            name: "anisotropy_ratio_1e6",
            stable_by: "singular values in f64 with sigma2 = |det J| / sigma1 (det in f64); eta clamped to max_aniso",
            heavy: false,
            run: anisotropy_1e6,
        },
        Case {
            name: "nan_inf_denormal_sampler_inputs",
            stable_by: "NaN Jacobian -> magnified, inf -> last level; indices clamped to +-2^30, NaN -> 0; bilinear weights max/min-clamped",
            heavy: false,
            run: nan_inf_denormal_sampler,
        },
        Case {
            name: "denormal_vertices",
            stable_by: "f64 vertices; power-of-two normalisation per triangle; f32 denormals are ordinary f64 values",
            heavy: false,
            run: denormal_vertices,
        },
        Case {
            name: "anti_aliasing_extremes",
            stable_by: "samples are passes of the exact fixed-point rasterizer (pieces moved by whole 1/256 px); per-tile sample storage; edge areas by f64 polygon subtraction in pixel-local coordinates, msaa16 past 16 triangles",
            heavy: false,
            run: anti_aliasing_extremes,
        },
        Case {
            name: "bump_tiny_height_maps_1x1_1xn",
            stable_by: "gradient taps wrap by integer index like any texel; a one-texel axis reads the same texel at +-1 (gradient exactly 0)",
            heavy: false,
            run: bump_tiny_height_maps,
        },
        Case {
            name: "bump_heights_0_and_1",
            stable_by: "heights kept as UNORM16 (8-bit q x 257 exact); equal taps subtract to exactly 0, so n = (0, 0, 1)",
            heavy: false,
            run: bump_constant_heights,
        },
        Case {
            name: "bump_scale_0_and_1e6",
            stable_by: "n = (s gx, s gy, 1) / |n| with |n| >= 1; the f32 stage clamps scale to 1e18 (already the slope direction) so |n|^2 stays finite and a 0 gradient stays flat (f32 inf * 0 = NaN fell to the ambient term)",
            heavy: false,
            run: bump_scale_extremes,
        },
        Case {
            name: "bump_grazing_light",
            stable_by: "light normalised in f64 on construction (z > 0 checked); intensity clamped by max(0, n . l)",
            heavy: false,
            run: bump_grazing_light,
        },
        Case {
            name: "embm_dudv_at_minus_1_and_plus_1",
            stable_by: "signed d = f a + c clamped to [-1, 1] with max/min (q = 0 read as 1); env lookup through the uv paths",
            heavy: false,
            run: embm_dudv_at_the_ends,
        },
        Case {
            name: "embm_matrix_1e7_periods",
            stable_by: "(s, t) rebased per triangle in f64 before f32; the matrix offset is added in f32 after rebasing (the limit: its ulp)",
            heavy: false,
            run: embm_matrix_far,
        },
        Case {
            name: "bump_16_bit_maps",
            stable_by: "heights and du/dv stored as UNORM16 (Pair16) and filtered in f32, never rounded to 8 bits",
            heavy: false,
            run: bump_sixteen_bit_maps,
        },
    ]
}

/// The anti-aliasing methods the AA case runs.
const AA_METHODS: [&str; 8] = ["ssaa2x2", "rgss4", "ssaa:1.5", "msaa4", "msaa16", "mask16", "accum:4", "edge"];

/// The largest channel difference between two renders.
fn max_diff(a: &Image, b: &Image) -> f64 {
    a.as_bytes().iter().zip(b.as_bytes()).map(|(x, y)| f64::from(x.abs_diff(*y))).fold(0.0, f64::max)
}

fn anti_aliasing_extremes() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let white = white_texture();
    let aa = |name: &str| RenderOptions { aa: name.parse().unwrap(), ..RenderOptions::with_mode(FilterMode::Bilinear) };
    // Samples on tile borders: tiles of 7 pixels (every seventh sample row
    // and column on a border) against one tile for the whole image.
    let edges = scenes::edge_scene(70, 56).unwrap();
    let mut worst_tiles = 0.0f64;
    for m in AA_METHODS {
        let whole = r.render(&edges, &white, &RenderOptions { tile_size: 70, ..aa(m) }).unwrap();
        let small = r.render(&edges, &white, &RenderOptions { tile_size: 7, ..aa(m) }).unwrap();
        worst_tiles = worst_tiles.max(max_diff(&whole, &small));
    }
    o.check("tiles of 7 px against one tile, every method (max channel difference)", worst_tiles, 0.0);
    // Slivers thinner than the sample spacing tiling a square (a fan of
    // 400 wedges, 1/50 px at the rim near the hub), and a square split on
    // a diagonal through sample positions: every interior sample covered
    // exactly once, so white on black stays 255 inside.
    let (w, h) = (32u32, 32u32);
    let v = |x: f64, y: f64| px_vertex(x, y, 1.0, w, h, [0.5, 0.5]);
    let mut fan: Vec<Triangle> = Vec::new();
    let rim = |k: usize| {
        let t = k as f64 / 400.0;
        match k / 100 {
            0 => (4.0 + 24.0 * (t * 4.0), 4.0),
            1 => (28.0, 4.0 + 24.0 * (t * 4.0 - 1.0)),
            2 => (28.0 - 24.0 * (t * 4.0 - 2.0), 28.0),
            _ => (4.0, 28.0 - 24.0 * (t * 4.0 - 3.0)),
        }
    };
    for k in 0..400 {
        let (a, b) = (rim(k), rim((k + 1) % 400));
        fan.push([v(16.1, 15.9), v(a.0, a.1), v(b.0, b.1)]);
    }
    let diagonal = vec![[v(4.25, 4.25), v(28.25, 4.25), v(28.25, 28.25)], [v(4.25, 4.25), v(28.25, 28.25), v(4.25, 28.25)]];
    let mut worst_inside = 0.0f64;
    for tris in [fan, diagonal] {
        let sc = scene(w, h, WrapMode::Clamp, [0.0, 0.0, 0.0, 1.0], tris);
        for m in AA_METHODS {
            let img = r.render(&sc, &white, &aa(m)).unwrap();
            for y in 6..26 {
                for x in 6..26 {
                    worst_inside = worst_inside.max(255.0 - f64::from(img.pixel(x, y)[0]));
                }
            }
        }
    }
    o.check("interior of slivers / a diagonal through samples: steps below 255", worst_inside, 0.0);
    // Sub-pixel triangles: edge's pixel equals the exact area (8-bit step).
    let mut worst_area = 0.0f64;
    let mut rng = Rng(41);
    for _ in 0..200 {
        let c = (rng.range(2.0, 14.0).floor(), rng.range(2.0, 14.0).floor());
        let p = |rng: &mut Rng| ((c.0 + rng.range(0.0, 256.0).floor() / 256.0), (c.1 + rng.range(0.0, 256.0).floor() / 256.0));
        let (a, b, d) = (p(&mut rng), p(&mut rng), p(&mut rng));
        let area = ((b.0 - a.0) * (d.1 - a.1) - (d.0 - a.0) * (b.1 - a.1)).abs() / 2.0;
        let sc = scene(16, 16, WrapMode::Clamp, [0.0, 0.0, 0.0, 1.0], vec![[v2(a, 16), v2(b, 16), v2(d, 16)]]);
        let img = r.render(&sc, &white, &aa("edge")).unwrap();
        let got = f64::from(img.pixel(c.0 as u32, c.1 as u32)[0]);
        worst_area = worst_area.max((got - area * 255.0).abs());
    }
    o.check("edge: sub-pixel triangle's pixel against its exact area (1/255)", worst_area, 0.5 + 1e-9);
    // Near-plane crossing with msaa and edge: same image as none but at edges.
    let near = scenes::near_plane_crossing(64, 48).unwrap();
    let none = r.render(&near, &white, &RenderOptions::with_mode(FilterMode::Bilinear)).unwrap();
    let mut worst_mean = 0.0f64;
    for m in ["msaa4", "msaa16", "edge"] {
        let img = r.render(&near, &white, &aa(m)).unwrap();
        let d: f64 = none.as_bytes().iter().zip(img.as_bytes()).map(|(x, y)| f64::from(x.abs_diff(*y))).sum();
        worst_mean = worst_mean.max(d / none.as_bytes().len() as f64);
    }
    o.check("near-plane crossing, msaa4/msaa16/edge against none (mean channel difference)", worst_mean, 8.0);
    // Thousands of fragments in one pixel: 3000 slivers through pixel (8, 8).
    let mut many: Vec<Triangle> = Vec::new();
    for k in 0..3000 {
        let t = k as f64 * std::f64::consts::TAU / 3000.0;
        let (dx, dy) = (t.cos() * 0.49, t.sin() * 0.49);
        many.push([v2((8.5, 8.5), 16), v2((8.5 + dx, 8.5 + dy), 16), v2((8.5 + dx * 0.99 - dy * 0.01, 8.5 + dy * 0.99 + dx * 0.01), 16)]);
    }
    let sc = scene(16, 16, WrapMode::Clamp, [0.0, 0.0, 0.0, 1.0], many);
    let mut frame = Image::zeroed(16, 16);
    let report = r.render_frame(&sc, &white, &aa("edge"), &mut frame).unwrap();
    let msaa16 = r.render(&sc, &white, &aa("msaa16")).unwrap();
    o.check("3000 fragments in one pixel: edge (its msaa16 fallback) against msaa16", max_diff(&frame, &msaa16), 0.0);
    let fallbacks = report.plan.aa_tiles.map_or(0, |a| a.fallback_pixels);
    o.check("3000 fragments in one pixel: edge pixels not bounded by the fallback", (fallbacks != 1) as u8 as f64, 0.0);
    o.detail = format!("{} methods; tiles of 7 and 70 px", AA_METHODS.len());
    o
}

/// A vertex at pixel position `p` of a `size`-pixel square target, w = 1.
fn v2(p: (f64, f64), size: u32) -> Vertex {
    px_vertex(p.0, p.1, 1.0, size, size, [0.5, 0.5])
}

/// Looks a case up by name and runs it.
pub fn run(name: &str) -> Outcome {
    let case = cases().into_iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no case {name}"));
    (case.run)()
}

// ---------------------------------------------------------------- helpers

pub use super::rng::Rng;

/// Side of the texel-index texture.
pub const INDEX_SIDE: u32 = 256;
/// Clear colour of probes: blue, which the index texture never has.
pub const PROBE_CLEAR: [f32; 4] = [0.0, 0.0, 1.0, 1.0];

/// Texel (a, b) = (a, b, 0, 255).
pub fn index_texture() -> Texture {
    Texture::from_fn(INDEX_SIDE, INDEX_SIDE, ColorEncoding::Linear, |x, y| [x as u8, y as u8, 0, 255]).unwrap()
}

/// A constant white texture with its chain.
pub fn white_texture() -> Texture {
    let mut t = Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [255; 4]).unwrap();
    t.build_mips();
    t
}

/// Seeded noise texture with its chain.
pub fn noise_texture(w: u32, h: u32, seed: u64) -> Texture {
    let mut rng = Rng(seed);
    let bytes: Vec<u8> = (0..w * h * 4).map(|_| rng.next_u64() as u8).collect();
    let mut t = Texture::from_rgba8(w, h, &bytes, ColorEncoding::Linear).unwrap();
    t.build_mips();
    t
}

/// A clip-space vertex at pixel position `(px, py)` with `w`.
pub fn px_vertex(px: f64, py: f64, w: f64, width: u32, height: u32, uv: [f64; 2]) -> Vertex {
    let x = (2.0 * px / width as f64 - 1.0) * w;
    let y = (1.0 - 2.0 * py / height as f64) * w;
    Vertex { clip: [x, y, 0.0, w], uv }
}

pub fn scene(w: u32, h: u32, wrap: WrapMode, clear: [f32; 4], tris: Vec<Triangle>) -> Scene {
    Scene::new("extreme", w, h, Wrap::both(wrap), clear, tris).unwrap()
}

pub fn render1(s: &Scene, t: &Texture, mode: FilterMode) -> Image {
    render(s, t, &RenderOptions::with_mode(mode), 1).unwrap()
}

/// The exact (f64) homogeneous solve for pixel centre `(px, py)`: `b'` with
/// `M b' = (ndc_x, ndc_y, 1)`, M's columns `(x_i, y_i, w_i)`. The visible
/// point has `w = 1 / sum(b')`, barycentrics `b' / sum(b')`.
pub fn homogeneous(t: &Triangle, px: f64, py: f64, width: u32, height: u32) -> Option<[f64; 3]> {
    let q = DVec3::new(2.0 * px / width as f64 - 1.0, 1.0 - 2.0 * py / height as f64, 1.0);
    let c: [DVec3; 3] = [0, 1, 2].map(|k| DVec3::new(t[k].clip[0], t[k].clip[1], t[k].clip[3]));
    let det = c[0].dot(c[1].cross(c[2]));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // Cramer's rule.
    let b0 = q.dot(c[1].cross(c[2])) / det;
    let b1 = c[0].dot(q.cross(c[2])) / det;
    let b2 = c[0].dot(c[1].cross(q)) / det;
    Some([b0, b1, b2])
}

/// Exact inside test (w > 0, barycentrics >= 0, -1 <= ndc_z < 1) and uv.
pub fn exact_at(t: &Triangle, px: f64, py: f64, width: u32, height: u32) -> Option<(bool, DVec2, f64)> {
    let b = homogeneous(t, px, py, width, height)?;
    let s = b[0] + b[1] + b[2];
    let zn: f64 = (0..3).map(|k| b[k] * t[k].clip[2]).sum();
    let inside = s > 0.0 && b.iter().all(|&x| x >= 0.0) && (-1.0..1.0).contains(&zn);
    let uv = (0..3).map(|k| DVec2::from_array(t[k].uv) * (b[k] / s)).sum();
    let minb = b.iter().map(|&x| x / s).fold(f64::INFINITY, f64::min);
    Some((inside, uv, minb))
}

/// Inside, and unambiguous under a 1/256-pixel jitter of the sample.
fn exact_inside_margin(t: &Triangle, px: f64, py: f64, w: u32, h: u32) -> Option<bool> {
    let e = 1.0 / 256.0;
    let at = |x: f64, y: f64| exact_at(t, x, y, w, h).map(|r| r.0);
    let c = at(px, py)?;
    for (dx, dy) in [(e, 0.0), (-e, 0.0), (0.0, e), (0.0, -e), (e, e), (-e, -e), (e, -e), (-e, e)] {
        if at(px + dx, py + dy)? != c {
            return None;
        }
    }
    Some(c)
}

/// Distance in texels from continuous coordinate `t` to texel `[k, k+1)`
/// modulo `n` (repeat).
fn texel_distance(t: f64, k: u8, n: f64) -> f64 {
    let r = (t - k as f64).rem_euclid(n); // in [0, n)
    if r < 1.0 { 0.0 } else { (r - 1.0).min(n - r) }
}

/// Probe of a point-sampled render with the index texture: the largest
/// distance (texels) from the exact coordinate to the sampled texel over
/// written pixels, coverage mismatches against the exact test (pixels not
/// ambiguous under snapping), written and expected counts.
pub struct Probe {
    pub max_texel_error: f64,
    pub coverage_mismatches: usize,
    pub written: usize,
    pub expected: usize,
    pub max_abs_uv: f64,
}

pub fn probe(s: &Scene) -> Probe {
    let img = render1(s, &index_texture(), FilterMode::Point);
    probe_image(s, &img)
}

pub fn probe_image(s: &Scene, img: &Image) -> Probe {
    let (w, h) = (s.width(), s.height());
    let n = INDEX_SIDE as f64;
    let mut p = Probe { max_texel_error: 0.0, coverage_mismatches: 0, written: 0, expected: 0, max_abs_uv: 0.0 };
    for j in 0..h {
        for i in 0..w {
            let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
            let out = img.pixel(i, j);
            let written = out[2] == 0;
            // The triangle whose exact barycentrics are the most inside.
            let mut best: Option<(bool, DVec2, f64, usize)> = None;
            for (k, t) in s.triangles().iter().enumerate() {
                if let Some((inside, uv, minb)) = exact_at(t, px, py, w, h) {
                    let better = match best {
                        None => true,
                        Some(b) => (inside && !b.0) || (inside == b.0 && minb > b.2),
                    };
                    if better {
                        best = Some((inside, uv, minb, k));
                    }
                }
            }
            let expect = s
                .triangles()
                .iter()
                .map(|t| exact_inside_margin(t, px, py, w, h))
                .try_fold(false, |acc, x| x.map(|x| acc || x));
            if let Some(e) = expect {
                if e != written {
                    p.coverage_mismatches += 1;
                }
                p.expected += e as usize;
            }
            if written {
                p.written += 1;
                if let Some((_, uv, _, _)) = best {
                    p.max_abs_uv = p.max_abs_uv.max(uv.x.abs()).max(uv.y.abs());
                    let eu = texel_distance(uv.x * n, out[0], n);
                    let ev = texel_distance(uv.y * n, out[1], n);
                    p.max_texel_error = p.max_texel_error.max(eu).max(ev);
                }
            }
        }
    }
    p
}

fn probe_checks(o: &mut Outcome, label: &str, p: &Probe, texel_bound: f64) {
    o.check(format!("{label}: uv error (texels)"), p.max_texel_error, texel_bound);
    o.check(format!("{label}: coverage mismatches vs exact"), p.coverage_mismatches as f64, 0.0);
    o.check(format!("{label}: nothing expected left undrawn"), (p.written == 0 && p.expected > 0) as u8 as f64, 0.0);
}

/// Pixels whose channels differ, and the largest difference (in 1/255).
pub fn image_diff(a: &Image, b: &Image) -> (usize, u8) {
    let mut n = 0;
    let mut m = 0;
    for (p, q) in a.as_bytes().chunks_exact(4).zip(b.as_bytes().chunks_exact(4)) {
        let d = p.iter().zip(q).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        if d > 0 {
            n += 1;
            m = m.max(d);
        }
    }
    (n, m)
}

/// 2^-24: half an f32 ulp at 1.
const EPS32: f64 = 1.0 / (1u64 << 24) as f64;

// ---------------------------------------------------------------- geometry

/// A ground plane y = -1 seen from a telephoto camera (focal 45) whose
/// horizon sits just above row 0, so the rows reach incidence angles past
/// 89.99 degrees.
fn grazing_plane() -> Outcome {
    let (w, h) = (96u32, 128u32);
    let (f, ty) = (45.0, 0.995);
    let (near, far) = (1.0, 1e5);
    // Eye (x, y, z) -> clip.
    let clip = |x: f64, y: f64, z: f64, uv: [f64; 2]| {
        let wc = -z;
        let zc = (far + near) / (near - far) * z + 2.0 * far * near / (near - far);
        Vertex { clip: [f * x, f * y + ty * wc, zc, wc], uv }
    };
    let tex_scale = 0.25; // periods per eye unit
    let g = |x: f64, d: f64| clip(x, -1.0, -d, [x * tex_scale, d * tex_scale]);
    let (x0, x1, d0, d1) = (-400.0, 400.0, 5.0, 2e4);
    let tris = vec![[g(x0, d0), g(x1, d0), g(x1, d1)], [g(x0, d0), g(x1, d1), g(x0, d1)]];
    let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, tris);
    let p = probe(&s);
    // Largest incidence angle among written pixels: the ray through the row
    // nearest the horizon. tan(phi) = (ty - ndc_y) / f for the ray's angle
    // below the horizon; incidence = 90 deg - phi.
    let img = render1(&s, &index_texture(), FilterMode::Point);
    let mut max_incidence: f64 = 0.0;
    for j in 0..h {
        if (0..w).any(|i| img.pixel(i, j)[2] == 0) {
            let ndc_y = 1.0 - 2.0 * (j as f64 + 0.5) / h as f64;
            let phi = ((ty - ndc_y) / f).atan();
            max_incidence = max_incidence.max(90.0 - phi.to_degrees());
        }
    }
    let mut o = Outcome::default();
    // f32 rounding of a rebased coordinate of magnitude <= max|uv|: half an ulp
    // in uv, times 256 texels, twice (u/w and the product) plus slack.
    let bound = 4.0 * EPS32 * p.max_abs_uv.max(1.0) * INDEX_SIDE as f64 + 1e-6;
    probe_checks(&mut o, "ground plane", &p, bound);
    o.check("90 - largest incidence reached (deg)", 90.0 - max_incidence, 0.01);
    o.detail = format!(
        "largest incidence {max_incidence:.4} deg, max |uv| {:.0}, {} px written",
        p.max_abs_uv, p.written
    );
    o
}

fn near_plane_crossing() -> Outcome {
    let (w, h) = (64u32, 64u32);
    let mut o = Outcome::default();
    let mut detail = Vec::new();
    // Eye space triangles crossing the eye plane z = 0 and the near plane;
    // focal 1, near 0.01, far 100.
    let (near, far) = (0.01, 100.0);
    let clip = |x: f64, y: f64, z: f64, uv: [f64; 2]| {
        let zc = (far + near) / (near - far) * z + 2.0 * far * near / (near - far);
        Vertex { clip: [x, y, zc, -z], uv }
    };
    let sets: Vec<(&str, Triangle)> = vec![
        ("one vertex behind (w = -2)", [
            clip(-0.3, -0.3, -0.5, [0.0, 0.0]),
            clip(0.3, -0.3, -0.5, [1.0, 0.0]),
            clip(0.0, 0.3, 2.0, [0.5, 3.0]),
        ]),
        ("two behind (w = -1, -3)", [
            clip(-0.3, -0.2, -1.0, [0.1, 0.2]),
            clip(1.0, -1.0, 1.0, [2.0, 0.0]),
            clip(-1.0, 1.0, 3.0, [0.0, 2.5]),
        ]),
        ("w = 1e-9 in front of the eye", [
            clip(-0.5, -0.5, -1.0, [0.0, 0.0]),
            clip(0.5, -0.5, -1.0, [1.0, 0.0]),
            clip(1e-9, 1e-9, -1e-9, [0.5, 1.0]),
        ]),
        ("w = -1e-9 just behind the eye", [
            clip(-0.5, -0.5, -1.0, [0.0, 0.0]),
            clip(0.5, -0.5, -1.0, [1.0, 0.0]),
            clip(1e-9, -1e-9, 1e-9, [0.5, 1.0]),
        ]),
    ];
    for (label, t) in sets {
        let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![t]);
        let p = probe(&s);
        probe_checks(&mut o, label, &p, 1e-3);
        detail.push(format!("{label}: {} px", p.written));
    }
    o.detail = detail.join("; ");
    o
}

/// The same screen triangle with its clip coordinates scaled by `scale`
/// (per-vertex w ratio 1 : 3 : 7, so perspective matters).
fn scaled_triangle(scale: f64, w: u32, h: u32) -> Triangle {
    let ws = [1.0, 3.0, 7.0];
    let pts = [(3.2, 4.1), (60.7, 9.9), (20.3, 58.6)];
    let uvs = [[0.0, 0.0], [1.0, 0.1], [0.2, 1.0]];
    [0, 1, 2].map(|k| {
        let mut v = px_vertex(pts[k].0, pts[k].1, ws[k], w, h, uvs[k]);
        for c in &mut v.clip {
            *c *= scale;
        }
        v
    })
}

fn tiny_and_huge_w() -> Outcome {
    let (w, h) = (64u32, 64u32);
    let tex = noise_texture(32, 32, 5);
    let base = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![scaled_triangle(1.0, w, h)]);
    let reference = render1(&base, &tex, FilterMode::Trilinear);
    let mut o = Outcome::default();
    let mut worst = (0usize, 0u8);
    for scale in [1e-300, 1e-30, 1e-12, 1e12, 1e30, 1e37] {
        let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![scaled_triangle(scale, w, h)]);
        let (n, m) = image_diff(&render1(&s, &tex, FilterMode::Trilinear), &reference);
        worst = (worst.0.max(n), worst.1.max(m));
        let p = probe(&s);
        probe_checks(&mut o, &format!("scale {scale:e}"), &p, 1e-4);
    }
    o.check("trilinear vs scale 1: pixels differing", worst.0 as f64, 0.0);
    o.check("trilinear vs scale 1: max channel diff (1/255)", worst.1 as f64, 0.0);
    o.detail = "clip coordinates x1e-300 .. x1e37, w ratio 1:3:7".into();
    o
}

/// Exact coverage of a triangle given in 1/256-pixel fixed point, by the
/// top-left rule (y down), brute force over every pixel of the target.
pub fn exact_fixed_coverage(p: [[i64; 2]; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
    let area = (p[1][0] - p[0][0]) as i128 * (p[2][1] - p[0][1]) as i128
        - (p[1][1] - p[0][1]) as i128 * (p[2][0] - p[0][0]) as i128;
    if area == 0 {
        return vec![];
    }
    let q = if area > 0 { p } else { [p[0], p[2], p[1]] };
    let mut out = vec![];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (i as i128 * 256 + 128, j as i128 * 256 + 128);
            let inside = (0..3).all(|k| {
                let (a, b) = (q[k], q[(k + 1) % 3]);
                let (dx, dy) = ((b[0] - a[0]) as i128, (b[1] - a[1]) as i128);
                let e = dx * (y - a[1] as i128) - dy * (x - a[0] as i128);
                // Top edge: horizontal, running +x; left edge: running -y.
                let top_left = (dy == 0 && dx > 0) || dy < 0;
                e > 0 || (e == 0 && top_left)
            });
            if inside {
                out.push((i, j));
            }
        }
    }
    out
}

fn written_pixels(img: &Image) -> Vec<(u32, u32)> {
    let mut v = vec![];
    for j in 0..img.height() {
        for i in 0..img.width() {
            if img.pixel(i, j)[0] == 255 {
                v.push((i, j));
            }
        }
    }
    v
}

/// Renders fixed-point triangles one at a time (white texture, black clear)
/// and compares coverage with the exact test. Returns (mismatched
/// triangles, pixels drawn by triangles that cover no sample, covered total).
fn coverage_trial(tris: &[[[i64; 2]; 3]], w: u32, h: u32) -> (usize, usize, usize) {
    let tex = white_texture();
    let renderer = Renderer::new(1).unwrap();
    let (mut bad, mut stray, mut total) = (0, 0, 0);
    for p in tris {
        let t: Triangle = [0, 1, 2].map(|k| {
            px_vertex(p[k][0] as f64 / 256.0, p[k][1] as f64 / 256.0, 1.0, w, h, [0.5, 0.5])
        });
        let s = Scene::new("c", w, h, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], vec![t]).unwrap();
        let img = renderer.render(&s, &tex, &RenderOptions::with_mode(FilterMode::Point)).unwrap();
        let got = written_pixels(&img);
        let want = exact_fixed_coverage(*p, w, h);
        if want.is_empty() {
            stray += got.len();
        }
        if got != want {
            bad += 1;
        }
        total += want.len();
    }
    (bad, stray, total)
}

/// Slivers: long thin triangles with twice-area 1..64 fixed-point units
/// (area 7.6e-6 to 5e-4 px^2) on the 1/256 grid, and off-grid ones of area
/// 1e-6 px^2 that snap to the grid.
fn slivers() -> Outcome {
    let (w, h) = (32u32, 32u32);
    let mut rng = Rng(11);
    let mut tris = vec![];
    for k in 0..400 {
        let a = [rng.range(0.0, 8192.0) as i64, rng.range(0.0, 8192.0) as i64];
        let d = [rng.range(-6000.0, 6000.0) as i64, rng.range(-6000.0, 6000.0) as i64];
        let b = [a[0] + d[0], a[1] + d[1]];
        // Third vertex near the midpoint, offset so twice-area is tiny.
        let m = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
        let off = 1 + (k % 3) as i64;
        let c = if k % 2 == 0 { [m[0] + off, m[1]] } else { [m[0], m[1] + off] };
        tris.push([a, b, c]);
    }
    // Off-grid slivers of area ~1e-6 px^2: exact positions snapped by rounding.
    let mut snapped = vec![];
    for _ in 0..200 {
        let a = DVec2::new(rng.range(1.0, 31.0), rng.range(1.0, 31.0));
        let dir = DVec2::from_angle(rng.range(0.0, std::f64::consts::TAU));
        let len = rng.range(1.0, 20.0);
        let b = a + dir * len;
        let c = (a + b) * 0.5 + dir.perp() * (2e-6 / len);
        snapped.push([a, b, c].map(|p| [(p.x * 256.0).round() as i64, (p.y * 256.0).round() as i64]));
    }
    let (bad1, stray1, tot1) = coverage_trial(&tris, w, h);
    let (bad2, stray2, tot2) = coverage_trial(&snapped, w, h);
    let mut o = Outcome::default();
    o.check("on-grid slivers with coverage != exact", bad1 as f64, 0.0);
    o.check("off-grid 1e-6 px^2 slivers with coverage != exact", bad2 as f64, 0.0);
    o.check("pixels drawn by slivers covering no sample", (stray1 + stray2) as f64, 0.0);
    o.detail = format!("600 slivers, {} samples covered in total", tot1 + tot2);
    o
}

fn sub_pixel() -> Outcome {
    let (w, h) = (16u32, 16u32);
    let mut rng = Rng(12);
    let mut tris = vec![];
    for _ in 0..600 {
        let size = rng.range(2.0, 300.0);
        let c = [rng.range(256.0, 3840.0), rng.range(256.0, 3840.0)];
        tris.push([0, 1, 2].map(|_| {
            [(c[0] + rng.range(-size, size)) as i64, (c[1] + rng.range(-size, size)) as i64]
        }));
    }
    // Triangles around one pixel centre, a corner and an edge midpoint.
    for (cx, cy) in [(1408i64, 1408i64), (1536, 1536), (1408, 1536)] {
        for r in [1i64, 2, 64] {
            tris.push([[cx - r, cy - r], [cx + r, cy], [cx, cy + r]]);
            tris.push([[cx, cy], [cx + r, cy], [cx, cy + r]]);
            tris.push([[cx, cy], [cx, cy + r], [cx + r, cy]]);
            tris.push([[cx, cy], [cx - r, cy], [cx, cy - r]]);
        }
    }
    let (bad, stray, total) = coverage_trial(&tris, w, h);
    let mut o = Outcome::default();
    o.check("sub-pixel triangles with coverage != exact", bad as f64, 0.0);
    o.check("pixels drawn by triangles covering no sample", stray as f64, 0.0);
    o.detail = format!("{} triangles (1/128 to 2 px), {total} samples covered", tris.len());
    o
}

fn degenerate() -> Outcome {
    let (w, h) = (32u32, 32u32);
    let v = |x: f64, y: f64| px_vertex(x, y, 1.0, w, h, [x / 32.0, y / 32.0]);
    let vw = |x: f64, y: f64, ww: f64| px_vertex(x, y, ww, w, h, [x / 32.0, y / 32.0]);
    let sets: Vec<Triangle> = vec![
        [v(1.0, 1.0), v(16.0, 16.0), v(31.0, 31.0)],                 // collinear diagonal
        [v(0.5, 5.5), v(10.5, 5.5), v(30.5, 5.5)],                   // collinear through centres
        [v(3.0, 3.0), v(3.0, 3.0), v(20.0, 9.0)],                    // repeated pair
        [v(7.7, 7.7), v(7.7, 7.7), v(7.7, 7.7)],                     // one point
        [vw(1.0, 1.0, 1.0), vw(16.0, 16.0, 4.0), vw(31.0, 31.0, 0.25)], // collinear, varying w
        [v(5.0, 5.0), v(5.0 + 1e-9, 5.0 + 1e-9), v(25.0, 25.0 + 1e-12)], // collinear within 1e-9
    ];
    let tex = white_texture();
    let mut o = Outcome::default();
    let mut total = 0;
    for t in &sets {
        for mode in [FilterMode::Point, FilterMode::Trilinear, FilterMode::Ewa] {
            let s = Scene::new("d", w, h, Wrap::both(WrapMode::Repeat), [0.0, 0.0, 0.0, 1.0], vec![*t]).unwrap();
            let img = render1(&s, &tex, mode);
            total += written_pixels(&img).len();
        }
    }
    o.check("pixels drawn by degenerate triangles", total as f64, 0.0);
    o.detail = format!("{} degenerate triangles x 3 modes", sets.len());
    o
}

/// Renders each triangle alone and sums coverage.
fn coverage_counts(tris: &[Triangle], w: u32, h: u32) -> Vec<u32> {
    let tex = white_texture();
    let renderer = Renderer::new(1).unwrap();
    let mut count = vec![0u32; (w * h) as usize];
    for t in tris {
        let s = Scene::new("c", w, h, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], vec![*t]).unwrap();
        let img = renderer.render(&s, &tex, &RenderOptions::with_mode(FilterMode::Point)).unwrap();
        for (k, p) in img.as_bytes().chunks_exact(4).enumerate() {
            count[k] += (p[0] == 255) as u32;
        }
    }
    count
}

fn watertight() -> Outcome {
    let (w, h) = (96u32, 96u32);
    let mut o = Outcome::default();
    // A closed fan of 97 triangles around a vertex ON a pixel centre, with
    // random rim radii and perspective (per-vertex w).
    let mut rng = Rng(21);
    let n = 97;
    let centre = (48.5, 48.5);
    let rim: Vec<(f64, f64, f64)> = (0..n)
        .map(|k| {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            let r = rng.range(20.0, 46.0);
            (centre.0 + r * a.cos(), centre.1 + r * a.sin(), rng.range(0.5, 4.0))
        })
        .collect();
    let cv = px_vertex(centre.0, centre.1, 1.3, w, h, [0.0, 0.0]);
    let fan: Vec<Triangle> = (0..n)
        .map(|k| {
            let (a, b) = (rim[k], rim[(k + 1) % n]);
            [cv, px_vertex(a.0, a.1, a.2, w, h, [0.0, 0.0]), px_vertex(b.0, b.1, b.2, w, h, [0.0, 0.0])]
        })
        .collect();
    let count = coverage_counts(&fan, w, h);
    let over = count.iter().filter(|&&c| c > 1).count();
    // Pixels clearly inside the rim polygon (not ambiguous under snapping) must be hit once.
    let mut holes = 0;
    for j in 0..h {
        for i in 0..w {
            let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
            let inside = fan.iter().map(|t| exact_inside_margin(t, px, py, w, h)).collect::<Option<Vec<_>>>();
            // Only rim-edge ambiguity matters: interior edges are shared.
            if let Some(v) = inside
                && v.iter().any(|&x| x)
                && count[(j * w + i) as usize] != 1
            {
                holes += 1;
            }
        }
    }
    o.check("fan: pixels covered more than once", over as f64, 0.0);
    o.check("fan: interior pixels not covered exactly once", holes as f64, 0.0);
    // A strip of 2 x 40 triangles with shared edges through pixel centres,
    // corners and random points, both windings.
    let mut strip = vec![];
    let top: Vec<Vertex> = (0..=40)
        .map(|k| px_vertex(4.0 + k as f64 * 2.2 + rng.range(-0.3, 0.3), 10.5 + rng.range(-6.0, 6.0), rng.range(0.5, 2.0), w, h, [0.0, 0.0]))
        .collect();
    let bottom: Vec<Vertex> = (0..=40)
        .map(|k| px_vertex(4.5 + k as f64 * 2.2, 80.5 + rng.range(-6.0, 6.0), rng.range(0.5, 2.0), w, h, [0.0, 0.0]))
        .collect();
    for k in 0..40 {
        strip.push([top[k], bottom[k], top[k + 1]]);
        strip.push([top[k + 1], bottom[k], bottom[k + 1]]);
    }
    let count = coverage_counts(&strip, w, h);
    let over = count.iter().filter(|&&c| c > 1).count();
    // Interior: between the strip's first and last column and rows 20..70.
    let mut holes = 0;
    for j in 20..70 {
        for i in 12..88 {
            if count[(j * w + i) as usize] != 1 {
                holes += 1;
            }
        }
    }
    o.check("strip: pixels covered more than once", over as f64, 0.0);
    o.check("strip: interior pixels not covered exactly once", holes as f64, 0.0);
    o.detail = format!("fan of {n} triangles around a pixel centre, strip of 80");
    o
}

fn far_outside() -> Outcome {
    let (w, h) = (64u32, 48u32);
    let mut o = Outcome::default();
    let v = |x: f64, y: f64, ww: f64, uv: [f64; 2]| px_vertex(x, y, ww, w, h, uv);
    let sets: Vec<(&str, Triangle)> = vec![
        ("covers the target from 1e7 px", [
            v(-1e7, -1e7, 1.0, [0.0, 0.0]),
            v(1e7, 10.0, 1.0, [1e5, 0.0]),
            v(20.0, 1e7, 1.0, [0.0, 1e5]),
        ]),
        ("long edge crossing the target", [
            v(-1e7, -3e6, 1.0, [0.0, 0.0]),
            v(1e7, 3e6 + 30.0, 2.0, [3.0, 0.0]),
            v(-1e7, 1e7, 0.5, [0.0, 3.0]),
        ]),
        ("1e9 px with perspective", [
            v(-1e9, 20.0, 3.0, [0.0, 0.0]),
            v(1e9, 25.0, 0.5, [7.0, 0.0]),
            v(30.0, 1e9, 1.0, [0.0, 7.0]),
        ]),
        ("entirely outside", [
            v(1e7, 1e7, 1.0, [0.0, 0.0]),
            v(2e7, 1e7, 1.0, [1.0, 0.0]),
            v(1e7, 2e7, 1.0, [0.0, 1.0]),
        ]),
    ];
    let mut detail = vec![];
    for (label, t) in sets {
        let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![t]);
        let p = probe(&s);
        // Vertex uv up to 1e5 with exact f64 planes; the sampled uv is f32 of
        // a rebased value <= |uv| at the pixel.
        let bound = 4.0 * EPS32 * p.max_abs_uv.max(1.0) * INDEX_SIDE as f64 + 1e-4;
        probe_checks(&mut o, label, &p, bound);
        detail.push(format!("{label}: {} px", p.written));
    }
    o.detail = detail.join("; ");
    o
}

fn huge_target() -> Outcome {
    let (w, h) = (8192u32, 8192u32);
    let v = |x: f64, y: f64, ww: f64, uv: [f64; 2]| px_vertex(x, y, ww, w, h, uv);
    // A quad covering the target, perspective on the right side; uv 8 periods.
    let a = v(0.0, 0.0, 1.0, [0.0, 0.0]);
    let b = v(8192.0, 0.0, 2.0, [8.0, 0.0]);
    let c = v(8192.0, 8192.0, 2.0, [8.0, 8.0]);
    let d = v(0.0, 8192.0, 1.0, [0.0, 8.0]);
    let tris = vec![[a, b, c], [a, c, d]];
    let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, tris.clone());
    let img = render(&s, &index_texture(), &RenderOptions::with_mode(FilterMode::Point), 2).unwrap();
    let unwritten = img.as_bytes().chunks_exact(4).filter(|p| p[3] != 255 || p[2] != 0).count();
    let n = INDEX_SIDE as f64;
    let mut max_err: f64 = 0.0;
    let mut rng = Rng(3);
    for _ in 0..2000 {
        let (i, j) = (rng.range(0.0, 8192.0) as u32, rng.range(0.0, 8192.0) as u32);
        let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
        let best = tris
            .iter()
            .filter_map(|t| exact_at(t, px, py, w, h))
            .max_by(|x, y| x.2.total_cmp(&y.2))
            .map(|r| r.1);
        if let Some(uv) = best {
            let p = img.pixel(i, j);
            max_err = max_err.max(texel_distance(uv.x * n, p[0], n)).max(texel_distance(uv.y * n, p[1], n));
        }
    }
    let mut o = Outcome::default();
    o.check("pixels not written by the covering quad", unwritten as f64, 0.0);
    o.check("uv error at 2000 random pixels (texels)", max_err, 1e-3);
    o.detail = "8192x8192 target, 2 threads".into();
    o
}

// ---------------------------------------------------------------- textures

/// Largest |fast - reference| (linear channel) over `n` random samples,
/// including extreme coordinates and derivatives, for every mode, wrap and
/// LOD model.
fn fast_vs_reference(tex: &Texture, n: usize, seed: u64, extreme: bool) -> (f64, f64) {
    let reference_image = tex.reference_image();
    let size = Vec2::new(tex.size().width() as f32, tex.size().height() as f32);
    let mut rng = Rng(seed);
    let (mut worst_mip, mut worst_level0): (f64, f64) = (0.0, 0.0);
    for mode in FilterMode::all() {
        for wrap in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
            for model in LodModel::all() {
                let desc = SamplerDesc { mode, wrap: Wrap::both(wrap), lod_model: model, ..SamplerDesc::default() };
                let fast = Sampler::new(desc).unwrap();
                let refs = ReferenceSampler::new(&desc, &reference_image);
                let mut uvs = vec![];
                let mut ds = vec![];
                for k in 0..n {
                    // Keep uv off texel boundaries a little so a 1-ulp
                    // difference does not flip a nearest texel.
                    let uv = Vec2::new(rng.range(-3.0, 3.0) as f32, rng.range(-3.0, 3.0) as f32);
                    let scale = if extreme {
                        [1e-30f32, 1e-3, 1.0, 1e3, 1e30][k % 5]
                    } else {
                        (rng.range(-6.0, 6.0)).exp2() as f32
                    };
                    let (a, b) = (rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32);
                    let r = rng.range(0.05, 1.0) as f32;
                    let d = UvDerivatives::new(a * scale / size.x, b * scale / size.y, -b * r * scale / size.x, a * r * scale / size.y);
                    uvs.push(uv);
                    ds.push(d);
                }
                let mut out = vec![Vec4::ZERO; n];
                fast.sample_batch(tex, &uvs, &ds, &mut out).unwrap();
                for k in 0..n {
                    let want = refs.sample(uvs[k].as_dvec2(), &ds[k]);
                    let got = out[k].as_dvec4();
                    let err = (got - want).abs().max_element();
                    // Discrete choices may flip on tiny perturbations: accept
                    // if a nudged reference agrees.
                    let err = if err > 1e-3 {
                        let nudged = [1e-4f32, -1e-4].iter().map(|e| {
                            let uv2 = uvs[k] + Vec2::splat(*e) / size;
                            let d2 = ds[k].scaled(1.0 + e);
                            (refs.sample(uv2.as_dvec2(), &d2) - got).abs().max_element()
                        });
                        nudged.fold(err, f64::min)
                    } else {
                        err
                    };
                    if mode.uses_mips() {
                        worst_mip = worst_mip.max(err);
                    } else {
                        worst_level0 = worst_level0.max(err);
                    }
                }
            }
        }
    }
    (worst_level0, worst_mip)
}

/// Tolerances of tests/sampler_reference.rs (linear texels) for |uv| <= 1,
/// plus the f32 rounding of `u * W - 0.5` at |uv| <= 3 (the random range):
/// a weight error of 2^-24 * 3 * side, times a texel step of at most 1.
const TOL_LEVEL0: f64 = 2e-5;
const TOL_MIP: f64 = 0.5 / 255.0 + 2e-5 + 1e-4;
fn coord_term(tex: &Texture) -> f64 {
    4.0 * EPS32 * 3.0 * tex.size().width().max(tex.size().height()) as f64
}

fn tiny_textures() -> Outcome {
    let mut o = Outcome::default();
    for (w, h) in [(1u32, 1u32), (1, 7), (7, 1), (1, 64), (64, 1)] {
        let tex = noise_texture(w, h, 100 + w as u64 * 7 + h as u64);
        let (l0, mip) = fast_vs_reference(&tex, 40, 7, true);
        o.check(format!("{w}x{h}: level-0 modes vs f64 reference"), l0, TOL_LEVEL0 + coord_term(&tex));
        o.check(format!("{w}x{h}: mip modes vs f64 reference"), mip, TOL_MIP + coord_term(&tex));
    }
    o.detail = "every mode x wrap x LOD model, derivatives 1e-30..1e30".into();
    o
}

fn npot_textures() -> Outcome {
    let mut o = Outcome::default();
    for (w, h) in [(300u32, 7u32), (75, 33), (3, 257)] {
        let tex = noise_texture(w, h, 200 + w as u64);
        let (l0, mip) = fast_vs_reference(&tex, 30, 8, false);
        o.check(format!("{w}x{h}: level-0 modes vs f64 reference"), l0, TOL_LEVEL0 + coord_term(&tex));
        o.check(format!("{w}x{h}: mip modes vs f64 reference"), mip, TOL_MIP + coord_term(&tex));
    }
    o.detail = "every mode x wrap x LOD model, derivatives 2^-6..2^6 texels/px".into();
    o
}

fn texture_16384() -> Outcome {
    let side = 16384u32;
    let start = std::time::Instant::now();
    // 2x2-texel checker (average exactly 127.5) with an index pattern in
    // green/blue so magnified point samples can be checked exactly.
    let mut tex = Texture::from_fn(side, side, ColorEncoding::Linear, |x, y| {
        let c = if ((x >> 1) ^ (y >> 1)) & 1 == 0 { 0 } else { 255 };
        [c, (x & 255) as u8, (y & 255) as u8, 255]
    })
    .unwrap();
    tex.build_mips();
    let build = start.elapsed();
    let (w, h) = (64u32, 64u32);
    // Whole texture minified onto 64x64 (256 texels per pixel): red = 127.5.
    let v = |x: f64, y: f64, uv: [f64; 2]| px_vertex(x, y, 1.0, w, h, uv);
    let whole = vec![
        [v(0.0, 0.0, [0.0, 0.0]), v(64.0, 0.0, [1.0, 0.0]), v(64.0, 64.0, [1.0, 1.0])],
        [v(0.0, 0.0, [0.0, 0.0]), v(64.0, 64.0, [1.0, 1.0]), v(0.0, 64.0, [0.0, 1.0])],
    ];
    let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, whole);
    let img = render1(&s, &tex, FilterMode::Trilinear);
    let red_err = img.as_bytes().chunks_exact(4).map(|p| (p[0] as f64 - 127.5).abs()).fold(0.0, f64::max);
    // The far corner at one texel per pixel, point sampled: exact texels.
    let t0 = (side - 64) as f64 / side as f64;
    let t1 = 1.0;
    let corner = vec![
        [v(0.0, 0.0, [t0, t0]), v(64.0, 0.0, [t1, t0]), v(64.0, 64.0, [t1, t1])],
        [v(0.0, 0.0, [t0, t0]), v(64.0, 64.0, [t1, t1]), v(0.0, 64.0, [t0, t1])],
    ];
    let s = scene(w, h, WrapMode::Clamp, PROBE_CLEAR, corner);
    let img = render1(&s, &tex, FilterMode::Point);
    let mut wrong = 0;
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (side - 64 + i, side - 64 + j);
            let p = img.pixel(i, j);
            if p[1] != (x & 255) as u8 || p[2] != (y & 255) as u8 {
                wrong += 1;
            }
        }
    }
    let mut o = Outcome::default();
    o.check("minified checker: |red - 127.5| (1/255)", red_err, 1.0);
    o.check("far-corner texels point sampled wrong", wrong as f64, 0.0);
    o.detail = format!("from_fn + build_mips {:.1} s, total {:.1} s", build.as_secs_f64(), start.elapsed().as_secs_f64());
    o
}

fn offset_triangles(offset: f64, w: u32, h: u32) -> Vec<Triangle> {
    let v = |x: f64, y: f64, ww: f64, uv: [f64; 2]| px_vertex(x, y, ww, w, h, [uv[0] + offset, uv[1] + offset]);
    vec![
        [v(2.0, 3.0, 1.0, [0.13, 0.27]), v(61.0, 5.0, 2.0, [2.31, 0.11]), v(30.0, 45.0, 1.5, [1.07, 1.93])],
        [v(2.0, 3.0, 1.0, [0.13, 0.27]), v(30.0, 45.0, 1.5, [1.07, 1.93]), v(3.0, 47.0, 0.7, [-0.4, 2.2])],
    ]
}

fn uv_offset() -> Outcome {
    let (w, h) = (64u32, 48u32);
    let tex = noise_texture(32, 16, 9);
    let mut o = Outcome::default();
    let mut detail = vec![];
    for (wrap, period) in [(WrapMode::Repeat, 1.0), (WrapMode::Mirror, 2.0)] {
        for mode in [FilterMode::Bilinear, FilterMode::Trilinear, FilterMode::Aniso(MaxAnisotropy::new(16).unwrap()), FilterMode::Ewa] {
            let base = render1(&scene(w, h, wrap, PROBE_CLEAR, offset_triangles(0.0, w, h)), &tex, mode);
            let (mut n, mut m) = (0usize, 0u8);
            for periods in [1e4, 1e5, 1e6, 1e7] {
                let s = scene(w, h, wrap, PROBE_CLEAR, offset_triangles(periods * period, w, h));
                let (dn, dm) = image_diff(&render1(&s, &tex, mode), &base);
                n = n.max(dn);
                m = m.max(dm);
            }
            o.check(format!("{wrap} {mode}: max channel diff vs offset 0 (1/255)"), m as f64, 1.0);
            o.check(format!("{wrap} {mode}: pixels differing (of {})", w * h), n as f64, (w * h) as f64 * 0.01);
            detail.push(format!("{wrap} {mode}: {n} px differ"));
        }
    }
    o.detail = detail.join("; ");
    o
}

fn uv_error_vs_magnitude() -> Outcome {
    let (w, h) = (64u32, 48u32);
    let mut o = Outcome::default();
    let mut detail = vec![];
    for offset in [0.0, 1e1, 1e3, 1e5, 1e7, 1e9] {
        let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, offset_triangles(offset, w, h));
        let p = probe(&s);
        // The triangle spans ~3 periods; after rebasing |uv| <= ~3, so the
        // f32 error is about 3 * 2^-24 * 256 texels whatever the offset.
        // Without rebasing it would be 2^-24 * offset * 256 (1.5e2 texels at 1e7).
        let bound = 4.0 * EPS32 * 4.0 * INDEX_SIDE as f64 + 1e-6;
        probe_checks(&mut o, &format!("offset {offset:e}"), &p, bound);
        detail.push(format!("{offset:e}: {:.2e}", p.max_texel_error));
    }
    o.detail = format!("uv error (texels) by offset: {}", detail.join(", "));
    o
}

fn lod_extremes() -> Outcome {
    let tex = noise_texture(64, 32, 77);
    let reference_image = tex.reference_image();
    let size = Vec2::new(64.0, 32.0);
    let mut o = Outcome::default();
    let mut worst: f64 = 0.0;
    let mut rng = Rng(4);
    for mode in FilterMode::all() {
        for bias in [-16.0f32, 0.0, 16.0] {
            for model in LodModel::all() {
                let desc = SamplerDesc { mode, lod_model: model, lod_bias: bias, ..SamplerDesc::default() };
                let fast = Sampler::new(desc).unwrap();
                let refs = ReferenceSampler::new(&desc, &reference_image);
                for scale in [0.0f32, 1e-38, 1e-30, 1e-10, 1e10, 1e30, 3e38] {
                    let uv = Vec2::new(rng.range(-2.0, 2.0) as f32, rng.range(-2.0, 2.0) as f32);
                    let d = UvDerivatives::new(scale / size.x, 0.3 * scale / size.y, -0.2 * scale / size.x, scale / size.y);
                    let got = fast.sample(&tex, uv, d).unwrap().as_dvec4();
                    let want = refs.sample(uv.as_dvec2(), &d);
                    worst = worst.max((got - want).abs().max_element());
                }
            }
        }
    }
    o.check("fast vs f64 reference, LOD -inf..+inf with bias +-16", worst, TOL_MIP);
    o.detail = "derivative scales 0, 1e-38 .. 3e38 texels/px".into();
    o
}

fn anisotropy_1e6() -> Outcome {
    let mut o = Outcome::default();
    let mut worst_s2: f64 = 0.0;
    let mut rng = Rng(6);
    for _ in 0..2000 {
        let ratio = rng.range(0.0, 6.0).exp2() * 10f64.powf(rng.range(0.0, 4.2)); // up to ~1e6
        let major = rng.range(-4.0, 8.0).exp2();
        let (t, p) = (rng.range(0.0, std::f64::consts::TAU), rng.range(0.0, std::f64::consts::TAU));
        let (s1, s2) = (major, major / ratio);
        // J = R(t) diag(s1, s2) R(p)^T, built in f64, rounded to f32.
        let (ct, st, cp, sp) = (t.cos(), t.sin(), p.cos(), p.sin());
        let j = Jacobian {
            dudx: (ct * s1 * cp + (-st) * s2 * (-sp)) as f32,
            dudy: (ct * s1 * sp + (-st) * s2 * cp) as f32,
            dvdx: (st * s1 * cp + ct * s2 * (-sp)) as f32,
            dvdy: (st * s1 * sp + ct * s2 * cp) as f32,
        };
        // Exact singular values of the f32-rounded matrix, f64 closed form
        // via its own det and Frobenius norm.
        let (a, b, c, d) = (j.dudx as f64, j.dudy as f64, j.dvdx as f64, j.dvdy as f64);
        let fro = a * a + b * b + c * c + d * d;
        let det = (a * d - b * c).abs();
        let s1e = (0.5 * (fro + (fro * fro - 4.0 * det * det).max(0.0).sqrt())).sqrt();
        let s2e = det / s1e;
        let (g1, g2) = j.singular_values();
        worst_s2 = worst_s2.max((g2 - s2e).abs() / s2e).max((g1 - s1e).abs() / s1e);
    }
    o.check("sigma1, sigma2 relative error at ratio <= 1e6", worst_s2, 1e-6);
    // Filtering at extreme anisotropy vs the reference.
    let tex = noise_texture(128, 128, 31);
    let reference_image = tex.reference_image();
    let mut worst: f64 = 0.0;
    for mode in [FilterMode::Aniso(MaxAnisotropy::new(16).unwrap()), FilterMode::Ewa, FilterMode::Trilinear] {
        for model in LodModel::all() {
            let desc = SamplerDesc { mode, lod_model: model, ..SamplerDesc::default() };
            let fast = Sampler::new(desc).unwrap();
            let refs = ReferenceSampler::new(&desc, &reference_image);
            for ratio in [1e2f64, 1e4, 1e6] {
                let t = rng.range(0.0, std::f64::consts::TAU);
                let (s1, s2) = (64.0, 64.0 / ratio);
                let d = UvDerivatives::new(
                    (t.cos() * s1 / 128.0) as f32,
                    (t.sin() * s1 / 128.0) as f32,
                    (-t.sin() * s2 / 128.0) as f32,
                    (t.cos() * s2 / 128.0) as f32,
                );
                let uv = Vec2::new(rng.range(0.0, 1.0) as f32, rng.range(0.0, 1.0) as f32);
                let got = fast.sample(&tex, uv, d).unwrap().as_dvec4();
                let want = refs.sample(uv.as_dvec2(), &d);
                worst = worst.max((got - want).abs().max_element());
            }
        }
    }
    o.check("aniso16/ewa/trilinear vs f64 reference at ratio 1e6", worst, TOL_MIP);
    o.detail = "2000 rotated Jacobians, ratios 1..1e6".into();
    o
}

// ---------------------------------------------------------------- numbers

fn nan_inf_denormal_sampler() -> Outcome {
    let tex = noise_texture(16, 8, 55);
    let reference_image = tex.reference_image();
    let lo = tex.levels().iter().flat_map(|l| l.texels()).flat_map(|t| t.to_le_bytes()).min().unwrap_or(0) as f64 / 255.0;
    let hi = tex.levels().iter().flat_map(|l| l.texels()).flat_map(|t| t.to_le_bytes()).max().unwrap_or(255) as f64 / 255.0;
    let specials = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e-45, -1e-45, 1e-40, f32::MAX, -f32::MAX, 0.0, -0.0, 0.3];
    let mut nan_out = 0usize;
    let mut out_of_range = 0usize;
    let mut worst: f64 = 0.0;
    let mut total = 0usize;
    for mode in FilterMode::all() {
        for wrap in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
            for model in LodModel::all() {
                let desc = SamplerDesc { mode, wrap: Wrap::both(wrap), lod_model: model, ..SamplerDesc::default() };
                let fast = Sampler::new(desc).unwrap();
                let refs = ReferenceSampler::new(&desc, &reference_image);
                for (k, &a) in specials.iter().enumerate() {
                    for &b in &specials {
                        let c = specials[(k * 7 + 3) % specials.len()];
                        let cases = [
                            (Vec2::new(a, b), UvDerivatives::new(0.01, 0.0, 0.0, 0.01)),
                            (Vec2::new(0.3, 0.6), UvDerivatives::new(a, b, c, 0.01)),
                            (Vec2::new(a, 0.2), UvDerivatives::new(b, 0.0, c, a)),
                        ];
                        for (uv, d) in cases {
                            let got = fast.sample(&tex, uv, d).unwrap();
                            total += 1;
                            if got.is_nan() {
                                nan_out += 1;
                                continue;
                            }
                            let g = got.as_dvec4();
                            if g.min_element() < lo - 1e-6 || g.max_element() > hi + 1e-6 {
                                out_of_range += 1;
                            }
                            let want = refs.sample(uv.as_dvec2(), &d);
                            // The documented difference: the reference forms
                            // the Jacobian in f64, so f32::MAX derivatives
                            // overflow only in the fast path (both then pick
                            // the last level or both magnify).
                            // Compared where the derivatives are finite or NaN:
                            // for infinite ones the two paths pick different
                            // (documented-as-total) fallbacks per mode; both are
                            // still checked above for NaN and range.
                            // Likewise where the texel-space Jacobian overflows f32
                            // (the reference forms it in f64: its documented difference).
                            let big = |v: Vec2| !v.is_nan() && !(v * 16.0).is_finite();
                            let inf_deriv = big(d.duv_dx) || big(d.duv_dy);
                            if want.is_finite() && !inf_deriv {
                                worst = worst.max((g - want).abs().max_element());
                            }
                        }
                    }
                }
            }
        }
    }
    let mut o = Outcome::default();
    o.check("NaN outputs", nan_out as f64, 0.0);
    o.check("outputs outside the texture's value range", out_of_range as f64, 0.0);
    o.check("max |fast - f64 reference| (linear)", worst, TOL_MIP);
    o.detail = format!("{total} samples with NaN/+-inf/denormal/f32::MAX uv and derivatives");
    o
}

fn denormal_vertices() -> Outcome {
    let (w, h) = (64u32, 64u32);
    let tex = noise_texture(32, 32, 5);
    let base = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![scaled_triangle(1.0, w, h)]);
    let reference = render1(&base, &tex, FilterMode::Trilinear);
    let mut o = Outcome::default();
    // f32 denormals, f64 near-denormal and denormal scales.
    for scale in [1e-40, 1e-300, 1e-310, 5e-320] {
        let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![scaled_triangle(scale, w, h)]);
        let (n, m) = image_diff(&render1(&s, &tex, FilterMode::Trilinear), &reference);
        // At 5e-320 the input itself keeps only ~14 bits (2^-1074 steps), so
        // vertices move by ~64 * 2^-14 px: a few edge pixels and 1/255 allowed.
        let (nb, mb) = if scale < 1e-315 { ((w * h) as f64 * 0.02, 1.0) } else { (0.0, 0.0) };
        o.check(format!("clip x{scale:e}: pixels differing from x1"), n as f64, nb);
        o.check(format!("clip x{scale:e}: max channel diff (1/255)"), m as f64, mb);
    }
    // Denormal offsets in otherwise ordinary vertices (x, y, z, uv): the
    // image equals the one without them up to the denormal's effect (none).
    let mut t = scaled_triangle(1.0, w, h);
    for v in &mut t {
        v.clip[2] = 1e-310;
        v.uv[0] += 4e-320;
    }
    let s = scene(w, h, WrapMode::Repeat, PROBE_CLEAR, vec![t]);
    let (n, _) = image_diff(&render1(&s, &tex, FilterMode::Trilinear), &reference);
    o.check("denormal z and uv offsets: pixels differing", n as f64, 0.0);
    o.detail = "whole-triangle clip scales 1e-40 (f32 denormal) to 5e-320 (f64 denormal)".into();
    o
}

// ---------------------------------------------------------------- bump mapping

/// Every filter mode (the bump scenes are small, so all are cheap).
fn bump_modes() -> Vec<FilterMode> {
    FilterMode::all()
}

/// A height map of UNORM16 values `f(x, y)`, with its chain.
fn height_map(w: u32, h: u32, f: impl Fn(u32, u32) -> u16) -> HeightMap {
    let data: Vec<u16> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
    let mut m = HeightMap::from_unorm16(w, h, &data).unwrap();
    m.build_mips();
    m
}

/// A du/dv map of `bits`-bit integers `f(x, y)`, with its chains.
fn dudv_map(w: u32, h: u32, bits: u32, f: impl Fn(u32, u32) -> [u16; 3]) -> DudvMap {
    let texels: Vec<[u16; 3]> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
    let mut m = DudvMap::from_channels(w, h, bits, &texels, true).unwrap();
    m.build_mips();
    m
}

/// A base colour texture with every channel in [40, 255] (so `ambient *
/// base` is a few steps above 0 and a NaN packed to 0 shows), with its chain.
fn bump_base() -> Texture {
    let mut rng = Rng(77);
    let bytes: Vec<u8> = (0..32 * 32).flat_map(|_| {
        let mut c = [255u8; 4];
        for x in &mut c[..3] {
            *x = 40 + (rng.next_u64() % 216) as u8;
        }
        c
    }).collect();
    let mut t = Texture::from_rgba8(32, 32, &bytes, ColorEncoding::Linear).unwrap();
    t.build_mips();
    t
}

/// The receding plane the emboss cases draw (LODs from magnification to
/// several levels down, so every mode reads its levels).
fn bump_plane() -> Scene {
    scenes::grazing_plane(64, 48, 30.0, 3.0, Wrap::both(WrapMode::Repeat)).unwrap()
}

/// Largest RGB difference (1/255) between `bumped` and `plain` times `f`
/// (rounded), and alpha differences.
fn scaled_diff(bumped: &Image, plain: &Image, f: f64) -> f64 {
    let mut worst = 0.0f64;
    for (b, p) in bumped.as_bytes().chunks_exact(4).zip(plain.as_bytes().chunks_exact(4)) {
        for k in 0..3 {
            let want = (f64::from(p[k]) * f).round().clamp(0.0, 255.0);
            worst = worst.max((f64::from(b[k]) - want).abs());
        }
        worst = worst.max(f64::from(b[3].abs_diff(p[3])));
    }
    worst
}

/// How far (1/255) any RGB channel of `bumped` falls outside
/// [`lo` x plain, plain]: 0 when every pixel's colour is within the
/// emboss range (a NaN packed to 0 falls below it).
fn outside_range(bumped: &Image, plain: &Image, lo: f64) -> f64 {
    let mut worst = 0.0f64;
    for (b, p) in bumped.as_bytes().chunks_exact(4).zip(plain.as_bytes().chunks_exact(4)) {
        for k in 0..3 {
            let (b, p) = (f64::from(b[k]), f64::from(p[k]));
            worst = worst.max(lo * p - b).max(b - p);
        }
    }
    worst
}

/// Pixels whose RGB differs from `plain` times `f` by more than one step.
fn pixels_changed(bumped: &Image, plain: &Image, f: f64) -> usize {
    bumped
        .as_bytes()
        .chunks_exact(4)
        .zip(plain.as_bytes().chunks_exact(4))
        .filter(|(b, p)| (0..3).any(|k| (f64::from(b[k]) - f64::from(p[k]) * f).abs() > 1.0))
        .count()
}

fn emboss_render(r: &Renderer, s: &Scene, base: &Texture, h: &HeightMap, p: Emboss, mode: FilterMode) -> Image {
    r.render(s, Material::bumped(base, BumpMaps::Emboss(h, p)), &RenderOptions::with_mode(mode)).unwrap()
}

/// The flat intensity `ambient + (1 - ambient) light.z`.
fn flat_intensity(p: &Emboss) -> f64 {
    p.ambient + (1.0 - p.ambient) * p.light[2]
}

fn bump_tiny_height_maps() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let base = bump_base();
    let p = Emboss::new(6.0, [0.3, -0.2, 0.9], 0.15).unwrap();
    // 1x1: every gradient is h - h = 0 under every wrap.
    let one = height_map(1, 1, |_, _| 30000);
    let mut worst = 0.0f64;
    for wrap in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
        let s = scenes::grazing_plane(64, 48, 30.0, 3.0, Wrap::both(wrap)).unwrap();
        for mode in bump_modes() {
            let plain = r.render(&s, &base, &RenderOptions::with_mode(mode)).unwrap();
            worst = worst.max(scaled_diff(&emboss_render(&r, &s, &base, &one, p, mode), &plain, flat_intensity(&p)));
        }
    }
    o.check("1x1 height map, every mode and wrap: against plain x flat intensity (1/255)", worst, 1.0);
    // 1xN and Nx1 ramps (4000 / 65535 per texel) on a quad of constant
    // colour with uv over [0, 1]: the one-texel axis has no gradient
    // (every row, or column, constant) and the interior matches the
    // analytic normal of the ramp in every mode (the LOD is below 0, so
    // every mode reads level 0).
    let colour = [200u8, 160, 120, 255];
    let mut flat = Texture::from_fn(32, 32, ColorEncoding::Linear, |_, _| colour).unwrap();
    flat.build_mips();
    let n = 8u32;
    let quad = scenes::textured_quad(32, 32, 1.0, flat.size(), Wrap::both(WrapMode::Clamp), [0.0, 0.0]).unwrap();
    let g = -8000.0 / 65535.0;
    let (mut spread, mut interior) = (0.0f64, 0.0f64);
    for (tall, map, want) in [
        (true, height_map(1, n, |_, y| (4000 * y) as u16), p.intensity([0.0, g])),
        (false, height_map(n, 1, |x, _| (4000 * x) as u16), p.intensity([g, 0.0])),
    ] {
        for mode in bump_modes() {
            let img = emboss_render(&r, &quad, &flat, &map, p, mode);
            for a in 0..32 {
                let line: Vec<u8> = (0..32).map(|b| if tall { img.pixel(b, a)[0] } else { img.pixel(a, b)[0] }).collect();
                let (lo, hi) = (line.iter().min().unwrap(), line.iter().max().unwrap());
                spread = spread.max(f64::from(hi - lo));
                // Taps one texel either side stay inside the ramp (and
                // EWA's support too) on lines 9..=22.
                if (9..=22).contains(&a) {
                    let expect = (f64::from(colour[0]) * want).round();
                    interior = interior.max((f64::from(line[0]) - expect).abs());
                }
            }
        }
    }
    o.check("1xN / Nx1 ramps, every mode: spread along the one-texel axis (1/255)", spread, 0.0);
    o.check("1xN / Nx1 ramps, every mode: interior against the analytic normal (1/255)", interior, 1.0);
    o.detail = format!("{} modes; 1x1 under repeat, clamp, mirror; 1x{n} and {n}x1 ramps with clamp", bump_modes().len());
    o
}

fn bump_constant_heights() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let (base, plane) = (bump_base(), bump_plane());
    let p = Emboss::new(5.0, [0.5, 0.4, 0.6], 0.2).unwrap();
    let maps = [
        ("0 (16-bit)", height_map(16, 16, |_, _| 0)),
        ("1 (16-bit)", height_map(16, 16, |_, _| 65535)),
        ("0 (8-bit)", { let mut m = HeightMap::from_unorm8(16, 16, &[0; 256]).unwrap(); m.build_mips(); m }),
        ("1 (8-bit)", { let mut m = HeightMap::from_unorm8(16, 16, &[255; 256]).unwrap(); m.build_mips(); m }),
    ];
    for (name, map) in &maps {
        let mut worst = 0.0f64;
        for mode in bump_modes() {
            let plain = r.render(&plane, &base, &RenderOptions::with_mode(mode)).unwrap();
            worst = worst.max(scaled_diff(&emboss_render(&r, &plane, &base, map, p, mode), &plain, flat_intensity(&p)));
        }
        o.check(format!("heights {name} everywhere, every mode: against plain x flat intensity (1/255)"), worst, 1.0);
    }
    o.detail = format!("flat intensity {:.4}; {} modes", flat_intensity(&p), bump_modes().len());
    o
}

/// Seeded 8-bit height noise (every texel a new height: the steepest
/// gradients a map has), with its chain.
fn noise_heights(w: u32, h: u32, seed: u64) -> HeightMap {
    let mut rng = Rng(seed);
    let data: Vec<u8> = (0..w * h).map(|_| rng.next_u64() as u8).collect();
    let mut m = HeightMap::from_unorm8(w, h, &data).unwrap();
    m.build_mips();
    m
}

fn bump_scale_extremes() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let (base, plane) = (bump_base(), bump_plane());
    let map = noise_heights(32, 32, 5);
    let light = [0.4, -0.3, 0.87];
    let flat = Emboss::new(0.0, light, 0.2).unwrap();
    let mut worst_flat = 0.0f64;
    let mut detail = vec![];
    for mode in bump_modes() {
        let plain = r.render(&plane, &base, &RenderOptions::with_mode(mode)).unwrap();
        worst_flat = worst_flat.max(scaled_diff(&emboss_render(&r, &plane, &base, &map, flat, mode), &plain, flat_intensity(&flat)));
    }
    o.check("scale 0 on height noise, every mode: against plain x flat intensity (1/255)", worst_flat, 1.0);
    let constant = height_map(8, 8, |_, _| 30000);
    let saturated: Vec<Image> = {
        let p = Emboss::new(1e6, light, 0.2).unwrap();
        bump_modes().into_iter().map(|mode| emboss_render(&r, &plane, &base, &map, p, mode)).collect()
    };
    for scale in [1e6, 1e30, f64::MAX] {
        let p = Emboss::new(scale, light, 0.2).unwrap();
        let (mut worst, mut worst_flat, mut vs_1e6) = (0.0f64, 0.0f64, 0.0f64);
        let mut changed = 0usize;
        for (k, mode) in bump_modes().into_iter().enumerate() {
            let plain = r.render(&plane, &base, &RenderOptions::with_mode(mode)).unwrap();
            let img = emboss_render(&r, &plane, &base, &map, p, mode);
            worst = worst.max(outside_range(&img, &plain, p.ambient));
            changed += image_diff(&img, &plain).0;
            worst_flat = worst_flat.max(scaled_diff(&emboss_render(&r, &plane, &base, &constant, p, mode), &plain, flat_intensity(&p)));
            if mode == FilterMode::Point {
                vs_1e6 = vs_1e6.max(max_diff(&img, &saturated[k]));
            }
        }
        o.check(format!("scale {scale:e}, every mode: colour outside [ambient x base, base] (1/255)"), worst, 1.0);
        o.check(format!("scale {scale:e} on a constant map: against plain x flat intensity (1/255)"), worst_flat, 1.0);
        if scale > 1e6 {
            // Point reads level-0 texels of an 8-bit map: a gradient is 0
            // or |g| >= 1/255, so at 1e6 the normal is already the slope
            // direction and larger scales change nothing. (Filtered
            // gradients can be arbitrarily small, so other modes still move.)
            o.check(format!("scale {scale:e} against scale 1e6 on height noise, point (1/255)"), vs_1e6, 1.0);
        }
        detail.push(format!("scale {scale:e}: {changed} of {} pixels differ from the plain render", bump_modes().len() * 64 * 48));
    }
    o.detail = detail.join("; ");
    o
}

fn bump_grazing_light() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let (base, plane) = (bump_base(), bump_plane());
    let map = noise_heights(32, 32, 6);
    let constant = height_map(8, 8, |_, _| 20000);
    let (mut worst, mut worst_flat) = (0.0f64, 0.0f64);
    for light in [[1.0, 0.0, 1e-6], [0.0, -1.0, 1e-6], [-0.7, 0.7, 1e-6]] {
        let p = Emboss::new(4.0, light, 0.25).unwrap();
        for mode in bump_modes() {
            let plain = r.render(&plane, &base, &RenderOptions::with_mode(mode)).unwrap();
            worst = worst.max(outside_range(&emboss_render(&r, &plane, &base, &map, p, mode), &plain, p.ambient));
            worst_flat = worst_flat.max(scaled_diff(&emboss_render(&r, &plane, &base, &constant, p, mode), &plain, flat_intensity(&p)));
        }
    }
    o.check("light.z = 1e-6 on height noise, every mode: colour outside [ambient x base, base] (1/255)", worst, 1.0);
    o.check("light.z = 1e-6 on a constant map: against plain x (ambient + (1 - ambient) light.z) (1/255)", worst_flat, 1.0);
    o.detail = "lights (1, 0, 1e-6), (0, -1, 1e-6), (-0.7, 0.7, 1e-6), normalised on construction".into();
    o
}

/// The plane with environment coordinates `st = uv / 2 + 1/8`.
fn embm_plane() -> (Scene, Scene) {
    let plane = bump_plane();
    let st = |uv: [f64; 2]| [uv[0] * 0.5 + 0.125, uv[1] * 0.5 + 0.125];
    let env: Vec<_> = plane.triangles().iter().map(|t| t.map(|v| st(v.uv))).collect();
    (plane.clone().with_env_coords(env).unwrap(), plane)
}

/// `plane` with uv replaced by its environment coordinates plus `shift`.
fn st_plus(plane: &Scene, shift: [f64; 2]) -> Scene {
    let tris = plane
        .triangles()
        .iter()
        .map(|t| t.map(|v| Vertex { uv: [v.uv[0] * 0.5 + 0.125 + shift[0], v.uv[1] * 0.5 + 0.125 + shift[1]], ..v }))
        .collect();
    Scene::new("st", plane.width(), plane.height(), plane.wrap(), plane.clear(), tris).unwrap()
}

fn embm_dudv_at_the_ends() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let (scene, plane) = embm_plane();
    let base = bump_base();
    // Opaque noise (EMBM keeps the base's alpha).
    let env = {
        let mut rng = Rng(12);
        let bytes: Vec<u8> = (0..64 * 32).flat_map(|_| [rng.next_u64() as u8, rng.next_u64() as u8, rng.next_u64() as u8, 255]).collect();
        let mut t = Texture::from_rgba8(64, 32, &bytes, ColorEncoding::Linear).unwrap();
        t.build_mips();
        t
    };
    let m = [[0.25, 0.125], [-0.0625, 0.375]];
    let p = Embm::new(m, 1.0, None).unwrap();
    let (mut worst, mut differing, mut one_step) = (0.0f64, 0usize, 0usize);
    let mut renders = 0;
    for (bits, lo, lo0, hi) in [(8u32, 1u16, 0u16, 255u16), (16, 1, 0, 65535)] {
        // -1 stored as 1 and as 0 (read as 1), +1 as the largest value.
        for (du, dv, qu, qv) in [(-1.0, -1.0, lo, lo0), (1.0, -1.0, hi, lo), (-1.0, 1.0, lo0, hi), (1.0, 1.0, hi, hi)] {
            let map = dudv_map(8, 8, bits, |_, _| [qu, qv, 0]);
            let want_scene = st_plus(&plane, [m[0][0] * du + m[0][1] * dv, m[1][0] * du + m[1][1] * dv]);
            for mode in bump_modes() {
                let opts = RenderOptions::with_mode(mode);
                let got = r.render(&scene, Material::bumped(&base, BumpMaps::Embm(&map, &env, p)), &opts).unwrap();
                let want = r.render(&want_scene, &env, &opts).unwrap();
                let (n, d) = image_diff(&got, &want);
                worst = worst.max(f64::from(d));
                one_step = one_step.max(n);
                differing = differing.max(pixels_changed(&got, &want, 1.0));
                renders += 1;
            }
        }
    }
    o.check("du, dv = +-1 (8 and 16 bit), every mode: against env at (s, t) + matrix columns (1/255)", worst, 1.0);
    o.check(format!("pixels off by more than one step in the worst render (of {})", 64 * 48), differing as f64, 0.0);
    o.detail = format!(
        "{renders} renders; matrix {m:?}, reflect 1; up to {one_step} pixels of a render one step off (the stage's f32 blend rounds where the plain path does not)"
    );
    o
}

/// The f32 spacing at `x` (its ulp).
fn ulp32(x: f64) -> f64 {
    let x = x.abs() as f32;
    f64::from(f32::from_bits(x.to_bits() + 1) - x)
}

fn embm_matrix_far() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let mut env = index_texture();
    env.build_mips();
    let black = {
        let mut t = Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [0, 0, 0, 255]).unwrap();
        t.build_mips();
        t
    };
    // (s, t) = uv, one texel of the 256x256 index map per pixel, so a
    // point-sampled pixel names the texel its (s', t') fell in.
    let (w, h) = (64u32, 48u32);
    let quad = scenes::textured_quad(w, h, 1.0, env.size(), Wrap::both(WrapMode::Repeat), [0.3, 0.6]).unwrap();
    let st: Vec<_> = quad.triangles().iter().map(|t| t.map(|v| v.uv)).collect();
    let scene = quad.clone().with_env_coords(st).unwrap();
    let ones = dudv_map(4, 4, 16, |_, _| [65535, 65535, 0]);
    let m0 = [[0.25, 0.125], [0.0, 0.375]];
    let render = |m: [[f64; 2]; 2], mode: FilterMode| {
        let p = Embm::new(m, 1.0, None).unwrap();
        r.render(&scene, Material::bumped(&black, BumpMaps::Embm(&ones, &env, p)), &RenderOptions::with_mode(mode)).unwrap()
    };
    let reduced = render(m0, FilterMode::Point);
    let n = f64::from(INDEX_SIDE);
    let mut detail = vec![];
    for k in [1e1, 1e3, 1e4, 1e5, 1e6, 1e7] {
        // du = dv = 1: s' = s + m00 + m01 + k, k whole periods.
        let far = render([[m0[0][0] + k, m0[0][1]], [m0[1][0], m0[1][1] + k]], FilterMode::Point);
        let mut err = 0.0f64;
        for (a, b) in far.as_bytes().chunks_exact(4).zip(reduced.as_bytes().chunks_exact(4)) {
            for c in 0..2 {
                let d = (f64::from(a[c]) - f64::from(b[c])).rem_euclid(n);
                err = err.max(d.min(n - d));
            }
        }
        // s' = s + m d rounds to f32 at |s'| ~ k: half an ulp of k
        // periods, in texels, plus the texel the point sample may cross into.
        let bound = 0.5 * ulp32(k + 2.0) * n + 1.0;
        o.check(format!("matrix + {k:e} periods, point: texel error vs the reduced matrix (texels)"), err, bound);
        let mut modes_diff = 0u8;
        if k <= 1e3 {
            for mode in bump_modes() {
                modes_diff = modes_diff.max(image_diff(&render([[m0[0][0] + k, m0[0][1]], [m0[1][0], m0[1][1] + k]], mode), &render(m0, mode)).1);
            }
        }
        detail.push(format!("{k:e}: {err} texels{}", if k <= 1e3 { format!(" (every mode: max diff {modes_diff})") } else { String::new() }));
    }
    o.detail = format!(
        "LIMIT: s' is f32 after rebasing (s in [0, 1) + the matrix offset), so its error is half an f32 ulp of |m d| periods: \
         1 texel of a 256 map near 1e4 periods, the whole period at 1e7; {}",
        detail.join(", ")
    );
    o
}

fn bump_sixteen_bit_maps() -> Outcome {
    let mut o = Outcome::default();
    let r = Renderer::new(2).unwrap();
    let colour = [200u8, 200, 200, 255];
    let mut flat = Texture::from_fn(32, 32, ColorEncoding::Linear, |_, _| colour).unwrap();
    flat.build_mips();
    let quad = scenes::textured_quad(32, 32, 1.0, flat.size(), Wrap::both(WrapMode::Clamp), [0.0, 0.0]).unwrap();
    // A 16-bit ramp of 40 / 65535 per texel (a sixth of an 8-bit step): the
    // 8-bit rounding of it is a staircase whose gradients are 0 or 1 / 255.
    let h16 = |x: u32| 20000 + 40 * x as u16;
    let wide = height_map(32, 32, |x, _| h16(x));
    let rounded = {
        let data: Vec<u8> = (0..32 * 32).map(|i| (f64::from(h16(i % 32)) / 257.0).round() as u8).collect();
        let mut m = HeightMap::from_unorm8(32, 32, &data).unwrap();
        m.build_mips();
        m
    };
    let p = Emboss::new(300.0, [0.6, 0.0, 0.8], 0.1).unwrap();
    let expect = (f64::from(colour[0]) * p.intensity([-80.0 / 65535.0, 0.0])).round();
    let (mut worst16, mut worst8) = (0.0f64, 0.0f64);
    for mode in bump_modes() {
        let a = emboss_render(&r, &quad, &flat, &wide, p, mode);
        let b = emboss_render(&r, &quad, &flat, &rounded, p, mode);
        for y in 0..32 {
            for x in 9..=22 {
                worst16 = worst16.max((f64::from(a.pixel(x, y)[0]) - expect).abs());
                worst8 = worst8.max((f64::from(b.pixel(x, y)[0]) - expect).abs());
            }
        }
    }
    o.check("16-bit height ramp (40/65535 per texel), every mode: against its analytic normal (1/255)", worst16, 1.0);
    // A 16-bit du of 26 / 32767 (8-bit rounds it to 0) times a matrix
    // entry that makes it a quarter period: the lookup moves 64 texels.
    let mut env = index_texture();
    env.build_mips();
    let black = Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [0, 0, 0, 255]).unwrap();
    let eq = scenes::textured_quad(64, 48, 1.0, env.size(), Wrap::both(WrapMode::Repeat), [0.0, 0.0]).unwrap();
    let st: Vec<_> = eq.triangles().iter().map(|t| t.map(|v| v.uv)).collect();
    let scene = eq.clone().with_env_coords(st).unwrap();
    let small = dudv_map(4, 4, 16, |_, _| [32768 + 26, 32768, 0]);
    let p = Embm::new([[0.25 * 32767.0 / 26.0, 0.0], [0.0, 0.0]], 1.0, None).unwrap();
    let img = r.render(&scene, Material::bumped(&black, BumpMaps::Embm(&small, &env, p)), &RenderOptions::with_mode(FilterMode::Point)).unwrap();
    let mut wrong = 0usize;
    for y in 0..48 {
        for x in 0..64 {
            let px = img.pixel(x, y);
            wrong += usize::from(px[0] != ((x + 64) % 256) as u8 || px[1] != y as u8);
        }
    }
    o.check("16-bit du = 26/32767 x matrix = a quarter period: pixels not shifted exactly 64 texels", wrong as f64, 0.0);
    o.detail = format!("the 8-bit rounding of the height ramp is off by up to {worst8} / 255 (its gradients are 0 or 1/255)");
    o
}
