//! The procedural builders reproduce the peers' public examples.

use std::path::Path;
use texrast::ColorEncoding;
use texrast::scenes::{grid_texture, rgba8_bytes};
use texrast::texture::load_png;

fn peers(file: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/peers")
        .join(file)
}

#[test]
fn grid_texture_equals_the_peers_png_bit_for_bit() {
    for (w, h) in [(256, 192), (300, 200)] {
        let file = load_png(
            peers(&format!("textures/grid{w}x{h}.png")),
            ColorEncoding::Linear,
        )
        .unwrap();
        assert_eq!(
            rgba8_bytes(&grid_texture(w, h).unwrap()),
            rgba8_bytes(&file),
            "{w}x{h}"
        );
    }
}

#[cfg(feature = "scene")]
mod with_scene_files {
    use super::peers;
    use texrast::scene_file::load_scene;
    use texrast::scenes::{floor_plane, textured_quad};
    use texrast::{TextureSize, Wrap, WrapMode};

    #[test]
    fn textured_quad_reproduces_texel_grid_exactly() {
        let file = load_scene(&peers("texel_grid.json")).unwrap().scene;
        let size = TextureSize::new(256, 192).unwrap();
        let ours =
            textured_quad(256, 192, 1.0, size, Wrap::both(WrapMode::Clamp), [0.0, 0.0]).unwrap();
        assert_eq!(ours.triangles(), file.triangles());
        assert_eq!((ours.wrap(), ours.clear()), (file.wrap(), file.clear()));
    }

    #[test]
    fn floor_plane_reproduces_floor_grid_to_rounding() {
        let file = load_scene(&peers("floor_grid.json")).unwrap().scene;
        let ours = floor_plane(640, 480, 25.0, 0.5).unwrap();
        assert_eq!((ours.wrap(), ours.clear()), (file.wrap(), file.clear()));
        assert_eq!(ours.triangles().len(), file.triangles().len());
        for (a, b) in ours
            .triangles()
            .iter()
            .flatten()
            .zip(file.triangles().iter().flatten())
        {
            for (x, y) in a.clip.iter().chain(&a.uv).zip(b.clip.iter().chain(&b.uv)) {
                assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{a:?} vs {b:?}");
            }
        }
    }
}
