//! Rasterization: clipping, triangle setup and interpolation.

pub mod clip;
pub mod interpolate;
pub mod prepare;
pub mod setup;

pub use clip::{ClipVertex, MAX_PIXEL_COORD, Polygon, clip_triangle, guard_band};
pub use interpolate::{Interpolation, LodGranularity, PixelUv, to_uv_derivatives};
pub use setup::{Edge, Plane, SUBPIXEL, SUBPIXEL_BITS, EnvPlanes, ScreenVertex, TriangleSetup, ndc_to_pixel};
pub use prepare::{Piece, Target, prepare, prepare_range, prepare_range_on, rebase, rebased_uv};
