//! Agreement with Mesa llvmpipe's renders of the public example scenes,
//! within SCENES.md's judging tolerances.

mod common;
use common::*;
use texrast::*;

fn agreement(scene: &str, opts: RenderOptions, peer_mode: &str, tol: u8) -> f64 {
    let (scene_v, mut tex) = load_example(scene);
    if opts.mode.uses_mips() {
        tex.build_mips();
    }
    let img = render(&scene_v, &tex, &opts, 2).unwrap();
    let (w, h, peer) = load_rgba8(peers_dir().join(format!("llvmpipe/{scene}__{peer_mode}.png")));
    assert_eq!((w, h), (img.width(), img.height()));
    fraction_within(img.as_bytes(), &peer, tol)
}

#[test]
fn floor_grid_point_matches_llvmpipe_on_99_percent_of_pixels() {
    let f = agreement("floor_grid", RenderOptions::with_mode(FilterMode::Point), "point", 2);
    assert!(f >= 0.99, "only {:.4} of pixels within 2/255", f);
}

#[test]
fn floor_grid_bilinear_matches_llvmpipe_on_99_percent_of_pixels() {
    let f = agreement("floor_grid", RenderOptions::with_mode(FilterMode::Bilinear), "bilinear", 2);
    assert!(f >= 0.99, "only {:.4} of pixels within 2/255", f);
}
