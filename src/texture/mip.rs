//! The mip chain: each level the box-filtered previous one.
//!
//! Level `l + 1` is resampled from level `l` with a box filter whose support
//! is exactly the destination texel's footprint in the source: destination
//! texel `j` of a side shrinking from `n` to `m = max(1, floor(n / 2))`
//! covers source interval `[j * n / m, (j + 1) * n / m)`, and each source
//! texel weighs by its overlap with that interval divided by `n / m`. For an
//! even side this is exactly the 2x2 mean; for an odd side the footprint is
//! wider than two texels (e.g. 75 -> 37 averages 2.03 texels), centres map
//! exactly (`(j + 0.5) * n / m`), the weights sum to 1 and nothing shifts by
//! half a texel. Filtering happens on linear values in f32 (sRGB textures
//! are decoded first and re-encoded per level, GL 4.6 section 8.14.4), and
//! each level is computed from the unquantised previous level.

use glam::Vec4;

/// Per destination index: the first source index and the weights of the
/// source texels it covers.
pub(crate) struct AxisWeights {
    taps: Vec<(u32, Vec<f32>)>,
}

impl AxisWeights {
    /// Box weights for shrinking a side from `n` to `m` texels (`m <= n`).
    pub(crate) fn new(n: u32, m: u32) -> Self {
        let ratio = n as f64 / m as f64;
        let taps = (0..m)
            .map(|j| {
                let lo = j as f64 * ratio;
                let hi = (j as f64 + 1.0) * ratio;
                let first = lo.floor() as u32;
                let last = ((hi.ceil() as u32).min(n)).max(first + 1);
                let w: Vec<f32> = (first..last)
                    .map(|i| {
                        let overlap = (hi.min(i as f64 + 1.0) - lo.max(i as f64)).max(0.0);
                        (overlap / ratio) as f32
                    })
                    .collect();
                (first, w)
            })
            .collect();
        Self { taps }
    }

    /// Iterates `(first source index, weights)` per destination index.
    pub(crate) fn taps(&self) -> &[(u32, Vec<f32>)] {
        &self.taps
    }
}

/// Resamples an `n_w x n_h` image (rows provided by `src_row`) down to
/// `m_w x m_h` with the box filter described in the module docs.
pub(crate) fn box_resample(
    (n_w, n_h): (u32, u32),
    (m_w, m_h): (u32, u32),
    src_row: impl Fn(u32, &mut [Vec4]),
) -> Vec<Vec4> {
    let wx = AxisWeights::new(n_w, m_w);
    let wy = AxisWeights::new(n_h, m_h);
    let mut out = Vec::with_capacity(m_w as usize * m_h as usize);
    let mut row = vec![Vec4::ZERO; n_w as usize];
    let mut column_sum = vec![Vec4::ZERO; n_w as usize];
    for (first_y, weights_y) in wy.taps() {
        column_sum.fill(Vec4::ZERO);
        for (k, &wgt) in weights_y.iter().enumerate() {
            src_row(first_y + k as u32, &mut row);
            for (acc, &t) in column_sum.iter_mut().zip(&row) {
                *acc += t * wgt;
            }
        }
        for (first_x, weights_x) in wx.taps() {
            let mut acc = Vec4::ZERO;
            for (k, &wgt) in weights_x.iter().enumerate() {
                acc += column_sum[*first_x as usize + k] * wgt;
            }
            out.push(acc);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_side_weights_are_the_two_texel_mean() {
        let w = AxisWeights::new(8, 4);
        for (j, (first, wts)) in w.taps().iter().enumerate() {
            assert_eq!(*first, 2 * j as u32);
            assert_eq!(wts, &vec![0.5, 0.5]);
        }
    }

    #[test]
    fn odd_side_weights_are_box_overlaps_that_sum_to_one() {
        // 5 -> 2: boxes [0, 2.5) and [2.5, 5), weights overlap / 2.5.
        let w = AxisWeights::new(5, 2);
        assert_eq!(w.taps()[0], (0, vec![0.4, 0.4, 0.2]));
        assert_eq!(w.taps()[1], (2, vec![0.2, 0.4, 0.4]));
        for n in [3u32, 75, 199, 301] {
            let m = n / 2;
            let w = AxisWeights::new(n, m);
            for (j, (first, wts)) in w.taps().iter().enumerate() {
                let sum: f32 = wts.iter().sum();
                assert!((sum - 1.0).abs() < 1e-5, "n {n} j {j} sum {sum}");
                // Mirror symmetry: no shift towards either end.
                let (mfirst, mwts) = &w.taps()[m as usize - 1 - j];
                let mut rev = mwts.clone();
                rev.reverse();
                assert_eq!(n - (mfirst + mwts.len() as u32), *first);
                for (a, b) in wts.iter().zip(&rev) {
                    assert!((a - b).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn one_texel_side_stays_one_texel() {
        let w = AxisWeights::new(1, 1);
        assert_eq!(w.taps()[0], (0, vec![1.0]));
    }
}
