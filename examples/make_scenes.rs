//! Writes the default scene set (SCENES.md JSON + PNG textures) into a folder:
//!
//! ```text
//! cargo run --example make_scenes -- assets/scenes
//! ```
//!
//! Scenes: plane_grazing, plane_offset_1e7, floor_grid, texel_grid, tunnel,
//! near_plane_crossing, mirror_npot, wrap_mirror_clamp, ramp16_magnified,
//! fan, edges (the report's anti-aliasing scene), and the bump-mapped
//! bump_emboss and bump_embm (the report's bump scenes, src/scenes.rs).
//! Textures go to `textures/` beside them; the grids are RGB8, the
//! checkers are 8-bit gray and the ramp is 16-bit RGBA, so the loader's
//! format paths are all exercised. The bump maps: heights
//! as 8-bit gray (16-bit heights would load here, but the peers' harness
//! reads PNGs through Pillow's `convert("RGBA")`, which clips 16-bit gray
//! to 255 instead of scaling it), du/dv as RGB8 with the pinned encoding
//! `q = round(d * 127 + 128)` and L in blue, base and environment RGB8.

#[cfg(feature = "scene")]
fn main() {
    if let Err(e) = run::main() {
        eprintln!("make_scenes: {e}");
        std::process::exit(1);
    }
}

#[cfg(not(feature = "scene"))]
fn main() {
    eprintln!("make_scenes needs the `scene` feature");
    std::process::exit(2);
}

#[cfg(feature = "scene")]
mod run {
    use clap::Parser;
    use std::path::{Path, PathBuf};
    use texrast::scene::Scene;
    use texrast::scene_file::{BumpSpec, write_bump_scene, write_scene};
    use texrast::scenes::{
        brick_heights, brick_texture, bump_embm_params, bump_embm_scene, bump_emboss_params,
        bump_emboss_scene, checker, edge_scene, fan, floor_plane, grazing_plane, grid_texture,
        near_plane_crossing, ramp16_data, renamed, rgba8_bytes, round_significant, shift_uv,
        sky_texture, textured_quad, tunnel, water_texture, wave_dudv,
    };
    use texrast::{TextureSize, Wrap, WrapMode};

    /// Writes the default scene set.
    #[derive(Parser)]
    struct Args {
        /// Output folder (created if missing), e.g. assets/scenes.
        out: PathBuf,
    }

    type Res<T> = Result<T, Box<dyn std::error::Error>>;

    /// Saves an RGB8 PNG of a procedural RGBA8 texture (alpha is opaque).
    fn save_rgb(path: &Path, w: u32, h: u32, rgba: &[u8]) -> Res<()> {
        let rgb: Vec<u8> = rgba
            .chunks_exact(4)
            .flat_map(|c| [c[0], c[1], c[2]])
            .collect();
        image::save_buffer(path, &rgb, w, h, image::ExtendedColorType::Rgb8)?;
        Ok(())
    }

    /// Saves an 8-bit gray PNG (the red channel of a gray texture).
    fn save_gray(path: &Path, w: u32, h: u32, rgba: &[u8]) -> Res<()> {
        let gray: Vec<u8> = rgba.chunks_exact(4).map(|c| c[0]).collect();
        image::save_buffer(path, &gray, w, h, image::ExtendedColorType::L8)?;
        Ok(())
    }

    /// Saves a 16-bit RGBA PNG.
    fn save_rgba16(path: &Path, w: u32, h: u32, data: &[u16]) -> Res<()> {
        let img = image::ImageBuffer::<image::Rgba<u16>, Vec<u16>>::from_raw(w, h, data.to_vec())
            .ok_or("16-bit buffer has the wrong length")?;
        img.save(path)?;
        Ok(())
    }

    pub fn main() -> Res<()> {
        let args = Args::parse();
        let tex_dir = args.out.join("textures");
        std::fs::create_dir_all(&tex_dir)?;

        // Textures.
        let size = |w, h| TextureSize::new(w, h);
        let checker512 = checker(512, 512, 16)?;
        save_gray(
            &tex_dir.join("checker512.png"),
            512,
            512,
            &rgba8_bytes(&checker512),
        )?;
        for (w, h) in [(256, 192), (300, 200), (256, 256)] {
            let g = grid_texture(w, h)?;
            save_rgb(
                &tex_dir.join(format!("grid{w}x{h}.png")),
                w,
                h,
                &rgba8_bytes(&g),
            )?;
        }
        save_gray(
            &tex_dir.join("checker64.png"),
            64,
            64,
            &rgba8_bytes(&checker(64, 64, 8)?),
        )?;
        save_rgba16(
            &tex_dir.join("ramp16_128.png"),
            128,
            128,
            &ramp16_data(128, 128),
        )?;

        let repeat = Wrap::both(WrapMode::Repeat);
        let plane = renamed(
            &grazing_plane(1024, 768, 10.0, 8.0, repeat)?,
            "plane_grazing",
        )?;
        let scenes: Vec<(Scene, &str)> = vec![
            // A checker plane at 10 degrees: strong anisotropy, POT texture.
            (plane.clone(), "checker512.png"),
            // The same plane with uv moved by 1e7 periods: must render identically.
            (
                renamed(&shift_uv(&plane, [1e7, 1e7])?, "plane_offset_1e7")?,
                "checker512.png",
            ),
            // The peers' public examples, rebuilt.
            (
                renamed(&floor_plane(640, 480, 25.0, 0.5)?, "floor_grid")?,
                "grid300x200.png",
            ),
            (
                renamed(
                    &textured_quad(
                        256,
                        192,
                        1.0,
                        size(256, 192)?,
                        Wrap::both(WrapMode::Clamp),
                        [0.0, 0.0],
                    )?,
                    "texel_grid",
                )?,
                "grid256x192.png",
            ),
            // 5760 triangles, rounded to 7 digits to keep the file small.
            (
                round_significant(&tunnel(1024, 768, 96, 30, 40.0)?, 7)?,
                "grid256x256.png",
            ),
            // Geometry behind the eye: near-plane clipping with w <= 0.
            (near_plane_crossing(800, 600)?, "grid256x256.png"),
            // NPOT texture with mirrored repeat on a tilted plane.
            (
                renamed(
                    &grazing_plane(800, 600, 20.0, 6.0, Wrap::both(WrapMode::Mirror))?,
                    "mirror_npot",
                )?,
                "grid300x200.png",
            ),
            // A per-axis wrap pair: mirror along u, clamp along v, NPOT.
            (
                renamed(
                    &textured_quad(
                        512,
                        384,
                        1.5,
                        size(300, 200)?,
                        Wrap {
                            u: WrapMode::Mirror,
                            v: WrapMode::Clamp,
                        },
                        [-0.5, -0.25],
                    )?,
                    "wrap_mirror_clamp",
                )?,
                "grid300x200.png",
            ),
            // A 16-bit ramp magnified 4x: bilinear must keep 16-bit steps.
            (
                renamed(
                    &textured_quad(
                        512,
                        512,
                        0.25,
                        size(128, 128)?,
                        Wrap::both(WrapMode::Clamp),
                        [0.0, 0.0],
                    )?,
                    "ramp16_magnified",
                )?,
                "ramp16_128.png",
            ),
            // 64 triangles around one vertex, both windings: watertightness.
            (fan(256, 256, [127.3, 128.6], 120.0, 64)?, "grid256x256.png"),
            // Anti-aliasing: silhouettes, slivers, two triangles crossing in
            // depth (the report's edge scene, at 640x480 for the peers).
            (edge_scene(640, 480)?, "checker64.png"),
        ];
        for (scene, texture) in &scenes {
            let path = args.out.join(format!("{}.json", scene.name()));
            std::fs::write(&path, write_scene(scene, &format!("textures/{texture}")))?;
            println!("{} ({} triangles)", path.display(), scene.triangles().len());
        }
        write_bump_scenes(&args.out, &tex_dir)
    }

    /// The report's two bump scenes (320x240) and their maps.
    fn write_bump_scenes(out: &Path, tex_dir: &Path) -> Res<()> {
        let t = |name: &str| tex_dir.join(name);
        save_rgb(&t("bricks128.png"), 128, 128, &rgba8_bytes(&brick_texture(128)?))?;
        image::save_buffer(
            t("bricks128_h.png"),
            &brick_heights(128),
            128,
            128,
            image::ExtendedColorType::L8,
        )?;
        save_rgb(&t("water64.png"), 64, 64, &rgba8_bytes(&water_texture(64)?))?;
        let dudv: Vec<u8> = wave_dudv(64).into_iter().flatten().collect();
        image::save_buffer(
            t("water64_dudv.png"),
            &dudv,
            64,
            64,
            image::ExtendedColorType::Rgb8,
        )?;
        save_rgb(&t("sky128x64.png"), 128, 64, &rgba8_bytes(&sky_texture(128, 64)?))?;
        let scenes = [
            (
                bump_emboss_scene(320, 240)?,
                "bricks128.png",
                BumpSpec::Emboss {
                    height: "textures/bricks128_h.png".into(),
                    params: bump_emboss_params()?,
                },
            ),
            (
                bump_embm_scene(320, 240)?,
                "water64.png",
                BumpSpec::Embm {
                    dudv: "textures/water64_dudv.png".into(),
                    env: "textures/sky128x64.png".into(),
                    params: bump_embm_params()?,
                },
            ),
        ];
        for (scene, texture, bump) in &scenes {
            let path = out.join(format!("{}.json", scene.name()));
            let json = write_bump_scene(scene, &format!("textures/{texture}"), Some(bump))?;
            std::fs::write(&path, json)?;
            println!(
                "{} ({} triangles, {})",
                path.display(),
                scene.triangles().len(),
                bump.method()
            );
        }
        Ok(())
    }
}
