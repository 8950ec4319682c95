//! Exact visible areas of triangle fragments in one pixel square, for the
//! `edge` anti-aliasing method (docs/scene-format.md): f64 polygon clipping
//! on the snapped vertices, nearer triangles cut away, crossing triangles
//! split along their intersection line, at equal depth the earlier triangle
//! winning (as the LESS test with triangles drawn in order), and depth
//! >= 1.0 never drawn.
//!
//! Everything is done in pixel-local coordinates (the pixel's top-left
//! corner at the origin): snapped vertices are multiples of 1/256, so
//! subtracting the corner is exact, and the clipping arithmetic then works
//! on numbers near [0, 1] whatever the pixel's position.
//!
//! The visible set of a triangle is a list of disjoint convex pieces. It
//! starts as the triangle clipped to the square and to `z < 1`
//! (Sutherland-Hodgman, one half-plane at a time); every other triangle
//! that hides part of it (a convex region: that triangle intersected with
//! the half-plane where it is nearer) is subtracted from each piece by
//! splitting the piece along each bounding line of the region in turn,
//! keeping the parts outside and dropping what is left inside at the end.

use crate::raster::Plane;

/// A point in pixel-local coordinates.
type P = [f64; 2];

/// Pieces whose area is below this (in pixels) are dropped, and a hiding
/// region that overlaps a piece by no more is ignored: clipping leaves
/// slivers of rounding size along shared edges that would otherwise
/// multiply the pieces for nothing.
const AREA_EPS: f64 = 1e-12;

/// Two depth planes that differ by at most this over the whole pixel are
/// the same plane, where the earlier triangle wins everywhere. Planes fitted
/// from different vertices of one flat surface differ by rounding (a few
/// f64 ulps of a depth in [0, 1]), which would otherwise cut a pixel along
/// an arbitrary line; the other methods compare f32 depths, whose step near
/// 1 is 6e-8, far coarser than this.
const DEPTH_TIE: f64 = 1e-13;

/// Inputs beyond this magnitude are treated as invalid (the guard band keeps
/// real vertices within 2^21 pixels): it keeps every product in the
/// clipping arithmetic finite, so nothing can turn into NaN.
const LIMIT: f64 = 1e30;

/// Vulkan's standard 4 sample positions in table order, offsets from the
/// pixel's top-left corner (the `msaa4` shading rule's fallbacks).
const STANDARD_4: [P; 4] = [[0.375, 0.125], [0.875, 0.375], [0.125, 0.625], [0.625, 0.875]];

/// One candidate triangle for a pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Candidate {
    /// The vertices in pixels (the snapped fixed-point vertices / 256), in
    /// either winding.
    pub vertices: [[f64; 2]; 3],
    /// The window-depth plane (as `TriangleSetup::depth`).
    pub depth: Plane,
}

/// The visible part of one candidate in a pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fragment {
    /// Index into the candidates.
    pub index: usize,
    /// Visible area as a fraction of the pixel, in (0, 1].
    pub area: f64,
    /// Where to shade, in absolute pixel coordinates: inside the candidate
    /// triangle (closed) and inside the pixel square.
    pub shade_at: [f64; 2],
}

/// Buffers reused from call to call, so that a call allocates nothing once
/// they have grown to the largest pixel seen.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    tris: Vec<Local>,
    cur: Pieces,
    next: Pieces,
    a: Vec<P>,
    b: Vec<P>,
}

/// Convex polygons stored back to back.
#[derive(Debug, Default)]
struct Pieces {
    verts: Vec<P>,
    /// `(start, end)` ranges of `verts`.
    spans: Vec<(usize, usize)>,
}

impl Pieces {
    fn clear(&mut self) {
        self.verts.clear();
        self.spans.clear();
    }

    /// Records `verts[start..]` as a piece if it has area, else drops it.
    fn close(&mut self, start: usize) {
        if self.verts.len() - start >= 3 && area(&self.verts[start..]) > AREA_EPS {
            self.spans.push((start, self.verts.len()));
        } else {
            self.verts.truncate(start);
        }
    }

    fn push(&mut self, poly: &[P]) {
        let start = self.verts.len();
        self.verts.extend_from_slice(poly);
        self.close(start);
    }
}

/// `f(p) = a (p.x - o.x) + b (p.y - o.y) + c`; the kept side is `f > 0`.
/// Anchoring edge lines at a vertex evaluates them as the cross product
/// `(q - o) x (p - o)`, without the cancellation of a folded constant.
#[derive(Debug, Clone, Copy)]
struct Line {
    a: f64,
    b: f64,
    c: f64,
    o: P,
}

impl Line {
    #[inline]
    fn eval(&self, p: P) -> f64 {
        self.a * (p[0] - self.o[0]) + self.b * (p[1] - self.o[1]) + self.c
    }

    /// The line through `p` and `q`, kept side on the left of `p -> q` in
    /// y-down coordinates (the inside of a positive-area triangle).
    fn edge(p: P, q: P) -> Self {
        Self { a: -(q[1] - p[1]), b: q[0] - p[0], c: 0.0, o: p }
    }

    /// `c + a x + b y` anchored at the pixel corner.
    fn affine(c: f64, a: f64, b: f64) -> Self {
        Self { a, b, c, o: [0.0, 0.0] }
    }
}

/// The pixel square's four sides, inside kept.
const SQUARE: [Line; 4] = [
    Line { a: 1.0, b: 0.0, c: 0.0, o: [0.0, 0.0] },
    Line { a: -1.0, b: 0.0, c: 1.0, o: [0.0, 0.0] },
    Line { a: 0.0, b: 1.0, c: 0.0, o: [0.0, 0.0] },
    Line { a: 0.0, b: -1.0, c: 1.0, o: [0.0, 0.0] },
];

/// A candidate prepared for the pixel.
#[derive(Debug, Clone, Copy)]
struct Local {
    /// False for non-finite, huge or zero-area input: no fragment, hides
    /// nothing.
    ok: bool,
    /// Edge lines of the positive-area vertex order, inside kept.
    edges: [Line; 3],
    /// Depth at the pixel corner, d/dx, d/dy.
    z: [f64; 3],
    /// Bounding box `[x0, y0, x1, y1]` of the triangle within the square.
    bbox: [f64; 4],
}

impl Local {
    const INVALID: Self = Self {
        ok: false,
        edges: [Line { a: 0.0, b: 0.0, c: 0.0, o: [0.0, 0.0] }; 3],
        z: [0.0; 3],
        bbox: [0.0; 4],
    };

    fn new(x: f64, y: f64, c: &Candidate, a: &mut Vec<P>, b: &mut Vec<P>) -> Self {
        let mut v = c.vertices.map(|p| [p[0] - x, p[1] - y]);
        let z = [c.depth.at(x, y), c.depth.dx, c.depth.dy];
        let sane = |t: f64| t.is_finite() && t.abs() <= LIMIT;
        if !(v.iter().flatten().all(|&t| sane(t)) && z.iter().all(|&t| sane(t))) {
            return Self::INVALID;
        }
        let area2 = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
        if area2 == 0.0 || !area2.is_finite() {
            return Self::INVALID;
        }
        if area2 < 0.0 {
            v.swap(1, 2);
        }
        let edges = [Line::edge(v[0], v[1]), Line::edge(v[1], v[2]), Line::edge(v[2], v[0])];
        // The bounding box of triangle ∩ square, for quick rejection.
        a.clear();
        a.extend_from_slice(&v);
        for line in &SQUARE {
            clip(a, line, b);
            std::mem::swap(a, b);
        }
        if a.len() < 3 || area(a) <= AREA_EPS {
            return Self::INVALID;
        }
        Self { ok: true, edges, z, bbox: bbox(a) }
    }

    /// Closed inside test on the whole triangle.
    fn contains(&self, p: P) -> bool {
        self.edges.iter().all(|e| e.eval(p) >= 0.0)
    }
}

/// Shoelace area of a polygon (either orientation).
fn area(poly: &[P]) -> f64 {
    let o = poly[0];
    let mut s = 0.0;
    for w in poly[1..].windows(2) {
        let (p, q) = ([w[0][0] - o[0], w[0][1] - o[1]], [w[1][0] - o[0], w[1][1] - o[1]]);
        s += p[0] * q[1] - p[1] * q[0];
    }
    0.5 * s.abs()
}

fn bbox(poly: &[P]) -> [f64; 4] {
    poly.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
        [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])]
    })
}

/// True when the boxes overlap with positive area.
fn overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// One Sutherland-Hodgman step on a convex polygon: appends the part where
/// `line > 0` to `inside` and, if given, the part where `line < 0` to
/// `outside`. Vertices on the line go to both; a side that no vertex is
/// strictly on gets nothing (a polygon lying wholly on the line, or on a
/// constant line `z = 1`, has no area on either side).
fn split(poly: &[P], line: &Line, inside: &mut Vec<P>, mut outside: Option<&mut Vec<P>>) {
    let n = poly.len();
    let (mut pos, mut neg) = (false, false);
    for &p in poly {
        let s = line.eval(p);
        pos |= s > 0.0;
        neg |= s < 0.0;
    }
    if !neg {
        if pos {
            inside.extend_from_slice(poly);
        }
        return;
    }
    if !pos {
        if let Some(out) = outside {
            out.extend_from_slice(poly);
        }
        return;
    }
    let mut p = poly[n - 1];
    let mut sp = line.eval(p);
    for &q in poly {
        let sq = line.eval(q);
        if (sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0) {
            // sp and sq have opposite signs, so t is in (0, 1) and finite.
            let t = sp / (sp - sq);
            let m = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            inside.push(m);
            if let Some(out) = outside.as_deref_mut() {
                out.push(m);
            }
        }
        if sq >= 0.0 {
            inside.push(q);
        }
        if sq <= 0.0
            && let Some(out) = outside.as_deref_mut()
        {
            out.push(q);
        }
        (p, sp) = (q, sq);
    }
}

/// `out = poly ∩ {line > 0}`.
fn clip(poly: &[P], line: &Line, out: &mut Vec<P>) {
    out.clear();
    split(poly, line, out, None);
}

/// Appends to `next` the parts of `piece` outside the convex region
/// `{all lines > 0}`; `a` and `b` are work buffers.
fn subtract(piece: &[P], lines: &[Line], next: &mut Pieces, a: &mut Vec<P>, b: &mut Vec<P>) {
    // First the intersection alone: a piece the region misses (or only
    // grazes) is kept whole rather than cut into parts along lines that
    // do not meet the region.
    a.clear();
    a.extend_from_slice(piece);
    for line in lines {
        clip(a, line, b);
        std::mem::swap(a, b);
        if a.is_empty() {
            break;
        }
    }
    if a.len() < 3 || area(a) <= AREA_EPS {
        next.push(piece);
        return;
    }
    // Split along each line: the part outside it is visible, the part
    // inside goes on to the next line; what is inside them all is hidden.
    a.clear();
    a.extend_from_slice(piece);
    for line in lines {
        b.clear();
        let start = next.verts.len();
        split(a, line, b, Some(&mut next.verts));
        next.close(start);
        std::mem::swap(a, b);
        if a.is_empty() {
            break;
        }
    }
}

/// The lines bounding where candidate `m` hides candidate `k` (both valid),
/// or `None` when it hides none of the pixel. With LESS and triangles drawn
/// in order, `m` hides `k` where `z_m < z_k`, or `z_m == z_k` and `m < k`.
fn hiding_lines(k: usize, tk: &Local, m: usize, tm: &Local, lines: &mut [Line; 4]) -> Option<usize> {
    // g = z_k - z_m, positive where m is nearer.
    let g = [tk.z[0] - tm.z[0], tk.z[1] - tm.z[1], tk.z[2] - tm.z[2]];
    let corners = [g[0], g[0] + g[1], g[0] + g[2], g[0] + g[1] + g[2]];
    lines[..3].copy_from_slice(&tm.edges);
    if corners.iter().all(|c| c.abs() <= DEPTH_TIE) {
        // The same plane: the earlier triangle wins everywhere.
        return (m < k).then_some(3);
    }
    if corners.iter().all(|&c| c <= 0.0) {
        // m is nowhere nearer (equality only along a line or a corner).
        return None;
    }
    if corners.iter().all(|&c| c > 0.0) {
        return Some(3);
    }
    lines[3] = Line::affine(g[0], g[1], g[2]);
    Some(4)
}

/// The visible fragments of `candidates` (in drawing order) within the
/// pixel square `[x, x + 1] x [y, y + 1]`, written to `out` in candidate
/// order, one per candidate with visible area. Invalid candidates
/// (non-finite, zero area) give no fragment and hide nothing.
///
/// Shading position, as `msaa4`: the pixel centre if it is inside the
/// (closed) triangle, else the first of Vulkan's standard 4 samples inside
/// it, else the vertex mean of the largest visible piece (strictly inside
/// the fragment, so attributes are never extrapolated).
///
/// The cost grows with the square of the candidate count and with the
/// pieces the cuts make; callers bound it (the `edge` method falls back to
/// `msaa16` beyond 16 visible fragments).
pub(crate) fn visible_fragments(
    x: f64,
    y: f64,
    candidates: &[Candidate],
    out: &mut Vec<Fragment>,
    scratch: &mut Scratch,
) {
    out.clear();
    if !(x.is_finite() && y.is_finite() && x.abs() <= LIMIT && y.abs() <= LIMIT) {
        return;
    }
    let Scratch { tris, cur, next, a, b } = scratch;
    tris.clear();
    tris.extend(candidates.iter().map(|c| Local::new(x, y, c, a, b)));
    let mut lines = [SQUARE[0]; 4];
    for (k, tk) in tris.iter().enumerate() {
        if !tk.ok {
            continue;
        }
        // The triangle within the square where z_k < 1.
        let [v0, v1, v2] = [tk.edges[0].o, tk.edges[1].o, tk.edges[2].o];
        a.clear();
        a.extend_from_slice(&[v0, v1, v2]);
        let far = Line::affine(1.0 - tk.z[0], -tk.z[1], -tk.z[2]);
        for line in SQUARE.iter().chain([&far]) {
            clip(a, line, b);
            std::mem::swap(a, b);
        }
        cur.clear();
        cur.push(a);
        for (m, tm) in tris.iter().enumerate() {
            if cur.spans.is_empty() {
                break;
            }
            if m == k || !tm.ok || !overlap(&tk.bbox, &tm.bbox) {
                continue;
            }
            let Some(n) = hiding_lines(k, tk, m, tm, &mut lines) else {
                continue;
            };
            next.clear();
            for &(s, e) in &cur.spans {
                let piece = &cur.verts[s..e];
                if overlap(&bbox(piece), &tm.bbox) {
                    subtract(piece, &lines[..n], next, a, b);
                } else {
                    next.push(piece);
                }
            }
            std::mem::swap(cur, next);
        }
        let mut total = 0.0;
        let mut largest = (0.0, 0);
        for (i, &(s, e)) in cur.spans.iter().enumerate() {
            let ar = area(&cur.verts[s..e]);
            total += ar;
            if ar > largest.0 {
                largest = (ar, i);
            }
        }
        if total <= AREA_EPS {
            continue;
        }
        let local = std::iter::once([0.5, 0.5]).chain(STANDARD_4).find(|&p| tk.contains(p)).unwrap_or_else(|| {
            let (s, e) = cur.spans[largest.1];
            let piece = &cur.verts[s..e];
            let n = piece.len() as f64;
            let sum = piece.iter().fold([0.0, 0.0], |acc, p| [acc[0] + p[0], acc[1] + p[1]]);
            [(sum[0] / n).clamp(0.0, 1.0), (sum[1] / n).clamp(0.0, 1.0)]
        });
        out.push(Fragment { index: k, area: total.min(1.0), shade_at: [x + local[0], y + local[1]] });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    /// A candidate with a constant depth.
    fn flat(v: [[f64; 2]; 3], z: f64) -> Candidate {
        Candidate { vertices: v, depth: Plane { origin: DVec2::ZERO, f0: z, dx: 0.0, dy: 0.0 } }
    }

    /// A candidate with depth `z0 + dzdx (x - ox) + dzdy (y - oy)`.
    fn sloped(v: [[f64; 2]; 3], z0: f64, o: [f64; 2], dzdx: f64, dzdy: f64) -> Candidate {
        Candidate { vertices: v, depth: Plane { origin: DVec2::new(o[0], o[1]), f0: z0, dx: dzdx, dy: dzdy } }
    }

    fn run(x: f64, y: f64, c: &[Candidate]) -> Vec<Fragment> {
        let mut out = Vec::new();
        visible_fragments(x, y, c, &mut out, &mut Scratch::default());
        out
    }

    fn area_of(f: &[Fragment], index: usize) -> f64 {
        f.iter().find(|f| f.index == index).map_or(0.0, |f| f.area)
    }

    /// A triangle far bigger than the pixel, covering it.
    fn big(x: f64, y: f64) -> [[f64; 2]; 3] {
        [[x - 50.0, y - 50.0], [x + 100.0, y - 50.0], [x - 50.0, y + 100.0]]
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12
    }

    /// Brute force: the visible candidate at each sample point, by the
    /// per-sample rule (closed inside, z < 1, LESS in
    /// drawing order).
    fn brute(x: f64, y: f64, c: &[Candidate], samples: Samples) -> Vec<f64> {
        let mut count = vec![0usize; c.len()];
        for [sx, sy] in samples.points() {
            {
                let p = [x + sx, y + sy];
                let mut best: Option<(usize, f64)> = None;
                for (k, t) in c.iter().enumerate() {
                    let v = t.vertices;
                    let s = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| {
                        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
                    };
                    let e = [s(v[0], v[1], p), s(v[1], v[2], p), s(v[2], v[0], p)];
                    // Zero-area candidates cover nothing (all e would be 0).
                    let inside = s(v[0], v[1], v[2]) != 0.0
                        && (e.iter().all(|&e| e >= 0.0) || e.iter().all(|&e| e <= 0.0));
                    let z = t.depth.at(p[0], p[1]);
                    if inside && z < 1.0 && best.is_none_or(|(_, bz)| z < bz) {
                        best = Some((k, z));
                    }
                }
                if let Some((k, _)) = best {
                    count[k] += 1;
                }
            }
        }
        count.into_iter().map(|k| k as f64 / samples.len() as f64).collect()
    }

    /// The Fibonacci lattice of `F_k` points in the unit square for
    /// [`brute`], `((i + 1/2) / F_k, ((i F_{k-1}) mod F_k + 1/2) / F_k)`: it
    /// has no rows or columns, so edges of small rational slope (those of
    /// integer vertices) do not alias with it as they do with a grid, whose
    /// error for them is up to a cell width per unit of edge.
    #[derive(Clone, Copy)]
    struct Samples(usize);

    impl Samples {
        fn len(self) -> usize {
            fibonacci(self.0)
        }
        fn points(self) -> impl Iterator<Item = [f64; 2]> {
            let (n, step) = (self.len(), fibonacci(self.0 - 1));
            (0..n).map(move |i| [(i as f64 + 0.5) / n as f64, ((i * step % n) as f64 + 0.5) / n as f64])
        }
    }

    fn fibonacci(k: usize) -> usize {
        (0..k).fold((0usize, 1usize), |(a, b), _| (b, a + b)).0
    }

    /// Closed inside test on a candidate with a tolerance, either winding.
    fn in_triangle(v: [[f64; 2]; 3], p: [f64; 2], tol: f64) -> bool {
        let s = |a: [f64; 2], b: [f64; 2]| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            (dx * (p[1] - a[1]) - dy * (p[0] - a[0])) / dx.hypot(dy)
        };
        let e = [s(v[0], v[1]), s(v[1], v[2]), s(v[2], v[0])];
        e.iter().all(|&e| e >= -tol) || e.iter().all(|&e| e <= tol)
    }

    #[test]
    fn pixel_covering_triangle_has_area_one_shaded_at_the_centre() {
        for (x, y) in [(0.0, 0.0), (7.0, 3.0), (123456.0, 2000000.0)] {
            let f = run(x, y, &[flat(big(x, y), 0.5)]);
            assert_eq!(f.len(), 1);
            assert!(close(f[0].area, 1.0), "{}", f[0].area);
            assert_eq!(f[0].shade_at, [x + 0.5, y + 0.5]);
        }
    }

    #[test]
    fn half_plane_edge_gives_the_analytic_area_in_both_windings() {
        // The edge x + y = 5.75 meets pixel (2, 3) at (2, 3.75) and
        // (2.75, 3); the triangle is the side x + y < 5.75 (its other edges
        // are far away), a corner of area 0.75^2 / 2.
        let t = [[2.0 - 40.0, 3.75 + 40.0], [2.75 + 40.0, 3.0 - 40.0], [-100.0, -100.0]];
        for v in [t, [t[0], t[2], t[1]]] {
            let f = run(2.0, 3.0, &[flat(v, 0.2)]);
            assert_eq!(f.len(), 1);
            assert!(close(f[0].area, 0.75 * 0.75 / 2.0), "{}", f[0].area);
        }
        // A vertical edge at x = 2.3: area 0.3.
        let f = run(2.0, 3.0, &[flat([[2.3, -50.0], [2.3, 50.0], [-50.0, 3.5]], 0.2)]);
        assert!(close(f[0].area, 0.3), "{}", f[0].area);
    }

    #[test]
    fn triangle_inside_the_pixel_has_its_own_area() {
        let v = [[4.125, 6.25], [4.875, 6.375], [4.5, 6.9375]];
        let exact = ((v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0])) / 2.0;
        let f = run(4.0, 6.0, &[flat(v, 0.3)]);
        assert_eq!(f.len(), 1);
        assert!(close(f[0].area, exact.abs()), "{} vs {exact}", f[0].area);
        // The centre (4.5, 6.5) is inside this one.
        assert_eq!(f[0].shade_at, [4.5, 6.5]);
    }

    #[test]
    fn square_split_on_its_diagonal_sums_to_its_coverage_without_overlap() {
        // The square [1.5, 3.5]^2 over pixel (2, 2): covers [2, 3] x [2, 3]
        // wholly; through pixel (3, 3) it covers [3, 3.5]^2 = 0.25.
        let (a, b, c, d) = ([1.5, 1.5], [3.5, 1.5], [3.5, 3.5], [1.5, 3.5]);
        for (px, want) in [((2.0, 2.0), 1.0), ((3.0, 3.0), 0.25), ((3.0, 1.0), 0.25)] {
            for depths in [(0.4, 0.4), (0.4, 0.6), (0.6, 0.4)] {
                let f = run(px.0, px.1, &[flat([a, b, c], depths.0), flat([a, c, d], depths.1)]);
                let sum: f64 = f.iter().map(|f| f.area).sum();
                assert!(close(sum, want), "{px:?} {depths:?}: {sum}");
            }
        }
        // Pixel (2, 2) is cut along its own diagonal: half each.
        let f = run(2.0, 2.0, &[flat([a, b, c], 0.4), flat([a, c, d], 0.4)]);
        assert!(close(area_of(&f, 0), 0.5) && close(area_of(&f, 1), 0.5), "{f:?}");
    }

    #[test]
    fn nearer_covering_triangle_hides_the_farther_in_either_order() {
        let (x, y) = (5.0, 9.0);
        let f = run(x, y, &[flat(big(x, y), 0.7), flat(big(x, y), 0.3)]);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].index, 1);
        assert!(close(f[0].area, 1.0));
        let f = run(x, y, &[flat(big(x, y), 0.3), flat(big(x, y), 0.7)]);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].index, 0);
    }

    #[test]
    fn nearer_partial_triangle_leaves_the_rest_of_the_farther() {
        // A nearer half-pixel (x < 5.4) over a farther covering triangle.
        let (x, y) = (5.0, 9.0);
        let near = [[5.4, -50.0], [5.4, 50.0], [-50.0, 9.5]];
        let f = run(x, y, &[flat(big(x, y), 0.7), flat(near, 0.3)]);
        assert!(close(area_of(&f, 0), 0.6) && close(area_of(&f, 1), 0.4), "{f:?}");
    }

    #[test]
    fn crossing_planes_split_along_their_intersection_line() {
        // z = 0.5 + 0.1 (x - xc) and z = 0.5 - 0.1 (x - xc): the first is
        // nearer left of the centre, the second right of it.
        let (x, y) = (10.0, 20.0);
        let xc = x + 0.5;
        let c = [
            sloped(big(x, y), 0.5, [xc, 0.0], 0.1, 0.0),
            sloped(big(x, y), 0.5, [xc, 0.0], -0.1, 0.0),
        ];
        let f = run(x, y, &c);
        assert!(close(area_of(&f, 0), 0.5) && close(area_of(&f, 1), 0.5), "{f:?}");
        // Crossing at x = xc - 0.2 instead (0.04 + 0.2 (x - xc) = 0): the
        // first is nearer on the left 0.3 of the pixel.
        let c = [
            sloped(big(x, y), 0.52, [xc, 0.0], 0.1, 0.0),
            sloped(big(x, y), 0.48, [xc, 0.0], -0.1, 0.0),
        ];
        let f = run(x, y, &c);
        assert!(close(area_of(&f, 0), 0.3) && close(area_of(&f, 1), 0.7), "{f:?}");
        // Both fragments are shaded inside their triangles (here: the centre).
        assert!(f.iter().all(|f| f.shade_at == [x + 0.5, y + 0.5]));
    }

    #[test]
    fn equal_depth_earlier_wins_including_planes_equal_up_to_rounding() {
        let (x, y) = (3.0, 4.0);
        let f = run(x, y, &[flat(big(x, y), 0.5), flat(big(x, y), 0.5)]);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].index, 0);
        assert!(close(f[0].area, 1.0));
        // One sloped plane anchored at two different points: equal up to
        // rounding, still a tie the earlier wins.
        let p = sloped(big(x, y), 0.4, [x, y], 0.013, -0.007);
        let q = sloped(big(x, y), 0.4 + 0.013 * 37.1 - 0.007 * 11.3, [x + 37.1, y + 11.3], 0.013, -0.007);
        for order in [[p, q], [q, p]] {
            let f = run(x, y, &order);
            assert_eq!(f.len(), 1, "{f:?}");
            assert_eq!(f[0].index, 0);
            assert!(close(f[0].area, 1.0));
        }
    }

    #[test]
    fn depth_one_or_more_never_draws() {
        let (x, y) = (0.0, 0.0);
        assert!(run(x, y, &[flat(big(x, y), 1.0)]).is_empty());
        assert!(run(x, y, &[flat(big(x, y), 1.5)]).is_empty());
        // A farther triangle at z >= 1 does not hide a nearer-order one, and
        // the part of a sloped one at z >= 1 is cut away: z = 1 at x = 0.25.
        let f = run(x, y, &[flat(big(x, y), 1.0), sloped(big(x, y), 1.0, [0.25, 0.0], -0.5, 0.0)]);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].index, 1);
        assert!(close(f[0].area, 0.75), "{f:?}");
        // Shaded at the centre, which is inside the triangle (and at z < 1).
        assert_eq!(f[0].shade_at, [0.5, 0.5]);
    }

    #[test]
    fn degenerate_candidates_give_no_fragment_and_hide_nothing() {
        let (x, y) = (2.0, 2.0);
        let line = [[0.0, 0.0], [5.0, 5.0], [2.5, 2.5]];
        let point = [[2.5, 2.5]; 3];
        let f = run(x, y, &[flat(line, 0.1), flat(point, 0.1), flat(big(x, y), 0.5)]);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].index, 2);
        assert!(close(f[0].area, 1.0));
        // A triangle touching the pixel only along an edge or at a corner.
        let touch = [[3.0, 2.0], [5.0, 2.0], [3.0, 4.0]];
        assert!(run(x, y, &[flat(touch, 0.1)]).is_empty());
        assert!(run(x, y, &[flat([[3.0, 3.0], [4.0, 3.0], [3.0, 4.0]], 0.1)]).is_empty());
    }

    #[test]
    fn non_finite_input_gives_no_fragment_and_no_panic() {
        let (x, y) = (1.0, 1.0);
        let good = flat(big(x, y), 0.5);
        let bad = [
            flat([[f64::NAN, 0.0], [5.0, 0.0], [0.0, 5.0]], 0.1),
            flat([[f64::INFINITY, 0.0], [5.0, 0.0], [0.0, 5.0]], 0.1),
            flat([[-1.0, -1.0], [5.0, -1.0], [-1.0, 5.0]], f64::NAN),
            sloped(big(x, y), 0.1, [0.0, 0.0], f64::INFINITY, 0.0),
            sloped(big(x, y), 0.1, [f64::NEG_INFINITY, 0.0], 0.0, 0.0),
            flat([[-1e300, -1e300], [1e300, -1e300], [-1e300, 1e300]], 0.1),
        ];
        for b in bad {
            let f = run(x, y, &[b, good]);
            assert_eq!(f.len(), 1, "{b:?}: {f:?}");
            assert_eq!(f[0].index, 1);
            assert!(close(f[0].area, 1.0));
        }
        for (x, y) in [(f64::NAN, 0.0), (0.0, f64::INFINITY)] {
            assert!(run(x, y, &[good]).is_empty());
        }
    }

    #[test]
    fn shading_falls_back_to_samples_in_table_order_then_inside_the_fragment() {
        let (x, y) = (0.0, 0.0);
        // Only the bottom-right quarter (x > 0.6, y > 0.6): no centre, the
        // fourth sample (0.625, 0.875) is the first inside.
        let corner = [[0.6, 0.6], [5.0, 0.6], [0.6, 5.0]];
        let f = run(x, y, &[flat(corner, 0.5)]);
        assert_eq!(f[0].shade_at, [0.625, 0.875]);
        // The right strip x > 0.8: the second sample (0.875, 0.375).
        let f = run(x, y, &[flat([[0.8, -5.0], [5.0, -5.0], [0.8, 5.0]], 0.5)]);
        assert_eq!(f[0].shade_at, [0.875, 0.375]);
        // A small triangle missing every sample: shaded inside it.
        let v = [[0.0625, 0.0625], [0.25, 0.0625], [0.0625, 0.25]];
        let f = run(x, y, &[flat(v, 0.5)]);
        assert_eq!(f.len(), 1);
        assert!(in_triangle(v, f[0].shade_at, 0.0), "{f:?}");
        assert!(close(f[0].area, 0.1875 * 0.1875 / 2.0));
    }

    #[test]
    fn allocation_free_reuse_gives_the_same_answer() {
        let (x, y) = (6.0, 6.0);
        let c = [
            sloped(big(x, y), 0.5, [x + 0.5, 0.0], 0.1, 0.05),
            flat([[6.2, 5.0], [7.5, 6.8], [5.5, 6.9]], 0.49),
            sloped(big(x, y), 0.5, [x + 0.5, 0.0], -0.1, 0.02),
        ];
        let mut scratch = Scratch::default();
        let (mut first, mut again) = (Vec::new(), Vec::new());
        visible_fragments(x, y, &c, &mut first, &mut scratch);
        visible_fragments(x + 1.0, y, &c, &mut again, &mut scratch);
        visible_fragments(x, y, &c, &mut again, &mut scratch);
        assert_eq!(first, again);
    }

    /// A random candidate near pixel (x, y): vertices on the 1/256 grid
    /// within a few pixels, a random depth plane (some of it >= 1).
    fn candidate(x: f64, y: f64, v: &[i32], z: &[f64]) -> Candidate {
        let p = |i: usize| [x + f64::from(v[2 * i]) / 256.0, y + f64::from(v[2 * i + 1]) / 256.0];
        sloped([p(0), p(1), p(2)], z[0], [x + 0.5, y + 0.5], z[1], z[2])
    }

    fn candidates(x: f64, y: f64, v: &[i32], z: &[f64]) -> Vec<Candidate> {
        v.chunks(6).zip(z.chunks(3)).map(|(v, z)| candidate(x, y, v, z)).collect()
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]

        /// Visible areas never add up to more than the pixel, each is in
        /// (0, 1], nothing is NaN, and every shading position is inside its
        /// candidate triangle and the pixel square.
        #[test]
        fn areas_sum_to_at_most_one_and_shading_is_inside(
            n in 1usize..7,
            v in proptest::collection::vec(-512i32..768, 36),
            z in proptest::collection::vec(-0.6f64..0.6, 18),
            pixel in (-3000i32..3000, -3000i32..3000),
        ) {
            let (x, y) = (f64::from(pixel.0), f64::from(pixel.1));
            let z: Vec<f64> = z.chunks(3).flat_map(|z| [0.6 + z[0], z[1], z[2]]).collect();
            let c = candidates(x, y, &v[..6 * n], &z[..3 * n]);
            let f = run(x, y, &c);
            let sum: f64 = f.iter().map(|f| f.area).sum();
            proptest::prop_assert!(sum <= 1.0 + 1e-12, "sum {}", sum);
            for fr in &f {
                proptest::prop_assert!(fr.area > 0.0 && fr.area <= 1.0, "{:?}", fr);
                let s = fr.shade_at;
                proptest::prop_assert!(s[0] >= x && s[0] <= x + 1.0 && s[1] >= y && s[1] <= y + 1.0, "{:?}", fr);
                proptest::prop_assert!(in_triangle(c[fr.index].vertices, s, 1e-9), "{:?} {:?}", fr, c[fr.index]);
            }
        }
    }

    proptest::proptest! {
        // A fixed seed: the sampled areas carry their own (small) error, so
        // a fresh seed per run could fail CI on an unlucky case that the
        // exact areas get right; with the seed the cases are the same each
        // run, and a failure reproduces.
        #![proptest_config(proptest::prelude::ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x7e57_a5ea),
            ..proptest::prelude::ProptestConfig::with_cases(48)
        })]

        /// Each candidate's area agrees with 196418 Fibonacci-lattice samples.
        #[test]
        fn areas_agree_with_a_fine_supersampled_grid(
            n in 1usize..5,
            v in proptest::collection::vec(-384i32..640, 24),
            z in proptest::collection::vec(-0.6f64..0.6, 12),
        ) {
            let (x, y) = (17.0, 5.0);
            let z: Vec<f64> = z.chunks(3).flat_map(|z| [0.6 + z[0], z[1], z[2]]).collect();
            let c = candidates(x, y, &v[..6 * n], &z[..3 * n]);
            let f = run(x, y, &c);
            let want = brute(x, y, &c, Samples(27));
            for (k, w) in want.iter().enumerate() {
                let got = area_of(&f, k);
                proptest::prop_assert!((got - w).abs() <= 1e-3, "candidate {}: {} vs grid {}", k, got, w);
            }
        }
    }
}
