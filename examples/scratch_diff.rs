#[path = "../tests/common/mod.rs"]
mod common;
use common::*;
use texrast::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode: FilterMode = args[1].parse().unwrap();
    let gran: LodGranularity = args.get(2).map(|s| s.parse().unwrap()).unwrap_or_default();
    let (scene, mut tex) = load_example("floor_grid");
    tex.build_mips();
    let img = render(&scene, &tex, &RenderOptions { mode, granularity: gran, ..Default::default() }, 1).unwrap();
    let (w, h, peer) = load_rgba8(peers_dir().join(format!("llvmpipe/floor_grid__{mode}.png")));
    let mut rows = vec![0; h as usize];
    let mut diff = vec![0u8; (w * h * 4) as usize];
    for y in 0..h { for x in 0..w {
        let i = ((y * w + x) * 4) as usize;
        let d = (0..3).map(|c| img.as_bytes()[i + c].abs_diff(peer[i + c])).max().unwrap();
        if d > 2 { rows[y as usize] += 1; }
        diff[i] = d.saturating_mul(4); diff[i+1] = diff[i]; diff[i+2] = diff[i]; diff[i+3] = 255;
    }}
    for (y, r) in rows.iter().enumerate() { if *r > 0 { print!("{y}:{r} "); } }
    println!();
    std::fs::create_dir_all("target/scratch").unwrap();
    image::save_buffer("target/scratch/diff.png", &diff, w, h, image::ColorType::Rgba8).unwrap();
    img.save_png("target/scratch/ours.png").unwrap();
}
