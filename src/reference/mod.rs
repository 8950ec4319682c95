//! The ground truth and image metrics: an integrator independent of the
//! rasterizer ([`render_truth`]; [`render_truth_material`] for bump-mapped
//! materials) and the numbers that judge a render against it
//! ([`compare`], [`psnr`], [`difference_image`], FLIP behind the `flip`
//! feature).

mod bump;
mod metrics;
mod sat;
mod truth;

#[cfg(feature = "flip")]
pub use metrics::flip;
pub use metrics::{ErrorStats, PSNR_CAP_DB, compare, difference_image, psnr, rmse, truth_rmse};
pub use bump::{TruthBump, TruthMaterial};
pub use truth::{
    MAX_TRUTH_GRID, Truth, TruthOptions, TruthStats, render_truth, render_truth_material,
};
#[cfg(test)]
pub(crate) use truth::mix64;
