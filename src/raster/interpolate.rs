//! Per-pixel texture coordinates and their analytic derivatives.
//!
//! Perspective-correct: `1/w`, `u/w` and `v/w` are linear in screen space;
//! one reciprocal per pixel gives `u = (u/w) / (1/w)`, and the quotient rule
//! gives the derivatives exactly: `du/dx = (d(u/w)/dx - u d(1/w)/dx) * w`.
//! Affine mode interpolates u and v linearly in screen space (wrong under
//! perspective, on purpose). Quad granularity takes coarse differences over
//! 2x2 blocks aligned to even x and y (d/dx from the block's top row, d/dy
//! from its left column), as GPUs do; triangle granularity uses one set of
//! derivatives per input triangle (which shows cracking).

use super::setup::TriangleSetup;
use crate::error::{Error, Result};
use crate::sampler::UvDerivatives;
use glam::{DVec2, Vec2};
use std::fmt;
use std::str::FromStr;

/// How uv are interpolated across a triangle (`--interp`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Interpolation {
    /// Perspective-correct (GL's smooth).
    #[default]
    Perspective,
    /// Linear in screen space (GL's noperspective): shows the artifact.
    Affine,
}

/// Where derivatives for the LOD come from (`--lod-granularity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LodGranularity {
    /// Analytic derivatives at each pixel.
    #[default]
    Pixel,
    /// Coarse differences over aligned 2x2 quads, as GPUs do.
    Quad,
    /// One LOD per input triangle (shows cracking).
    Triangle,
}

macro_rules! named_enum {
    ($t:ty, $what:literal, $($v:ident = $s:literal),+) => {
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(match self { $(Self::$v => $s),+ })
            }
        }
        impl FromStr for $t {
            type Err = Error;
            fn from_str(s: &str) -> Result<Self> {
                match s {
                    $($s => Ok(Self::$v),)+
                    _ => Err(Error::InvalidTarget(format!(
                        concat!("unknown ", $what, " '{}' (expected {})"),
                        s,
                        [$($s),+].join(", ")
                    ))),
                }
            }
        }
    };
}

named_enum!(Interpolation, "interpolation", Perspective = "perspective", Affine = "affine");
named_enum!(LodGranularity, "lod granularity", Pixel = "pixel", Quad = "quad", Triangle = "triangle");

/// The uv (f64) and derivatives at one pixel centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelUv {
    /// Texture coordinates.
    pub uv: DVec2,
    /// d(u, v)/dx.
    pub duv_dx: DVec2,
    /// d(u, v)/dy.
    pub duv_dy: DVec2,
}

impl TriangleSetup {
    /// uv at pixel position `(x, y)` (pixel units, centres at +0.5).
    #[inline(always)]
    pub fn uv_at(&self, interp: Interpolation, x: f64, y: f64) -> DVec2 {
        match interp {
            Interpolation::Perspective => {
                let r = 1.0 / self.inv_w.at(x, y);
                DVec2::new(self.u_w.at(x, y) * r, self.v_w.at(x, y) * r)
            }
            Interpolation::Affine => DVec2::new(self.u.at(x, y), self.v.at(x, y)),
        }
    }

    /// uv and analytic derivatives at `(x, y)`, one reciprocal.
    #[inline(always)]
    pub fn uv_and_derivatives(&self, interp: Interpolation, x: f64, y: f64) -> PixelUv {
        match interp {
            Interpolation::Perspective => {
                self.perspective_from_planes(self.inv_w.at(x, y), self.u_w.at(x, y), self.v_w.at(x, y))
            }
            Interpolation::Affine => PixelUv {
                uv: DVec2::new(self.u.at(x, y), self.v.at(x, y)),
                duv_dx: DVec2::new(self.u.dx, self.v.dx),
                duv_dy: DVec2::new(self.u.dy, self.v.dy),
            },
        }
    }

    /// uv and analytic derivatives from the plane values `1/w`, `u/w`,
    /// `v/w` at a pixel: one reciprocal, then the quotient rule
    /// `du/dx = (d(u/w)/dx - u d(1/w)/dx) * w`.
    #[inline(always)]
    pub fn perspective_from_planes(&self, q: f64, uw: f64, vw: f64) -> PixelUv {
        let r = 1.0 / q;
        let (u, v) = (uw * r, vw * r);
        PixelUv {
            uv: DVec2::new(u, v),
            duv_dx: DVec2::new((self.u_w.dx - u * self.inv_w.dx) * r, (self.v_w.dx - v * self.inv_w.dx) * r),
            duv_dy: DVec2::new((self.u_w.dy - u * self.inv_w.dy) * r, (self.v_w.dy - v * self.inv_w.dy) * r),
        }
    }

    /// Coarse derivatives of the aligned 2x2 quad holding pixel `(i, j)`:
    /// d/dx from the quad's top row, d/dy from its left column.
    #[inline(always)]
    pub fn quad_derivatives(&self, interp: Interpolation, i: u32, j: u32) -> (DVec2, DVec2) {
        self.quad_derivatives_at(interp, (i & !1) as f64 + 0.5, (j & !1) as f64 + 0.5, 1.0)
    }

    /// Coarse derivatives of a 2x2 block of samples `step` apart whose
    /// first sample is at `(x0, y0)`, in units of `step`.
    #[inline(always)]
    pub fn quad_derivatives_at(&self, interp: Interpolation, x0: f64, y0: f64, step: f64) -> (DVec2, DVec2) {
        let base = self.uv_at(interp, x0, y0);
        let right = self.uv_at(interp, x0 + step, y0);
        let below = self.uv_at(interp, x0, y0 + step);
        (right - base, below - base)
    }
}

/// Converts f64 derivatives to the sampler's f32 form.
#[inline(always)]
pub fn to_uv_derivatives(dx: DVec2, dy: DVec2) -> UvDerivatives {
    UvDerivatives { duv_dx: Vec2::new(dx.x as f32, dx.y as f32), duv_dy: Vec2::new(dy.x as f32, dy.y as f32) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for g in [LodGranularity::Pixel, LodGranularity::Quad, LodGranularity::Triangle] {
            assert_eq!(g.to_string().parse::<LodGranularity>().unwrap(), g);
        }
        for i in [Interpolation::Perspective, Interpolation::Affine] {
            assert_eq!(i.to_string().parse::<Interpolation>().unwrap(), i);
        }
        assert!("cubic".parse::<Interpolation>().unwrap_err().to_string().contains("cubic"));
    }
}
