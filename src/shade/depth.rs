//! The depth test LESS of one span against a tile's depth buffer, as a bit
//! mask of the visible pixels; the buffer takes the passing depths.
//!
//! Pixel `k`'s depth is `(z0 + k * dz) as f32` (f64 from the span start, so
//! no drift; rounded to the f32 the buffer stores). The lane form tests a
//! vector of pixels per compare (four with SSE4.1, eight with AVX2 and the
//! AVX-512 sets, whose tile loops are eight-lane code);
//! [`test_span_scalar`] is the reference it is tested against bit for bit.

use crate::simd::Simd;
#[cfg(target_arch = "x86_64")]
use crate::simd::Vector;

/// Tests pixels `0..d.len()` (at most 64) of a span whose depth starts at
/// `z0` and steps by `dz`; returns bit `k` set when pixel `k` passes
/// (`z < d[k]`, so NaN never passes) and writes its depth into `d[k]`.
#[inline(always)]
pub(crate) fn test_span<S: Simd>(simd: S, d: &mut [f32], z0: f64, dz: f64) -> u64 {
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(avx2) = simd.avx2() {
            return test_span_lanes(avx2.v8(), d, z0, dz);
        }
        if let Some(sse) = simd.sse41() {
            return test_span_lanes(sse.v4(), d, z0, dz);
        }
    }
    let _ = simd;
    test_span_scalar(d, z0, dz)
}

/// The scalar form of [`test_span`].
#[inline]
pub fn test_span_scalar(d: &mut [f32], z0: f64, dz: f64) -> u64 {
    test_pixels(d, z0, dz, 0)
}

/// Pixels `first..first + d.len()` of the span (`d` holds their depths),
/// their bits at `first + k`; `first + d.len() <= 64`.
#[inline]
fn test_pixels(d: &mut [f32], z0: f64, dz: f64, first: usize) -> u64 {
    debug_assert!(first + d.len() <= 64);
    let mut visible = 0u64;
    for (k, d) in d.iter_mut().enumerate().take(64 - first.min(64)) {
        let z = (z0 + (first + k) as f64 * dz) as f32;
        let pass = z < *d;
        *d = if pass { z } else { *d };
        visible |= u64::from(pass) << (first + k);
    }
    visible
}

/// [`test_span`] a vector of pixels at a time.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn test_span_lanes<V: Vector>(v: V, d: &mut [f32], z0: f64, dz: f64) -> u64 {
    let n = d.len().min(64);
    let d = &mut d[..n];
    let groups = n / V::N;
    let mut visible = 0u64;
    for g in 0..groups {
        let k = g * V::N;
        let (z, old) = (v.depths(z0, dz, k), v.load(d, k));
        let kept = v.select(v.lt_mask(z, old), z, old);
        d[k..k + V::N].copy_from_slice(v.to_fa(kept).as_ref());
        visible |= u64::from(v.lt_bits(z, old)) << k;
    }
    // The last pixels, from z0 like the rest (not restarted at z0 + k dz,
    // which could round differently).
    visible | test_pixels(&mut d[groups * V::N..], z0, dz, groups * V::N)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`test_span`]'s scalar result, after checking that every lane
    /// form this CPU runs gives the same mask and buffer bit for bit (at
    /// least the SSE4.1 one on x86_64: this fails rather than skip it).
    fn test_span_on(d: &mut [f32], z0: f64, dz: f64) -> u64 {
        let before = d.to_vec();
        let visible = test_span(crate::simd::Portable, d, z0, dz);
        #[cfg(target_arch = "x86_64")]
        {
            agrees(crate::simd::Sse41::new().expect("an x86_64 test machine has SSE4.1"), &before, d, visible, z0, dz);
            if let Some(avx2) = crate::simd::Avx2::new() {
                agrees(avx2, &before, d, visible, z0, dz);
            }
        }
        visible
    }

    /// [`test_span`] on `s` from `before` gives `visible` and `after`.
    #[cfg(target_arch = "x86_64")]
    fn agrees<S: Simd>(s: S, before: &[f32], after: &[f32], visible: u64, z0: f64, dz: f64) {
        let mut d = before.to_vec();
        assert_eq!(test_span(s, &mut d, z0, dz), visible, "{s:?}: len {} dz {dz}", d.len());
        let bits = |x: &[f32]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&d), bits(after), "{s:?}: len {} dz {dz}", d.len());
    }

    /// SplitMix64 values in [0, 1) as f32 buffer contents.
    fn values(seed: u64, n: usize) -> Vec<f32> {
        (0..n as u64).map(|k| (crate::reference::mix64(seed ^ k) >> 40) as f32 / (1u64 << 24) as f32).collect()
    }

    #[test]
    fn span_test_equals_the_scalar_form_bit_for_bit() {
        let steps = [0.0, 1e-3, -2.5e-3, 1e-9, 0.03, f64::NAN, -0.017];
        for len in 0..=64 {
            for (s, &dz) in steps.iter().enumerate() {
                let z0 = 0.5 + 0.01 * s as f64;
                let mut a = values((len * 8 + s) as u64, len);
                // Some equal depths: LESS must reject them.
                for k in (0..len).step_by(5) {
                    a[k] = (z0 + k as f64 * dz) as f32;
                }
                let mut b = a.clone();
                let (va, vb) = (test_span_on(&mut a, z0, dz), test_span_scalar(&mut b, z0, dz));
                assert_eq!(va, vb, "len {len} dz {dz}");
                assert_eq!(a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), b.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn only_nearer_pixels_pass_and_are_written() {
        let mut d = vec![0.5f32; 10];
        d[3] = 0.1;
        let v = test_span_on(&mut d, 0.2, 0.05);
        // z(k) = 0.2 + 0.05 k: passes while < 0.5 (k <= 5, z(6) = 0.5 fails), except k = 3 (0.35 > 0.1).
        assert_eq!(v, 0b11_0111);
        assert_eq!(d[0], 0.2);
        assert_eq!(d[3], 0.1);
        assert_eq!(d[9], 0.5);
        let mut n = vec![1.0f32; 4];
        assert_eq!(test_span_on(&mut n, f64::NAN, 0.0), 0, "NaN depth never passes");
        assert_eq!(n, vec![1.0; 4]);
    }
}
