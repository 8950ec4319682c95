//! The resolve: sample colours to one output pixel, in f32, rounded once
//! (docs/scene-format.md: q = floor(clamp(x, 0, 1) * 255 + 0.5)).

use std::sync::atomic::{AtomicUsize, Ordering};

/// Sample colours in 8-bit units summed per channel (exact integers in
/// f32: up to 64 passes of 255 is far below 2^24).
pub(crate) type ColorSum = [f32; 4];

/// The channels of a packed RGBA8 colour as f32 in 8-bit units.
#[inline(always)]
pub(crate) fn unpack(c: u32) -> ColorSum {
    [(c & 0xFF) as f32, ((c >> 8) & 0xFF) as f32, ((c >> 16) & 0xFF) as f32, (c >> 24) as f32]
}

/// A packed RGBA8 colour's channels in four 16-bit lanes, so up to 257
/// colours sum without carries.
#[inline(always)]
pub(crate) fn spread(c: u32) -> u64 {
    let c = u64::from(c);
    (c & 0xFF) | ((c & 0xFF00) << 8) | ((c & 0xFF_0000) << 16) | ((c & 0xFF00_0000) << 24)
}

/// `acc += weight * c`.
#[inline(always)]
pub(crate) fn add_weighted(acc: &mut ColorSum, c: u32, weight: f32) {
    let c = unpack(c);
    for k in 0..4 {
        acc[k] += weight * c[k];
    }
}

/// How resolved pixels are written: linear, or sRGB-encoded after the
/// mean (the average is of linear light, as GL_FRAMEBUFFER_SRGB resolves).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Resolve {
    /// Encode R, G and B to sRGB before the rounding.
    pub srgb: bool,
}

impl Resolve {
    /// `sum / n` (8-bit units) rounded once to RGBA8.
    #[inline(always)]
    pub(crate) fn mean(self, sum: ColorSum, n: f32) -> u32 {
        self.pack(sum.map(|s| s / n))
    }

    /// The mean of sample colours (at most 257 of them), rounded once: a
    /// pixel whose samples all agree is that colour.
    #[inline(always)]
    pub(crate) fn mean_of(self, samples: &[u32]) -> u32 {
        let Some(&first) = samples.first() else { return 0 };
        if !self.srgb && samples.iter().all(|&c| c == first) {
            return first;
        }
        let sum = samples.iter().fold(0u64, |s, &c| s + spread(c));
        self.mean_of_sum(sum, samples.len() as u32)
    }

    /// Each pixel's mean of its `samples` colours (stored pixel by pixel)
    /// into `out`. The sample counts of the methods get their own loop, so
    /// the per-pixel test and sum unroll over a known length.
    pub(crate) fn means_of_pixels(self, colors: &[u32], samples: usize, out: &mut [u32]) {
        // Inlined at each literal count, so the common counts' loops have a
        // fixed trip count.
        #[inline(always)]
        fn each(r: Resolve, colors: &[u32], n: usize, out: &mut [u32]) {
            for (o, s) in out.iter_mut().zip(colors.chunks_exact(n)) {
                *o = r.mean_of(s);
            }
        }
        match samples {
            4 => each(self, colors, 4, out),
            8 => each(self, colors, 8, out),
            16 => each(self, colors, 16, out),
            n => each(self, colors, n.max(1), out),
        }
    }

    /// The mean of `n` colours (at most 257) whose channels were summed by
    /// [`spread`], rounded once. Linear output in exact integer
    /// arithmetic, which is what the f32 mean rounds to (a byte sum is
    /// exact in f32, and sum / n is never within f32's step of a half
    /// without being one): floor(sum / n + 1/2) = (2 sum + n) div 2n.
    #[inline(always)]
    pub(crate) fn mean_of_sum(self, sum: u64, n: u32) -> u32 {
        let lane = |k: u32| ((sum >> (16 * k)) & 0xFFFF) as u32;
        if self.srgb {
            return self.mean([0, 1, 2, 3].map(|k| lane(k) as f32), n as f32);
        }
        let round = |s: u32| (2 * s + n) / (2 * n);
        (0..4).fold(0, |c, k| c | (round(lane(k)) << (8 * k)))
    }

    /// A colour in 8-bit units rounded to RGBA8: in those units directly, so
    /// a mean that is exactly k + 0.5 rounds up as the rule says (going
    /// through x / 255 * 255 in f32 could land just below it).
    #[inline(always)]
    pub(crate) fn pack(self, c: ColorSum) -> u32 {
        // Non-negative after the clamp, so truncation is the floor (and a
        // plain conversion, where floor() is a libm call without SSE4.1).
        let q = |x: f32| (x.clamp(0.0, 255.0) + 0.5) as u32;
        let e = |x: f32| {
            if !self.srgb {
                return q(x);
            }
            let l = f64::from(x.clamp(0.0, 255.0)) / 255.0;
            q((crate::texture::linear_to_srgb(l) * 255.0) as f32)
        };
        // NaN clamps to NaN and floors to 0 as `as u32` saturates.
        e(c[0]) | (e(c[1]) << 8) | (e(c[2]) << 16) | (q(c[3]) << 24)
    }
}

/// The sample storage of a render (colour, depth, masks, fragments and
/// accumulators of the tiles being rendered), all workers together: its
/// current size and the largest it reached.
#[derive(Debug, Default)]
pub(crate) struct SampleMemory {
    current: AtomicUsize,
    peak: AtomicUsize,
}

impl SampleMemory {
    /// A worker's storage went from `old` to `new` bytes.
    pub(crate) fn resize(&self, old: usize, new: usize) {
        if new >= old {
            let now = self.current.fetch_add(new - old, Ordering::Relaxed) + (new - old);
            self.peak.fetch_max(now, Ordering::Relaxed);
        } else {
            self.current.fetch_sub(old - new, Ordering::Relaxed);
        }
    }

    /// The largest total reached.
    pub(crate) fn peak(&self) -> usize {
        self.peak.load(Ordering::Relaxed)
    }
}

/// Bytes of a vector's allocation.
pub(crate) fn bytes_of<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mean_of_exactly_half_rounds_up_once() {
        let r = Resolve { srgb: false };
        // (10 + 11) / 2 = 10.5 -> 11; (0 + 255 + 255 + 255) / 4 = 191.25 -> 191.
        assert_eq!(r.mean([21.0, 765.0, 0.0, 1020.0], 2.0) & 0xFF, 11);
        assert_eq!(r.mean([765.0, 0.0, 0.0, 1020.0], 4.0) & 0xFF, 191);
        assert_eq!(r.pack([f32::NAN, -3.0, 300.0, 255.0]), 0xFF_FF_00_00);
    }

    #[test]
    fn integer_mean_of_samples_equals_the_f32_mean_rounded_once() {
        let r = Resolve { srgb: false };
        let mut x = 0x1234_5678u32;
        for n in [1usize, 2, 3, 4, 8, 16, 64] {
            for _ in 0..200 {
                let samples: Vec<u32> = (0..n)
                    .map(|_| {
                        x ^= x << 13;
                        x ^= x >> 17;
                        x ^= x << 5;
                        x
                    })
                    .collect();
                let mut sum = [0.0; 4];
                for &c in &samples {
                    add_weighted(&mut sum, c, 1.0);
                }
                assert_eq!(r.mean_of(&samples), r.mean(sum, n as f32), "{samples:x?}");
            }
        }
        assert_eq!(r.mean_of(&[7; 16]), 7);
    }

    #[test]
    fn means_of_pixels_equal_each_pixels_mean_at_every_sample_count() {
        let mut x = 0x9E37_79B9u32;
        for srgb in [false, true] {
            let r = Resolve { srgb };
            for n in [1usize, 3, 4, 8, 16, 32] {
                let colors: Vec<u32> = (0..n * 7)
                    .map(|i| {
                        x ^= x << 13;
                        x ^= x >> 17;
                        x ^= x << 5;
                        // Some pixels all one colour, as interiors are.
                        if i / n % 2 == 0 { 0x8040_20FF } else { x }
                    })
                    .collect();
                let mut out = vec![0; 7];
                r.means_of_pixels(&colors, n, &mut out);
                let each: Vec<u32> = colors.chunks(n).map(|s| r.mean_of(s)).collect();
                assert_eq!(out, each, "{n} samples, srgb {srgb}");
            }
        }
    }

    #[test]
    fn srgb_resolve_encodes_the_linear_mean() {
        let r = Resolve { srgb: true };
        // Half of black and white is linear 0.5, sRGB 188 (not 128).
        assert_eq!(r.mean([255.0, 255.0, 255.0, 510.0], 2.0), 0xFF_BC_BC_BC);
    }

    #[test]
    fn sample_memory_keeps_the_peak_of_the_total() {
        let m = SampleMemory::default();
        m.resize(0, 100);
        m.resize(0, 50);
        m.resize(100, 10);
        m.resize(0, 30);
        assert_eq!(m.peak(), 150);
    }
}
