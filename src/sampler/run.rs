//! A run: the coordinates of up to one tile row of pixels, as a structure
//! of arrays so four-pixel groups load each quantity with one instruction.

use super::lod::UvDerivatives;
use super::texels::{GROUP, Group};
use glam::Vec2;

/// The most pixels in one run (a tile row).
pub const RUN_LEN: usize = 64;

// A run is a whole number of groups (each_group copies whole groups).
const _: () = assert!(RUN_LEN.is_multiple_of(GROUP));

/// uv and derivatives of `len` pixels, one array per component.
#[derive(Debug, Clone)]
pub struct Run {
    len: usize,
    pub(crate) u: [f32; RUN_LEN],
    pub(crate) v: [f32; RUN_LEN],
    pub(crate) dudx: [f32; RUN_LEN],
    pub(crate) dvdx: [f32; RUN_LEN],
    pub(crate) dudy: [f32; RUN_LEN],
    pub(crate) dvdy: [f32; RUN_LEN],
}

impl Default for Run {
    fn default() -> Self {
        let z = [0.0; RUN_LEN];
        Self { len: 0, u: z, v: z, dudx: z, dvdx: z, dudy: z, dvdy: z }
    }
}

impl Run {
    /// The number of pixels.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Sets the number of pixels (at most [`RUN_LEN`]); components past the
    /// old length keep whatever they held.
    #[inline(always)]
    pub fn set_len(&mut self, n: usize) {
        self.len = n.min(RUN_LEN);
    }

    /// The length rounded up to a whole group of sixteen (at most
    /// [`RUN_LEN`], a multiple of sixteen): the lanes a kernel may read.
    #[inline(always)]
    pub fn padded_len(&self) -> usize {
        (self.len.div_ceil(16) * 16).min(RUN_LEN)
    }

    /// Copies the last pixel into the lanes `len..padded_len()`, so a
    /// kernel's last group of eight or sixteen can run whole: those lanes
    /// filter like the last pixel (the same levels, so a group that shares
    /// levels still does) and their results are dropped. Each lane's
    /// result depends only on its own inputs, so padding changes no pixel.
    #[inline(always)]
    pub fn pad_tail(&mut self) {
        self.pad_tail_of(true);
    }

    /// [`Self::pad_tail`] of uv only, or (`derivatives`) of every
    /// component: a run whose derivatives are not set pads only uv.
    #[inline(always)]
    pub fn pad_tail_of(&mut self, derivatives: bool) {
        let (n, end) = (self.len, self.padded_len());
        if n == 0 || n == end {
            return;
        }
        let pad = |c: &mut [f32; RUN_LEN]| {
            let last = c[n - 1];
            c[n..end].fill(last);
        };
        pad(&mut self.u);
        pad(&mut self.v);
        if derivatives {
            for c in [&mut self.dudx, &mut self.dvdx, &mut self.dudy, &mut self.dvdy] {
                pad(c);
            }
        }
    }

    /// Pixel `k`'s uv.
    #[inline(always)]
    pub fn uv(&self, k: usize) -> Vec2 {
        Vec2::new(self.u[k], self.v[k])
    }

    /// Pixel `k`'s derivatives.
    #[inline(always)]
    pub fn derivatives(&self, k: usize) -> UvDerivatives {
        UvDerivatives::new(self.dudx[k], self.dvdx[k], self.dudy[k], self.dvdy[k])
    }

    /// Every pixel's derivatives as structs, written in one pass before
    /// they are used. Kernels that take `&UvDerivatives` per pixel read
    /// them from here: a struct built from the four arrays just before the
    /// call is four 4-byte stores that the callee reloads as 8-byte pairs,
    /// which store-to-load forwarding cannot serve (a stall per pixel that
    /// made EWA 1.5x slower through this path than from a slice).
    #[inline(always)]
    pub fn derivatives_all(&self) -> [UvDerivatives; RUN_LEN] {
        std::array::from_fn(|k| self.derivatives(k))
    }

    /// Sets pixel `k`'s uv.
    #[inline(always)]
    pub fn set_uv(&mut self, k: usize, uv: Vec2) {
        self.u[k] = uv.x;
        self.v[k] = uv.y;
    }

    /// Sets pixel `k`'s derivatives.
    #[inline(always)]
    pub fn set_derivatives(&mut self, k: usize, d: UvDerivatives) {
        self.dudx[k] = d.duv_dx.x;
        self.dvdx[k] = d.duv_dx.y;
        self.dudy[k] = d.duv_dy.x;
        self.dvdy[k] = d.duv_dy.y;
    }
}

/// Fills `out` (the run's pixels) from pixel `start` (a multiple of 4)
/// four at a time with `four(k)` for pixels `k..k + 4`, and the last
/// `(len - start) % 4` one at a time with `one(k)`.
#[inline(always)]
pub(crate) fn by_groups_from(
    run: &Run,
    out: &mut [u32],
    start: usize,
    mut four: impl FnMut(usize) -> [u32; 4],
    mut one: impl FnMut(usize) -> u32,
) {
    let n = run.len().min(out.len());
    let start = start.min(n);
    let end = start + (n - start) / 4 * 4;
    for (g, o) in out[start..end].chunks_exact_mut(4).enumerate() {
        o.copy_from_slice(&four(start + 4 * g));
    }
    for (k, o) in out.iter_mut().enumerate().take(n).skip(end) {
        *o = one(k);
    }
}

/// The coordinates and derivatives of a group of [`GROUP`] pixels, one
/// array per quantity (as a run holds them, so lanes load them whole).
pub(crate) struct GroupCoords {
    pub(crate) u: Group<f32>,
    pub(crate) v: Group<f32>,
    /// `[dudx, dvdx, dudy, dvdy]`.
    pub(crate) d: [Group<f32>; 4],
}

impl GroupCoords {
    /// Pixel `k`'s derivatives.
    #[inline(always)]
    pub(crate) fn derivatives(&self, k: usize) -> UvDerivatives {
        UvDerivatives::new(self.d[0][k], self.d[1][k], self.d[2][k], self.d[3][k])
    }
}

/// What [`each_group`] computes for a group of [`GROUP`] pixels (a trait,
/// not a closure: its `#[inline(always)]` body is compiled into the
/// instruction set's root, where a closure this large would stay a
/// call compiled without the root's features).
pub(crate) trait GroupOp {
    /// One pixel's result.
    type Out: Copy;
    /// The results of the pixels of `g`.
    fn group(&self, g: &GroupCoords) -> Group<Self::Out>;
}

/// `op` of each group of [`GROUP`] pixels of `run` into `out`. The last
/// group is padded with its last pixel, so padding lanes read the levels
/// the real ones do; their results land in `out` past the run's length,
/// which callers ignore.
#[inline(always)]
pub(crate) fn each_group<Op: GroupOp>(run: &Run, out: &mut [Op::Out; RUN_LEN], op: Op) {
    let n = run.len();
    let mut k0 = 0;
    while k0 < n {
        let g = GroupCoords {
            u: group_at(&run.u, k0, n),
            v: group_at(&run.v, k0, n),
            d: [group_at(&run.dudx, k0, n), group_at(&run.dvdx, k0, n), group_at(&run.dudy, k0, n), group_at(&run.dvdy, k0, n)],
        };
        // The whole group, padding lanes too (RUN_LEN is a whole number of
        // groups): a copy of fixed size, not a call to memmove.
        out[k0..k0 + GROUP].copy_from_slice(&op.group(&g));
        k0 += GROUP;
    }
}

/// Lanes `k0..k0 + GROUP` of a run's component `c` of `n` pixels, past
/// the last pixel its value: one copy of a whole group, lane by lane only
/// for the last group of a run.
#[inline(always)]
fn group_at(c: &[f32; RUN_LEN], k0: usize, n: usize) -> Group<f32> {
    let mut g = [0.0; GROUP];
    if k0 + GROUP <= n {
        g.copy_from_slice(&c[k0..k0 + GROUP]);
    } else {
        for (k, g) in g.iter_mut().enumerate() {
            *g = c[(k0 + k).min(n - 1)];
        }
    }
    g
}

/// `out[k] = f(uv, derivatives)` for each pixel of the run, the derivatives
/// read from [`Run::derivatives_all`].
#[inline(always)]
pub(crate) fn each_pixel(run: &Run, out: &mut [u32], mut f: impl FnMut(Vec2, &UvDerivatives) -> u32) {
    let ds = run.derivatives_all();
    for (k, (o, d)) in out.iter_mut().zip(&ds).enumerate().take(run.len()) {
        *o = f(run.uv(k), d);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_copies_the_last_pixel_up_to_a_whole_sixteen() {
        let mut run = Run::default();
        run.set_len(19);
        for k in 0..19 {
            run.set_uv(k, Vec2::new(k as f32, -(k as f32)));
            run.set_derivatives(k, UvDerivatives::new(k as f32, 1.0, 2.0, 3.0));
        }
        assert_eq!(run.padded_len(), 32);
        run.pad_tail();
        for k in 19..32 {
            assert_eq!((run.uv(k), run.derivatives(k)), (run.uv(18), run.derivatives(18)), "lane {k}");
        }
        assert_eq!(run.u[32], 0.0, "nothing past the padded length");
        // Without derivatives only uv is padded; a full run needs nothing.
        run.set_len(3);
        run.pad_tail_of(false);
        assert_eq!((run.uv(15), run.dudx[15]), (run.uv(2), 15.0));
        run.set_len(RUN_LEN);
        assert_eq!(run.padded_len(), RUN_LEN);
        let before = run.clone();
        run.pad_tail();
        assert_eq!(run.u, before.u);
    }
}
