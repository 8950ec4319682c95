//! Shared helpers for integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use texrast::*;

/// The peers' example folder.
pub fn peers_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/peers/examples"))
}

/// Loads an example scene with a lenient parser (the strict loader has its own tests).
pub fn load_example(name: &str) -> (Scene, Texture) {
    let dir = peers_dir();
    let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    let wrap: WrapMode = j["wrap"].as_str().unwrap().parse().unwrap();
    let clear: Vec<f32> = j["clear"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect();
    let tris = j["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let vs: Vec<Vertex> = t
                .as_array()
                .unwrap()
                .iter()
                .map(|v| {
                    let a: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                    Vertex::from_array([a[0], a[1], a[2], a[3], a[4], a[5]])
                })
                .collect();
            [vs[0], vs[1], vs[2]]
        })
        .collect();
    let scene = Scene::new(
        j["name"].as_str().unwrap(),
        j["width"].as_u64().unwrap() as u32,
        j["height"].as_u64().unwrap() as u32,
        Wrap::both(wrap),
        [clear[0], clear[1], clear[2], clear[3]],
        tris,
    )
    .unwrap();
    let tex = texture::load_png(dir.join(j["texture"].as_str().unwrap()), ColorEncoding::Linear).unwrap();
    (scene, tex)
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
