//! Shared helpers for integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use texrast::*;

/// The copy of the peers' example scenes and llvmpipe renders in assets/.
pub fn peers_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/peers"))
}

/// Loads an example scene and its texture through the strict loader.
pub fn load_example(name: &str) -> (Scene, Texture) {
    let f = texrast::scene_file::load_scene(&peers_dir().join(format!("{name}.json"))).unwrap();
    let tex = texture::load_png(&f.texture_path, ColorEncoding::Linear).unwrap();
    (f.scene, tex)
}

/// Loads a PNG as RGBA8 bytes.
pub fn load_rgba8(path: PathBuf) -> (u32, u32, Vec<u8>) {
    let img = image::open(&path).unwrap().to_rgba8();
    (img.width(), img.height(), img.into_raw())
}

/// Fraction of pixels whose every channel is within `tol` of the other image's.
pub fn fraction_within(a: &[u8], b: &[u8], tol: u8) -> f64 {
    let n = a.len() / 4;
    let ok = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| x.abs_diff(*y) <= tol))
        .count();
    ok as f64 / n as f64
}
