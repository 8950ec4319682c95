//! texrast: a pure-CPU reference texture sampler and rasterizer.
#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod error;
pub mod reference;
pub mod sampler;
pub mod scene;
pub mod texture;

pub use error::{Error, Result};
pub use sampler::{FilterMode, LodModel, Sampler, SamplerDesc, UvDerivatives, Wrap, WrapMode};
pub use texture::{ColorEncoding, Texture, TextureSize};
