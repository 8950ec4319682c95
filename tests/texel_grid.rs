//! The texel_grid example scene: a screen-aligned quad at exactly one texel
//! per pixel must reproduce its texture bit for bit in point, bilinear and
//! trilinear (llvmpipe does).

use texrast::*;

fn texel_grid() -> (Scene, Texture) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/peers/");
    let tex = texture::load_png(format!("{dir}textures/grid256x192.png"), ColorEncoding::Linear).unwrap();
    let v = |a: [f64; 6]| Vertex::from_array(a);
    let (a, b, c, d) = (
        v([-1.0, 1.0, 0.5, 1.0, 0.0, 0.0]),
        v([1.0, 1.0, 0.5, 1.0, 1.0, 0.0]),
        v([1.0, -1.0, 0.5, 1.0, 1.0, 1.0]),
        v([-1.0, -1.0, 0.5, 1.0, 0.0, 1.0]),
    );
    let scene =
        Scene::new("texel_grid", 256, 192, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], vec![[a, b, c], [a, c, d]])
            .unwrap();
    (scene, tex)
}

#[test]
fn one_texel_per_pixel_reproduces_the_texture_exactly() {
    let (scene, mut tex) = texel_grid();
    tex.build_mips();
    let expected: Vec<u8> = tex.levels()[0].texels().iter().flat_map(|t| t.to_le_bytes()).collect();
    for mode in [FilterMode::Point, FilterMode::Bilinear, FilterMode::Trilinear, FilterMode::MipPoint] {
        for threads in [1, 2] {
            let img = render(&scene, &tex, &RenderOptions::with_mode(mode), threads).unwrap();
            let diff = img.as_bytes().iter().zip(&expected).filter(|(a, b)| a != b).count();
            assert_eq!(diff, 0, "{mode} with {threads} threads: {diff} bytes differ");
        }
    }
}
