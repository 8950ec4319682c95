//! The ground truth's materials: what the integrator's point function
//! shows at a covered screen point ([`TruthMaterial`]).

use super::truth::bilinear;
use crate::bump::{BumpMaps, DudvMap, Embm, Emboss, Material};
use crate::error::{Error, Result};
use crate::sampler::Wrap;
use crate::texture::LinearImage;
use std::borrow::Cow;

/// The bump part of a [`TruthMaterial`]: level-0 linear images and the
/// parameters the formulas need.
#[derive(Debug, Clone, PartialEq)]
pub enum TruthBump<'a> {
    /// No bump map: the base texture alone.
    None,
    /// Emboss.
    Emboss {
        /// The height map's level 0 (h in channel x).
        height: Cow<'a, LinearImage>,
        /// The emboss parameters (light normalised).
        params: Emboss,
    },
    /// Environment-map bump mapping.
    Embm {
        /// The du/dv map's stored values at level 0 (UNORM16 of q in x, y).
        dudv: Cow<'a, LinearImage>,
        /// `(a, c)` with signed `d = clamp(f a + c, -1, 1)` for a filtered
        /// stored value `f` ([`DudvMap::signed_map`]).
        signed_map: (f64, f64),
        /// The luminance map's level 0 (L in channel x); required when
        /// `params.luminance` is `Some`, ignored otherwise.
        luminance: Option<Cow<'a, LinearImage>>,
        /// The environment map's level 0 (linear RGBA).
        env: Cow<'a, LinearImage>,
        /// The EMBM parameters.
        params: Embm,
    },
}

/// What the ground truth samples: the base colour image and optional bump
/// maps, all level-0 linear images ([`crate::Texture::reference_image`]).
///
/// docs/scene-format.md, "Bump mapping": "the truth for a bump-mapped
/// scene is the same box average over the pixel, of the colour these
/// formulas give with every texture reconstructed bilinearly from level
/// 0". At a covered point with uv `(u, v)` (every image under the scene's
/// wrap):
///
/// - Plain: the base image, bilinear.
/// - Emboss: with `h` the height image's bilinear field (channel x) and
///   `W0 x H0` its size, `x_gradient = h(u - 1/W0, v) - h(u + 1/W0, v)`,
///   `y_gradient = h(u, v - 1/H0) - h(u, v + 1/H0)` (steps of one level-0
///   texel), intensity [`Emboss::intensity`]; RGB = base * intensity,
///   alpha the base's.
/// - EMBM: `(du, dv) = clamp(f a + c, -1, 1)` of the du/dv image's
///   bilinear stored values `f` (`(a, c)` = [`DudvMap::signed_map`], as
///   [`DudvMap::to_signed`]), `L` the luminance image's bilinear channel x;
///   `(s', t') =` [`Embm::perturb`]`((s, t), (du, dv))` with `(s, t)` the
///   scene's environment coordinates interpolated exactly like uv;
///   environment = the env image bilinear at `(s', t')` times
///   [`Embm::luminance_factor`]`(L)`; RGB = base (1 - reflect) +
///   environment reflect, alpha the base's.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthMaterial<'a> {
    /// The base colour texture's level 0 (linear RGBA).
    pub base: Cow<'a, LinearImage>,
    /// The bump maps and parameters.
    pub bump: TruthBump<'a>,
}

impl<'a> TruthMaterial<'a> {
    /// A plain material borrowing `base` (what [`super::render_truth`] uses).
    pub fn plain(base: &'a LinearImage) -> Self {
        Self {
            base: Cow::Borrowed(base),
            bump: TruthBump::None,
        }
    }
}

impl TruthMaterial<'static> {
    /// The truth's view of a draw's material: the `reference_image()` of
    /// each texture it samples, and its parameters. Errors when the
    /// material is not drawable (a 16-bit map as the base or environment)
    /// or when EMBM scales by luminance but the du/dv map kept no
    /// luminance channel.
    pub fn new(material: &Material) -> Result<Self> {
        material.validate()?;
        let base = Cow::Owned(material.base.reference_image());
        let bump = match material.bump {
            None => TruthBump::None,
            Some(BumpMaps::Emboss(h, params)) => TruthBump::Emboss {
                height: Cow::Owned(h.texture().reference_image()),
                params,
            },
            Some(BumpMaps::Embm(d, env, params)) => {
                Self::embm_bump(d, env.reference_image(), params)?
            }
        };
        Ok(Self { base, bump })
    }

    fn embm_bump(d: &DudvMap, env: LinearImage, params: Embm) -> Result<TruthBump<'static>> {
        let luminance = match (params.luminance, d.luminance_image()) {
            (Some(_), Some(l)) => Some(Cow::Owned(l)),
            (Some(_), None) => {
                return Err(Error::InvalidTexture(
                    "EMBM luminance scaling needs the du/dv map's third channel, which was not kept".into(),
                ));
            }
            (None, _) => None,
        };
        Ok(TruthBump::Embm {
            dudv: Cow::Owned(d.texture().reference_image()),
            signed_map: d.signed_map(),
            luminance,
            env: Cow::Owned(env),
            params,
        })
    }
}

impl TruthMaterial<'_> {
    /// True for EMBM (the scene needs environment coordinates).
    pub fn needs_env_coords(&self) -> bool {
        matches!(self.bump, TruthBump::Embm { .. })
    }

    /// True without bump maps.
    pub fn is_plain(&self) -> bool {
        matches!(self.bump, TruthBump::None)
    }

    /// Checks internal consistency (luminance present when scaled by).
    pub(super) fn validate(&self) -> Result<()> {
        if let TruthBump::Embm {
            luminance: None,
            params,
            ..
        } = &self.bump
            && params.luminance.is_some()
        {
            return Err(Error::InvalidTexture(
                "truth material: EMBM luminance scaling needs a luminance image".into(),
            ));
        }
        Ok(())
    }

    /// The largest width and height of the images sampled at uv (base and
    /// maps), in texels: the footprint the probe level measures.
    pub(super) fn uv_size(&self) -> (f64, f64) {
        let mut imgs: Vec<&LinearImage> = vec![&self.base];
        match &self.bump {
            TruthBump::None => {}
            TruthBump::Emboss { height, .. } => imgs.push(height),
            TruthBump::Embm {
                dudv, luminance, ..
            } => {
                imgs.push(dudv);
                imgs.extend(luminance.as_deref());
            }
        }
        let w = imgs.iter().map(|i| i.size().width()).max().unwrap_or(1);
        let h = imgs.iter().map(|i| i.size().height()).max().unwrap_or(1);
        (w as f64, h as f64)
    }

    /// The environment map's size in texels (EMBM only).
    pub(super) fn env_size(&self) -> Option<(f64, f64)> {
        match &self.bump {
            TruthBump::Embm { env, .. } => {
                Some((env.size().width() as f64, env.size().height() as f64))
            }
            _ => None,
        }
    }

    /// The colour of a bump-mapped point at `(u, v)` with environment
    /// coordinates `st` (ignored unless EMBM), `base` the base colour there.
    #[inline]
    pub(super) fn bump_colour(
        &self,
        wrap: Wrap,
        base: [f64; 4],
        u: f64,
        v: f64,
        st: [f64; 2],
    ) -> [f64; 4] {
        match &self.bump {
            TruthBump::None => base,
            TruthBump::Emboss { height, params } => {
                let (w, h) = (height.size().width() as f64, height.size().height() as f64);
                let hv = |u: f64, v: f64| bilinear(height, wrap, u, v)[0];
                let gx = hv(u - 1.0 / w, v) - hv(u + 1.0 / w, v);
                let gy = hv(u, v - 1.0 / h) - hv(u, v + 1.0 / h);
                let k = params.intensity([gx, gy]);
                [base[0] * k, base[1] * k, base[2] * k, base[3]]
            }
            TruthBump::Embm {
                dudv,
                signed_map: (a, c),
                luminance,
                env,
                params,
            } => {
                let q = bilinear(dudv, wrap, u, v);
                let d = [
                    (q[0] * a + c).clamp(-1.0, 1.0),
                    (q[1] * a + c).clamp(-1.0, 1.0),
                ];
                let factor = match luminance {
                    Some(l) if params.luminance.is_some() => {
                        params.luminance_factor(bilinear(l, wrap, u, v)[0])
                    }
                    _ => 1.0,
                };
                let [s, t] = params.perturb(st, d);
                let e = bilinear(env, wrap, s, t);
                let r = params.reflect;
                std::array::from_fn(|k| {
                    if k == 3 {
                        base[3]
                    } else {
                        base[k] * (1.0 - r) + e[k] * factor * r
                    }
                })
            }
        }
    }
}
