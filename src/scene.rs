//! The scene: clip-space triangles with texture coordinates, as a vertex
//! shader would output them (docs/scene-format.md), independent of any file format.

use crate::error::{Error, Result};
use crate::sampler::Wrap;

/// Largest render target side (docs/scene-format.md: 1..=16384).
pub const MAX_TARGET_SIDE: u32 = 16384;

/// One vertex: clip-space position (GL convention) and texture coordinates.
/// Texture coordinates stay f64 until they are rebased per triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// Clip-space `(x, y, z, w)`; the view volume is `-w <= x, y, z <= w`.
    pub clip: [f64; 4],
    /// `(u, v)`: u grows right across the file, v grows down its rows.
    pub uv: [f64; 2],
}

impl Vertex {
    /// A vertex from the six numbers of a scene file, `[x, y, z, w, u, v]`.
    pub fn from_array(a: [f64; 6]) -> Self {
        Self { clip: [a[0], a[1], a[2], a[3]], uv: [a[4], a[5]] }
    }
}

/// A triangle, three vertices in drawing order (both windings are drawn).
pub type Triangle = [Vertex; 3];

/// A validated scene: target size, wrap, clear colour and triangles.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    name: String,
    width: u32,
    height: u32,
    wrap: Wrap,
    clear: [f32; 4],
    triangles: Vec<Triangle>,
    /// Environment-map coordinates `(s, t)` per vertex of each triangle
    /// (EMBM's 8-number vertices), when the scene has them.
    env: Option<Vec<[[f64; 2]; 3]>>,
}

impl Scene {
    /// Validates sizes (1..=16384), the clear colour and every vertex
    /// (all finite, magnitudes that fit f32); errors name the triangle and value.
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        wrap: Wrap,
        clear: [f32; 4],
        triangles: Vec<Triangle>,
    ) -> Result<Self> {
        for (what, side) in [("width", width), ("height", height)] {
            if side == 0 || side > MAX_TARGET_SIDE {
                return Err(Error::InvalidTarget(format!(
                    "{what} {side} is outside 1..={MAX_TARGET_SIDE}"
                )));
            }
        }
        if let Some(c) = clear.iter().find(|c| !c.is_finite()) {
            return Err(Error::InvalidScene(format!("clear colour has non-finite value {c}")));
        }
        for (t, tri) in triangles.iter().enumerate() {
            for (k, v) in tri.iter().enumerate() {
                for (c, &x) in v.clip.iter().chain(&v.uv).enumerate() {
                    if !x.is_finite() || x.abs() > f32::MAX as f64 {
                        let field = ["x", "y", "z", "w", "u", "v"][c];
                        return Err(Error::InvalidScene(format!(
                            "triangle {t} vertex {k}: {field} = {x} is not a finite f32-range number"
                        )));
                    }
                }
            }
        }
        Ok(Self { name: name.into(), width, height, wrap, clear, triangles, env: None })
    }

    /// The scene's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Target width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Target height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The wrap modes.
    pub fn wrap(&self) -> Wrap {
        self.wrap
    }
    /// The clear colour (linear RGBA).
    pub fn clear(&self) -> [f32; 4] {
        self.clear
    }
    /// The triangles in drawing order.
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// The scene with environment-map coordinates `(s, t)` for every vertex
    /// (one entry per triangle, in order), as EMBM reads them; they follow
    /// every rule of uv (f64, rebased per triangle, perspective-correct).
    /// Errors name a count mismatch or a non-finite value.
    pub fn with_env_coords(mut self, env: Vec<[[f64; 2]; 3]>) -> Result<Self> {
        if env.len() != self.triangles.len() {
            return Err(Error::InvalidScene(format!(
                "{} environment coordinate triples for {} triangles",
                env.len(),
                self.triangles.len()
            )));
        }
        for (t, tri) in env.iter().enumerate() {
            for (k, st) in tri.iter().enumerate() {
                for (c, &x) in st.iter().enumerate() {
                    if !x.is_finite() || x.abs() > f32::MAX as f64 {
                        let field = ["s", "t"][c];
                        return Err(Error::InvalidScene(format!(
                            "triangle {t} vertex {k}: {field} = {x} is not a finite f32-range number"
                        )));
                    }
                }
            }
        }
        self.env = Some(env);
        Ok(self)
    }

    /// The environment-map coordinates, when the scene has them.
    pub fn env_coords(&self) -> Option<&[[[f64; 2]; 3]]> {
        self.env.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::WrapMode;

    #[test]
    fn rejects_bad_sizes_and_non_finite_vertices() {
        let w = Wrap::both(WrapMode::Repeat);
        assert!(Scene::new("s", 0, 4, w, [0.0; 4], vec![]).is_err());
        assert!(Scene::new("s", 4, 16385, w, [0.0; 4], vec![]).is_err());
        let mut v = Vertex::from_array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        v.uv[1] = f64::NAN;
        let e = Scene::new("s", 4, 4, w, [0.0; 4], vec![[v, v, v]]).unwrap_err().to_string();
        assert!(e.contains("triangle 0 vertex 0: v = NaN"), "{e}");
        v.uv[1] = 1e300;
        assert!(Scene::new("s", 4, 4, w, [0.0; 4], vec![[v, v, v]]).is_err());
    }
}
