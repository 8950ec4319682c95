//! Anti-aliasing methods as the command line names them (`--aa`).

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// An anti-aliasing method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AaMode {
    /// One sample at each pixel centre.
    None,
    /// Ordered 2x2 grid supersampling (4 samples).
    Ssaa2x2,
    /// Rotated-grid supersampling (4 samples).
    Rgss4,
    /// Supersampling at a virtual resolution of F x F, F possibly non-integer.
    Ssaa(f32),
    /// Multisampling, 4 coverage samples, one shade per pixel.
    Msaa4,
    /// Multisampling with a 4x4 coverage mask.
    Msaa16,
    /// Accumulation buffer of N jittered passes.
    Accum(u32),
    /// Analytic edge coverage by area.
    Edge,
}

impl AaMode {
    /// True for the methods this version renders.
    pub fn is_supported(self) -> bool {
        matches!(self, Self::None)
    }
}

impl fmt::Display for AaMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::None => f.write_str("none"),
            Self::Ssaa2x2 => f.write_str("ssaa2x2"),
            Self::Rgss4 => f.write_str("rgss4"),
            Self::Ssaa(x) => write!(f, "ssaa:{x}"),
            Self::Msaa4 => f.write_str("msaa4"),
            Self::Msaa16 => f.write_str("msaa16"),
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
                "unknown aa '{s}' (expected none, ssaa2x2, rgss4, ssaa:F, msaa4, msaa16, accum:N or edge)"
            ))
        };
        Ok(match s {
            "none" => Self::None,
            "ssaa2x2" => Self::Ssaa2x2,
            "rgss4" => Self::Rgss4,
            "msaa4" => Self::Msaa4,
            "msaa16" => Self::Msaa16,
            "edge" => Self::Edge,
            _ => {
                if let Some(f) = s.strip_prefix("ssaa:") {
                    let f: f32 = f.parse().map_err(|_| bad())?;
                    if !(1.0..=16.0).contains(&f) {
                        return Err(Error::InvalidTarget(format!("ssaa factor {f} is outside 1..=16")));
                    }
                    Self::Ssaa(f)
                } else if let Some(n) = s.strip_prefix("accum:") {
                    let n: u32 = n.parse().map_err(|_| bad())?;
                    if !(1..=1024).contains(&n) {
                        return Err(Error::InvalidTarget(format!("accum passes {n} is outside 1..=1024")));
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
    fn names_round_trip_and_bad_values_are_named() {
        for s in ["none", "ssaa2x2", "rgss4", "ssaa:1.5", "msaa4", "msaa16", "accum:8", "edge"] {
            assert_eq!(s.parse::<AaMode>().unwrap().to_string(), s);
        }
        assert!("ssaa:0.5".parse::<AaMode>().unwrap_err().to_string().contains("0.5"));
        assert!("fxaa".parse::<AaMode>().unwrap_err().to_string().contains("fxaa"));
    }
}
