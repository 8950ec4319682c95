//! Exact integrals of the BILINEAR reconstruction of level 0 over
//! axis-aligned boxes in texel space, with the wrap mode applied to the
//! infinite texel lattice, from one summed-area table (Crow, "Summed-area
//! tables for texture mapping", SIGGRAPH 1984) in f64.
//!
//! In texel coordinates `s = u W - 0.5` the reconstruction is
//! `f(s, t) = sum_ab T_ab hat(s - a) hat(t - b)`, so the integral over
//! `[s0, s1] x [t0, t1]` is `sum_ab T_ab (c(s1; a) - c(s0; a)) (c(t1; b) -
//! c(t0; b))` with `c(s; a) = integral of hat(x - a) up to s`. For
//! `k = floor(s)`, `phi = s - k`: `c = 1` for `a < k`,
//! `cA = 1/2 + phi - phi^2/2` at `a = k`, `cB = phi^2/2` at `a = k + 1`, 0
//! above; i.e. `(1 - cA) P(k) + (cA - cB) P(k+1) + cB P(k+2)` in terms of
//! signed prefix sums `P(k) = sum over [0, k)` (minus the sum over `[k, 0)`
//! for `k < 0`), and the constant that an origin at minus infinity would add
//! cancels in the box difference. Prefix sums of the wrapped lattice reduce
//! to prefix sums of the image: repeat `P(qn + r) = q P(n) + P(r)`; mirror
//! (period 2n) adds the mirrored half as `P(n) - P(2n - r)`; clamp extends
//! the edge texels linearly.

use crate::sampler::{Wrap, WrapMode};
use crate::texture::LinearImage;

/// Largest `(W + 1) (H + 1)` for which a table is built (32 bytes per
/// entry: 256 MiB); bigger textures use point samples only.
pub(crate) const MAX_SAT_ENTRIES: usize = 1 << 23;

/// Up to this many `(coefficient, prefix index)` terms per axis and box.
const MAX_TERMS: usize = 12;

/// A summed-area table `S(x, y) = sum of texels [0, x) x [0, y)`, RGBA f64.
pub(crate) struct Sat {
    w: u32,
    h: u32,
    wrap: Wrap,
    data: Vec<[f64; 4]>,
}

/// A short list of `(coefficient, index)` terms, merged by index.
struct Terms {
    n: usize,
    t: [(f64, u32); MAX_TERMS],
}

impl Terms {
    fn new() -> Self {
        Self {
            n: 0,
            t: [(0.0, 0); MAX_TERMS],
        }
    }
    #[inline]
    fn add(&mut self, c: f64, idx: u32) {
        if c == 0.0 {
            return;
        }
        for e in &mut self.t[..self.n] {
            if e.1 == idx {
                e.0 += c;
                return;
            }
        }
        if self.n < MAX_TERMS {
            self.t[self.n] = (c, idx);
            self.n += 1;
        }
    }
    fn iter(&self) -> impl Iterator<Item = &(f64, u32)> {
        self.t[..self.n].iter()
    }
}

/// Adds `c * P(k)` of the wrapped lattice along an axis of `n` texels as
/// terms on the image's own prefix sums `P(0..=n)`.
fn add_prefix(terms: &mut Terms, mode: WrapMode, c: f64, k: i64, n: u32) {
    let ni = n as i64;
    match mode {
        WrapMode::Repeat => {
            let (q, r) = (k.div_euclid(ni), k.rem_euclid(ni));
            terms.add(c * q as f64, n);
            terms.add(c, r as u32);
        }
        WrapMode::Mirror => {
            let (q, r) = (k.div_euclid(2 * ni), k.rem_euclid(2 * ni));
            if r <= ni {
                terms.add(c * (2 * q) as f64, n);
                terms.add(c, r as u32);
            } else {
                terms.add(c * (2 * q + 2) as f64, n);
                terms.add(-c, (2 * ni - r) as u32);
            }
        }
        WrapMode::Clamp => {
            if k <= 0 {
                // k copies of texel 0 counted negatively: k * (P(1) - P(0)).
                terms.add(c * k as f64, 1);
            } else if k <= ni {
                terms.add(c, k as u32);
            } else {
                let extra = (k - ni) as f64;
                terms.add(c * (1.0 + extra), n);
                terms.add(-c * extra, n - 1);
            }
        }
    }
}

/// Adds `sign * sum_a T_a c0(s; a)` (see module docs) as prefix terms.
fn add_corner(terms: &mut Terms, mode: WrapMode, sign: f64, s: f64, n: u32) {
    let kf = s.floor();
    let phi = s - kf;
    let k = kf as i64;
    let ca = 0.5 + phi - 0.5 * phi * phi;
    let cb = 0.5 * phi * phi;
    add_prefix(terms, mode, sign * (1.0 - ca), k, n);
    add_prefix(terms, mode, sign * (ca - cb), k.saturating_add(1), n);
    add_prefix(terms, mode, sign * cb, k.saturating_add(2), n);
}

impl Sat {
    /// The table of `img`, or `None` when it would exceed [`MAX_SAT_ENTRIES`].
    pub(crate) fn new(img: &LinearImage, wrap: Wrap) -> Option<Self> {
        let (w, h) = (img.size().width(), img.size().height());
        let (wu, hu) = (w as usize + 1, h as usize + 1);
        if wu.checked_mul(hu)? > MAX_SAT_ENTRIES {
            return None;
        }
        let mut data = vec![[0.0f64; 4]; wu * hu];
        let t = img.texels();
        for y in 0..h as usize {
            let mut row = [0.0f64; 4];
            for x in 0..w as usize {
                let texel = t[y * w as usize + x].to_array();
                for c in 0..4 {
                    row[c] += texel[c] as f64;
                }
                let above = data[y * wu + x + 1];
                data[(y + 1) * wu + x + 1] = std::array::from_fn(|c| above[c] + row[c]);
            }
        }
        Some(Self { w, h, wrap, data })
    }

    /// Mean of the bilinear reconstruction over the texel-space box
    /// `[s0, s1] x [t0, t1]` (`s1 > s0`, `t1 > t0`).
    pub(crate) fn box_mean(&self, s0: f64, s1: f64, t0: f64, t1: f64) -> [f64; 4] {
        let mut tu = Terms::new();
        add_corner(&mut tu, self.wrap.u, 1.0, s1, self.w);
        add_corner(&mut tu, self.wrap.u, -1.0, s0, self.w);
        let mut tv = Terms::new();
        add_corner(&mut tv, self.wrap.v, 1.0, t1, self.h);
        add_corner(&mut tv, self.wrap.v, -1.0, t0, self.h);
        let wu = self.w as usize + 1;
        let mut sum = [0.0f64; 4];
        for &(cv, iv) in tv.iter() {
            let row = &self.data[iv as usize * wu..(iv as usize + 1) * wu];
            let mut acc = [0.0f64; 4];
            for &(cu, iu) in tu.iter() {
                let e = row[iu as usize];
                for c in 0..4 {
                    acc[c] += cu * e[c];
                }
            }
            for c in 0..4 {
                sum[c] += cv * acc[c];
            }
        }
        let area = (s1 - s0) * (t1 - t0);
        sum.map(|x| x / area)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::{ColorEncoding, Texture};

    /// Midpoint-rule integral of the bilinear reconstruction (independent).
    fn brute(img: &LinearImage, wrap: Wrap, s0: f64, s1: f64, t0: f64, t1: f64) -> f64 {
        let (w, h) = (img.size().width(), img.size().height());
        let m = 400;
        let mut sum = 0.0;
        for j in 0..m {
            for i in 0..m {
                let s = s0 + (s1 - s0) * (i as f64 + 0.5) / m as f64;
                let t = t0 + (t1 - t0) * (j as f64 + 0.5) / m as f64;
                let (a, b) = (s.floor(), t.floor());
                let (fx, fy) = (s - a, t - b);
                let tex = |x: f64, y: f64| {
                    let xi = crate::sampler::wrap_index_i64(wrap.u, x as i64, w);
                    let yi = crate::sampler::wrap_index_i64(wrap.v, y as i64, h);
                    img.texel(xi, yi).x as f64
                };
                let top = tex(a, b) * (1.0 - fx) + tex(a + 1.0, b) * fx;
                let bot = tex(a, b + 1.0) * (1.0 - fx) + tex(a + 1.0, b + 1.0) * fx;
                sum += top * (1.0 - fy) + bot * fy;
            }
        }
        sum / (m * m) as f64
    }

    #[test]
    fn box_mean_matches_brute_force_for_every_wrap() {
        let img = Texture::from_fn(5, 3, ColorEncoding::Linear, |x, y| {
            [((x * 53 + y * 97) % 256) as u8, 0, 0, 255]
        })
        .unwrap()
        .reference_image();
        for mode in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
            let wrap = Wrap::both(mode);
            let sat = Sat::new(&img, wrap).unwrap();
            for b in [
                [0.2, 1.7, 0.1, 0.9],
                [-3.3, 2.2, -1.6, 4.1],
                [-12.7, -10.1, 7.3, 9.9],
                [4.5, 5.5, 2.5, 3.5],
            ] {
                let got = sat.box_mean(b[0], b[1], b[2], b[3])[0];
                let want = brute(&img, wrap, b[0], b[1], b[2], b[3]);
                assert!((got - want).abs() < 2e-5, "{mode} {b:?}: {got} vs {want}");
                assert!(sat.box_mean(b[0], b[1], b[2], b[3])[3] > 1.0 - 1e-12);
            }
        }
    }
}
