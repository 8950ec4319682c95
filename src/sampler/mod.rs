//! The sampler family: settings, LOD, wrap, and one kernel per filter.
//!
//! A [`Sampler`] is validated once; `Sampler::dispatch` binds it to a
//! texture and picks the monomorphic kernel for (filter, wrap pair,
//! encoding) once, so no texel loop matches on an enum or calls through a
//! `dyn` (the way softpipe binds function pointers when a sampler is bound).
//! [`Sampler::sample`] and [`Sampler::sample_batch`] are the direct entry
//! points; the rasterizer uses `dispatch`.

mod anisotropic;
mod ewa;
pub(crate) mod fixed;
#[cfg(target_arch = "x86_64")]
mod group;
mod lod;
mod mode;
mod point;
mod reference;
mod run;
pub(crate) mod texels;
mod trilinear;
mod wrap;

pub(crate) use anisotropic::AnisoKernel;
pub use anisotropic::{AnisoPlan, PROBE_COUNT_SLACK, plan as aniso_plan};
pub(crate) use ewa::EwaKernel;
pub use ewa::{EWA_ALPHA, EWA_TEXEL_BUDGET, Ellipse, ewa_weight};
pub use lod::{Footprint, Jacobian, UvDerivatives, fast_log2};
pub use mode::{FilterMode, LodModel, MAX_ANISOTROPY_LIMIT, MaxAnisotropy, Wrap, WrapMode};
pub(crate) use point::{BilinearKernel, PointKernel};
pub use reference::ReferenceSampler;
pub(crate) use run::{RUN_LEN, Run};
pub(crate) use texels::Texels;
pub(crate) use trilinear::MipKernel;
pub use trilinear::nearest_level;
pub(crate) use wrap::{
    AxisSize, ClampWrap, INDEX_LIMIT, MirrorWrap, MixedWrap, RepeatWrap, WrapAxis,
};
pub use wrap::wrap_index_i64;

use crate::error::{Error, Result};
use crate::simd::{InstructionSet, Simd, WithSimd};
use crate::texture::{ColorEncoding, Pair16Decode, SrgbDecode, TexelDecode, Texture, UnormDecode};
use glam::{Vec2, Vec4};

/// The largest |LOD bias| accepted (GL's MAX_TEXTURE_LOD_BIAS is >= 2; 16
/// covers every level of a 16384 texture).
pub const MAX_LOD_BIAS: f32 = 16.0;

/// Everything that configures a sampler, as GL's sampler object does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplerDesc {
    /// The filter.
    pub mode: FilterMode,
    /// Wrap modes for u and v.
    pub wrap: Wrap,
    /// How derivatives become a LOD.
    pub lod_model: LodModel,
    /// Added to `log2(rho)` (GL TEXTURE_LOD_BIAS).
    pub lod_bias: f32,
    /// Lower LOD clamp (GL TEXTURE_MIN_LOD, default -1000).
    pub min_lod: f32,
    /// Upper LOD clamp (GL TEXTURE_MAX_LOD, default 1000).
    pub max_lod: f32,
    /// The instruction set of the RGBA8 fast path (`Auto`: the widest the
    /// CPU has; a forced set the CPU lacks is an error when sampling).
    pub isa: InstructionSet,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        Self {
            mode: FilterMode::Trilinear,
            wrap: Wrap::both(WrapMode::Repeat),
            lod_model: LodModel::Blur,
            lod_bias: 0.0,
            min_lod: -1000.0,
            max_lod: 1000.0,
            isa: InstructionSet::Auto,
        }
    }
}

impl SamplerDesc {
    /// The default settings with `mode` and `wrap`.
    pub fn new(mode: FilterMode, wrap: Wrap) -> Self {
        Self { mode, wrap, ..Self::default() }
    }
}

/// LOD settings as the kernels use them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LodParams {
    /// The LOD model.
    pub model: LodModel,
    /// The LOD bias.
    pub bias: f32,
    /// Lower clamp.
    pub min_lod: f32,
    /// Upper clamp.
    pub max_lod: f32,
}

impl LodParams {
    /// GL's clamp of a biased LOD to `[min_lod, max_lod]` (never NaN).
    #[inline(always)]
    pub fn clamp(&self, lambda: f32) -> f32 {
        lambda.max(self.min_lod).min(self.max_lod)
    }

    /// `clamp(log2(rho) + bias)` for derivatives `d` on a texture whose
    /// level-0 size the derivatives are already scaled to.
    #[inline(always)]
    pub fn lambda_texels(&self, j: Jacobian) -> f32 {
        self.clamp(j.lod(self.model) + self.bias)
    }
}

/// A kernel bound to a texture: one filter, wrap pair and encoding.
pub(crate) trait SampleKernel: Sync {
    /// Whether the kernel's vector path runs its last partial group whole
    /// over a padded run ([`Run::pad_tail`]), so producers of runs pad
    /// them; kernels whose tail is cheap leave it false and skip the copy.
    const PADDED_TAIL: bool = false;

    /// The filtered linear RGBA value at `uv` for a pixel with derivatives `d`.
    fn sample(&self, uv: Vec2, d: &UvDerivatives) -> Vec4;

    /// The emboss height slopes at `uv` (the first channel as the height),
    /// in level-0 texels: the central differences one texel of each level
    /// read apart, with the same filter, levels, probes or weights as
    /// [`Self::sample`] (docs/scene-format.md, "Bump mapping").
    fn slope(&self, uv: Vec2, d: &UvDerivatives) -> Vec2;

    /// [`Self::sample`] of each pixel of `run` into `out`, the same bits,
    /// in groups of lanes where the kernel has them.
    #[inline(always)]
    fn values_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec4; RUN_LEN]) {
        let _ = simd;
        let ds = run.derivatives_all();
        for (k, (o, d)) in out.iter_mut().zip(&ds).enumerate().take(run.len()) {
            *o = self.sample(run.uv(k), d);
        }
    }

    /// [`Self::slope`] of each pixel of `run` into `out`, the same bits,
    /// in groups of lanes where the kernel has them (`simd` is the set
    /// whose root the caller runs in).
    #[inline(always)]
    fn slopes_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [Vec2; RUN_LEN]) {
        let _ = simd;
        let ds = run.derivatives_all();
        for (k, (o, d)) in out.iter_mut().zip(&ds).enumerate().take(run.len()) {
            *o = self.slope(run.uv(k), d);
        }
    }

    /// Shades a run of pixels to RGBA8: `out[k]` is `sample` of pixel `k`
    /// quantised by SCENES.md's rule (`out.len() == run.len()`), with the
    /// vector groups the token `simd` proves the CPU runs. Kernels with a
    /// fixed-point path ([`FixedArith`]) override this for UNORM textures;
    /// the default is the f32 path. Derivatives may be all zero for
    /// kernels that take no LOD. Every set gives the same bits.
    #[inline(always)]
    fn shade_run<S: Simd>(&self, simd: S, run: &Run, out: &mut [u32]) {
        let _ = simd;
        shade_run_f32(self, run, out);
    }

    /// [`Self::shade_run`] for a draw whose pixels also have environment
    /// coordinates (`env`, lane for lane with `run`: EMBM's (s, t)); the
    /// renderer's loops call this. Kernels that read no environment
    /// coordinates ignore them.
    #[inline(always)]
    fn shade_run_env<S: Simd>(&self, simd: S, run: &Run, env: &Run, out: &mut [u32]) {
        let _ = env;
        self.shade_run(simd, run, out);
    }

    /// [`Self::shade_run`] without any vector code: one pixel at a time
    /// through the scalar filter in the same arithmetic (fixed point for
    /// UNORM textures where the kernel has it). The reference the vector
    /// paths are tested against ([`Sampler::sample_batch_rgba8_scalar`]).
    #[inline(always)]
    fn shade_run_scalar(&self, run: &Run, out: &mut [u32]) {
        shade_run_f32(self, run, out);
    }

    /// The texels one sample reads, for kernels that count them (EWA, so
    /// tests can check [`EWA_TEXEL_BUDGET`]); `None` for the others.
    fn texels_read(&self, _uv: Vec2, _d: &UvDerivatives) -> Option<usize> {
        None
    }
}

/// Code that runs with a monomorphic kernel (see `Sampler::dispatch`).
pub(crate) trait KernelVisitor {
    /// What the visit returns.
    type Output;
    /// Runs with the kernel chosen for the draw.
    fn visit<K: SampleKernel>(self, kernel: &K) -> Self::Output;
}

/// A validated sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampler {
    desc: SamplerDesc,
}

impl Sampler {
    /// Validates the settings: finite bias within +-16, min_lod <= max_lod,
    /// neither NaN.
    pub fn new(desc: SamplerDesc) -> Result<Self> {
        if !desc.lod_bias.is_finite() || desc.lod_bias.abs() > MAX_LOD_BIAS {
            return Err(Error::InvalidSampler(format!(
                "lod bias {} is outside -{MAX_LOD_BIAS}..={MAX_LOD_BIAS}",
                desc.lod_bias
            )));
        }
        if desc.min_lod.is_nan() || desc.max_lod.is_nan() || desc.min_lod > desc.max_lod {
            return Err(Error::InvalidSampler(format!(
                "lod clamp [{}, {}] is empty or NaN",
                desc.min_lod, desc.max_lod
            )));
        }
        Ok(Self { desc })
    }

    /// The settings.
    pub fn desc(&self) -> &SamplerDesc {
        &self.desc
    }

    /// The LOD settings.
    pub fn lod_params(&self) -> LodParams {
        LodParams {
            model: self.desc.lod_model,
            bias: self.desc.lod_bias,
            min_lod: self.desc.min_lod,
            max_lod: self.desc.max_lod,
        }
    }

    /// Binds the sampler to `texture` and runs `visitor` with the kernel for
    /// this draw. A mip mode on a texture without its chain is an error.
    pub(crate) fn dispatch<V: KernelVisitor>(&self, texture: &Texture, visitor: V) -> Result<V::Output> {
        self.check_mips(texture)?;
        Ok(match texture.encoding() {
            ColorEncoding::Linear => self.with_decode(texture, UnormDecode, visitor),
            ColorEncoding::Srgb => self.with_decode(texture, SrgbDecode::default(), visitor),
            ColorEncoding::Pair16 => self.with_decode(texture, Pair16Decode, visitor),
        })
    }

    /// [`Self::dispatch`] for colour textures only (UNORM or sRGB bytes):
    /// the renderer's tile loops, compiled once per kernel, are not
    /// instantiated for [`ColorEncoding::Pair16`] maps, which only the bump
    /// stages sample. A map here is an error.
    pub(crate) fn dispatch_color<V: KernelVisitor>(&self, texture: &Texture, visitor: V) -> Result<V::Output> {
        self.check_mips(texture)?;
        Ok(match texture.encoding() {
            ColorEncoding::Linear => self.with_decode(texture, UnormDecode, visitor),
            ColorEncoding::Srgb => self.with_decode(texture, SrgbDecode::default(), visitor),
            ColorEncoding::Pair16 => {
                return Err(Error::InvalidTexture(
                    "a two-channel 16-bit map (height or du/dv) is not a colour texture".into(),
                ));
            }
        })
    }

    fn check_mips(&self, texture: &Texture) -> Result<()> {
        if self.desc.mode.uses_mips() && !texture.has_mips() {
            return Err(Error::InvalidTexture(format!(
                "mode {} needs the mip chain; call Texture::build_mips first",
                self.desc.mode
            )));
        }
        Ok(())
    }

    fn with_decode<D: TexelDecode, V: KernelVisitor>(&self, tex: &Texture, d: D, v: V) -> V::Output {
        use WrapMode::*;
        let w = self.desc.wrap;
        match (w.u, w.v) {
            (Repeat, Repeat) => self.with_wrap(tex, RepeatWrap, RepeatWrap, d, v),
            (Clamp, Clamp) => self.with_wrap(tex, ClampWrap, ClampWrap, d, v),
            (Mirror, Mirror) => self.with_wrap(tex, MirrorWrap, MirrorWrap, d, v),
            (u, vv) => self.with_wrap(tex, MixedWrap(u), MixedWrap(vv), d, v),
        }
    }

    fn with_wrap<WU: WrapAxis, WV: WrapAxis, D: TexelDecode, V: KernelVisitor>(
        &self,
        tex: &Texture,
        wrap_u: WU,
        wrap_v: WV,
        decode: D,
        v: V,
    ) -> V::Output {
        let texels = Texels { levels: tex.levels(), wrap_u, wrap_v, decode };
        let lod = self.lod_params();
        let size = Vec2::new(tex.size().width() as f32, tex.size().height() as f32);
        match self.desc.mode {
            FilterMode::Point => v.visit(&PointKernel(texels)),
            FilterMode::Bilinear => v.visit(&BilinearKernel(texels)),
            FilterMode::MipPoint => v.visit(&MipKernel::<_, _, _, false, false> { texels, lod, size }),
            FilterMode::MipBilinear => v.visit(&MipKernel::<_, _, _, true, false> { texels, lod, size }),
            FilterMode::MipLinear => v.visit(&MipKernel::<_, _, _, false, true> { texels, lod, size }),
            FilterMode::Trilinear => v.visit(&MipKernel::<_, _, _, true, true> { texels, lod, size }),
            FilterMode::Aniso(n) => {
                v.visit(&AnisoKernel { texels, lod, max_aniso: n.get() as f32, size })
            }
            FilterMode::Ewa => {
                v.visit(&EwaKernel { texels, lod, size, max_aniso: MAX_ANISOTROPY_LIMIT as f32 })
            }
        }
    }

    /// The texels one sample reads, for filters that count them (EWA,
    /// whose budget is [`EWA_TEXEL_BUDGET`]); `None` for the others.
    pub fn texels_read(&self, texture: &Texture, uv: Vec2, d: UvDerivatives) -> Result<Option<usize>> {
        struct Count(Vec2, UvDerivatives);
        impl KernelVisitor for Count {
            type Output = Option<usize>;
            fn visit<K: SampleKernel>(self, k: &K) -> Option<usize> {
                k.texels_read(self.0, &self.1)
            }
        }
        self.dispatch(texture, Count(uv, d))
    }

    /// One sample (dispatches per call: use [`Sampler::sample_batch`] or
    /// `Sampler::dispatch` in loops).
    pub fn sample(&self, texture: &Texture, uv: Vec2, d: UvDerivatives) -> Result<Vec4> {
        let mut out = [Vec4::ZERO];
        self.sample_batch(texture, &[uv], &[d], &mut out)?;
        Ok(out[0])
    }

    /// Samples `uvs[i]` with derivatives `derivs[i]` into `out[i]`; the kernel
    /// is chosen once for the whole batch.
    pub fn sample_batch(
        &self,
        texture: &Texture,
        uvs: &[Vec2],
        derivs: &[UvDerivatives],
        out: &mut [Vec4],
    ) -> Result<()> {
        batch_lengths(uvs.len(), derivs.len(), out.len())?;
        struct Batch<'a>(&'a [Vec2], &'a [UvDerivatives], &'a mut [Vec4]);
        impl KernelVisitor for Batch<'_> {
            type Output = ();
            fn visit<K: SampleKernel>(self, k: &K) {
                for ((uv, d), o) in self.0.iter().zip(self.1).zip(self.2.iter_mut()) {
                    *o = k.sample(*uv, d);
                }
            }
        }
        self.dispatch(texture, Batch(uvs, derivs, out))
    }

    /// [`Sampler::sample_batch_rgba8`] through the scalar form of the same
    /// arithmetic (`SampleKernel::shade_run_scalar`): no vector code, one
    /// sample at a time. The fast paths must give exactly these bytes.
    pub fn sample_batch_rgba8_scalar(
        &self,
        texture: &Texture,
        uvs: &[Vec2],
        derivs: &[UvDerivatives],
        out: &mut [u32],
    ) -> Result<()> {
        batch_lengths(uvs.len(), derivs.len(), out.len())?;
        self.dispatch_color(texture, Rgba8Batch { uvs, derivs, out, lanes: None }).map(|_| ())
    }

    /// Samples `uvs[i]` with derivatives `derivs[i]` straight to packed
    /// RGBA8 (R in the low byte), quantised by SCENES.md's rule: the
    /// renderer's path (`SampleKernel::shade_run`), fixed point on UNORM
    /// textures and four, eight or sixteen samples at a time where they
    /// share their levels, on the instruction set of [`SamplerDesc::isa`].
    /// Within 1/255 of quantising [`Sampler::sample_batch`]; bit for bit
    /// [`Sampler::sample_batch_rgba8_scalar`]. Returns the set the batch
    /// ran on; a forced set the CPU lacks is an error.
    pub fn sample_batch_rgba8(
        &self,
        texture: &Texture,
        uvs: &[Vec2],
        derivs: &[UvDerivatives],
        out: &mut [u32],
    ) -> Result<InstructionSet> {
        batch_lengths(uvs.len(), derivs.len(), out.len())?;
        let lanes = self.desc.isa.resolve()?;
        let ran = self.dispatch_color(texture, Rgba8Batch { uvs, derivs, out, lanes: Some(lanes) })?;
        Ok(ran.unwrap_or(InstructionSet::Portable))
    }
}

/// An RGBA8 batch on `lanes`, or with `None` the scalar reference.
struct Rgba8Batch<'a> {
    uvs: &'a [Vec2],
    derivs: &'a [UvDerivatives],
    out: &'a mut [u32],
    lanes: Option<crate::simd::Lanes>,
}

impl KernelVisitor for Rgba8Batch<'_> {
    /// The set the batch ran on (`None` for the scalar reference).
    type Output = Option<InstructionSet>;
    fn visit<K: SampleKernel>(self, k: &K) -> Option<InstructionSet> {
        let Self { uvs, derivs, out, lanes } = self;
        match lanes {
            Some(lanes) => Some(lanes.dispatch(BatchOp { k, uvs, derivs, out })),
            None => {
                batch_runs::<K>(uvs, derivs, out, |run, out| k.shade_run_scalar(run, out));
                None
            }
        }
    }
}

/// Shades `run` into `out` (its length) with kernel `k` on `lanes`: points
/// anywhere (anti-aliasing's sample and fragment positions). `env` are the
/// points' environment coordinates and derivatives (EMBM), when the draw
/// has them.
pub(crate) fn shade_run<K: SampleKernel>(
    lanes: crate::simd::Lanes,
    k: &K,
    run: &Run,
    env: Option<&Run>,
    out: &mut [u32],
) {
    lanes.dispatch(RunOp { k, run, env: env.unwrap_or(run), out });
}

/// [`shade_run`] compiled for one instruction set.
struct RunOp<'a, K> {
    k: &'a K,
    run: &'a Run,
    env: &'a Run,
    out: &'a mut [u32],
}

impl<K: SampleKernel> WithSimd for RunOp<'_, K> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        self.k.shade_run_env(simd, self.run, self.env, self.out);
    }
}

/// The fast batch compiled for one instruction set.
struct BatchOp<'a, K> {
    k: &'a K,
    uvs: &'a [Vec2],
    derivs: &'a [UvDerivatives],
    out: &'a mut [u32],
}

impl<K: SampleKernel> WithSimd for BatchOp<'_, K> {
    /// The set compiled into the root that ran the batch.
    type Output = InstructionSet;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> InstructionSet {
        let k = self.k;
        batch_runs::<K>(self.uvs, self.derivs, self.out, |run, out| k.shade_run(simd, run, out));
        S::SET
    }
}

/// The batch as runs of [`RUN_LEN`], each shaded by `shade`.
#[inline(always)]
fn batch_runs<K: SampleKernel>(
    uvs: &[Vec2],
    derivs: &[UvDerivatives],
    out: &mut [u32],
    mut shade: impl FnMut(&Run, &mut [u32]),
) {
    let mut run = Run::default();
    let chunks = uvs.chunks(RUN_LEN).zip(derivs.chunks(RUN_LEN));
    for ((uvs, ds), out) in chunks.zip(out.chunks_mut(RUN_LEN)) {
        fill_run(&mut run, uvs, ds);
        if K::PADDED_TAIL {
            run.pad_tail();
        }
        shade(&run, out);
    }
}

/// `run` holds `uvs` and `derivs` (at most [`RUN_LEN`], equal lengths).
#[inline(always)]
fn fill_run(run: &mut Run, uvs: &[Vec2], derivs: &[UvDerivatives]) {
    run.set_len(uvs.len());
    for (i, (uv, d)) in uvs.iter().zip(derivs).enumerate() {
        run.set_uv(i, *uv);
        run.set_derivatives(i, *d);
    }
}

/// Batch slices must have one length.
fn batch_lengths(uvs: usize, derivs: usize, out: usize) -> Result<()> {
    if uvs != derivs || uvs != out {
        return Err(Error::InvalidSampler(format!(
            "batch lengths differ: {uvs} uvs, {derivs} derivatives, {out} outputs"
        )));
    }
    Ok(())
}

/// The f32 path over a run: each pixel's [`SampleKernel::sample`] quantised
/// to RGBA8. The default `SampleKernel::shade_run`, and what the
/// fixed-point kernels run for encodings they cannot filter as bytes.
#[inline(always)]
pub(crate) fn shade_run_f32<K: SampleKernel + ?Sized>(kernel: &K, run: &Run, out: &mut [u32]) {
    run::each_pixel(run, out, |uv, d| crate::framebuffer::pack_unorm8(kernel.sample(uv, d)));
}

