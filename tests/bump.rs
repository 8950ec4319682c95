//! Bump mapping (docs/scene-format.md, "Bump mapping"): emboss and EMBM
//! through every filter, anti-aliasing method, instruction set and thread
//! count, checked against the formulas on scenes where they are known.

use texrast::scenes::{checker, grazing_plane, textured_quad};
use texrast::{
    AaMode, BumpMaps, DudvMap, Embm, Emboss, FilterMode, HeightMap, Image, InstructionSet, Material, MaxAnisotropy,
    RenderOptions, Renderer, Scene, Texture, Wrap, WrapMode, Luminance,
};

fn modes() -> [FilterMode; 8] {
    [
    FilterMode::Point,
    FilterMode::Bilinear,
    FilterMode::MipPoint,
    FilterMode::MipBilinear,
    FilterMode::MipLinear,
    FilterMode::Trilinear,
    FilterMode::Aniso(MaxAnisotropy::new(16).unwrap()),
    FilterMode::Ewa,
    ]
}

fn with_mips(mut t: Texture) -> Texture {
    t.build_mips();
    t
}

fn constant_height(w: u32, h: u32, value: u16) -> HeightMap {
    let mut m = HeightMap::from_unorm16(w, h, &vec![value; (w * h) as usize]).unwrap();
    m.build_mips();
    m
}

/// A height map of bumps: a checker of `cells` cells, heights 0.2 and 0.8.
fn bumpy_height(w: u32, h: u32, cells: u32) -> HeightMap {
    let data: Vec<u16> = (0..h)
        .flat_map(|y| (0..w).map(move |x| if ((x * cells / w) + (y * cells / h)).is_multiple_of(2) { 13107 } else { 52428 }))
        .collect();
    let mut m = HeightMap::from_unorm16(w, h, &data).unwrap();
    m.build_mips();
    m
}

fn dudv(w: u32, h: u32, f: impl Fn(u32, u32) -> [u16; 3]) -> DudvMap {
    let texels: Vec<[u16; 3]> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
    let mut m = DudvMap::from_channels(w, h, 8, &texels, true).unwrap();
    m.build_mips();
    m
}

/// The scene with environment coordinates `st = uv * 0.5 + 0.1`.
fn with_env(scene: &Scene) -> Scene {
    let st = scene.triangles().iter().map(|t| t.map(|v| [v.uv[0] * 0.5 + 0.1, v.uv[1] * 0.5 + 0.1])).collect();
    scene.clone().with_env_coords(st).unwrap()
}

fn render(r: &Renderer, scene: &Scene, m: Material<'_>, opts: &RenderOptions) -> Image {
    r.render(scene, m, opts).unwrap()
}

fn max_diff(a: &Image, b: &Image) -> u8 {
    a.as_bytes().iter().zip(b.as_bytes()).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

/// The image `plain` with RGB times `f`, rounded.
fn scaled(plain: &Image, f: f64) -> Vec<u8> {
    plain
        .as_bytes()
        .chunks_exact(4)
        .flat_map(|p| {
            let s = |c: u8| (c as f64 / 255.0 * f * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8;
            [s(p[0]), s(p[1]), s(p[2]), p[3]]
        })
        .collect()
}

fn assert_within(got: &[u8], want: &[u8], step: u8, what: &str) {
    let worst = got.iter().zip(want).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
    assert!(worst <= step, "{what}: off by {worst}");
}

#[test]
fn constant_height_renders_the_plain_scene_times_the_flat_intensity() {
    let r = Renderer::new(2).unwrap();
    let scene = grazing_plane(96, 64, 20.0, 4.0, Wrap::both(WrapMode::Repeat)).unwrap();
    let base = with_mips(checker(64, 64, 8).unwrap());
    let height = constant_height(32, 16, 40000);
    let p = Emboss::new(3.0, [0.4, -0.3, 0.6], 0.15).unwrap();
    let flat = p.ambient + (1.0 - p.ambient) * p.light[2];
    for mode in modes() {
        for aa in [AaMode::None, AaMode::Msaa4, AaMode::Ssaa2x2, AaMode::Edge, AaMode::Accum(3)] {
            let opts = RenderOptions { aa, ..RenderOptions::with_mode(mode) };
            let plain = render(&r, &scene, (&base).into(), &opts);
            let bumped = render(&r, &scene, Material::bumped(&base, BumpMaps::Emboss(&height, p)), &opts);
            // One rounding more than the plain image's for a single sample;
            // a resolve may round its mean once more.
            let step = if aa == AaMode::None { 0 } else { 1 };
            assert_within(bumped.as_bytes(), &scaled(&plain, flat), step, &format!("{mode} {aa}"));
        }
    }
}

#[test]
fn linear_height_ramp_gives_the_analytic_normal() {
    let r = Renderer::new(1).unwrap();
    let (w, h) = (48u32, 32u32);
    let base = with_mips(Texture::from_fn(w, h, texrast::ColorEncoding::Linear, |_, _| [200, 160, 120, 255]).unwrap());
    let scene = textured_quad(w, h, 1.0, base.size(), Wrap::both(WrapMode::Clamp), [0.0, 0.0]).unwrap();
    // h = 900 x / 65535 and 300 y / 65535 (x, y in texels): the central
    // differences are -1800 / 65535 and -600 / 65535 on interior texels.
    let data: Vec<u16> = (0..h).flat_map(|y| (0..w).map(move |x| (900 * x + 300 * y) as u16)).collect();
    let mut height = HeightMap::from_unorm16(w, h, &data).unwrap();
    height.build_mips();
    let p = Emboss::new(20.0, [0.3, 0.5, 0.8], 0.1).unwrap();
    let want = p.intensity([-1800.0 / 65535.0, -600.0 / 65535.0]);
    for mode in [FilterMode::Point, FilterMode::Bilinear, FilterMode::Trilinear] {
        let img = render(&r, &scene, Material::bumped(&base, BumpMaps::Emboss(&height, p)), &RenderOptions::with_mode(mode));
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let px = img.pixel(x, y);
                let expect = (200.0 / 255.0 * want * 255.0 + 0.5).floor() as i32;
                assert!((px[0] as i32 - expect).abs() <= 1, "{mode} ({x}, {y}): {} vs {expect}", px[0]);
            }
        }
    }
}

#[test]
fn gradients_at_the_border_follow_the_wrap_mode() {
    let r = Renderer::new(1).unwrap();
    let (w, h) = (16u32, 8u32);
    let base = with_mips(Texture::from_fn(w, h, texrast::ColorEncoding::Linear, |_, _| [255, 255, 255, 255]).unwrap());
    // Heights rise along x: at the last column, repeat's next texel is
    // column 0 (height 0); clamp and mirror read the last column again.
    let data: Vec<u16> = (0..h).flat_map(|_| (0..w).map(|x| (x * 4000) as u16)).collect();
    let mut height = HeightMap::from_unorm16(w, h, &data).unwrap();
    height.build_mips();
    let p = Emboss::new(10.0, [0.6, 0.0, 0.8], 0.0).unwrap();
    let unit = 4000.0 / 65535.0;
    let cases = [
        (WrapMode::Clamp, p.intensity([14.0 * unit - 15.0 * unit, 0.0])),
        (WrapMode::Repeat, p.intensity([14.0 * unit, 0.0])),
        (WrapMode::Mirror, p.intensity([14.0 * unit - 15.0 * unit, 0.0])),
    ];
    for (wrap, want) in cases {
        let scene = textured_quad(w, h, 1.0, base.size(), Wrap::both(wrap), [0.0, 0.0]).unwrap();
        let img = render(&r, &scene, Material::bumped(&base, BumpMaps::Emboss(&height, p)), &RenderOptions::with_mode(FilterMode::Point));
        let got = img.pixel(w - 1, 3)[0] as f64 / 255.0;
        assert!((got - want).abs() <= 0.6 / 255.0, "{wrap}: {got} vs {want}");
    }
}

#[test]
fn mip_gradients_fade_where_level0_gradients_sparkle() {
    // Far away, a fine bump checker: level-0 slopes alias into bright and
    // dark pixels; trilinear reads the averaged levels, whose slopes fade.
    let r = Renderer::new(2).unwrap();
    let scene = grazing_plane(128, 96, 12.0, 24.0, Wrap::both(WrapMode::Repeat)).unwrap();
    let base = with_mips(Texture::from_fn(8, 8, texrast::ColorEncoding::Linear, |_, _| [255, 255, 255, 255]).unwrap());
    let height = bumpy_height(64, 64, 32);
    let p = Emboss::new(4.0, [0.5, -0.5, 0.7], 0.1).unwrap();
    let spread = |mode| {
        let img = render(&r, &scene, Material::bumped(&base, BumpMaps::Emboss(&height, p)), &RenderOptions::with_mode(mode));
        let top: Vec<f64> = (0..128).flat_map(|x| (2..20).map(move |y| (x, y))).map(|(x, y)| img.pixel(x, y)[0] as f64).collect();
        let mean = top.iter().sum::<f64>() / top.len() as f64;
        (top.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / top.len() as f64).sqrt()
    };
    let (sparkle, faded) = (spread(FilterMode::Bilinear), spread(FilterMode::Trilinear));
    assert!(faded < 0.5 * sparkle, "trilinear spread {faded} vs bilinear {sparkle}");
}

#[test]
fn zero_dudv_gives_the_unperturbed_environment_lookup() {
    let r = Renderer::new(2).unwrap();
    let plane = grazing_plane(96, 64, 35.0, 3.0, Wrap::both(WrapMode::Repeat)).unwrap();
    let scene = with_env(&plane);
    let base = with_mips(checker(32, 32, 4).unwrap());
    let env = with_mips(Texture::from_fn(64, 32, texrast::ColorEncoding::Linear, |x, y| [(x * 4) as u8, (y * 8) as u8, 90, 255]).unwrap());
    let zero = dudv(16, 16, |_, _| [128, 128, 255]);
    let p = Embm::new([[0.3, 0.1], [-0.2, 0.4]], 0.6, None).unwrap();
    // The environment seen through (s, t) as uv.
    let st_as_uv = {
        let tris = plane
            .triangles()
            .iter()
            .map(|t| t.map(|v| texrast::Vertex { uv: [v.uv[0] * 0.5 + 0.1, v.uv[1] * 0.5 + 0.1], ..v }))
            .collect();
        Scene::new("st", plane.width(), plane.height(), plane.wrap(), plane.clear(), tris).unwrap()
    };
    for mode in modes() {
        let opts = RenderOptions::with_mode(mode);
        let got = render(&r, &scene, Material::bumped(&base, BumpMaps::Embm(&zero, &env, p)), &opts);
        let b = render(&r, &plane, (&base).into(), &opts);
        let e = render(&r, &st_as_uv, (&env).into(), &opts);
        let want: Vec<u8> = b
            .as_bytes()
            .chunks_exact(4)
            .zip(e.as_bytes().chunks_exact(4))
            .flat_map(|(b, e)| {
                let mix = |k: usize| ((b[k] as f64 * 0.4 + e[k] as f64 * 0.6) + 0.5).floor() as u8;
                [mix(0), mix(1), mix(2), b[3]]
            })
            .collect();
        // The environment rounds once more in the reference image.
        assert_within(got.as_bytes(), &want, 1, &format!("{mode}"));
    }
}

#[test]
fn dudv_moves_the_environment_lookup_by_the_matrix() {
    let r = Renderer::new(1).unwrap();
    let (w, h) = (32u32, 32u32);
    let base = with_mips(Texture::from_fn(4, 4, texrast::ColorEncoding::Linear, |_, _| [0, 0, 0, 255]).unwrap());
    let env = with_mips(Texture::from_fn(32, 4, texrast::ColorEncoding::Linear, |x, _| [(x * 8) as u8, 0, 0, 255]).unwrap());
    // (s, t) = uv, s from 0 to 1 across the image, an environment ramp
    // along s, du = +1 everywhere: the lookup moves by m00 = 0.25 of the
    // map (8 texels) to the right.
    let plane = textured_quad(w, h, 1.0, env.size(), Wrap::both(WrapMode::Repeat), [0.0, 0.0]).unwrap();
    let st: Vec<_> = plane.triangles().iter().map(|t| t.map(|v| v.uv)).collect();
    let scene = plane.clone().with_env_coords(st).unwrap();
    let right = dudv(4, 4, |_, _| [255, 128, 255]);
    let p = Embm::new([[0.25, 0.0], [0.0, 0.0]], 1.0, None).unwrap();
    let img = render(&r, &scene, Material::bumped(&base, BumpMaps::Embm(&right, &env, p)), &RenderOptions::with_mode(FilterMode::Point));
    for x in 0..w {
        let want = (((x + 8) % 32) * 8) as u8;
        assert_eq!(img.pixel(x, 5)[0], want, "column {x}");
    }
}

#[test]
fn luminance_scales_the_reflection() {
    let r = Renderer::new(1).unwrap();
    let base = with_mips(Texture::from_fn(4, 4, texrast::ColorEncoding::Linear, |_, _| [0, 0, 0, 255]).unwrap());
    let plane = textured_quad(16, 16, 1.0, base.size(), Wrap::both(WrapMode::Repeat), [0.0, 0.0]).unwrap();
    let scene = with_env(&plane);
    let env = with_mips(Texture::from_fn(4, 4, texrast::ColorEncoding::Linear, |_, _| [200, 200, 200, 255]).unwrap());
    // L = 102 / 255 = 0.4; factor clamp(0.4 * 2 - 0.3) = 0.5.
    let map = dudv(4, 4, |_, _| [128, 128, 102]);
    let p = Embm::new([[0.0; 2]; 2], 1.0, Some([2.0, -0.3])).unwrap();
    let img = render(&r, &scene, Material::bumped(&base, BumpMaps::Embm(&map, &env, p)), &RenderOptions::with_mode(FilterMode::Bilinear));
    assert_eq!(img.pixel(7, 7)[0], 100);
}

#[test]
fn eight_bit_luminance_in_the_du_dv_texel_renders_as_a_sixteen_bit_map_of_its_own() {
    let r = Renderer::new(1).unwrap();
    let scene = with_env(&grazing_plane(80, 60, 25.0, 5.0, Wrap::both(WrapMode::Repeat)).unwrap());
    let base = with_mips(checker(64, 64, 8).unwrap());
    let env = with_mips(checker(32, 16, 4).unwrap());
    let q = |x: u32, y: u32| [(x * 16) as u16, (y * 16) as u16, ((x + 2 * y) * 5) as u16];
    let eight = dudv(16, 16, q);
    // The same values at 16 bits (q * 257 is q / 255 exactly).
    let wide: Vec<[u16; 3]> = (0..16).flat_map(|y| (0..16).map(move |x| q(x, y).map(|c| c * 257))).collect();
    let mut sixteen = DudvMap::from_channels(16, 16, 16, &wide, true).unwrap();
    sixteen.build_mips();
    assert!(matches!(eight.luminance(), Some(Luminance::Third)));
    assert!(matches!(sixteen.luminance(), Some(Luminance::Own(_))));
    let p = Embm::new([[0.05, 0.0], [0.0, 0.05]], 0.5, Some([1.5, -0.2])).unwrap();
    for mode in modes() {
        let opts = RenderOptions::with_mode(mode);
        let a = render(&r, &scene, Material::bumped(&base, BumpMaps::Embm(&eight, &env, p)), &opts);
        let b = render(&r, &scene, Material::bumped(&base, BumpMaps::Embm(&sixteen, &env, p)), &opts);
        // Level 0 holds the same values (to the last bit of their f32
        // decode); the mip chains round their box averages to 8 and to 16
        // bits. The reflection is rounded to 8 bits before the blend, so a
        // last-bit difference in (s', t') can move it a step and the
        // blend's rounding another: 2 steps. A nearest-texel lookup jumps
        // a whole texel where that moves (s', t') across a texel boundary,
        // so those modes may differ in a few pixels.
        let step = 2;
        let off = a.as_bytes().chunks_exact(4).zip(b.as_bytes().chunks_exact(4)).filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > step)).count();
        let nearest = matches!(mode, FilterMode::Point | FilterMode::MipPoint | FilterMode::MipLinear);
        let allowed = if nearest { a.as_bytes().len() / 4 / 200 } else { 0 };
        assert!(off <= allowed, "{mode}: {off} pixels off by more than {step}");
    }
}

#[test]
fn every_set_and_thread_count_gives_the_same_bump_image() {
    let scene = with_env(&grazing_plane(80, 60, 25.0, 5.0, Wrap::both(WrapMode::Repeat)).unwrap());
    let base = with_mips(checker(64, 64, 8).unwrap());
    let height = bumpy_height(32, 32, 8);
    let env = with_mips(checker(32, 16, 4).unwrap());
    let map = dudv(16, 16, |x, y| [(x * 16) as u16, (y * 16) as u16, 200]);
    let emboss = Emboss::new(2.0, [0.3, 0.3, 0.9], 0.2).unwrap();
    let embm = Embm::new([[0.05, 0.0], [0.0, 0.05]], 0.5, Some([1.0, 0.0])).unwrap();
    let materials = [Material::bumped(&base, BumpMaps::Emboss(&height, emboss)), Material::bumped(&base, BumpMaps::Embm(&map, &env, embm))];
    let (one, two) = (Renderer::new(1).unwrap(), Renderer::new(2).unwrap());
    for m in materials {
        for mode in [FilterMode::Bilinear, FilterMode::Trilinear, FilterMode::Aniso(MaxAnisotropy::new(16).unwrap())] {
            let want = render(&one, &scene, m, &RenderOptions { isa: InstructionSet::Portable, ..RenderOptions::with_mode(mode) });
            for isa in InstructionSet::CONCRETE {
                if !isa.is_available() {
                    eprintln!("skipped: {isa} is not available on this CPU");
                    continue;
                }
                let opts = RenderOptions { isa, ..RenderOptions::with_mode(mode) };
                assert_eq!(render(&two, &scene, m, &opts).as_bytes(), want.as_bytes(), "{:?} {mode} {isa}", m.method());
            }
        }
    }
}

#[test]
fn every_aa_method_renders_bump_materials() {
    let r = Renderer::new(2).unwrap();
    let scene = with_env(&texrast::scenes::edge_scene(64, 48).unwrap());
    let base = with_mips(checker(32, 32, 4).unwrap());
    let height = bumpy_height(32, 32, 4);
    let env = with_mips(checker(16, 16, 2).unwrap());
    let map = dudv(8, 8, |x, _| [(x * 32) as u16, 128, 255]);
    let emboss = Material::bumped(&base, BumpMaps::Emboss(&height, Emboss::new(4.0, [0.5, 0.0, 0.8], 0.1).unwrap()));
    let embm = Material::bumped(&base, BumpMaps::Embm(&map, &env, Embm::new([[0.1, 0.0], [0.0, 0.1]], 0.5, None).unwrap()));
    let methods = ["ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "msaa4", "msaa8", "msaa16", "mask16", "accum:4", "edge"];
    for m in [emboss, embm] {
        let plain = render(&r, &scene, (&base).into(), &RenderOptions::with_mode(FilterMode::Trilinear));
        let none = render(&r, &scene, m, &RenderOptions::with_mode(FilterMode::Trilinear));
        assert!(max_diff(&plain, &none) > 8, "{:?} changes the image", m.method());
        for name in methods {
            let aa: AaMode = name.parse().unwrap();
            let opts = RenderOptions { aa, ..RenderOptions::with_mode(FilterMode::Trilinear) };
            let img = render(&r, &scene, m, &opts);
            // Anti-aliased, the bump-mapped image stays near the one-sample
            // one away from edges: compare the means.
            let mean = |i: &Image| i.as_bytes().iter().map(|&b| b as f64).sum::<f64>() / i.as_bytes().len() as f64;
            assert!((mean(&img) - mean(&none)).abs() < 3.0, "{:?} {name}: mean {} vs {}", m.method(), mean(&img), mean(&none));
        }
    }
}

#[test]
fn embm_without_env_coords_and_missing_mips_are_errors() {
    let r = Renderer::new(1).unwrap();
    let scene = grazing_plane(32, 32, 30.0, 2.0, Wrap::both(WrapMode::Repeat)).unwrap();
    let base = with_mips(checker(16, 16, 2).unwrap());
    let env = with_mips(checker(16, 16, 2).unwrap());
    let map = dudv(4, 4, |_, _| [128, 128, 0]);
    let p = Embm::new([[0.1, 0.0], [0.0, 0.1]], 0.5, None).unwrap();
    let e = r.render(&scene, Material::bumped(&base, BumpMaps::Embm(&map, &env, p)), &RenderOptions::default()).unwrap_err();
    assert!(e.to_string().contains("environment coordinates"), "{e}");
    let flat = HeightMap::from_unorm8(4, 4, &[0; 16]).unwrap();
    let p = Emboss::new(1.0, [0.0, 0.0, 1.0], 0.1).unwrap();
    let e = r.render(&scene, Material::bumped(&base, BumpMaps::Emboss(&flat, p)), &RenderOptions::default()).unwrap_err();
    assert!(e.to_string().contains("mip chain"), "{e}");
    assert!(r.render(&scene, Material::bumped(&base, BumpMaps::Emboss(&flat, p)), &RenderOptions::with_mode(FilterMode::Bilinear)).is_ok());
}

/// llvmpipe's point renders of the two public bump scenes read exact
/// texels, so they are the formulas at the pixel centres: ours must agree
/// (the emboss background differs by the clear colour's rounding: 0.7 of
/// 255 is 178.5, which SCENES.md rounds up and llvmpipe's f32 down).
#[test]
fn public_bump_scenes_match_llvmpipe_point_renders() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/peers");
    let r = Renderer::new(2).unwrap();
    for (scene, exact) in [("bump_emboss_small", 0.76), ("embm_small", 0.99)] {
        let file = texrast::scene_file::load_scene(&dir.join(format!("{scene}.json"))).unwrap();
        let base = file.load_texture(texrast::ColorEncoding::Linear).unwrap();
        let bump = file.load_bump(texrast::ColorEncoding::Linear).unwrap().unwrap();
        let img = r.render(&file.scene, Material::bumped(&base, bump.maps()), &RenderOptions::with_mode(FilterMode::Point)).unwrap();
        let peer = image::open(dir.join(format!("llvmpipe/{scene}__point.png"))).unwrap().to_rgba8();
        let (mut same, mut worst) = (0usize, 0u8);
        for (a, b) in img.as_bytes().chunks_exact(4).zip(peer.as_raw().chunks_exact(4)) {
            let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
            worst = worst.max(d);
            same += usize::from(d == 0);
        }
        let frac = same as f64 / (img.width() * img.height()) as f64;
        assert!(worst <= 1 && frac >= exact, "{scene}: {frac} exact, worst {worst}");
    }
}
