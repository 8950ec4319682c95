//! Bad input at the library boundary: every constructor returns an error
//! that names the problem.

use texrast::sampler::MaxAnisotropy;
use texrast::*;

fn err<T: std::fmt::Debug>(r: Result<T>) -> String {
    r.expect_err("expected an error").to_string()
}

fn vtx(a: [f64; 6]) -> Vertex {
    Vertex::from_array(a)
}

#[test]
fn scene_rejects_bad_sizes_clear_colours_and_non_finite_vertices_by_name() {
    let w = Wrap::both(WrapMode::Repeat);
    assert!(err(Scene::new("s", 0, 4, w, [0.0; 4], vec![])).contains("width 0"));
    assert!(err(Scene::new("s", 4, 16385, w, [0.0; 4], vec![])).contains("height 16385"));
    assert!(err(Scene::new("s", 4, 4, w, [0.0, f32::NAN, 0.0, 1.0], vec![])).contains("clear colour"));
    let ok = vtx([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    for (field, k, value, shown) in [
        ("x", 0, f64::NAN, "NaN"),
        ("w", 3, f64::INFINITY, "inf"),
        ("y", 1, f64::NEG_INFINITY, "-inf"),
        ("u", 4, 1e39, "1000000000000000000000000000000000000000"),
    ] {
        let mut bad = ok;
        if k < 4 { bad.clip[k] = value } else { bad.uv[k - 4] = value }
        let e = err(Scene::new("s", 4, 4, w, [0.0; 4], vec![[ok, ok, ok], [ok, ok, bad]]));
        assert!(e.contains(&format!("triangle 1 vertex 2: {field} = {shown}")), "{e}");
    }
}

#[test]
fn texture_constructors_reject_bad_sizes_and_byte_counts_by_name() {
    assert!(err(TextureSize::new(0, 4)).contains("width 0"));
    assert!(err(TextureSize::new(4, 16385)).contains("height 16385"));
    assert!(err(Texture::from_rgba8(2, 2, &[0; 15], ColorEncoding::Linear)).contains("15 bytes"));
    assert!(err(Texture::from_rgba16(2, 2, &[0; 3], ColorEncoding::Linear)).contains("3 values"));
    assert!(err(Texture::from_fn(0, 1, ColorEncoding::Linear, |_, _| [0; 4])).contains("width 0"));
    assert!(err(Texture::from_fn(1, 20000, ColorEncoding::Linear, |_, _| [0; 4])).contains("height 20000"));
}

#[test]
fn sampler_rejects_nan_or_huge_bias_and_empty_lod_clamps_by_name() {
    let d = SamplerDesc::default();
    assert!(err(Sampler::new(SamplerDesc { lod_bias: f32::NAN, ..d })).contains("lod bias NaN"));
    assert!(err(Sampler::new(SamplerDesc { lod_bias: 17.0, ..d })).contains("lod bias 17"));
    assert!(err(Sampler::new(SamplerDesc { lod_bias: f32::INFINITY, ..d })).contains("lod bias inf"));
    assert!(err(Sampler::new(SamplerDesc { min_lod: 3.0, max_lod: 2.0, ..d })).contains("lod clamp [3, 2]"));
    assert!(err(Sampler::new(SamplerDesc { min_lod: f32::NAN, ..d })).contains("NaN"));
    assert!(err(MaxAnisotropy::new(0)).contains("max anisotropy 0"));
    assert!(err(MaxAnisotropy::new(17)).contains("max anisotropy 17"));
}

#[test]
fn mip_mode_without_a_chain_is_an_error_naming_build_mips() {
    let tex = Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [9; 4]).unwrap();
    let s = Sampler::new(SamplerDesc::new(FilterMode::Trilinear, Wrap::both(WrapMode::Repeat))).unwrap();
    assert!(err(s.sample(&tex, glam::Vec2::ZERO, UvDerivatives::default())).contains("build_mips"));
    let e = err(s.sample_batch(&tex, &[glam::Vec2::ZERO], &[], &mut [glam::Vec4::ZERO]));
    assert!(e.contains("batch lengths differ"), "{e}");
}

#[test]
fn renderer_rejects_too_many_threads_and_bad_tile_sizes_by_name() {
    assert!(err(Renderer::new(257)).contains("257 threads"));
    let tex = Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [9; 4]).unwrap();
    let scene = Scene::new("s", 4, 4, Wrap::both(WrapMode::Repeat), [0.0; 4], vec![]).unwrap();
    for tile_size in [0, 16385] {
        let opts = RenderOptions { aa: AaMode::Msaa4, tile_size, ..RenderOptions::with_mode(FilterMode::Point) };
        assert!(err(Renderer::new(1).unwrap().render(&scene, &tex, &opts)).contains(&format!("tile size {tile_size}")));
    }
}

#[test]
fn names_that_do_not_parse_are_errors_naming_the_value_and_the_choices() {
    let e = err("cubic".parse::<FilterMode>());
    assert!(e.contains("'cubic'") && e.contains("trilinear"), "{e}");
    let e = err("fxaa".parse::<AaMode>());
    assert!(e.contains("'fxaa'") && e.contains("msaa4"), "{e}");
    assert!(err("ssaa:0.5".parse::<AaMode>()).contains("0.5"));
    assert!(err("accum:0".parse::<AaMode>()).contains("accum passes 0"));
    assert!(err("tile".parse::<WrapMode>()).contains("tile"));
    assert!(err("fuzzy".parse::<LodModel>()).contains("fuzzy"));
    assert!(err("warp".parse::<Interpolation>()).contains("warp"));
    assert!(err("block".parse::<LodGranularity>()).contains("block"));
}
