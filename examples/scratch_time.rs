#[path = "../tests/common/mod.rs"]
mod common;
use common::*;
use texrast::*;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let threads: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let (scene, mut tex) = load_example("floor_grid");
    tex.build_mips();
    // full-screen plane 1024x768 of a 512 checker, slight perspective
    let v = |a: [f64; 6]| Vertex::from_array(a);
    let (a, b, c, d) = (v([-1.0, 1.0, 0.5, 1.0, 0.0, 0.0]), v([2.0, 2.0, 0.5, 2.0, 4.0, 0.0]), v([1.0, -1.0, 0.5, 1.0, 4.0, 3.0]), v([-1.0, -1.0, 0.5, 1.0, 0.0, 3.0]));
    let plane = Scene::new("plane", 1024, 768, Wrap::both(WrapMode::Repeat), [0.0; 4], vec![[a, b, c], [a, c, d]]).unwrap();
    let mut tex512 = Texture::from_fn(512, 512, ColorEncoding::Linear, |x, y| [(x ^ y) as u8, x as u8, y as u8, 255]).unwrap();
    tex512.build_mips();
    let r = Renderer::new(threads).unwrap();
    for (name, sc, t) in [("floor", &scene, &tex), ("plane1024", &plane, &tex512)] {
        for m in std::env::var("MODES").unwrap_or("point,bilinear,trilinear,aniso16,ewa".into()).split(',') {
            let opts = RenderOptions::with_mode(m.parse().unwrap());
            r.render(sc, t, &opts).unwrap();
            let mut ts = vec![];
            for _ in 0..std::env::var("FRAMES").map(|s| s.parse().unwrap()).unwrap_or(5) { let s = Instant::now(); r.render(sc, t, &opts).unwrap(); ts.push(s.elapsed().as_secs_f64() * 1e3); }
            ts.sort_by(f64::total_cmp);
            println!("{name} {m}: {:.2} ms", ts[2]);
        }
    }
}
