//! texrast: a pure-CPU reference texture sampler and rasterizer.
//!
//! It renders textured triangles the way a GPU does (point, bilinear,
//! mip, trilinear, anisotropic and EWA filtering; perspective-correct
//! setup with homogeneous clipping; a tiled framebuffer rendered in
//! parallel, bit-identical for any thread count), and measures every
//! mode against an f64 ground truth ([`mod@reference`]).
//!
//! The pipeline, one module per stage: [`scene`] (clip-space triangles) ->
//! [`raster`] (clip, fixed-point setup, perspective-correct uv and analytic
//! derivatives) -> [`shade`] (the one place the sampler is called) ->
//! [`sampler`] (LOD models and filters) -> [`texture`] (RGBA8 store, box mip
//! chain) -> [`framebuffer`] (64x64 tiles, resolve). [`plan`] decides which
//! stages and buffers a render needs. [`camera`] builds perspective scenes
//! in code (projection, look-at, quads, floors).
//!
//! Scene files (JSON: clip-space triangles, a texture path, a wrap mode)
//! and the `render` command that renders them are described in
//! `docs/scene-format.md` in the repository.
//!
//! ## From a scene file
//!
//! [`scene_file::load_scene`] reads a scene file; its texture path is
//! resolved against the file's folder, and [`SceneFile::load_texture`]
//! loads it ([`texture::load_png`] loads any PNG).
//!
//! ```
//! use texrast::*;
//!
//! // A scene file and its texture, written here so the example runs anywhere.
//! let dir = std::env::temp_dir().join(format!("texrast-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).expect("temporary folder");
//! Image::filled(4, 4, [230, 60, 40, 255]).save_png(dir.join("red.png"))?;
//! let v = |x: f64, y: f64, u: f64, w: f64| Vertex::from_array([x, y, 0.0, 1.0, u, w]);
//! let (a, b, c, d) = (v(-1.0, 1.0, 0.0, 0.0), v(1.0, 1.0, 1.0, 0.0), v(1.0, -1.0, 1.0, 1.0), v(-1.0, -1.0, 0.0, 1.0));
//! let scene = Scene::new("red", 4, 4, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0],
//!                        vec![[a, b, c], [a, c, d]])?;
//! std::fs::write(dir.join("red.json"), scene_file::write_scene(&scene, "red.png")).expect("scene file");
//!
//! let file = scene_file::load_scene(&dir.join("red.json"))?;
//! let texture = file.load_texture(ColorEncoding::Linear)?; // dir/red.png
//! // The same file read directly: texture::load_png reads any PNG.
//! assert_eq!(texture::load_png(&file.texture_path, ColorEncoding::Linear)?.size(), texture.size());
//! let image = Renderer::new(1)?.render(&file.scene, &texture, &RenderOptions::with_mode(FilterMode::Point))?;
//! assert_eq!(image.pixel(2, 1), [230, 60, 40, 255]);
//! image.save_png(dir.join("out.png"))?;
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), texrast::Error>(())
//! ```
//!
//! ## In code
//!
//! ```
//! use texrast::*;
//!
//! // A 4x4 checker on a screen-aligned quad at one texel per pixel.
//! let mut tex = Texture::from_fn(4, 4, ColorEncoding::Linear, |x, y| {
//!     if (x + y) % 2 == 0 { [255, 255, 255, 255] } else { [0, 0, 0, 255] }
//! })?;
//! tex.build_mips();
//! let v = |x: f64, y: f64, u: f64, w: f64| Vertex::from_array([x, y, 0.0, 1.0, u, w]);
//! let (a, b, c, d) = (v(-1.0, 1.0, 0.0, 0.0), v(1.0, 1.0, 1.0, 0.0), v(1.0, -1.0, 1.0, 1.0), v(-1.0, -1.0, 0.0, 1.0));
//! let scene = Scene::new("quad", 4, 4, Wrap::both(WrapMode::Repeat), [0.0, 0.0, 0.0, 1.0],
//!                        vec![[a, b, c], [a, c, d]])?;
//! let image = render(&scene, &tex, &RenderOptions::with_mode(FilterMode::Trilinear), 1)?;
//! assert_eq!(image.pixel(0, 0), [255, 255, 255, 255]); // texel (0, 0), exactly
//! assert_eq!(image.pixel(1, 0), [0, 0, 0, 255]);
//! # Ok::<(), texrast::Error>(())
//! ```
#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used))]
// `!(x > 0.0)` is how this crate says "not positive, or NaN": the NaN case
// is the point, and `partial_cmp` would hide it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod aa;
pub mod bump;
pub mod camera;
pub mod error;
pub mod framebuffer;
// Fixtures of this repository's tests, benches and examples: not part of
// the documented interface.
#[doc(hidden)]
pub mod gallery;
pub mod plan;
pub mod raster;
pub mod render;
pub mod reference;
pub mod sampler;
pub mod scene;
#[cfg(feature = "scene")]
pub mod scene_file;
#[doc(hidden)]
pub mod scenes;
pub mod shade;
pub mod simd;
pub mod texture;
mod workers;

pub use aa::AaMode;
pub use bump::{BumpMaps, BumpMethod, BumpTextures, DudvMap, Embm, Emboss, HeightMap, Luminance, Material};
/// The vector types of the API (`Vec2` uv, `Vec4` colours).
pub use glam;
pub use error::{Error, Result};
pub use framebuffer::{Image, OutputEncoding};
pub use raster::{Interpolation, LodGranularity};
pub use render::{FrameReport, MAX_TILE_SIZE, RenderOptions, Renderer, WorkerPlacement, render};
pub use sampler::{FilterMode, LodModel, MaxAnisotropy, Sampler, SamplerDesc, UvDerivatives, Wrap, WrapMode};
pub use scene::{Scene, Triangle, Vertex};
pub use simd::InstructionSet;
#[cfg(feature = "scene")]
pub use scene_file::SceneFile;
pub use texture::{ColorEncoding, Texture, TextureSize};
