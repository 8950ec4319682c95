//! The bump stages: what a draw of a bump-mapped material does to each
//! run's base colours, with kernels bound to its maps by the draw's
//! sampler (same filter, LOD model, granularity and wrap as the base).
//!
//! The base kernel is a type parameter of the tile loop; the maps'
//! kernels are trait objects ([`MapKernel`]) called per pixel, so the
//! loop is compiled once per base kernel and not once per combination of
//! base and map kernels (thousands of loops).

use super::{BumpMaps, Embm, Emboss, Luminance, Material};
use crate::error::Result;
use crate::sampler::texels::{GROUP, Group, per_lane};
use crate::sampler::{KernelVisitor, RUN_LEN, Run, SampleKernel, Sampler, UvDerivatives, shade_run};
use crate::simd::{Lanes, Simd, WithSimd};
use glam::{Vec2, Vec3, Vec4};

/// A kernel bound to one map, as a trait object. Each call covers a whole
/// run and enters the instruction set's root (`lanes`), so the per-pixel
/// filter inside is compiled with the set's features.
pub(crate) trait MapKernel: Sync {
    /// The filtered values (linear f32) of the run's pixels.
    fn values(&self, lanes: Lanes, run: &Run, out: &mut [Vec4; RUN_LEN]);
    /// The emboss height slopes of the run's pixels ([`SampleKernel::slope`]).
    fn slopes(&self, lanes: Lanes, run: &Run, out: &mut [Vec2; RUN_LEN]);
    /// The filtered colours of the run's pixels, RGBA8 (linear): the
    /// kernel's own fast path ([`SampleKernel::shade_run`]).
    fn colors(&self, lanes: Lanes, run: &Run, out: &mut [u32; RUN_LEN]);
}

impl<K: SampleKernel> MapKernel for K {
    fn values(&self, lanes: Lanes, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        lanes.dispatch(MapRun { k: self, run, out });
    }
    fn slopes(&self, lanes: Lanes, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        lanes.dispatch(MapRun { k: self, run, out });
    }
    fn colors(&self, lanes: Lanes, run: &Run, out: &mut [u32; RUN_LEN]) {
        shade_run(lanes, self, run, None, &mut out[..run.len()]);
    }
}

/// What a kernel computes over a run, by the array it fills.
trait RunOutput {
    fn fill<K: SampleKernel, S: Simd>(&mut self, k: &K, simd: S, run: &Run);
}

impl RunOutput for [Vec4; RUN_LEN] {
    /// [`SampleKernel::values_run`].
    #[inline(always)]
    fn fill<K: SampleKernel, S: Simd>(&mut self, k: &K, simd: S, run: &Run) {
        k.values_run(simd, run, self);
    }
}

impl RunOutput for [Vec2; RUN_LEN] {
    /// [`SampleKernel::slopes_run`].
    #[inline(always)]
    fn fill<K: SampleKernel, S: Simd>(&mut self, k: &K, simd: S, run: &Run) {
        k.slopes_run(simd, run, self);
    }
}

/// A kernel's run filter in a set's root.
struct MapRun<'a, K, O> {
    k: &'a K,
    run: &'a Run,
    out: &'a mut O,
}

impl<K: SampleKernel, O: RunOutput> WithSimd for MapRun<'_, K, O> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        self.out.fill(self.k, simd, self.run);
    }
}

/// A bump stage: the bump-mapped colours of a run from its base colours.
pub(crate) trait BumpStage: Sync {
    /// `out[k]`, the base colour of pixel `k` of `run` (RGBA8, linear), becomes
    /// its bump-mapped colour; `env` holds the pixels' environment
    /// coordinates (EMBM; lane for lane with `run`). `lanes` is the draw's
    /// instruction set.
    fn apply(&self, lanes: Lanes, run: &Run, env: &Run, out: &mut [u32]);
}

/// The channel at bit `shift` of a packed linear colour (UNORM8, as
/// `LinearDecode` decodes it).
#[inline(always)]
fn channel(c: u32, shift: u32) -> f32 {
    ((c >> shift) & 0xff) as f32 * (1.0 / 255.0)
}

/// The alpha bytes of a group of packed colours (the stages keep the
/// base's alpha; its unpack and pack are exact).
#[inline(always)]
fn alpha_of(c: &Group<u32>) -> Group<u32> {
    per_lane!(GROUP, k => c[k] & 0xff00_0000)
}

/// Packs channel values into the byte at bit `shift` of `px`, rounded as
/// `pack_unorm8` rounds (a group at a time, so it vectorizes).
#[inline(always)]
fn add_channel(px: &mut Group<u32>, value: &Group<f32>, shift: u32) {
    for (p, m) in px.iter_mut().zip(value) {
        // max/min as pack_unorm8 (NaN packs to 0).
        #[allow(clippy::manual_clamp)]
        let m = m.max(0.0).min(1.0);
        // SAFETY: m is in [0, 1], so the value is in [0.5, 255.5] and fits
        // i32; the unchecked truncation vectorizes (a saturating `as` is
        // compiled a lane at a time).
        let byte: i32 = unsafe { (m * 255.0 + 0.5).to_int_unchecked() };
        *p |= (byte as u32) << shift;
    }
}

/// Up to a group of packed colours (zeros past the slice's end); a whole
/// group is one fixed copy, not a call to memmove.
#[inline(always)]
fn load_group(s: &[u32]) -> Group<u32> {
    match <&Group<u32>>::try_from(s) {
        Ok(g) => *g,
        Err(_) => per_lane!(GROUP, k => s.get(k).copied().unwrap_or(0)),
    }
}

/// The first `out.len()` (at most a group) of `px` into `out`.
#[inline(always)]
fn store_group(px: &Group<u32>, out: &mut [u32]) {
    match <&mut Group<u32>>::try_from(&mut *out) {
        Ok(g) => *g = *px,
        Err(_) => {
            for (o, p) in out.iter_mut().zip(px) {
                *o = *p;
            }
        }
    }
}

/// Emboss (docs/scene-format.md): `n = normalize(scale g.x, scale g.y, 1)`,
/// colour = base x `(ambient + (1 - ambient) max(0, n . light))`.
#[derive(Clone, Copy)]
pub(crate) struct EmbossStage<'k> {
    height: &'k dyn MapKernel,
    scale: f32,
    light: Vec3,
    ambient: f32,
}

impl<'k> EmbossStage<'k> {
    pub(crate) fn new(height: &'k dyn MapKernel, p: &Emboss) -> Self {
        let l = p.light;
        // Past 1e18 the normal is the slope direction to f32 precision for
        // any gradient a 16-bit map has (>= 2^-16 per texel); clamping keeps
        // scale * g and its square finite (no inf length) and scale * 0 = 0
        // (f32 inf * 0 would be NaN: the ambient term on flat texels).
        let scale = p.scale.min(1e18) as f32;
        Self { height, scale, light: Vec3::new(l[0] as f32, l[1] as f32, l[2] as f32), ambient: p.ambient as f32 }
    }

    /// The intensity for slopes `g` (level-0 texels).
    #[inline(always)]
    pub(crate) fn intensity(&self, g: Vec2) -> f32 {
        let (x, y) = (self.scale * g.x, self.scale * g.y);
        // |n| >= 1, so the division is safe; a huge scale makes n the
        // slope direction (scale <= 1e18 keeps |n|^2 below f32::MAX).
        let d = (x * self.light.x + y * self.light.y + self.light.z) / (x * x + y * y + 1.0).sqrt();
        self.ambient + (1.0 - self.ambient) * d.max(0.0)
    }
}

/// The emboss colours of a run from its slopes, in a set's root.
struct EmbossShade<'a> {
    stage: &'a EmbossStage<'a>,
    g: &'a [Vec2; RUN_LEN],
    out: &'a mut [u32],
}

impl WithSimd for EmbossShade<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        // A copy, which stores through `out` cannot change, so its fields
        // are not reloaded after them.
        let stage = *self.stage;
        // The whole run's intensities in one loop first (lanes past its
        // end are computed and dropped): inside the group loop, beside the
        // packing, the square roots and divisions were compiled a lane at
        // a time.
        let mut intensity = [0f32; RUN_LEN];
        for (i, g) in intensity.iter_mut().zip(self.g) {
            *i = stage.intensity(*g);
        }
        for (out, i) in self.out.chunks_mut(GROUP).zip(intensity.chunks_exact(GROUP)) {
            let base = load_group(out);
            let mut px = alpha_of(&base);
            for shift in [0, 8, 16] {
                let lit: Group<f32> = per_lane!(GROUP, k => channel(base[k], shift) * i[k]);
                add_channel(&mut px, &lit, shift);
            }
            store_group(&px, out);
        }
    }
}

impl BumpStage for EmbossStage<'_> {
    fn apply(&self, lanes: Lanes, run: &Run, _env: &Run, out: &mut [u32]) {
        let mut g = [Vec2::ZERO; RUN_LEN];
        self.height.slopes(lanes, run, &mut g);
        let n = run.len().min(out.len());
        lanes.dispatch(EmbossShade { stage: self, g: &g, out: &mut out[..n] });
    }
}

/// EMBM (docs/scene-format.md): the signed du/dv sample moves the
/// environment lookup through the matrix; the luminance optionally scales
/// the reflection; base and reflection blend by `reflect`.
#[derive(Clone, Copy)]
pub(crate) struct EmbmStage<'k> {
    dudv: &'k dyn MapKernel,
    luminance: Option<LuminanceSource<'k>>,
    env: &'k dyn MapKernel,
    /// `m00, m01, m10, m11`.
    matrix: [f32; 4],
    reflect: f32,
    lum: [f32; 2],
    /// Signed `d = f a + c` of a filtered stored value `f`.
    signed: (f32, f32),
    /// Whether the du/dv map is 8-bit RGBA8, filtered by the kernel's
    /// RGBA8 path: its filtered stored values are then whole steps of
    /// 1/255, as a GPU's filtered UNORM8 texel (and llvmpipe's) is.
    /// 16-bit maps take the f32 values, which keep their 16 bits.
    packed: bool,
}

/// Where the stage reads L ([`Luminance`]).
#[derive(Clone, Copy)]
pub(crate) enum LuminanceSource<'k> {
    /// Channel z of the du/dv lookup.
    Third,
    /// Channel x of a lookup of its own.
    Map(&'k dyn MapKernel),
}

impl<'k> EmbmStage<'k> {
    /// `luminance`: where L is read, when the material scales by it;
    /// `signed`: [`DudvMap::signed_map`](super::DudvMap::signed_map);
    /// `packed`: the map is 8-bit ([`EmbmStage::packed`]).
    pub(crate) fn new(
        dudv: &'k dyn MapKernel,
        luminance: Option<LuminanceSource<'k>>,
        env: &'k dyn MapKernel,
        p: &Embm,
        signed: (f64, f64),
        packed: bool,
    ) -> Self {
        let m = p.matrix.map(|r| r.map(|x| x as f32));
        let lum = p.luminance.map_or([0.0, 1.0], |l| l.map(|x| x as f32));
        Self {
            dudv,
            luminance: if p.luminance.is_some() { luminance } else { None },
            env,
            matrix: [m[0][0], m[0][1], m[1][0], m[1][1]],
            reflect: p.reflect as f32,
            lum,
            signed: (signed.0 as f32, signed.1 as f32),
            packed,
        }
    }

    /// The signed du, dv of filtered stored values (clamped to [-1, 1];
    /// max/min, so NaN becomes -1, not NaN).
    #[inline(always)]
    fn signed(&self, du: f32, dv: f32) -> (f32, f32) {
        let (a, c) = self.signed;
        (clamp_unit(du * a + c), clamp_unit(dv * a + c))
    }

    /// Everything after the du/dv lookup, with the run's stored values `q`.
    fn finish<Q: StoredValues>(&self, lanes: Lanes, run: &Run, env: &Run, q: &Q, out: &mut [u32]) {
        // The environment lookups: (s', t') with the derivatives of (s, t),
        // through the kernel's RGBA8 path (the reflection rounds to 8 bits
        // before the blend, as the base colour does and as llvmpipe's
        // filtered RGBA8 does; the fixed-point filter is the fast one).
        let mut moved = env.clone();
        lanes.dispatch(Perturb { stage: self, q, st: &mut moved });
        moved.pad_tail();
        let mut e = [0u32; RUN_LEN];
        self.env.colors(lanes, &moved, &mut e);
        let e = &e;
        match self.luminance {
            None => lanes.dispatch(EmbmBlend::<Q> { stage: self, e, l: None, out }),
            Some(LuminanceSource::Third) => lanes.dispatch(EmbmBlend { stage: self, e, l: Some((q, 2)), out }),
            // L's own lookup, only where L has a texture of its own.
            Some(LuminanceSource::Map(m)) => {
                let mut own = [Vec4::ZERO; RUN_LEN];
                m.values(lanes, run, &mut own);
                lanes.dispatch(EmbmBlend { stage: self, e, l: Some((&own, 0)), out })
            }
        }
    }
}

/// `x` clamped to [-1, 1], NaN to -1.
#[inline(always)]
#[allow(clippy::manual_clamp)]
fn clamp_unit(x: f32) -> f32 {
    x.max(-1.0).min(1.0)
}

/// A run's filtered stored du/dv map values, as the map's kernel gives
/// them: packed RGBA8 (8-bit maps) or f32 (16-bit maps, and L's own map).
trait StoredValues: Sync {
    /// Channel `c` of pixel `k`, in [0, 1].
    fn stored(&self, k: usize, c: usize) -> f32;
}

impl StoredValues for [u32; RUN_LEN] {
    #[inline(always)]
    fn stored(&self, k: usize, c: usize) -> f32 {
        channel(self[k], 8 * c as u32)
    }
}

impl StoredValues for [Vec4; RUN_LEN] {
    #[inline(always)]
    fn stored(&self, k: usize, c: usize) -> f32 {
        self[k][c]
    }
}

/// The environment coordinates moved by a run's du/dv values, in a set's
/// root (so the loop vectorizes with the set's lanes).
struct Perturb<'a, Q> {
    stage: &'a EmbmStage<'a>,
    q: &'a Q,
    st: &'a mut Run,
}

impl<Q: StoredValues> WithSimd for Perturb<'_, Q> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        // A copy, which the stores to `st` cannot change (EmbossShade).
        let stage = *self.stage;
        let [m00, m01, m10, m11] = stage.matrix;
        // The whole run (a fixed trip count); lanes past its length are
        // computed and never read.
        for k in 0..RUN_LEN {
            let (du, dv) = stage.signed(self.q.stored(k, 0), self.q.stored(k, 1));
            self.st.u[k] += m00 * du + m01 * dv;
            self.st.v[k] += m10 * du + m11 * dv;
        }
    }
}

/// The EMBM colours of a run from its base colours, reflections (RGBA8)
/// and luminance values (`l`: the values and the channel holding L), in a
/// set's root.
struct EmbmBlend<'a, L> {
    stage: &'a EmbmStage<'a>,
    e: &'a [u32; RUN_LEN],
    l: Option<(&'a L, usize)>,
    out: &'a mut [u32],
}

impl<L: StoredValues> WithSimd for EmbmBlend<'_, L> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        let [a, b] = self.stage.lum;
        let r = self.stage.reflect;
        let keep = 1.0 - r;
        // A group of pixels a channel at a time (lanes past the run's end
        // are computed and dropped), so the blend vectorizes: per channel
        // `base (1 - r) + (e f) r`, alpha the base's.
        for (g, out) in self.out.chunks_mut(GROUP).enumerate() {
            let at = g * GROUP;
            // The reflection's factor (1 without luminance: e * 1 is e).
            let f: Group<f32> = match self.l {
                Some((l, c)) => per_lane!(GROUP, k => (l.stored(at + k, c) * a + b).clamp(0.0, 1.0)),
                None => [1.0; GROUP],
            };
            let base = load_group(out);
            let e = &self.e[at..at + GROUP];
            let mut px = alpha_of(&base);
            for shift in [0, 8, 16] {
                let mix: Group<f32> = per_lane!(GROUP, k => channel(base[k], shift) * keep + channel(e[k], shift) * f[k] * r);
                add_channel(&mut px, &mix, shift);
            }
            store_group(&px, out);
        }
    }
}

impl BumpStage for EmbmStage<'_> {
    fn apply(&self, lanes: Lanes, run: &Run, env: &Run, out: &mut [u32]) {
        let n = run.len().min(out.len());
        let out = &mut out[..n];
        if self.packed {
            let mut c = [0u32; RUN_LEN];
            self.dudv.colors(lanes, run, &mut c);
            self.finish(lanes, run, env, &c, out);
        } else {
            let mut q = [Vec4::ZERO; RUN_LEN];
            self.dudv.values(lanes, run, &mut q);
            self.finish(lanes, run, env, &q, out);
        }
    }
}

/// A draw's kernel with its material's bump stage (or none): the base
/// colours from the kernel's own fast path, then the stage.
pub(crate) struct Bumped<'a, K> {
    pub(crate) base: &'a K,
    pub(crate) stage: Option<&'a dyn BumpStage>,
}

impl<K: SampleKernel> SampleKernel for Bumped<'_, K> {
    const PADDED_TAIL: bool = K::PADDED_TAIL;

    #[inline(always)]
    fn sample(&self, uv: Vec2, d: &UvDerivatives) -> Vec4 {
        self.base.sample(uv, d)
    }

    #[inline(always)]
    fn slope(&self, uv: Vec2, d: &UvDerivatives) -> Vec2 {
        self.base.slope(uv, d)
    }

    #[inline(always)]
    fn slopes_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        self.base.slopes_run(simd, run, out);
    }

    #[inline(always)]
    fn values_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        self.base.values_run(simd, run, out);
    }

    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        self.shade_run_env(simd, run, run, out);
    }

    #[inline(always)]
    fn shade_run_env<S: Simd>(&self, simd: S, run: &Run, env: &Run, out: &mut [u32]) {
        self.base.shade_run(simd, run, out);
        if let Some(stage) = self.stage {
            stage.apply(simd.lanes(), run, env, out);
        }
    }

    #[inline(always)]
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        self.base.shade_run_scalar(run, out);
        if let Some(stage) = self.stage {
            stage.apply(Lanes::Portable(crate::simd::Portable), run, run, out);
        }
    }
}

/// Binds a kernel to a map and hands it on as a trait object.
struct Bind<F>(F);

impl<R, F: FnOnce(&dyn MapKernel) -> R> KernelVisitor for Bind<F> {
    type Output = R;
    fn visit<K: SampleKernel>(self, kernel: &K) -> R {
        (self.0)(kernel)
    }
}

/// Runs `draw` with the material's bump stage (`None` for a plain
/// material), its maps' kernels bound by `sampler`. A map without the mip
/// chain a mip mode needs is an error.
pub(crate) fn with_stage<R>(
    sampler: &Sampler,
    material: &Material<'_>,
    draw: impl FnOnce(Option<&dyn BumpStage>) -> Result<R>,
) -> Result<R> {
    match material.bump {
        None => draw(None),
        Some(BumpMaps::Emboss(height, p)) => {
            sampler.dispatch(height.texture(), Bind(|h: &dyn MapKernel| draw(Some(&EmbossStage::new(h, &p)))))?
        }
        Some(BumpMaps::Embm(dudv, env, p)) => {
            let (signed, packed) = (dudv.signed_map(), dudv.bits() == 8);
            sampler.dispatch(
                dudv.texture(),
                Bind(|d: &dyn MapKernel| {
                    let with_env = |l: Option<LuminanceSource<'_>>| {
                        sampler.dispatch(env, Bind(|e: &dyn MapKernel| draw(Some(&EmbmStage::new(d, l, e, &p, signed, packed)))))?
                    };
                    match (p.luminance, dudv.luminance()) {
                        (Some(_), Some(Luminance::Third)) => with_env(Some(LuminanceSource::Third)),
                        (Some(_), Some(Luminance::Own(lum))) => {
                            sampler.dispatch(lum, Bind(|l: &dyn MapKernel| with_env(Some(LuminanceSource::Map(l)))))?
                        }
                        (Some(_), None) => Err(crate::error::Error::InvalidTexture(
                            "bump.luminance needs the du/dv map's third channel (load_dudv with luminance)".into(),
                        )),
                        (None, _) => with_env(None),
                    }
                }),
            )?
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bump::HeightMap;
    use crate::sampler::{FilterMode, LodModel, SamplerDesc, UvDerivatives, Wrap, WrapMode};
    use crate::simd::InstructionSet;

    /// Slopes of one run through the group path and pixel by pixel.
    struct Compare<'r>(&'r Run, Lanes);

    impl KernelVisitor for Compare<'_> {
        type Output = Vec<(usize, Vec2, Vec2)>;
        fn visit<K: SampleKernel>(self, k: &K) -> Self::Output {
            let (mut slopes, mut values) = ([Vec2::ZERO; RUN_LEN], [Vec4::ZERO; RUN_LEN]);
            k.slopes(self.1, self.0, &mut slopes);
            k.values(self.1, self.0, &mut values);
            let ds = self.0.derivatives_all();
            let bits = |v: Vec4| v.to_array().map(f32::to_bits);
            (0..self.0.len())
                .map(|i| {
                    let (uv, d) = (self.0.uv(i), &ds[i]);
                    let (s, v) = (k.slope(uv, d), k.sample(uv, d));
                    let same = bits(slopes[i].extend(0.0).extend(0.0)) == bits(s.extend(0.0).extend(0.0))
                        && bits(values[i]) == bits(v);
                    (i, slopes[i], s, same)
                })
                .filter(|r| !r.3)
                .map(|(i, a, b, _)| (i, a, b))
                .collect()
        }
    }

    /// A run crossing level boundaries, texture borders and extreme values.
    fn test_run(len: usize) -> Run {
        let mut run = Run::default();
        run.set_len(len);
        for k in 0..len {
            let t = k as f32;
            let uv = match k % 13 {
                0 => Vec2::new(f32::NAN, 0.5),
                1 => Vec2::new(-3.7e6, 1e9),
                2 => Vec2::new(1.0 - 1e-7, -0.0),
                _ => Vec2::new(t * 0.071 - 1.3, 0.37 - t * 0.053),
            };
            run.set_uv(k, uv);
            // LODs from below 0 to past the chain, smoothly, so groups hold
            // one level, two, and more.
            let s = 2f32.powf(t * 0.21 - 3.0) / 64.0;
            run.set_derivatives(k, UvDerivatives::new(s, 0.3 * s, -0.2 * s, 1.7 * s));
        }
        run
    }

    #[test]
    fn grouped_slopes_and_values_are_the_per_pixel_ones_bit_for_bit() {
        use crate::texture::{ColorEncoding, Texture};
        for (w, h, kind) in [(64, 32, 0), (37, 23, 0), (1, 5, 0), (32, 16, 1), (19, 8, 2)] {
            let data: Vec<u16> = (0..w * h).map(|i| ((i * 7919 + i * i * 31) % 65536) as u16).collect();
            let bytes: Vec<u8> = data.iter().flat_map(|&x| x.to_le_bytes().repeat(2)).collect();
            let mut map = match kind {
                0 => HeightMap::from_unorm16(w, h, &data).unwrap().texture().clone(),
                1 => Texture::from_rgba8(w, h, &bytes, ColorEncoding::Linear).unwrap(),
                _ => Texture::from_rgba8(w, h, &bytes, ColorEncoding::Srgb).unwrap(),
            };
            map.build_mips();
            for mode in FilterMode::all() {
                for (wu, wv) in [(WrapMode::Repeat, WrapMode::Repeat), (WrapMode::Mirror, WrapMode::Clamp), (WrapMode::Clamp, WrapMode::Mirror)] {
                    for set in InstructionSet::CONCRETE.into_iter().filter(|s| s.is_available()) {
                        let lanes = set.resolve().unwrap();
                        let desc = SamplerDesc { mode, wrap: Wrap { u: wu, v: wv }, lod_model: LodModel::Blur, ..SamplerDesc::default() };
                        let sampler = Sampler::new(desc).unwrap();
                        for len in [RUN_LEN, 61, 7, 1] {
                            let run = test_run(len);
                            let bad = sampler.dispatch(&map, Compare(&run, lanes)).unwrap();
                            assert!(bad.is_empty(), "{w}x{h} {mode} {wu:?}/{wv:?} {set} len {len}: {:?}", &bad[..bad.len().min(3)]);
                        }
                    }
                }
            }
        }
    }
}
