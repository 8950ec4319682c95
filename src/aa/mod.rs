//! Anti-aliasing: the methods as the command line names them (`--aa`),
//! their sample patterns, and how each renders a tile (docs/scene-format.md,
//! "Anti-aliasing").
//!
//! - Supersampling (`ssaa2x2`, `ssaa4x4`, `rgss4`, `accum:N`, integer
//!   `ssaa:F`): one pass of the ordinary one-sample tile loop per sample
//!   position, the geometry moved so the sample sits at each pixel's
//!   centre, summed in an f32 tile accumulator (`supersample`).
//! - Fractional `ssaa:F`: the scene rendered at a virtual size, tile by
//!   tile, and each output pixel the area-weighted mean of the virtual
//!   pixels its square overlaps (`supersample`).
//! - Multisampling (`msaa4`, `msaa8`, `msaa16`, `mask16`) and `edge`
//!   (`multisample`, `edge`): one shade per pixel per triangle.

pub(crate) mod draw;
pub(crate) mod edge;
pub(crate) mod method;
pub(crate) mod multisample;
pub(crate) mod pattern;
pub(crate) mod resolve;
pub(crate) mod supersample;
pub(crate) mod visible;

pub(crate) use draw::TileDraw;
use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// An anti-aliasing method (docs/scene-format.md pins each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AaMode {
    /// One sample at each pixel centre.
    None,
    /// Ordered 2x2 grid supersampling (4 samples).
    Ssaa2x2,
    /// Ordered 4x4 grid supersampling (16 samples).
    Ssaa4x4,
    /// Rotated-grid supersampling (Vulkan's standard 4 positions).
    Rgss4,
    /// Supersampling at a virtual resolution F times the output's,
    /// 1 < F <= 4; an integer F is the F x F ordered grid.
    Ssaa(f64),
    /// Multisampling, Vulkan's standard 4 positions, one shade per pixel
    /// per triangle, depth per sample.
    Msaa4,
    /// Multisampling, Vulkan's standard 8 positions.
    Msaa8,
    /// Multisampling on the 4x4 ordered grid.
    Msaa16,
    /// The lecture's 16-bit coverage mask: triangles front to back, no
    /// depth per sample.
    Mask16,
    /// Accumulation buffer of N jittered passes (1..=64).
    Accum(u32),
    /// The exact visible area of each triangle in the pixel.
    Edge,
}

/// The largest `accum:N`.
pub const MAX_ACCUM_PASSES: u32 = 64;
/// The largest `ssaa:F`.
pub const MAX_SSAA_FACTOR: f64 = 4.0;

impl AaMode {
    /// True for the methods this version renders (all of them).
    pub fn is_supported(self) -> bool {
        true
    }

    /// The `ssaa:F` factor as an integer grid side, when it is one.
    pub(crate) fn integer_factor(f: f64) -> Option<u32> {
        (f.fract() == 0.0).then_some(f as u32)
    }
}

impl fmt::Display for AaMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::None => f.write_str("none"),
            Self::Ssaa2x2 => f.write_str("ssaa2x2"),
            Self::Ssaa4x4 => f.write_str("ssaa4x4"),
            Self::Rgss4 => f.write_str("rgss4"),
            Self::Ssaa(x) => write!(f, "ssaa:{x}"),
            Self::Msaa4 => f.write_str("msaa4"),
            Self::Msaa8 => f.write_str("msaa8"),
            Self::Msaa16 => f.write_str("msaa16"),
            Self::Mask16 => f.write_str("mask16"),
            Self::Accum(n) => write!(f, "accum:{n}"),
            Self::Edge => f.write_str("edge"),
        }
    }
}

impl FromStr for AaMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || {
            Error::InvalidTarget(format!(
                "unknown aa '{s}' (expected none, ssaa2x2, ssaa4x4, rgss4, ssaa:F with 1 < F <= 4, \
                 msaa4, msaa8, msaa16, mask16, accum:N with 1 <= N <= 64, or edge)"
            ))
        };
        Ok(match s {
            "none" => Self::None,
            "ssaa2x2" => Self::Ssaa2x2,
            "ssaa4x4" => Self::Ssaa4x4,
            "rgss4" => Self::Rgss4,
            "msaa4" => Self::Msaa4,
            "msaa8" => Self::Msaa8,
            "msaa16" => Self::Msaa16,
            "mask16" => Self::Mask16,
            "edge" => Self::Edge,
            _ => {
                if let Some(f) = s.strip_prefix("ssaa:") {
                    let f: f64 = f.trim().parse().map_err(|_| bad())?;
                    if !(f > 1.0 && f <= MAX_SSAA_FACTOR) {
                        return Err(Error::InvalidTarget(format!(
                            "aa '{s}': the ssaa factor must be a number with 1 < F <= {MAX_SSAA_FACTOR}"
                        )));
                    }
                    Self::Ssaa(f)
                } else if let Some(n) = s.strip_prefix("accum:") {
                    let n: u32 = n.trim().parse().map_err(|_| {
                        Error::InvalidTarget(format!("aa '{s}': accum passes must be an integer 1..={MAX_ACCUM_PASSES}"))
                    })?;
                    if !(1..=MAX_ACCUM_PASSES).contains(&n) {
                        return Err(Error::InvalidTarget(format!(
                            "aa '{s}': accum passes {n} is outside 1..={MAX_ACCUM_PASSES}"
                        )));
                    }
                    Self::Accum(n)
                } else {
                    return Err(bad());
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_with_f_and_n_normalised() {
        for s in [
            "none", "ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "ssaa:2", "ssaa:4", "msaa4", "msaa8", "msaa16", "mask16",
            "accum:1", "accum:8", "accum:64", "edge",
        ] {
            assert_eq!(s.parse::<AaMode>().unwrap().to_string(), s);
        }
        assert_eq!("ssaa:2.0".parse::<AaMode>().unwrap().to_string(), "ssaa:2");
        assert_eq!("accum:08".parse::<AaMode>().unwrap().to_string(), "accum:8");
    }

    #[test]
    fn out_of_range_and_unknown_values_are_rejected_by_name() {
        for s in ["ssaa:0.5", "ssaa:1", "ssaa:nan", "ssaa:NaN", "ssaa:inf", "ssaa:5", "ssaa:4.0001", "ssaa:", "accum:0", "accum:65", "accum:-1", "accum:1.5", "fxaa", "msaa2", ""] {
            let e = s.parse::<AaMode>().unwrap_err().to_string();
            assert!(e.contains(&format!("'{s}'")), "{s}: {e}");
        }
    }
}
