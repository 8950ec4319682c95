//! The effects the gallery (`examples/gallery.rs`) shows, asserted on small
//! renders of the same scenes: each artifact is present in the broken mode
//! and absent (or much weaker) in its fix.

use texrast::gallery::{magnified_quad, perspective_quad, tiled_floor, tilted_square};
use texrast::scenes::{checker, grazing_plane, grid_texture, textured_quad};
use texrast::{
    FilterMode, Image, Interpolation, LodGranularity, LodModel, RenderOptions, Renderer, Scene, Texture,
    TextureSize, Wrap, WrapMode,
};

fn render(scene: &Scene, texture: &Texture, opts: RenderOptions) -> Image {
    Renderer::new(1).unwrap().render(scene, texture, &opts).unwrap()
}

fn mode(name: &str) -> RenderOptions {
    RenderOptions::with_mode(name.parse().unwrap())
}

fn with_mips(mut t: Texture) -> Texture {
    t.build_mips();
    t
}

/// Mean of (r + g + b) / 3 per pixel, 0..=255.
fn luma(img: &Image, x: u32, y: u32) -> f64 {
    let p = img.pixel(x, y);
    (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0
}

/// The largest per-channel difference between two images of equal size.
fn max_diff(a: &Image, b: &Image) -> u8 {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    a.as_bytes().iter().zip(b.as_bytes()).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

/// The fraction of pixels whose luma differs by more than `threshold`.
fn fraction_differing(a: &Image, b: &Image, threshold: f64) -> f64 {
    let mut n = 0usize;
    for y in 0..a.height() {
        for x in 0..a.width() {
            if (luma(a, x, y) - luma(b, x, y)).abs() > threshold {
                n += 1;
            }
        }
    }
    n as f64 / f64::from(a.width() * a.height())
}

/// Mean absolute luma difference between horizontal and vertical
/// neighbours over rows `rows` (a local-contrast / sharpness measure).
fn mean_abs_gradient(img: &Image, rows: std::ops::Range<u32>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for y in rows {
        for x in 0..img.width() - 1 {
            sum += (luma(img, x + 1, y) - luma(img, x, y)).abs();
            sum += (luma(img, x, y + 1) - luma(img, x, y)).abs();
            n += 2;
        }
    }
    sum / n as f64
}

/// Standard deviation of luma over rows `rows`.
fn luma_std(img: &Image, rows: std::ops::Range<u32>) -> f64 {
    let v: Vec<f64> = rows.flat_map(|y| (0..img.width()).map(move |x| (x, y))).map(|(x, y)| luma(img, x, y)).collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

fn distinct_colours(img: &Image) -> usize {
    let mut v: Vec<&[u8]> = img.as_bytes().chunks_exact(4).collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}

#[test]
fn affine_uv_bends_a_perspective_quad_but_matches_perspective_when_w_is_one() {
    let tex = with_mips(checker(64, 64, 8).unwrap());
    let affine = |o: RenderOptions| RenderOptions { interp: Interpolation::Affine, ..o };
    let scene = perspective_quad(160, 120, 2.0).unwrap();
    let p = render(&scene, &tex, mode("bilinear"));
    let a = render(&scene, &tex, affine(mode("bilinear")));
    let f = fraction_differing(&p, &a, 100.0);
    assert!(f > 0.10, "only {f} of the pixels flip between black and white");
    // Screen-aligned (w = 1 everywhere): affine is exact.
    let size = TextureSize::new(64, 64).unwrap();
    let flat = textured_quad(96, 64, 0.7, size, Wrap::both(WrapMode::Repeat), [0.1, 0.3]).unwrap();
    for m in ["bilinear", "trilinear"] {
        let d = max_diff(&render(&flat, &tex, mode(m)), &render(&flat, &tex, affine(mode(m))));
        assert!(d <= 1, "{m}: affine differs by {d} on a screen-aligned quad");
    }
}

#[test]
fn point_magnification_is_blocky_where_bilinear_is_smooth() {
    let tex = grid_texture(64, 64).unwrap();
    // 96 x 96 pixels at 1/8 texel per pixel: about 12 x 12 texels on screen.
    let scene = magnified_quad(96, 96, 0.125, 64, 20.0).unwrap();
    let point = render(&scene, &tex, mode("point"));
    let bilinear = render(&scene, &tex, mode("bilinear"));
    let (np, nb) = (distinct_colours(&point), distinct_colours(&bilinear));
    // Point shows only the texels it covers (about 144 in the rotated square
    // plus the ones the corners cut); bilinear blends between them.
    assert!(np <= 250, "point shows {np} colours");
    assert!(nb > 8 * np, "bilinear {nb} colours vs point {np}");
    let same = |img: &Image| {
        let mut n = 0;
        for y in 0..96 {
            for x in 0..95 {
                n += usize::from(img.pixel(x, y) == img.pixel(x + 1, y));
            }
        }
        n as f64 / (96.0 * 95.0)
    };
    assert!(same(&point) > 0.8 && same(&bilinear) < 0.5, "{} {}", same(&point), same(&bilinear));
}

#[test]
fn bilinear_aliases_near_the_horizon_where_trilinear_averages() {
    let tex = with_mips(checker(256, 256, 32).unwrap());
    let scene = tiled_floor(160, 120, 1, 4, 25.0, 0.25).unwrap();
    // The horizon is at row ~32; rows 33..45 are far away and minified.
    let far = 33..45;
    let b = luma_std(&render(&scene, &tex, mode("bilinear")), far.clone());
    let t = luma_std(&render(&scene, &tex, mode("trilinear")), far);
    assert!(b > 3.0 * t, "bilinear std {b} vs trilinear {t}");
}

#[test]
fn mip_bilinear_agrees_with_trilinear_at_whole_lods_and_jumps_halfway() {
    // Banding's cause: mip_bilinear reads the nearest level, so it matches
    // trilinear where the LOD is a whole number and is furthest from it
    // halfway between levels, where it switches level abruptly (a seam on
    // a floor whose LOD varies smoothly).
    let tex = with_mips(grid_texture(256, 256).unwrap());
    let diff = |texels_per_pixel: f64| {
        let s = magnified_quad(96, 96, texels_per_pixel, 256, 0.0).unwrap();
        let (a, b) = (render(&s, &tex, mode("mip_bilinear")), render(&s, &tex, mode("trilinear")));
        let sum: u64 = a.as_bytes().iter().zip(b.as_bytes()).map(|(x, y)| u64::from(x.abs_diff(*y))).sum();
        sum as f64 / (96.0 * 96.0 * 4.0)
    };
    for lod in [1.0f64, 2.0] {
        let d = diff(lod.exp2());
        assert!(d < 0.5, "lod {lod}: mean difference {d}");
    }
    let (below, above) = (diff(1.49f64.exp2()), diff(1.51f64.exp2()));
    assert!(below > 5.0 && above > 5.0, "halfway: mean differences {below} and {above}");
}

#[test]
fn one_lod_per_triangle_cracks_thin_triangles_but_not_a_flat_quad() {
    let tex = with_mips(grid_texture(256, 256).unwrap());
    let tri = |o: RenderOptions| RenderOptions { granularity: LodGranularity::Triangle, ..o };
    let floor = tiled_floor(160, 120, 100, 8, 10.0, 0.5).unwrap();
    let by_pixel = render(&floor, &tex, mode("trilinear"));
    let by_triangle = render(&floor, &tex, tri(mode("trilinear")));
    let f = fraction_differing(&by_pixel, &by_triangle, 8.0);
    assert!(f > 0.05, "only {f} of the pixels change with one LOD per triangle");
    // Constant derivatives (screen-aligned, minified): one LOD is exact.
    let flat = magnified_quad(64, 64, 2.5, 256, 20.0).unwrap();
    let d = max_diff(&render(&flat, &tex, mode("trilinear")), &render(&flat, &tex, tri(mode("trilinear"))));
    assert!(d <= 1, "triangle LOD differs by {d} on a flat quad");
}

#[test]
fn sharp_lod_keeps_more_contrast_than_blur_lockheed_and_exact_on_an_oblique_plane() {
    let tex = with_mips(checker(256, 256, 32).unwrap());
    let scene = grazing_plane(128, 96, 15.0, 1.5, Wrap::both(WrapMode::Repeat)).unwrap();
    let g = |m: LodModel| {
        let img = render(&scene, &tex, RenderOptions { lod_model: m, ..mode("trilinear") });
        mean_abs_gradient(&img, 0..95)
    };
    let [blur, sharp, lockheed, exact] = LodModel::all().map(g);
    assert!(sharp > 1.2 * blur, "sharp {sharp} vs blur {blur}");
    assert!(sharp > 1.2 * lockheed, "sharp {sharp} vs lockheed {lockheed}");
    // Exact takes the largest singular value, >= the blur and lockheed norms.
    assert!(exact <= blur * 1.01 && exact <= lockheed * 1.01, "exact {exact} blur {blur} lockheed {lockheed}");
}

#[test]
fn every_filter_renders_the_filters_floor() {
    let mut tex = grid_texture(64, 64).unwrap();
    tex.build_mips();
    let scene = tiled_floor(64, 48, 1, 4, 25.0, 0.45).unwrap();
    for m in FilterMode::all() {
        let img = render(&scene, &tex, RenderOptions::with_mode(m));
        // The bottom row is floor, not the clear colour.
        assert_ne!(img.pixel(32, 47), [13, 13, 51, 255], "{m}");
    }
}

/// Of the partly covered pixels (neither 0 nor 255 red), the share at a
/// quarter or three quarters of coverage.
fn odd_quarters(img: &Image) -> f64 {
    let partial: Vec<u8> = img.as_bytes().chunks(4).map(|p| p[0]).filter(|&r| r != 0 && r != 255).collect();
    partial.iter().filter(|&&r| r == 64 || r == 191).count() as f64 / partial.len().max(1) as f64
}

#[test]
fn a_rotated_grid_has_more_coverage_levels_than_an_ordered_one_on_near_horizontal_edges() {
    let scene = tilted_square(120, 90).unwrap();
    let white = with_mips(Texture::from_fn(4, 4, texrast::ColorEncoding::Linear, |_, _| [255; 4]).unwrap());
    let aa = |name: &str| RenderOptions { aa: name.parse().unwrap(), ..mode("bilinear") };
    // The ordered grid's samples share two rows and two columns, so a
    // near-horizontal edge crosses them in pairs: 2 of 4 covered, rarely 1
    // or 3; the rotated grid has four rows and columns: 1, 2 or 3 alike.
    let ordered = odd_quarters(&render(&scene, &white, aa("ssaa2x2")));
    let rotated = odd_quarters(&render(&scene, &white, aa("rgss4")));
    assert!(ordered < 0.2 && rotated > 0.4, "ordered {ordered:.2}, rotated {rotated:.2}");
    let none = render(&scene, &white, mode("bilinear"));
    assert!(none.as_bytes().chunks(4).all(|p| p[0] == 0 || p[0] == 255), "no AA: a staircase of black and white");
}
