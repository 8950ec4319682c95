//! Triangle setup: viewport mapping, fixed-point edge functions with the
//! top-left rule, and the attribute planes (1/w, u/w, v/w, depth, and
//! affine u, v).

use super::clip::ClipVertex;
use glam::DVec2;

/// Sub-pixel precision of vertex positions: 8 bits, as llvmpipe's
/// `FIXED_ORDER` (and GL's minimum `SUBPIXEL_BITS` of 4, exceeded).
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed-point units.
pub const SUBPIXEL: i64 = 1 << SUBPIXEL_BITS;

/// Maps normalised device coordinates to pixels: `px = (ndc_x + 1) / 2 * W`,
/// `py = (1 - ndc_y) / 2 * H` (row 0 at the top; docs/scene-format.md).
#[inline]
pub fn ndc_to_pixel(ndc: DVec2, width: u32, height: u32) -> DVec2 {
    DVec2::new((ndc.x + 1.0) * 0.5 * width as f64, (1.0 - ndc.y) * 0.5 * height as f64)
}

/// A vertex in window space.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScreenVertex {
    /// Snapped position in fixed point (1/256 pixel), for coverage.
    pub fixed: [i64; 2],
    /// Exact position in pixels, for the attribute planes: snapping moves a
    /// vertex by up to 1/512 pixel, which near a horizon (hundreds of texels
    /// per pixel) would shift uv by texels; llvmpipe's planes use the
    /// unsnapped positions too.
    pub exact: DVec2,
    /// Window depth `(ndc_z + 1) / 2`.
    pub depth: f64,
    /// `1 / w`.
    pub inv_w: f64,
    /// Texture coordinates (rebased).
    pub uv: DVec2,
    /// Environment-map coordinates (rebased; zero without EMBM).
    pub st: DVec2,
}

impl ScreenVertex {
    /// Projects a clipped vertex (`w > 0`) onto a `width x height` target.
    pub fn project(v: &ClipVertex, width: u32, height: u32) -> Self {
        let inv_w = 1.0 / v.pos.w;
        let ndc = DVec2::new(v.pos.x * inv_w, v.pos.y * inv_w);
        let px = ndc_to_pixel(ndc, width, height);
        let fixed = [(px.x * SUBPIXEL as f64).round() as i64, (px.y * SUBPIXEL as f64).round() as i64];
        Self { fixed, exact: px, depth: (v.pos.z * inv_w + 1.0) * 0.5, inv_w, uv: v.uv, st: v.st }
    }

    /// The snapped position in pixels.
    pub fn position(&self) -> DVec2 {
        DVec2::new(self.fixed[0] as f64, self.fixed[1] as f64) / SUBPIXEL as f64
    }
}

/// An edge function `E(X, Y) = a X + b Y + c` over fixed-point positions;
/// a sample is inside when `E >= 0` for all three edges. The top-left rule
/// is folded into `c` (non-top-left edges need `E > 0`, i.e. `E - 1 >= 0`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// Coefficient of X.
    pub a: i64,
    /// Coefficient of Y.
    pub b: i64,
    /// Constant, including the fill-rule bias.
    pub c: i64,
}

impl Edge {
    /// The edge from `p` to `q` of a triangle with positive area (as
    /// [`signed_area2`] computes it), interior on the `E >= 0` side.
    fn new(p: [i64; 2], q: [i64; 2]) -> Self {
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        // E(P) = dx (P.y - p.y) - dy (P.x - p.x).
        let a = -dy;
        let b = dx;
        let c = dy * p[0] - dx * p[1];
        // Top-left rule in y-down coordinates (D3D10 / GL convention): with
        // this orientation a top edge runs towards +x horizontally and a
        // left edge runs towards -y. Samples on other edges are outside.
        let top_left = (dy == 0 && dx > 0) || dy < 0;
        Self { a, b, c: if top_left { c } else { c - 1 } }
    }

    /// The value at fixed-point `(x, y)`.
    #[inline(always)]
    pub fn eval(&self, x: i64, y: i64) -> i64 {
        self.a * x + self.b * y + self.c
    }

    /// The value without the fill rule's bias: >= 0 on the closed
    /// half-plane, whichever kind of edge this is.
    #[inline(always)]
    pub fn eval_closed(&self, x: i64, y: i64) -> i64 {
        // Edge::new biases the edges that are not top or left by -1; with
        // a = -dy and b = dx those have a < 0, or a == 0 and b < 0.
        let biased = self.a < 0 || (self.a == 0 && self.b < 0);
        self.eval(x, y) + i64::from(biased)
    }
}

/// Twice the signed area in fixed-point units squared.
pub fn signed_area2(p: [[i64; 2]; 3]) -> i64 {
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
}

/// Which pixels a triangle's box holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PixelBox {
    /// Those whose centre can be inside.
    Centres,
    /// Those whose square the snapped vertices' box meets.
    Squares,
}

/// The pixel box `[x0, y0, x1, y1]` of fixed-point vertices `p`, clamped
/// to the target; `None` when empty.
fn pixel_box(p: &[[i64; 2]; 3], width: u32, height: u32, kind: PixelBox) -> Option<[u32; 4]> {
    let min_x = p.iter().map(|q| q[0]).min()?;
    let max_x = p.iter().map(|q| q[0]).max()?;
    let min_y = p.iter().map(|q| q[1]).min()?;
    let max_y = p.iter().map(|q| q[1]).max()?;
    // Centres: pixel i has its centre at i * 256 + 128. Squares: pixel i
    // spans [i * 256, (i + 1) * 256].
    let half = if kind == PixelBox::Centres { SUBPIXEL / 2 } else { 0 };
    let lo = |m: i64| (m - half + SUBPIXEL - 1).div_euclid(SUBPIXEL) - i64::from(kind == PixelBox::Squares);
    let hi = |m: i64| (m - half).div_euclid(SUBPIXEL) + 1;
    let x0 = lo(min_x).clamp(0, width as i64);
    let x1 = hi(max_x).clamp(0, width as i64);
    let y0 = lo(min_y).clamp(0, height as i64);
    let y1 = hi(max_y).clamp(0, height as i64);
    (x0 < x1 && y0 < y1).then_some([x0 as u32, y0 as u32, x1 as u32, y1 as u32])
}

/// True when some edge line of `a` (positive area, interior where the
/// unbiased edge function is > 0) has every vertex of `b` where it is <= 0.
/// In i128: the products of two guard-band coordinates differences fit i64,
/// but nothing here needs to rely on it.
fn edge_separates(a: &[[i64; 2]; 3], b: &[[i64; 2]; 3]) -> bool {
    (0..3).any(|k| {
        let (p, q) = (a[k], a[(k + 1) % 3]);
        let (dx, dy) = (i128::from(q[0] - p[0]), i128::from(q[1] - p[1]));
        b.iter().all(|v| dx * i128::from(v[1] - p[1]) - dy * i128::from(v[0] - p[0]) <= 0)
    })
}

/// A linear function of pixel coordinates, `f(x, y) = f0 + dx (x - x0) +
/// dy (y - y0)`, anchored at a vertex so large coordinates do not cancel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Plane {
    /// Anchor position in pixels.
    pub origin: DVec2,
    /// Value at the anchor.
    pub f0: f64,
    /// d f / dx.
    pub dx: f64,
    /// d f / dy.
    pub dy: f64,
}

impl Plane {
    /// The plane through values `f` at positions `p` (non-collinear).
    fn fit(p: [DVec2; 3], f: [f64; 3]) -> Self {
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let area2 = e1.x * e2.y - e2.x * e1.y;
        let (d1, d2) = (f[1] - f[0], f[2] - f[0]);
        Self {
            origin: p[0],
            f0: f[0],
            dx: (d1 * e2.y - d2 * e1.y) / area2,
            dy: (d2 * e1.x - d1 * e2.x) / area2,
        }
    }

    /// The value at pixel position `(x, y)`.
    #[inline(always)]
    pub fn at(&self, x: f64, y: f64) -> f64 {
        self.f0 + self.dx * (x - self.origin.x) + self.dy * (y - self.origin.y)
    }
}

/// Everything the rasterizer needs of one (clipped) triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleSetup {
    /// The three edge functions.
    pub edges: [Edge; 3],
    /// Pixel bounding box `[x0, x1) x [y0, y1)` of the pixel centres that
    /// can be inside, clamped to the target.
    pub bbox: [u32; 4],
    /// `1 / w`.
    pub inv_w: Plane,
    /// `u / w`.
    pub u_w: Plane,
    /// `v / w`.
    pub v_w: Plane,
    /// Window depth (affine in screen space).
    pub depth: Plane,
    /// u interpolated affinely (the artifact mode).
    pub u: Plane,
    /// v interpolated affinely.
    pub v: Plane,
    /// Index of the input triangle this piece came from.
    pub source: u32,
    /// The snapped fixed-point vertices, in positive-area order (the
    /// edges run 0 -> 1 -> 2 -> 0).
    pub vertices: [[i64; 2]; 3],
    /// The largest vertex depth: when it is below 1 (with margin) and the
    /// tile has no depth buffer, no pixel needs its depth computed.
    pub max_depth: f64,
    /// The smallest vertex depth (the front-to-back order of `mask16`).
    pub min_depth: f64,
    /// The environment coordinates' planes (EMBM), when the draw has them.
    pub env: Option<EnvPlanes>,
}

/// The planes of EMBM's environment coordinates `(s, t)`, which follow
/// every rule of uv: `s / w` and `t / w` for perspective, `s` and `t` for
/// affine interpolation, over the same `1 / w`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvPlanes {
    /// `s / w`.
    pub s_w: Plane,
    /// `t / w`.
    pub t_w: Plane,
    /// s interpolated affinely.
    pub s: Plane,
    /// t interpolated affinely.
    pub t: Plane,
}

impl TriangleSetup {
    /// Sets up a triangle; `None` if it has zero area after snapping or
    /// covers no pixel centre of the target.
    pub fn new(v: [ScreenVertex; 3], width: u32, height: u32, source: u32) -> Option<Self> {
        Self::with_box(v, width, height, source, PixelBox::Centres)
    }

    /// [`Self::new`] keeping every triangle that touches a pixel square of
    /// the target (its box: the pixels its snapped vertices' box meets),
    /// so a triangle between pixel centres still reaches the samples that
    /// anti-aliasing places elsewhere in the pixel.
    pub fn new_touching(v: [ScreenVertex; 3], width: u32, height: u32, source: u32) -> Option<Self> {
        Self::with_box(v, width, height, source, PixelBox::Squares)
    }

    fn with_box(v: [ScreenVertex; 3], width: u32, height: u32, source: u32, kind: PixelBox) -> Option<Self> {
        let mut p = [v[0].fixed, v[1].fixed, v[2].fixed];
        let mut v = v;
        let area = signed_area2(p);
        if area == 0 {
            return None;
        }
        if area < 0 {
            // Both windings are drawn: reorder to positive area.
            p.swap(1, 2);
            v.swap(1, 2);
        }
        let edges = [Edge::new(p[0], p[1]), Edge::new(p[1], p[2]), Edge::new(p[2], p[0])];
        let bbox = pixel_box(&p, width, height, kind)?;
        let pos = [v[0].exact, v[1].exact, v[2].exact];
        let (e1, e2) = (pos[1] - pos[0], pos[2] - pos[0]);
        if e1.perp_dot(e2) == 0.0 {
            return None;
        }
        let plane = |f: [f64; 3]| Plane::fit(pos, f);
        Some(Self {
            edges,
            bbox,
            inv_w: plane([v[0].inv_w, v[1].inv_w, v[2].inv_w]),
            u_w: plane([v[0].uv.x * v[0].inv_w, v[1].uv.x * v[1].inv_w, v[2].uv.x * v[2].inv_w]),
            v_w: plane([v[0].uv.y * v[0].inv_w, v[1].uv.y * v[1].inv_w, v[2].uv.y * v[2].inv_w]),
            depth: plane([v[0].depth, v[1].depth, v[2].depth]),
            u: plane([v[0].uv.x, v[1].uv.x, v[2].uv.x]),
            v: plane([v[0].uv.y, v[1].uv.y, v[2].uv.y]),
            source,
            vertices: p,
            max_depth: v[0].depth.max(v[1].depth).max(v[2].depth),
            min_depth: v[0].depth.min(v[1].depth).min(v[2].depth),
            env: None,
        })
    }

    /// The setup with environment-coordinate planes fitted to the `st` of
    /// its vertices `v` (the vertices it was set up from, in any order).
    pub fn with_env(mut self, v: &[ScreenVertex; 3]) -> Self {
        let pos = [v[0].exact, v[1].exact, v[2].exact];
        let plane = |f: [f64; 3]| Plane::fit(pos, f);
        self.env = Some(EnvPlanes {
            s_w: plane([v[0].st.x * v[0].inv_w, v[1].st.x * v[1].inv_w, v[2].st.x * v[2].inv_w]),
            t_w: plane([v[0].st.y * v[0].inv_w, v[1].st.y * v[1].inv_w, v[2].st.y * v[2].inv_w]),
            s: plane([v[0].st.x, v[1].st.x, v[2].st.x]),
            t: plane([v[0].st.y, v[1].st.y, v[2].st.y]),
        });
        self
    }

    /// The setup whose texture coordinates are its environment
    /// coordinates, so every uv rule (interpolation, derivatives, quads)
    /// applies to `(s, t)` unchanged; `None` without them.
    #[inline]
    pub fn env_view(&self) -> Option<Self> {
        let e = self.env?;
        Some(Self { u_w: e.s_w, v_w: e.t_w, u: e.s, v: e.t, env: None, ..*self })
    }

    /// True when no pixel centre can be inside both `self` and `other`: a
    /// line through an edge of one has the other on its closed outer side
    /// (the separating axis theorem for two triangles; touching along an
    /// edge or at a vertex counts as apart, since the top-left rule gives
    /// each centre on a shared line to one side only), or their pixel boxes
    /// are disjoint.
    pub fn apart_from(&self, other: &Self) -> bool {
        let [ax0, ay0, ax1, ay1] = self.bbox;
        let [bx0, by0, bx1, by1] = other.bbox;
        if ax1 <= bx0 || bx1 <= ax0 || ay1 <= by0 || by1 <= ay0 {
            return true;
        }
        edge_separates(&self.vertices, &other.vertices) || edge_separates(&other.vertices, &self.vertices)
    }

    /// The pixel columns `[i0, i1)` of row `j` whose centres are inside,
    /// intersected with `[lo, hi)`: solved exactly per edge in i64 (the
    /// first row of [`Self::span_walk`]).
    #[inline]
    pub fn span(&self, j: u32, lo: u32, hi: u32) -> (u32, u32) {
        self.span_walk(j, lo, hi).next_row()
    }

    /// False when no pixel centre of columns `[x0, x1)` and rows
    /// `[y0, y1)` (non-empty ranges) can be inside: some edge is negative
    /// at all of them (its maximum over the rectangle, at a corner, is
    /// below zero). True may still cover nothing (a sliver passing a
    /// corner); binning uses it to leave out the tiles of a long sliver's
    /// box that it never reaches.
    pub fn may_cover(&self, [x0, y0, x1, y1]: [u32; 4]) -> bool {
        let centre = |i: u32| i as i64 * SUBPIXEL + SUBPIXEL / 2;
        let (xs, ys) = ([centre(x0), centre(x1 - 1)], [centre(y0), centre(y1 - 1)]);
        self.edges.iter().all(|e| e.eval(xs[usize::from(e.a > 0)], ys[usize::from(e.b > 0)]) >= 0)
    }

    /// [`Self::may_cover`] for any point of the pixel squares of columns
    /// `[x0, x1)` and rows `[y0, y1)` (their corners instead of centres):
    /// false only when no sample anywhere in them can be inside.
    pub fn may_touch(&self, [x0, y0, x1, y1]: [u32; 4]) -> bool {
        let corner = |i: u32| i as i64 * SUBPIXEL;
        let (xs, ys) = ([corner(x0), corner(x1)], [corner(y0), corner(y1)]);
        self.edges.iter().all(|e| e.eval(xs[usize::from(e.a > 0)], ys[usize::from(e.b > 0)]) >= 0)
    }

    /// The triangle moved by `(dx, dy)` fixed-point units (exactly: edges,
    /// box and the planes' anchors move together), with the box of the
    /// pixel centres it covers on a `width x height` target; `None` when
    /// it covers none. Moving by `128 - s` puts the sample at sub-pixel
    /// offset `s` of every pixel where the moved triangle has the pixel's
    /// centre, so a sample pattern renders as passes of the ordinary
    /// one-sample rasterizer, top-left rule and all.
    pub fn translated(&self, dx: i64, dy: i64, width: u32, height: u32) -> Option<Self> {
        let p = self.vertices.map(|q| [q[0] + dx, q[1] + dy]);
        let bbox = pixel_box(&p, width, height, PixelBox::Centres)?;
        let edges = [Edge::new(p[0], p[1]), Edge::new(p[1], p[2]), Edge::new(p[2], p[0])];
        let d = DVec2::new(dx as f64, dy as f64) / SUBPIXEL as f64;
        let moved = |mut q: Plane| {
            q.origin += d;
            q
        };
        Some(Self {
            edges,
            bbox,
            inv_w: moved(self.inv_w),
            u_w: moved(self.u_w),
            v_w: moved(self.v_w),
            depth: moved(self.depth),
            u: moved(self.u),
            v: moved(self.v),
            vertices: p,
            env: self.env.map(|e| EnvPlanes { s_w: moved(e.s_w), t_w: moved(e.t_w), s: moved(e.s), t: moved(e.t) }),
            ..*self
        })
    }

    /// The spans of rows `j, j + 1, ...` in turn, each intersected with
    /// `[lo, hi)`, stepped exactly ([`SpanWalk`]). Per edge `E(i) = A i +
    /// B` at `X = i * 256 + 128`: `A > 0` starts the span at
    /// `ceil(-B / A)`, `A < 0` ends it after `floor(B / -A)`, `A = 0`
    /// empties the row when `B < 0`.
    #[inline]
    pub fn span_walk(&self, j: u32, lo: u32, hi: u32) -> SpanWalk {
        let y = j as i64 * SUBPIXEL + SUBPIXEL / 2;
        let bound = |e: &Edge| {
            let a = e.a * SUBPIXEL;
            let b = e.a * (SUBPIXEL / 2) + e.b * y + e.c;
            let db = e.b * SUBPIXEL;
            let kind = match a.signum() {
                1 => BoundKind::Lower,
                -1 => BoundKind::Upper,
                _ => BoundKind::Flat,
            };
            if kind == BoundKind::Flat {
                // The sign of b itself, which steps by db (no division).
                return EdgeBound { kind, d: i64::MAX, q: b, r: 0, dq: db, dr: 0 };
            }
            let d = a.abs();
            EdgeBound { kind, d, q: b.div_euclid(d), r: b.rem_euclid(d), dq: db.div_euclid(d), dr: db.rem_euclid(d) }
        };
        let [e0, e1, e2] = &self.edges;
        SpanWalk { bounds: [bound(e0), bound(e1), bound(e2)], lo: lo as i64, hi: hi as i64 }
    }
}

/// What one edge bounds in a row's span.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BoundKind {
    /// `A > 0`: the span starts at `-floor(B / A)`.
    Lower,
    /// `A < 0`: the span ends after `floor(B / -A)`.
    Upper,
    /// `A = 0`: the row is empty when `B < 0`.
    Flat,
}

/// One edge's `floor(B / d)` as quotient `q` and remainder `r` in
/// `[0, d)`, with B's step per row `dq * d + dr` split the same way.
#[derive(Debug, Clone, Copy)]
struct EdgeBound {
    kind: BoundKind,
    d: i64,
    q: i64,
    r: i64,
    dq: i64,
    dr: i64,
}

/// The spans of consecutive rows of one triangle, from
/// [`TriangleSetup::span_walk`], with each edge's floor division (done
/// once, at the first row) carried from row to row (B grows by
/// the same amount every row, so quotient and remainder step by fixed
/// parts and one carry). A row costs a few additions and compares instead
/// of three 64-bit divisions, which were a tenth of the tunnel's frame.
#[derive(Debug, Clone)]
pub struct SpanWalk {
    bounds: [EdgeBound; 3],
    lo: i64,
    hi: i64,
}

impl SpanWalk {
    /// The current row's span `[i0, i1)` (`(0, 0)` when empty), then
    /// steps to the next row.
    #[inline]
    pub fn next_row(&mut self) -> (u32, u32) {
        let (mut i0, mut i1, mut flat_out) = (self.lo, self.hi, false);
        for e in &mut self.bounds {
            match e.kind {
                BoundKind::Lower => i0 = i0.max(-e.q),
                BoundKind::Upper => i1 = i1.min(e.q + 1),
                BoundKind::Flat => flat_out |= e.q < 0,
            }
            // r + dr < 2d, so one carry keeps r in [0, d) (Flat: d is
            // i64::MAX and r, dr are 0). Branch-free: the carry is as
            // likely as not, row after row.
            e.r += e.dr;
            let carry = -i64::from(e.r >= e.d);
            e.r -= e.d & carry;
            e.q += e.dq - carry;
        }
        if flat_out || i0 >= i1 { (0, 0) } else { (i0 as u32, i1 as u32) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sv(x: f64, y: f64) -> ScreenVertex {
        let f = |c: f64| (c * SUBPIXEL as f64).round() as i64;
        ScreenVertex { fixed: [f(x), f(y)], exact: DVec2::new(x, y), depth: 0.5, inv_w: 1.0, uv: DVec2::new(x, y), st: DVec2::ZERO }
    }

    fn covered(t: &TriangleSetup, w: u32, h: u32) -> Vec<(u32, u32)> {
        let mut out = vec![];
        for j in 0..h {
            let (a, b) = t.span(j, 0, w);
            for i in a..b {
                out.push((i, j));
            }
        }
        out
    }

    fn brute(t: &TriangleSetup, w: u32, h: u32) -> Vec<(u32, u32)> {
        let mut out = vec![];
        for j in 0..h {
            for i in 0..w {
                let (x, y) = (i as i64 * SUBPIXEL + SUBPIXEL / 2, j as i64 * SUBPIXEL + SUBPIXEL / 2);
                if t.edges.iter().all(|e| e.eval(x, y) >= 0) {
                    out.push((i, j));
                }
            }
        }
        out
    }

    #[test]
    fn exact_spans_equal_per_pixel_edge_tests() {
        let tris = [
            [sv(0.3, 0.2), sv(13.7, 3.1), sv(5.5, 11.9)],
            [sv(8.0, 0.5), sv(8.0, 12.5), sv(0.5, 6.5)],
            [sv(0.5, 0.5), sv(12.5, 0.5), sv(0.5, 12.5)],
            [sv(2.0, 2.0), sv(2.5, 14.0), sv(3.0, 2.0)],
        ];
        for t in tris {
            let s = TriangleSetup::new(t, 16, 16, 0).unwrap();
            assert_eq!(covered(&s, 16, 16), brute(&s, 16, 16));
        }
    }

    proptest::proptest! {
        /// Any triangle and rectangle: when `may_cover` says no, no pixel
        /// centre of the rectangle is covered.
        #[test]
        fn may_cover_is_false_only_without_covered_centres(
            c in proptest::collection::vec(-400i32..=400, 6),
            x in (0u32..40, 1u32..24),
            y in (0u32..40, 1u32..24),
        ) {
            let p = |k: usize| sv(f64::from(c[2 * k]) / 8.0, f64::from(c[2 * k + 1]) / 8.0);
            let Some(s) = TriangleSetup::new([p(0), p(1), p(2)], 64, 64, 0) else {
                return Ok(());
            };
            let rect = [x.0, y.0, x.0 + x.1, y.0 + y.1];
            let any = (rect[1]..rect[3]).any(|j| {
                let (a, b) = s.span(j, rect[0], rect[2]);
                a < b
            });
            if !s.may_cover(rect) {
                proptest::prop_assert!(!any, "{:?} covers a centre of {:?}", c, rect);
            }
        }

        /// Triangles of any shape and size (slivers, flat edges, edges
        /// far outside the rows walked), on an eighth-pixel lattice (so
        /// edges pass exactly through pixel centres and remainders reach
        /// their divisor) or off it: the walk stepped from a start row
        /// gives each row the span solved from that row directly (`span`),
        /// clipped to a column range.
        #[test]
        fn span_walk_steps_to_the_spans_of_span(
            c in proptest::collection::vec(-800i32..=800, 6),
            lattice in proptest::bool::ANY,
            start in 0u32..40,
            cols in (0u32..30, 30u32..70),
        ) {
            let scale = if lattice { (8.0, 8.0) } else { (7.3, 10.7) };
            let p = |k: usize| sv(f64::from(c[2 * k]) / scale.0, f64::from(c[2 * k + 1]) / scale.1);
            let Some(s) = TriangleSetup::new([p(0), p(1), p(2)], 64, 64, 0) else {
                return Ok(());
            };
            let mut walk = s.span_walk(start, cols.0, cols.1);
            for j in start..start + 80 {
                proptest::prop_assert_eq!(walk.next_row(), s.span(j, cols.0, cols.1), "row {}", j);
            }
        }
    }

    #[test]
    fn shared_edge_covers_each_pixel_once_in_both_windings() {
        // A square split along its diagonal through pixel centres.
        let (a, b, c, d) = (sv(0.5, 0.5), sv(8.5, 0.5), sv(8.5, 8.5), sv(0.5, 8.5));
        for (t1, t2) in [([a, b, c], [a, c, d]), ([c, b, a], [d, c, a])] {
            let s1 = TriangleSetup::new(t1, 10, 10, 0).unwrap();
            let s2 = TriangleSetup::new(t2, 10, 10, 1).unwrap();
            let mut count = [[0u8; 10]; 10];
            for (i, j) in covered(&s1, 10, 10).into_iter().chain(covered(&s2, 10, 10)) {
                count[j as usize][i as usize] += 1;
            }
            // Interior of [0.5, 8.5]^2 with the top and left edges included.
            for (j, row) in count.iter().enumerate() {
                for (i, &n) in row.iter().enumerate() {
                    let inside = i < 8 && j < 8;
                    assert_eq!(n, inside as u8, "pixel ({i},{j})");
                }
            }
        }
    }

    #[test]
    fn triangles_sharing_an_edge_or_a_vertex_are_apart_and_overlapping_ones_are_not() {
        let (a, b, c, d) = (sv(0.5, 0.5), sv(8.5, 0.5), sv(8.5, 8.5), sv(0.5, 8.5));
        let t = |v, k| TriangleSetup::new(v, 10, 10, k).unwrap();
        assert!(t([a, b, c], 0).apart_from(&t([a, c, d], 1)), "shared diagonal");
        assert!(t([c, b, a], 0).apart_from(&t([d, c, a], 1)), "shared diagonal, other winding");
        assert!(t([a, b, sv(4.5, 4.5)], 0).apart_from(&t([sv(4.5, 4.5), c, d], 1)), "one shared vertex");
        assert!(!t([a, b, c], 0).apart_from(&t([a, b, d], 1)), "two halves over each other");
        assert!(!t([a, b, d], 0).apart_from(&t([sv(2.0, 2.0), sv(3.0, 2.0), sv(2.0, 3.0)], 1)), "one inside the other");
    }

    proptest::proptest! {
        /// Triangles on a half-pixel lattice (so edges and vertices often
        /// pass through pixel centres): whenever `apart_from` says two are
        /// apart, no pixel centre is covered by both.
        #[test]
        fn apart_triangles_never_cover_a_common_pixel(
            c in proptest::collection::vec(0u8..=24, 12),
        ) {
            let p = |k: usize| sv(f64::from(c[2 * k]) * 0.5, f64::from(c[2 * k + 1]) * 0.5);
            let (Some(s1), Some(s2)) = (
                TriangleSetup::new([p(0), p(1), p(2)], 12, 12, 0),
                TriangleSetup::new([p(3), p(4), p(5)], 12, 12, 1),
            ) else {
                return Ok(());
            };
            if s1.apart_from(&s2) {
                let a = covered(&s1, 12, 12);
                let common = covered(&s2, 12, 12).into_iter().filter(|q| a.contains(q)).count();
                proptest::prop_assert_eq!(common, 0);
            }
        }
    }

    #[test]
    fn zero_area_triangles_are_dropped() {
        assert!(TriangleSetup::new([sv(1.0, 1.0), sv(2.0, 2.0), sv(3.0, 3.0)], 8, 8, 0).is_none());
    }

    #[test]
    fn planes_reproduce_vertex_values() {
        let s = TriangleSetup::new([sv(0.3, 0.2), sv(13.7, 3.1), sv(5.5, 11.9)], 16, 16, 0).unwrap();
        for v in [sv(0.3, 0.2), sv(13.7, 3.1), sv(5.5, 11.9)] {
            let p = v.exact;
            assert!((s.u.at(p.x, p.y) - v.uv.x).abs() < 1e-12);
            assert!((s.v.at(p.x, p.y) - v.uv.y).abs() < 1e-12);
        }
    }
}
