//! The report's pipeline (truth, render, compare) on tiny scenes, and the
//! orderings the report claims: point aliases most on minified textures,
//! mips fix most of it, and anisotropic filtering beats trilinear on an
//! oblique plane.

use texrast::reference::{Truth, TruthOptions, compare, difference_image, render_truth};
use texrast::scenes::{checker, grazing_plane, textured_quad};
use texrast::{FilterMode, LodModel, RenderOptions, Renderer, Scene, Texture, TextureSize, Wrap, WrapMode};

fn truth_of(scene: &Scene, texture: &Texture) -> Truth {
    let opts = TruthOptions { max_grid: 64, ..TruthOptions::default() };
    render_truth(scene, &texture.reference_image(), &opts).unwrap()
}

fn rmse(scene: &Scene, texture: &Texture, truth: &Truth, mode: &str, lod: LodModel) -> f64 {
    let opts = RenderOptions { mode: mode.parse::<FilterMode>().unwrap(), lod_model: lod, ..RenderOptions::default() };
    let image = Renderer::new(1).unwrap().render(scene, texture, &opts).unwrap();
    compare(image.as_bytes(), truth).unwrap().rmse
}

/// A 48x32 quad at 5.3 texels per pixel of a checker with 4-texel cells.
fn minified_checker() -> (Scene, Texture) {
    let mut tex = checker(256, 256, 64).unwrap();
    tex.build_mips();
    let size = TextureSize::new(256, 256).unwrap();
    let scene = textured_quad(48, 32, 5.3, size, Wrap::both(WrapMode::Repeat), [0.0, 0.0]).unwrap();
    (scene, tex)
}

/// A 64x48 plane at 15 degrees with a checker of 8-texel cells repeated twice across.
fn oblique_checker() -> (Scene, Texture) {
    let mut tex = checker(256, 256, 32).unwrap();
    tex.build_mips();
    let scene = grazing_plane(64, 48, 15.0, 2.0, Wrap::both(WrapMode::Repeat)).unwrap();
    (scene, tex)
}

#[test]
fn point_sampling_a_minified_checker_is_far_worse_than_trilinear() {
    let (scene, tex) = minified_checker();
    let truth = truth_of(&scene, &tex);
    assert!(truth.residual() < 1.0, "truth residual {}", truth.residual());
    let point = rmse(&scene, &tex, &truth, "point", LodModel::Blur);
    let bilinear = rmse(&scene, &tex, &truth, "bilinear", LodModel::Blur);
    let tri = rmse(&scene, &tex, &truth, "trilinear", LodModel::Blur);
    eprintln!("residual {} point {point} bilinear {bilinear} trilinear {tri}", truth.residual());
    assert!(point > 3.0 * tri, "point {point} vs trilinear {tri}");
    assert!(bilinear > 2.0 * tri, "bilinear {bilinear} vs trilinear {tri}");
}

#[test]
fn anisotropic_filtering_beats_trilinear_on_an_oblique_plane() {
    let (scene, tex) = oblique_checker();
    let truth = truth_of(&scene, &tex);
    // The truth is capped at a 64 x 64 grid here; its residual (a
    // conservative bound on its own RMSE) is well below the gap asserted.
    assert!(truth.residual() < 2.5, "truth residual {}", truth.residual());
    let tri = rmse(&scene, &tex, &truth, "trilinear", LodModel::Blur);
    let aniso = rmse(&scene, &tex, &truth, "aniso16", LodModel::Blur);
    let point = rmse(&scene, &tex, &truth, "point", LodModel::Blur);
    eprintln!("residual {} point {point} trilinear {tri} aniso16 {aniso}", truth.residual());
    assert!(aniso + 2.0 * truth.residual() < tri, "aniso16 {aniso} vs trilinear {tri}");
    assert!(point > tri, "point {point} vs trilinear {tri}");
}

#[test]
fn difference_image_of_the_truth_itself_is_black() {
    let (scene, tex) = minified_checker();
    let truth = truth_of(&scene, &tex);
    let diff = difference_image(&truth.to_rgba8(), &truth, 4.0).unwrap();
    // Quantisation leaves at most half a unit, times 4 = 2.
    assert!(diff.pixels().all(|p| p[0] <= 2 && p[1] <= 2 && p[2] <= 2 && p[3] == 255));
    assert_eq!((diff.width(), diff.height()), (48, 32));
}
