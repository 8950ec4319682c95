//! Bump mapping (docs/scene-format.md, "Bump mapping"): the lecture's
//! emboss (height gradients bend the normal, diffuse light) and
//! environment-map bump mapping (a signed du/dv map moves the
//! environment lookup, Direct3D's BUMPENVMAP and BUMPENVMAPLUMINANCE).
//!
//! A [`Material`] is what a draw samples: the base texture and, for a
//! bump-mapped surface, its maps and parameters. The maps are textures of
//! their own, each with its own mip chain, LOD and wrap rules, sampled by
//! the draw's filter; heights and du/dv values are stored at 16 bits
//! ([`ColorEncoding::Pair16`]) so 16-bit files keep their precision and
//! 8-bit ones lose nothing.

mod maps;
pub(crate) mod stage;

pub use maps::{DudvMap, HeightMap, Luminance, load_dudv, load_height};

use crate::error::{Error, Result};
use crate::texture::{ColorEncoding, Texture};
use std::fmt;
use std::time::Duration;

/// Emboss parameters, validated: `light` is normalised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Emboss {
    /// Gradient scale (finite, >= 0).
    pub scale: f64,
    /// Unit direction towards the light in the tangent frame (z > 0).
    pub light: [f64; 3],
    /// Ambient term in [0, 1].
    pub ambient: f64,
}

impl Emboss {
    /// Validates `scale` (finite, >= 0), `light` (finite, third component
    /// > 0; normalised here) and `ambient` (in [0, 1]).
    pub fn new(scale: f64, light: [f64; 3], ambient: f64) -> Result<Self> {
        if !scale.is_finite() || scale < 0.0 {
            return Err(Error::InvalidScene(format!("bump.scale {scale} must be finite and >= 0")));
        }
        if !(0.0..=1.0).contains(&ambient) {
            return Err(Error::InvalidScene(format!("bump.ambient {ambient} is outside [0, 1]")));
        }
        let len = light.iter().map(|c| c * c).sum::<f64>().sqrt();
        if light.iter().any(|c| !c.is_finite()) || !(light[2] > 0.0) || !len.is_finite() {
            return Err(Error::InvalidScene(format!(
                "bump.light {light:?} must be finite with a third component > 0"
            )));
        }
        Ok(Self { scale, light: light.map(|c| c / len), ambient })
    }

    /// The intensity for height gradients `g` (level-0 texels):
    /// `ambient + (1 - ambient) max(0, n . light)` with `n =
    /// normalize(scale g.x, scale g.y, 1)`, in f64 (the reference).
    pub fn intensity(&self, g: [f64; 2]) -> f64 {
        let n = [self.scale * g[0], self.scale * g[1], 1.0];
        let len = (n[0] * n[0] + n[1] * n[1] + 1.0).sqrt();
        let d = (n[0] * self.light[0] + n[1] * self.light[1] + n[2] * self.light[2]) / len;
        self.ambient + (1.0 - self.ambient) * d.max(0.0)
    }
}

/// EMBM parameters, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Embm {
    /// The 2x2 matrix, by rows: `s' = s + m[0][0] du + m[0][1] dv`.
    pub matrix: [[f64; 2]; 2],
    /// Blend of the reflection over the base, in [0, 1].
    pub reflect: f64,
    /// `[scale, offset]`: the reflection times `clamp(L scale + offset, 0,
    /// 1)`, L the du/dv map's third channel; `None`: no scaling.
    pub luminance: Option<[f64; 2]>,
}

impl Embm {
    /// Validates the matrix and luminance (finite) and `reflect` (in [0, 1]).
    pub fn new(matrix: [[f64; 2]; 2], reflect: f64, luminance: Option<[f64; 2]>) -> Result<Self> {
        if matrix.iter().flatten().any(|m| !m.is_finite()) {
            return Err(Error::InvalidScene(format!("bump.matrix {matrix:?} has a non-finite entry")));
        }
        if !(0.0..=1.0).contains(&reflect) {
            return Err(Error::InvalidScene(format!("bump.reflect {reflect} is outside [0, 1]")));
        }
        if let Some(l) = luminance
            && l.iter().any(|x| !x.is_finite())
        {
            return Err(Error::InvalidScene(format!("bump.luminance {l:?} has a non-finite entry")));
        }
        Ok(Self { matrix, reflect, luminance })
    }

    /// The moved environment coordinates for signed `(du, dv)`.
    pub fn perturb(&self, st: [f64; 2], d: [f64; 2]) -> [f64; 2] {
        let m = &self.matrix;
        [st[0] + m[0][0] * d[0] + m[0][1] * d[1], st[1] + m[1][0] * d[0] + m[1][1] * d[1]]
    }

    /// The luminance factor for the map's third channel `l` (1 without
    /// `luminance`).
    pub fn luminance_factor(&self, l: f64) -> f64 {
        match self.luminance {
            Some([scale, offset]) => (l * scale + offset).clamp(0.0, 1.0),
            None => 1.0,
        }
    }
}

/// Which bump method a draw runs (the JSON line's `bump`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BumpMethod {
    /// No bump map.
    #[default]
    None,
    /// Emboss.
    Emboss,
    /// Environment-map bump mapping.
    Embm,
}

impl fmt::Display for BumpMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::None => "none",
            Self::Emboss => "emboss",
            Self::Embm => "embm",
        })
    }
}

/// The maps of a bump-mapped material.
#[derive(Debug, Clone, Copy)]
pub enum BumpMaps<'a> {
    /// Emboss: the height map and its parameters.
    Emboss(&'a HeightMap, Emboss),
    /// EMBM: the du/dv map, the environment map (a colour texture) and the
    /// parameters. The scene's triangles need environment coordinates
    /// ([`crate::Scene::with_env_coords`]).
    Embm(&'a DudvMap, &'a Texture, Embm),
}

impl BumpMaps<'_> {
    /// The method.
    pub fn method(&self) -> BumpMethod {
        match self {
            Self::Emboss(..) => BumpMethod::Emboss,
            Self::Embm(..) => BumpMethod::Embm,
        }
    }
}

/// What a draw samples: a base colour texture and optional bump maps. A
/// `&Texture` converts into a plain material, so `render(&scene, &texture,
/// ..)` works as before.
#[derive(Debug, Clone, Copy)]
pub struct Material<'a> {
    /// The base colour texture.
    pub base: &'a Texture,
    /// The bump maps, if any.
    pub bump: Option<BumpMaps<'a>>,
}

impl<'a> From<&'a Texture> for Material<'a> {
    fn from(base: &'a Texture) -> Self {
        Self { base, bump: None }
    }
}

impl<'a> From<&&'a Texture> for Material<'a> {
    fn from(base: &&'a Texture) -> Self {
        Self { base, bump: None }
    }
}

impl<'a> Material<'a> {
    /// A bump-mapped material.
    pub fn bumped(base: &'a Texture, bump: BumpMaps<'a>) -> Self {
        Self { base, bump: Some(bump) }
    }

    /// The bump method.
    pub fn method(&self) -> BumpMethod {
        self.bump.map_or(BumpMethod::None, |b| b.method())
    }

    /// Every texture the material samples with the draw's filter.
    pub fn textures(&self) -> Vec<&'a Texture> {
        let mut t = vec![self.base];
        match self.bump {
            Some(BumpMaps::Emboss(h, _)) => t.push(h.texture()),
            Some(BumpMaps::Embm(d, env, _)) => {
                t.extend(d.textures());
                t.push(env);
            }
            None => {}
        }
        t
    }

    /// True when every texture has its mip chain.
    pub fn has_mips(&self) -> bool {
        self.textures().iter().all(|t| t.has_mips())
    }

    /// Checks the material can be drawn: the base is a colour texture and
    /// the environment map too.
    pub(crate) fn validate(&self) -> Result<()> {
        let colour = |t: &Texture, what: &str| {
            if t.encoding() == ColorEncoding::Pair16 {
                return Err(Error::InvalidTexture(format!("the {what} must be a colour texture, not a 16-bit map")));
            }
            Ok(())
        };
        colour(self.base, "base texture")?;
        if let Some(BumpMaps::Embm(_, env, _)) = self.bump {
            colour(env, "environment map")?;
        }
        Ok(())
    }
}

/// The owned textures of a bump-mapped scene, as loaded from its files
/// (the scene file's `bump`), with their parameters.
#[derive(Debug, Clone)]
pub enum BumpTextures {
    /// Emboss.
    Emboss(HeightMap, Emboss),
    /// EMBM.
    Embm(DudvMap, Texture, Embm),
}

impl BumpTextures {
    /// The borrowed maps.
    pub fn maps(&self) -> BumpMaps<'_> {
        match self {
            Self::Emboss(h, p) => BumpMaps::Emboss(h, *p),
            Self::Embm(d, e, p) => BumpMaps::Embm(d, e, *p),
        }
    }

    /// Builds every map's mip chain; returns the time it took.
    pub fn build_mips(&mut self) -> Duration {
        match self {
            Self::Emboss(h, _) => h.build_mips(),
            Self::Embm(d, e, _) => d.build_mips() + e.build_mips(),
        }
    }
}
