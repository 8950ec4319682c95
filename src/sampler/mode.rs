//! The sampler's settings as the API and the command line name them.

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// The largest anisotropy accepted (GL's usual MAX_TEXTURE_MAX_ANISOTROPY).
pub const MAX_ANISOTROPY_LIMIT: u32 = 16;

/// A maximum anisotropy in `1..=16`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MaxAnisotropy(u32);

impl MaxAnisotropy {
    /// Validates `n` in `1..=16`.
    pub fn new(n: u32) -> Result<Self> {
        if (1..=MAX_ANISOTROPY_LIMIT).contains(&n) {
            Ok(Self(n))
        } else {
            Err(Error::InvalidSampler(format!(
                "max anisotropy {n} is outside 1..={MAX_ANISOTROPY_LIMIT}"
            )))
        }
    }

    /// The value.
    pub fn get(self) -> u32 {
        self.0
    }
}

/// Filter modes, named exactly as SCENES.md (`--mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FilterMode {
    /// Nearest texel of level 0 (GL NEAREST).
    Point,
    /// Bilinear of level 0 (GL LINEAR).
    Bilinear,
    /// Nearest texel of the nearest level (GL NEAREST_MIPMAP_NEAREST).
    MipPoint,
    /// Bilinear in the nearest level (GL LINEAR_MIPMAP_NEAREST).
    MipBilinear,
    /// Nearest texel in the two nearest levels, lerped (GL NEAREST_MIPMAP_LINEAR).
    MipLinear,
    /// Bilinear in the two nearest levels, lerped (GL LINEAR_MIPMAP_LINEAR).
    Trilinear,
    /// Up to N trilinear probes along the footprint's major axis.
    Aniso(MaxAnisotropy),
    /// Elliptical weighted average with a Gaussian (pbrt-v4), anisotropy <= 16.
    Ewa,
}

impl FilterMode {
    /// Every mode, in the order of SCENES.md's table.
    pub fn all() -> Vec<FilterMode> {
        let mut v = vec![
            Self::Point,
            Self::Bilinear,
            Self::MipPoint,
            Self::MipBilinear,
            Self::MipLinear,
            Self::Trilinear,
        ];
        v.extend([2, 4, 8, 16].map(|n| Self::Aniso(MaxAnisotropy(n))));
        v.push(Self::Ewa);
        v
    }

    /// True when the mode reads levels other than 0.
    pub fn uses_mips(self) -> bool {
        !matches!(self, Self::Point | Self::Bilinear)
    }

    /// True when the mode needs derivatives (a LOD) at all.
    pub fn uses_derivatives(self) -> bool {
        self.uses_mips()
    }

    /// The maximum anisotropy the mode allows.
    pub fn max_anisotropy(self) -> u32 {
        match self {
            Self::Aniso(n) => n.get(),
            Self::Ewa => MAX_ANISOTROPY_LIMIT,
            _ => 1,
        }
    }
}

impl fmt::Display for FilterMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Point => f.write_str("point"),
            Self::Bilinear => f.write_str("bilinear"),
            Self::MipPoint => f.write_str("mip_point"),
            Self::MipBilinear => f.write_str("mip_bilinear"),
            Self::MipLinear => f.write_str("mip_linear"),
            Self::Trilinear => f.write_str("trilinear"),
            Self::Aniso(n) => write!(f, "aniso{}", n.get()),
            Self::Ewa => f.write_str("ewa"),
        }
    }
}

impl FromStr for FilterMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "point" => Self::Point,
            "bilinear" => Self::Bilinear,
            "mip_point" => Self::MipPoint,
            "mip_bilinear" => Self::MipBilinear,
            "mip_linear" => Self::MipLinear,
            "trilinear" => Self::Trilinear,
            "aniso2" => Self::Aniso(MaxAnisotropy(2)),
            "aniso4" => Self::Aniso(MaxAnisotropy(4)),
            "aniso8" => Self::Aniso(MaxAnisotropy(8)),
            "aniso16" => Self::Aniso(MaxAnisotropy(16)),
            "ewa" => Self::Ewa,
            _ => {
                return Err(Error::InvalidSampler(format!(
                    "unknown mode '{s}' (expected one of: {})",
                    Self::all().iter().map(|m| m.to_string()).collect::<Vec<_>>().join(", ")
                )));
            }
        })
    }
}

/// How a coordinate outside [0, 1) addresses the texture, per axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WrapMode {
    /// GL REPEAT: the index modulo the size.
    Repeat,
    /// GL CLAMP_TO_EDGE: the index clamped to the edge texels.
    Clamp,
    /// GL MIRRORED_REPEAT: period two sizes, the second half mirrored.
    Mirror,
}

impl WrapMode {
    /// The rebasing period in uv units: texture coordinates may be shifted
    /// by whole multiples of it without changing any sample (SCENES.md);
    /// `None` for clamp, which has no period.
    pub fn period(self) -> Option<f64> {
        match self {
            Self::Repeat => Some(1.0),
            Self::Mirror => Some(2.0),
            Self::Clamp => None,
        }
    }
}

impl fmt::Display for WrapMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Repeat => "repeat",
            Self::Clamp => "clamp",
            Self::Mirror => "mirror",
        })
    }
}

impl FromStr for WrapMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "repeat" => Ok(Self::Repeat),
            "clamp" => Ok(Self::Clamp),
            "mirror" => Ok(Self::Mirror),
            _ => Err(Error::InvalidSampler(format!(
                "unknown wrap '{s}' (expected repeat, clamp or mirror)"
            ))),
        }
    }
}

/// Wrap modes for the u and v axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Wrap {
    /// Along u (texture columns).
    pub u: WrapMode,
    /// Along v (texture rows).
    pub v: WrapMode,
}

impl Wrap {
    /// The same mode on both axes.
    pub fn both(mode: WrapMode) -> Self {
        Self { u: mode, v: mode }
    }
}

/// How the Jacobian becomes a level of detail (DESIGN.md conventions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LodModel {
    /// GL's rho: the longer screen-axis column of J (blurs oblique views).
    #[default]
    Blur,
    /// The shorter column of J (sharp, aliases).
    Sharp,
    /// The longer row of J (texture-axis extents).
    Lockheed,
    /// The largest singular value of J (the ellipse's major radius).
    Exact,
}

impl LodModel {
    /// Every model.
    pub fn all() -> [LodModel; 4] {
        [Self::Blur, Self::Sharp, Self::Lockheed, Self::Exact]
    }
}

impl fmt::Display for LodModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Blur => "blur",
            Self::Sharp => "sharp",
            Self::Lockheed => "lockheed",
            Self::Exact => "exact",
        })
    }
}

impl FromStr for LodModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "blur" => Ok(Self::Blur),
            "sharp" => Ok(Self::Sharp),
            "lockheed" => Ok(Self::Lockheed),
            "exact" => Ok(Self::Exact),
            _ => Err(Error::InvalidSampler(format!(
                "unknown lod model '{s}' (expected blur, sharp, lockheed or exact)"
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_names_round_trip_through_display_and_from_str() {
        for m in FilterMode::all() {
            assert_eq!(m.to_string().parse::<FilterMode>().unwrap(), m);
        }
        for m in LodModel::all() {
            assert_eq!(m.to_string().parse::<LodModel>().unwrap(), m);
        }
        for w in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror] {
            assert_eq!(w.to_string().parse::<WrapMode>().unwrap(), w);
        }
    }

    #[test]
    fn unknown_names_are_errors_that_name_the_value() {
        let e = "aniso3".parse::<FilterMode>().unwrap_err().to_string();
        assert!(e.contains("aniso3"), "{e}");
        assert!(MaxAnisotropy::new(0).is_err() && MaxAnisotropy::new(17).is_err());
    }
}
