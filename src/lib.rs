//! texrast: a pure-CPU reference texture sampler and rasterizer.
//!
//! It renders textured triangles the way a GPU does (point, bilinear,
//! mip, trilinear, anisotropic and EWA filtering; perspective-correct
//! setup with homogeneous clipping; a tiled framebuffer rendered in
//! parallel, bit-identical for any thread count), and measures every
//! mode against an f64 ground truth ([`reference`]).
//!
//! The pipeline, one module per stage: [`scene`] (clip-space triangles) ->
//! [`raster`] (clip, fixed-point setup, perspective-correct uv and analytic
//! derivatives) -> [`shade`] (the one place the sampler is called) ->
//! [`sampler`] (LOD models and filters) -> [`texture`] (RGBA8 store, box mip
//! chain) -> [`framebuffer`] (64x64 tiles, resolve). [`plan`] decides which
//! stages and buffers a render needs.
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
pub mod error;
pub mod framebuffer;
pub mod gallery;
pub mod plan;
pub mod raster;
pub mod render;
pub mod reference;
pub mod sampler;
pub mod scene;
#[cfg(feature = "scene")]
pub mod scene_file;
pub mod scenes;
pub mod shade;
pub mod simd;
pub mod texture;

pub use aa::AaMode;
/// The vector types of the API (`Vec2` uv, `Vec4` colours).
pub use glam;
pub use error::{Error, Result};
pub use framebuffer::Image;
pub use raster::{Interpolation, LodGranularity};
pub use render::{RenderOptions, Renderer, render};
pub use sampler::{FilterMode, LodModel, Sampler, SamplerDesc, UvDerivatives, Wrap, WrapMode};
pub use scene::{Scene, Triangle, Vertex};
pub use simd::InstructionSet;
pub use texture::{ColorEncoding, Texture, TextureSize};
