//! Packing a piece's visible spans into runs.
//!
//! A span is one row's visible pixels of a piece in a tile. Small
//! triangles have short spans (the tunnel's average about eleven pixels),
//! and a run per span would leave most of a kernel's sixteen-lane groups
//! to padding and pay the run's set-up per span. So consecutive spans
//! share a run until the next would not fit, across rows and pieces (a
//! draw has one kernel; each span's coordinates come from its own piece);
//! the run is shaded into a buffer and each span copied to its row. A run
//! that holds one span is shaded straight into the tile, so full tile rows
//! cost no copy.
//!
//! Colours land in the order the spans were pushed: runs are shaded in
//! order and a run's spans copied in order. So where a later piece passed
//! the depth test over an earlier one (the test and the depth write happen
//! at push time), its colour is the one that stays, as without packing.

use super::{ShadeParams, SpanLanes, run_coords};
use crate::raster::Piece;
use crate::sampler::{RUN_LEN, Run, SampleKernel};
use crate::simd::{Lanes, Simd, WithSimd};

/// Where a span of the run goes.
#[derive(Debug, Clone, Copy, Default)]
struct Span {
    /// Its first pixel in the tile's colour buffer.
    dst: u32,
    /// Its first lane in the run.
    lane: u8,
    /// Its length in pixels (1..=RUN_LEN).
    len: u8,
}

/// A run being filled with spans (module docs), shaded with the vector
/// groups of the instruction set `S` the tile loop runs on.
pub(super) struct SpanPacker {
    run: Run,
    /// The environment coordinates of the run's pixels (EMBM draws).
    env: Run,
    spans: [Span; RUN_LEN],
    count: usize,
    /// The shaded run before its spans are copied out; eight lanes of
    /// slack so the copy moves whole groups of eight.
    out: [u32; RUN_LEN + 8],
}

impl Default for SpanPacker {
    fn default() -> Self {
        Self {
            run: Run::default(),
            env: Run::default(),
            spans: [Span::default(); RUN_LEN],
            count: 0,
            out: [0; RUN_LEN + 8],
        }
    }
}

impl SpanPacker {
    /// Adds pixels `a..b` of row `j` of `piece` (at most [`RUN_LEN`]),
    /// whose colours go to `color[dst..dst + b - a]`;
    /// shades the run first when they would not fit.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push<K: SampleKernel, const DERIVS: bool, S: Simd>(
        &mut self,
        simd: S,
        kernel: &K,
        piece: &Piece,
        params: ShadeParams,
        (a, b, j): (u32, u32, u32),
        dst: usize,
        color: &mut [u32],
    ) {
        let n = (b - a) as usize;
        if self.run.len() + n > RUN_LEN {
            self.flush::<K, DERIVS, S>(simd, kernel, color);
        }
        let lane = self.run.len();
        let at = SpanLanes { a, b, j, lane };
        run_coords_on::<DERIVS, S>(simd, piece, params, at, &mut self.run, Some(&mut self.env));
        self.spans[self.count] = Span { dst: dst as u32, lane: lane as u8, len: n as u8 };
        self.count += 1;
    }

    /// Shades the run's spans into `color` and empties it.
    #[inline(always)]
    pub(super) fn flush<K: SampleKernel, const DERIVS: bool, S: Simd>(
        &mut self,
        simd: S,
        kernel: &K,
        color: &mut [u32],
    ) {
        if self.count == 0 {
            return;
        }
        if K::PADDED_TAIL {
            self.run.pad_tail_of(DERIVS);
        }
        let n = self.run.len();
        if self.count == 1 {
            let dst = self.spans[0].dst as usize;
            kernel.shade_run_env(simd, &self.run, &self.env, &mut color[dst..dst + n]);
        } else {
            kernel.shade_run_env(simd, &self.run, &self.env, &mut self.out[..n]);
            for s in &self.spans[..self.count] {
                let (dst, lane, len) = (s.dst as usize, s.lane as usize, s.len as usize);
                copy_span(simd, &mut color[dst..dst + len], &self.out[lane..lane + len + 8]);
            }
        }
        self.run.set_len(0);
        self.count = 0;
    }
}

/// [`run_coords`] with the widest f64 lanes `S` proves: AVX-512 F's eight
/// or AVX2's four (each a function of its own, since the tile loop's
/// shading closure does not take the root's features).
#[inline(always)]
fn run_coords_on<const DERIVS: bool, S: Simd>(
    simd: S,
    piece: &Piece,
    params: ShadeParams,
    at: SpanLanes,
    run: &mut Run,
    env: Option<&mut Run>,
) {
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd;
    #[cfg(target_arch = "x86_64")]
    if simd.avx512().is_some() {
        // SAFETY: the Avx512 token proves AVX2 and AVX-512 F.
        return unsafe { super::run_coords_avx512::<DERIVS>(piece, params, at, run, env) };
    } else if simd.avx2().is_some() {
        // SAFETY: the Avx2 token proves AVX2.
        return unsafe { super::run_coords_avx2::<DERIVS>(piece, params, at, run, env) };
    }
    run_coords::<DERIVS>(piece, params, at, run, env);
}

/// uv and, with `derivs`, derivatives of pixels `a..b` of row `j` of
/// `piece` into the lanes from `lane` of `run` (at most to [`RUN_LEN`]),
/// which then ends there, and the same of its (s, t) into `env` when it
/// has them (EMBM): the tile loop's stepped span formula on the widest f64
/// lanes of `lanes`, for anti-aliasing's fragments shaded at their pixel
/// centres.
#[allow(clippy::too_many_arguments)]
pub(crate) fn span_coords(
    lanes: Lanes,
    derivs: bool,
    piece: &Piece,
    params: ShadeParams,
    (a, b, j): (u32, u32, u32),
    lane: usize,
    run: &mut Run,
    env: Option<&mut Run>,
) {
    lanes.dispatch(SpanCoords { derivs, piece, params, at: SpanLanes { a, b, j, lane }, run, env });
}

/// [`span_coords`] in a set's root.
struct SpanCoords<'a> {
    derivs: bool,
    piece: &'a Piece,
    params: ShadeParams,
    at: SpanLanes,
    run: &'a mut Run,
    env: Option<&'a mut Run>,
}

impl WithSimd for SpanCoords<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Self { derivs, piece, params, at, run, env } = self;
        if derivs {
            run_coords_on::<true, S>(simd, piece, params, at, run, env);
        } else {
            run_coords_on::<false, S>(simd, piece, params, at, run, env);
        }
    }
}

/// `dst.copy_from_slice(&src[..dst.len()])`, with AVX2 in masked groups of
/// eight (`src` has eight values of slack): spans are short, and a copy of
/// variable length is a call to memmove.
#[inline(always)]
fn copy_span<S: Simd>(simd: S, dst: &mut [u32], src: &[u32]) {
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd;
    #[cfg(target_arch = "x86_64")]
    if let Some(avx2) = simd.avx2() {
        use crate::simd::Vector;
        let v = avx2.v8();
        for (k, d) in dst.chunks_mut(8).enumerate() {
            if let Some(eight) = src.get(8 * k..8 * k + 8).and_then(|s| <&[u32; 8]>::try_from(s).ok()) {
                v.store(d, eight);
            }
        }
        return;
    }
    dst.copy_from_slice(&src[..dst.len()]);
}
