//! Sample positions: offsets from a pixel's top-left corner, in pixels
//! (docs/scene-format.md's table), and their 1/256 fixed-point form.

use crate::raster::SUBPIXEL;

/// Vulkan's standard 4-sample positions (also `rgss4`'s).
pub(crate) const STANDARD4: [[f64; 2]; 4] = [[0.375, 0.125], [0.875, 0.375], [0.125, 0.625], [0.625, 0.875]];

/// Vulkan's standard 8-sample positions.
pub(crate) const STANDARD8: [[f64; 2]; 8] = [
    [0.5625, 0.3125],
    [0.4375, 0.6875],
    [0.8125, 0.5625],
    [0.3125, 0.1875],
    [0.1875, 0.8125],
    [0.0625, 0.4375],
    [0.6875, 0.9375],
    [0.9375, 0.0625],
];

/// The F x F ordered grid, row by row: ((i + 0.5) / F, (j + 0.5) / F).
pub(crate) fn ordered_grid(f: u32) -> Vec<[f64; 2]> {
    let at = |k: u32| (k as f64 + 0.5) / f as f64;
    (0..f).flat_map(|j| (0..f).map(move |i| [at(i), at(j)])).collect()
}

/// The radical inverse of `k` in base `b` (`halton(0, b) = 0`).
pub(crate) fn halton(mut k: u32, b: u32) -> f64 {
    let (mut x, mut scale) = (0.0, 1.0 / b as f64);
    while k > 0 {
        x += (k % b) as f64 * scale;
        k /= b;
        scale /= b as f64;
    }
    x
}

/// Pass `k` of `accum:N`: (frac(halton2(k) + 0.5), frac(halton3(k) + 0.5)),
/// so pass 0 samples the pixel centre.
pub(crate) fn accum_position(k: u32) -> [f64; 2] {
    let f = |x: f64| (x + 0.5).fract();
    [f(halton(k, 2)), f(halton(k, 3))]
}

/// A position in 1/256 pixel units, rounded to the nearest.
pub(crate) fn to_fixed(p: [f64; 2]) -> [i64; 2] {
    p.map(|c| (c * SUBPIXEL as f64).round() as i64)
}

/// The translation that puts sample `p` where the pixel centre is: the
/// one-sample rasterizer then covers and interpolates at `p`.
pub(crate) fn centre_shift(p: [f64; 2]) -> [i64; 2] {
    let f = to_fixed(p);
    [SUBPIXEL / 2 - f[0], SUBPIXEL / 2 - f[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accum_pass_zero_is_the_centre_and_passes_are_distinct_halton_points() {
        assert_eq!(accum_position(0), [0.5, 0.5]);
        assert_eq!(accum_position(1), [0.0, 0.5 + 1.0 / 3.0]);
        assert_eq!(halton(6, 2), 0.375);
        let p: Vec<[i64; 2]> = (0..64).map(|k| to_fixed(accum_position(k))).collect();
        for (a, pa) in p.iter().enumerate() {
            assert!(p[a + 1..].iter().all(|pb| pb != pa), "pass {a} repeats");
        }
    }

    #[test]
    fn ordered_grids_are_the_tables_rows() {
        assert_eq!(ordered_grid(2), vec![[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]);
        let g = ordered_grid(4);
        assert_eq!((g[1], g[4], g[15]), ([0.375, 0.125], [0.125, 0.375], [0.875, 0.875]));
        assert_eq!(centre_shift([0.25, 0.75]), [64, -64]);
    }
}
