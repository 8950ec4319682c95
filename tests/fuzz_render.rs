//! Random triangles (with extreme values) and random sampler settings
//! thrown at the renderer: no panic (overflow checks are on in the test
//! profile), every pixel written, no NaN (outputs are u8, so: every pixel is
//! the clear colour or one of the two texture colours' convex mixes), and
//! 1 vs 2 threads bit-identical.

use proptest::prelude::*;
use texrast::*;

const W: u32 = 64;
const H: u32 = 48;
const CLEAR: [u8; 4] = [0, 0, 255, 255];

/// A coordinate: ordinary, huge, tiny, denormal, zero or negative.
fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0..2.0f64,
        1 => prop::sample::select(vec![0.0, -0.0, 1e-9, -1e-9, 1e-40, 1e-310, 1e7, -1e7, 1e30, -1e30, 3e38]),
        1 => -1e7..1e7f64,
    ]
}

fn w_coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.1..4.0f64,
        1 => prop::sample::select(vec![0.0, 1e-9, -1e-9, -1.0, -3.0, 1e-310, 1e-30, 1e30]),
    ]
}

fn uv_coord() -> impl Strategy<Value = f64> {
    prop_oneof![4 => -3.0..3.0f64, 1 => prop::sample::select(vec![1e4, 1e7 + 0.25, -1e7, 1e-310, 1e30])]
}

fn vertex() -> impl Strategy<Value = Vertex> {
    (coord(), coord(), -1.5..1.5f64, w_coord(), uv_coord(), uv_coord())
        .prop_map(|(x, y, z, w, u, v)| {
            // Scene::new accepts magnitudes up to f32::MAX.
            let lim = |c: f64| c.clamp(-3e38, 3e38);
            let s = w.abs().max(1e-300);
            Vertex { clip: [lim(x * s), lim(y * s), z * w, w], uv: [u, v] }
        })
}

fn triangle() -> impl Strategy<Value = Triangle> {
    prop_oneof![
        4 => [vertex(), vertex(), vertex()],
        // Collinear and repeated vertices.
        1 => (vertex(), vertex(), 0.0..1.0f64).prop_map(|(a, b, t)| {
            let mut c = a;
            for k in 0..4 {
                c.clip[k] = a.clip[k] + (b.clip[k] - a.clip[k]) * t;
            }
            [a, b, c]
        }),
        1 => (vertex(), vertex()).prop_map(|(a, b)| [a, a, b]),
    ]
}

fn options() -> impl Strategy<Value = (RenderOptions, WrapMode)> {
    let modes = FilterMode::all();
    (
        prop::sample::select(modes),
        prop::sample::select(LodModel::all().to_vec()),
        prop::sample::select(vec![LodGranularity::Pixel, LodGranularity::Quad, LodGranularity::Triangle]),
        prop::sample::select(vec![Interpolation::Perspective, Interpolation::Affine]),
        prop::sample::select(vec![WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror]),
        prop_oneof![3 => Just(0.0f32), 1 => -16.0..16.0f32],
    )
        .prop_map(|(mode, lod_model, granularity, interp, wrap, lod_bias)| {
            (RenderOptions { mode, lod_model, lod_bias, granularity, interp, ..RenderOptions::default() }, wrap)
        })
}

/// A two-colour checker (red/green channels 40 and 200) with its chain:
/// every filter's output is a convex mix, so each channel lies in [40, 200].
fn two_colour_texture() -> Texture {
    let mut t = Texture::from_fn(8, 4, ColorEncoding::Linear, |x, y| {
        if (x + y) % 2 == 0 { [40, 200, 0, 255] } else { [200, 40, 0, 255] }
    })
    .unwrap();
    t.build_mips();
    t
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn random_triangles_render_totally_and_identically_on_1_and_2_threads(
        tris in prop::collection::vec(triangle(), 1..6),
        (opts, wrap) in options(),
    ) {
        let tex = two_colour_texture();
        let clear = CLEAR.map(|c| c as f32 / 255.0);
        let scene = Scene::new("fuzz", W, H, Wrap::both(wrap), clear, tris).unwrap();
        let one = Renderer::new(1).unwrap().render(&scene, &tex, &opts).unwrap();
        let two = Renderer::new(2).unwrap().render(&scene, &tex, &opts).unwrap();
        prop_assert!(one.as_bytes() == two.as_bytes(), "1 vs 2 threads differ");
        for p in one.as_bytes().chunks_exact(4) {
            // Alpha 255 everywhere: the resolve starts from zeros, so an
            // unwritten pixel would have alpha 0.
            prop_assert_eq!(p[3], 255, "pixel not written");
            let is_clear = p == CLEAR;
            let in_range = p[2] == 0 && (40..=200).contains(&p[0]) && (40..=200).contains(&p[1]);
            prop_assert!(is_clear || in_range, "pixel {:?} is neither clear nor a texture mix", p);
        }
    }
}
