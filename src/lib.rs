//! texrast: a pure-CPU reference texture sampler and rasterizer.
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
pub mod texture;

pub use aa::AaMode;
pub use error::{Error, Result};
pub use framebuffer::Image;
pub use raster::{Interpolation, LodGranularity};
pub use render::{RenderOptions, Renderer, render};
pub use sampler::{FilterMode, LodModel, Sampler, SamplerDesc, UvDerivatives, Wrap, WrapMode};
pub use scene::{Scene, Triangle, Vertex};
pub use texture::{ColorEncoding, Texture, TextureSize};
