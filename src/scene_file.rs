//! Scene files: the JSON format of docs/scene-format.md, read strictly and
//! written back.
//!
//! Reading happens in two passes:
//! 1. a lexical scan of the raw text that rejects what JSON does not have
//!    (`NaN`, `Infinity`, `-Infinity`, `nan`, `inf`, ...) naming the line and
//!    column, and any number whose magnitude overflows f32 (`1e39`, `1e400`)
//!    naming the value as written; serde_json alone would say only
//!    "expected value" or "number out of range";
//! 2. serde with `deny_unknown_fields` and hand-written visitors, so every
//!    shape error names the triangle, vertex and component at fault, with
//!    serde_json's line and column.
//!
//! Every problem is an [`Error::InvalidScene`] whose message starts with the
//! file's path (an unreadable file is [`Error::Io`]). Texture coordinates are
//! read as f64 and kept at full precision.

use crate::error::{Error, Result};
use crate::sampler::{Wrap, WrapMode};
use crate::scene::{MAX_TARGET_SIDE, Scene, Triangle, Vertex};
use crate::texture::{ColorEncoding, Texture};
use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, SeqAccess, Visitor};
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

/// The clear colour when a file has no `clear` field (docs/scene-format.md).
pub const DEFAULT_CLEAR: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// The fields a scene file may have; anything else is an error.
pub const SCENE_FIELDS: [&str; 7] = [
    "name",
    "width",
    "height",
    "texture",
    "wrap",
    "clear",
    "triangles",
];

/// A loaded scene file: the validated scene and where its texture is.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFile {
    /// The scene (target size, wrap, clear colour, triangles).
    pub scene: Scene,
    /// The `texture` field resolved against the scene file's folder.
    pub texture_path: PathBuf,
}

impl SceneFile {
    /// Loads the scene's texture from [`Self::texture_path`] with texels in
    /// `encoding`; an error says it is the scene's texture and names the
    /// path ([`Error::SceneTexture`]).
    pub fn load_texture(&self, encoding: ColorEncoding) -> Result<Texture> {
        crate::texture::load_png(&self.texture_path, encoding)
            .map_err(|e| Error::SceneTexture { path: self.texture_path.clone(), source: Box::new(e) })
    }
}

/// Reads and validates a scene file (docs/scene-format.md); the texture
/// path is resolved against the file's folder (the texture itself is not
/// read: [`SceneFile::load_texture`] reads it).
pub fn load_scene(path: &Path) -> Result<SceneFile> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let json = String::from_utf8(bytes).map_err(|e| {
        let (line, column) = {
            let head =
                String::from_utf8_lossy(&e.as_bytes()[..e.utf8_error().valid_up_to()]).into_owned();
            line_column(&head, head.len())
        };
        Error::InvalidScene(format!(
            "{}: not UTF-8 text (invalid byte at line {line} column {column})",
            path.display()
        ))
    })?;
    let base_dir = path.parent().unwrap_or_else(|| Path::new(""));
    parse_with_origin(&json, base_dir, &path.display().to_string())
}

/// Parses scene JSON as [`load_scene`] does; `base_dir` is the folder the
/// `texture` path is relative to. Messages start with "scene JSON".
pub fn parse_scene(json: &str, base_dir: &Path) -> Result<SceneFile> {
    parse_with_origin(json, base_dir, "scene JSON")
}

/// The parser behind both entry points; `origin` starts every message.
fn parse_with_origin(json: &str, base_dir: &Path, origin: &str) -> Result<SceneFile> {
    let fail = |msg: String| Error::InvalidScene(format!("{origin}: {msg}"));
    // A UTF-8 byte-order mark is not JSON but harmless; some editors write one.
    let json = json.strip_prefix('\u{feff}').unwrap_or(json);
    scan_tokens(json).map_err(fail)?;
    // serde would also read a struct from an array of its fields; a scene is an object.
    let body = json.trim_start();
    if let Some(c) = body.chars().next().filter(|&c| c != '{') {
        let (line, column) = line_column(json, json.len() - body.len());
        return Err(fail(format!(
            "expected a scene object {{ ... }} at the top level, found `{c}` at line {line} column {column}"
        )));
    }
    let raw: RawScene = serde_json::from_str(json).map_err(|e| fail(describe_json_error(&e)))?;
    let scene = Scene::new(
        raw.name,
        raw.width,
        raw.height,
        raw.wrap.0,
        raw.clear,
        raw.triangles.0,
    )
    .map_err(|e| match e {
        Error::InvalidScene(m) | Error::InvalidTarget(m) => fail(m),
        other => fail(other.to_string()),
    })?;
    Ok(SceneFile {
        scene,
        texture_path: base_dir.join(raw.texture),
    })
}

/// One sentence for a serde_json error, saying where a truncated file ended.
fn describe_json_error(e: &serde_json::Error) -> String {
    use serde_json::error::Category;
    match e.classify() {
        Category::Eof => format!(
            "the JSON ends too early (truncated file?): input ended at line {} column {} ({e})",
            e.line(),
            e.column()
        ),
        Category::Syntax => format!("malformed JSON: {e}"),
        Category::Data | Category::Io => e.to_string(),
    }
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let head = &text[..at.min(text.len())];
    let line = head.matches('\n').count() + 1;
    let line_start = head.rfind('\n').map_or(0, |i| i + 1);
    (line, head[line_start..].chars().count() + 1)
}

/// Pass 1: walks the text outside strings and rejects non-JSON number words
/// (NaN, Infinity, ...) and numbers that overflow f32. Everything else,
/// including other syntax errors, is left to serde_json.
fn scan_tokens(text: &str) -> std::result::Result<(), String> {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                // Skip the string, honouring backslash escapes.
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            b'-' | b'+' | b'0'..=b'9' | b'.' | b'a'..=b'z' | b'A'..=b'Z' => {
                let start = i;
                while i < bytes.len()
                    && matches!(bytes[i], b'-' | b'+' | b'.' | b'0'..=b'9' | b'a'..=b'z' | b'A'..=b'Z' | b'_')
                {
                    i += 1;
                }
                check_token(&text[start..i]).map_err(|msg| {
                    let (line, column) = line_column(text, start);
                    format!("line {line} column {column}: {msg}")
                })?;
            }
            _ => i += 1,
        }
    }
    Ok(())
}

/// Checks one bare token of pass 1.
fn check_token(token: &str) -> std::result::Result<(), String> {
    if matches!(token, "true" | "false" | "null") {
        return Ok(());
    }
    let word = token.trim_start_matches(['-', '+']).to_ascii_lowercase();
    if word.starts_with("nan") || word.starts_with("inf") {
        return Err(format!(
            "`{token}` is not a JSON number (JSON has no NaN or Infinity; scene numbers must be finite)"
        ));
    }
    let numeric = token.starts_with(|c: char| c == '-' || c.is_ascii_digit());
    let value = if numeric {
        token.parse::<f64>().ok()
    } else {
        None
    };
    if value.is_some_and(|x| !x.is_finite() || x.abs() > f32::MAX as f64) {
        return Err(format!(
            "number {token} overflows f32 (largest magnitude {:e})",
            f32::MAX
        ));
    }
    // Anything else malformed is reported by serde_json with its position.
    Ok(())
}

/// The file's fields as serde reads them (pass 2).
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a scene object with fields name, width, height, texture, wrap, triangles and optional clear"
)]
struct RawScene {
    name: String,
    #[serde(deserialize_with = "target_width")]
    width: u32,
    #[serde(deserialize_with = "target_height")]
    height: u32,
    texture: String,
    wrap: RawWrap,
    #[serde(default = "default_clear", deserialize_with = "clear_colour")]
    clear: [f32; 4],
    triangles: Triangles,
}

fn default_clear() -> [f32; 4] {
    DEFAULT_CLEAR
}

/// `width` / `height`: an integer in 1..=16384. An integral float such as
/// `1024.0` (what some generators write) is accepted as that integer.
fn target_width<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    target_side("width", d)
}

fn target_height<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<u32, D::Error> {
    target_side("height", d)
}

fn target_side<'de, D: Deserializer<'de>>(field: &str, d: D) -> std::result::Result<u32, D::Error> {
    let x = f64::deserialize(d)?;
    if x.fract() == 0.0 && (1.0..=MAX_TARGET_SIDE as f64).contains(&x) {
        Ok(x as u32)
    } else {
        Err(de::Error::custom(format!(
            "{field} {x} is not an integer in 1..={MAX_TARGET_SIDE}"
        )))
    }
}

/// `clear`: exactly four numbers (RGBA, linear).
fn clear_colour<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<[f32; 4], D::Error> {
    struct ClearVisitor;
    impl<'de> Visitor<'de> for ClearVisitor {
        type Value = [f32; 4];
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("`clear` as an array of 4 numbers [r, g, b, a]")
        }
        fn visit_seq<A: SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> std::result::Result<Self::Value, A::Error> {
            let mut c = [0.0f32; 4];
            for (i, slot) in c.iter_mut().enumerate() {
                let x: f64 = seq
                    .next_element_seed(NumberSeed(ClearPlace))?
                    .ok_or_else(|| {
                        de::Error::custom(format!(
                            "`clear` has {i} numbers, expected 4 [r, g, b, a]"
                        ))
                    })?;
                *slot = x as f32;
            }
            if seq.next_element::<IgnoredAny>()?.is_some() {
                return Err(de::Error::custom(
                    "`clear` has more than 4 numbers, expected 4 [r, g, b, a]",
                ));
            }
            Ok(c)
        }
    }
    d.deserialize_seq(ClearVisitor)
}

/// `wrap`: one mode name for both axes, or a pair `[u, v]`.
struct RawWrap(Wrap);

fn wrap_mode<E: de::Error>(s: &str) -> std::result::Result<WrapMode, E> {
    s.parse::<WrapMode>().map_err(|_| {
        E::custom(format!(
            "unknown wrap mode \"{s}\" (expected \"repeat\", \"clamp\" or \"mirror\")"
        ))
    })
}

impl<'de> Deserialize<'de> for RawWrap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct WrapVisitor;
        impl<'de> Visitor<'de> for WrapVisitor {
            type Value = RawWrap;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("`wrap` as \"repeat\", \"clamp\", \"mirror\" or a pair like [\"repeat\", \"clamp\"]")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<RawWrap, E> {
                Ok(RawWrap(Wrap::both(wrap_mode(s)?)))
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<RawWrap, A::Error> {
                let mut modes = [WrapMode::Repeat; 2];
                for (i, slot) in modes.iter_mut().enumerate() {
                    let s: String = seq.next_element()?.ok_or_else(|| {
                        de::Error::custom(format!("`wrap` pair has {i} modes, expected 2 [u, v]"))
                    })?;
                    *slot = wrap_mode(&s)?;
                }
                if seq.next_element::<IgnoredAny>()?.is_some() {
                    return Err(de::Error::custom(
                        "`wrap` pair has more than 2 modes, expected 2 [u, v]",
                    ));
                }
                Ok(RawWrap(Wrap {
                    u: modes[0],
                    v: modes[1],
                }))
            }
        }
        d.deserialize_any(WrapVisitor)
    }
}

/// `triangles`: an array of triangles, each 3 vertices of 6 numbers; the
/// visitors carry indices so errors name the triangle and vertex.
struct Triangles(Vec<Triangle>);

impl<'de> Deserialize<'de> for Triangles {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct TrianglesVisitor;
        impl<'de> Visitor<'de> for TrianglesVisitor {
            type Value = Triangles;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("`triangles` as an array of triangles")
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Triangles, A::Error> {
                let mut out = Vec::new();
                while let Some(tri) = seq.next_element_seed(TriangleSeed(out.len()))? {
                    out.push(tri);
                }
                Ok(Triangles(out))
            }
        }
        d.deserialize_seq(TrianglesVisitor)
    }
}

/// Reads triangle number `.0`.
struct TriangleSeed(usize);

impl<'de> DeserializeSeed<'de> for TriangleSeed {
    type Value = Triangle;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<Triangle, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for TriangleSeed {
    type Value = Triangle;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "triangle {} as an array of 3 vertices", self.0)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Triangle, A::Error> {
        let t = self.0;
        let mut tri = [Vertex::from_array([0.0; 6]); 3];
        for (k, slot) in tri.iter_mut().enumerate() {
            *slot = seq.next_element_seed(VertexSeed(t, k))?.ok_or_else(|| {
                de::Error::custom(format!("triangle {t} has {k} vertices, expected 3"))
            })?;
        }
        if seq.next_element::<IgnoredAny>()?.is_some() {
            return Err(de::Error::custom(format!(
                "triangle {t} has more than 3 vertices, expected 3"
            )));
        }
        Ok(tri)
    }
}

/// Reads vertex `.1` of triangle `.0`.
struct VertexSeed(usize, usize);

/// The names of a vertex's six numbers, in file order.
const COMPONENTS: [&str; 6] = ["x", "y", "z", "w", "u", "v"];

impl<'de> DeserializeSeed<'de> for VertexSeed {
    type Value = Vertex;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<Vertex, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for VertexSeed {
    type Value = Vertex;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "triangle {} vertex {} as an array of 6 numbers [x, y, z, w, u, v]",
            self.0, self.1
        )
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Vertex, A::Error> {
        let VertexSeed(t, k) = self;
        let mut a = [0.0f64; 6];
        for (c, slot) in a.iter_mut().enumerate() {
            *slot = seq
                .next_element_seed(NumberSeed(VertexPlace(t, k, c)))?
                .ok_or_else(|| {
                    de::Error::custom(format!(
                        "triangle {t} vertex {k} has {c} numbers, expected 6 [x, y, z, w, u, v]"
                    ))
                })?;
        }
        if seq.next_element::<IgnoredAny>()?.is_some() {
            return Err(de::Error::custom(format!(
                "triangle {t} vertex {k} has more than 6 numbers, expected 6 [x, y, z, w, u, v]"
            )));
        }
        Ok(Vertex::from_array(a))
    }
}

/// Where a number sits, for the "expected a number" message.
trait Place: Copy {
    fn describe(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result;
}

#[derive(Clone, Copy)]
struct VertexPlace(usize, usize, usize);
impl Place for VertexPlace {
    fn describe(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a number for triangle {} vertex {} {}",
            self.0, self.1, COMPONENTS[self.2]
        )
    }
}

#[derive(Clone, Copy)]
struct ClearPlace;
impl Place for ClearPlace {
    fn describe(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number in `clear`")
    }
}

/// One JSON number as f64 (integers included), with a placed message.
struct NumberSeed<P>(P);

impl<'de, P: Place> DeserializeSeed<'de> for NumberSeed<P> {
    type Value = f64;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<f64, D::Error> {
        d.deserialize_f64(self)
    }
}

impl<'de, P: Place> Visitor<'de> for NumberSeed<P> {
    type Value = f64;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.describe(f)
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> std::result::Result<f64, E> {
        Ok(x)
    }
    fn visit_i64<E: de::Error>(self, x: i64) -> std::result::Result<f64, E> {
        Ok(x as f64)
    }
    fn visit_u64<E: de::Error>(self, x: u64) -> std::result::Result<f64, E> {
        Ok(x as f64)
    }
}

/// Writes `scene` as scene-file JSON with `texture_rel_path` as its
/// `texture` field (relative to where the file will be saved). The layout
/// is pretty (one field per line) with one triangle per line to keep large
/// scenes readable and small; numbers are written so they read back to the
/// same f64 (the clear colour to the same f32).
pub fn write_scene(scene: &Scene, texture_rel_path: &str) -> String {
    let string = |s: &str| serde_json::to_string(s).unwrap_or_else(|_| String::from("\"\""));
    let num = |x: f64| serde_json::to_string(&x).unwrap_or_else(|_| String::from("0"));
    let wrap = scene.wrap();
    let wrap = if wrap.u == wrap.v {
        string(&wrap.u.to_string())
    } else {
        format!(
            "[{}, {}]",
            string(&wrap.u.to_string()),
            string(&wrap.v.to_string())
        )
    };
    let clear: Vec<String> = scene
        .clear()
        .iter()
        .map(|c| serde_json::to_string(c).unwrap_or_else(|_| String::from("0")))
        .collect();
    let mut out = String::new();
    // Writing to a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(out, "{{");
    let _ = writeln!(out, "  \"name\": {},", string(scene.name()));
    let _ = writeln!(out, "  \"width\": {},", scene.width());
    let _ = writeln!(out, "  \"height\": {},", scene.height());
    let _ = writeln!(out, "  \"texture\": {},", string(texture_rel_path));
    let _ = writeln!(out, "  \"wrap\": {wrap},");
    let _ = writeln!(out, "  \"clear\": [{}],", clear.join(", "));
    let tris = scene.triangles();
    if tris.is_empty() {
        let _ = writeln!(out, "  \"triangles\": []");
    } else {
        let _ = writeln!(out, "  \"triangles\": [");
        for (t, tri) in tris.iter().enumerate() {
            let verts: Vec<String> = tri
                .iter()
                .map(|v| {
                    let n: Vec<String> = v.clip.iter().chain(&v.uv).map(|&x| num(x)).collect();
                    format!("[{}]", n.join(", "))
                })
                .collect();
            let comma = if t + 1 < tris.len() { "," } else { "" };
            let _ = writeln!(out, "    [{}]{comma}", verts.join(", "));
        }
        let _ = writeln!(out, "  ]");
    }
    let _ = writeln!(out, "}}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"{
  "name": "t",
  "width": 4, "height": 2,
  "texture": "tex/a.png",
  "wrap": "repeat",
  "triangles": [
    [[-1, 1, 0, 1, 0, 0], [1, 1, 0, 1, 1, 0], [1, -1, 0, 1, 1, 1]]
  ]
}"#;

    fn err(json: &str) -> String {
        parse_scene(json, Path::new("base"))
            .unwrap_err()
            .to_string()
    }

    fn with(field: &str, value: &str) -> String {
        // OK with one field set to `value` (JSON text).
        let mut v: serde_json::Value = serde_json::from_str(OK).unwrap();
        v[field] = serde_json::from_str(value).unwrap();
        v.to_string()
    }

    #[test]
    fn minimal_scene_loads_with_default_clear_and_resolved_texture() {
        let f = parse_scene(OK, Path::new("base")).unwrap();
        assert_eq!(f.scene.name(), "t");
        assert_eq!((f.scene.width(), f.scene.height()), (4, 2));
        assert_eq!(f.scene.clear(), DEFAULT_CLEAR);
        assert_eq!(f.scene.wrap(), Wrap::both(WrapMode::Repeat));
        assert_eq!(f.scene.triangles().len(), 1);
        assert_eq!(f.texture_path, Path::new("base").join("tex/a.png"));
    }

    #[test]
    fn wrap_accepts_each_mode_and_a_u_v_pair() {
        for (s, w) in [
            ("\"clamp\"", Wrap::both(WrapMode::Clamp)),
            ("\"mirror\"", Wrap::both(WrapMode::Mirror)),
            (
                "[\"repeat\", \"clamp\"]",
                Wrap {
                    u: WrapMode::Repeat,
                    v: WrapMode::Clamp,
                },
            ),
        ] {
            let f = parse_scene(&with("wrap", s), Path::new("")).unwrap();
            assert_eq!(f.scene.wrap(), w, "{s}");
        }
    }

    #[test]
    fn bad_wrap_values_are_rejected_by_name() {
        let e = err(&with("wrap", "\"wrapped\""));
        assert!(e.contains("unknown wrap mode \"wrapped\""), "{e}");
        let e = err(&with("wrap", "[\"repeat\"]"));
        assert!(e.contains("`wrap` pair has 1 modes, expected 2"), "{e}");
        let e = err(&with("wrap", "[\"repeat\", \"clamp\", \"clamp\"]"));
        assert!(e.contains("more than 2"), "{e}");
        let e = err(&with("wrap", "3"));
        assert!(e.contains("expected `wrap` as"), "{e}");
    }

    #[test]
    fn empty_triangle_list_is_a_valid_scene() {
        let f = parse_scene(&with("triangles", "[]"), Path::new("")).unwrap();
        assert!(f.scene.triangles().is_empty());
    }

    #[test]
    fn unknown_field_is_rejected_naming_it() {
        let e = err(&with("bump_map", "\"b.png\""));
        assert!(
            e.starts_with("invalid scene: scene JSON: unknown field `bump_map`"),
            "{e}"
        );
    }

    #[test]
    fn each_missing_required_field_is_named() {
        for field in ["name", "width", "height", "texture", "wrap", "triangles"] {
            let mut v: serde_json::Value = serde_json::from_str(OK).unwrap();
            v.as_object_mut().unwrap().remove(field);
            let e = err(&v.to_string());
            assert!(e.contains(&format!("missing field `{field}`")), "{e}");
        }
    }

    #[test]
    fn duplicate_field_is_rejected() {
        let json = OK.replacen("\"name\": \"t\",", "\"name\": \"t\", \"name\": \"u\",", 1);
        assert!(err(&json).contains("duplicate field `name`"));
    }

    #[test]
    fn target_sizes_outside_range_or_fractional_are_rejected() {
        for bad in ["0", "16385", "-4", "2.5", "\"4\""] {
            let e = err(&with("width", bad));
            assert!(e.contains("invalid scene: scene JSON: "), "{e}");
            assert!(e.contains("line"), "{bad}: {e}");
        }
        assert!(err(&with("height", "0")).contains("height 0 is not an integer in 1..=16384"));
        let f = parse_scene(&with("width", "16384.0"), Path::new("")).unwrap();
        assert_eq!(f.scene.width(), 16384);
    }

    #[test]
    fn vertex_with_wrong_count_names_triangle_and_vertex() {
        let e = err(&with(
            "triangles",
            "[[[0,0,0,1,0,0],[0,0,0,1,0],[0,0,0,1,0,0]]]",
        ));
        assert!(
            e.contains("triangle 0 vertex 1 has 5 numbers, expected 6 [x, y, z, w, u, v]"),
            "{e}"
        );
        let e = err(&with(
            "triangles",
            "[[[0,0,0,1,0,0],[0,0,0,1,0,0,7],[0,0,0,1,0,0]]]",
        ));
        assert!(
            e.contains("triangle 0 vertex 1 has more than 6 numbers"),
            "{e}"
        );
    }

    #[test]
    fn triangle_with_wrong_vertex_count_is_rejected() {
        let v = "[0,0,0,1,0,0]";
        let e = err(&with("triangles", &format!("[[{v},{v},{v}],[{v},{v}]]")));
        assert!(e.contains("triangle 1 has 2 vertices, expected 3"), "{e}");
        let e = err(&with("triangles", &format!("[[{v},{v},{v},{v}]]")));
        assert!(e.contains("triangle 0 has more than 3 vertices"), "{e}");
    }

    #[test]
    fn non_number_component_names_its_place() {
        let e = err(&with(
            "triangles",
            "[[[0,0,0,1,0,0],[0,0,0,1,0,0],[0,0,0,1,\"u\",0]]]",
        ));
        assert!(
            e.contains("expected a number for triangle 0 vertex 2 u"),
            "{e}"
        );
    }

    #[test]
    fn clear_must_be_four_numbers() {
        let f = parse_scene(&with("clear", "[0.2, 0.3, 0.5, 1]"), Path::new("")).unwrap();
        assert_eq!(f.scene.clear(), [0.2, 0.3, 0.5, 1.0]);
        assert!(err(&with("clear", "[0, 0, 0]")).contains("`clear` has 3 numbers, expected 4"));
        assert!(err(&with("clear", "[0, 0, 0, 1, 1]")).contains("more than 4"));
        assert!(err(&with("clear", "null")).contains("expected `clear` as an array of 4 numbers"));
    }

    #[test]
    fn nan_and_infinity_tokens_are_rejected_with_line_and_column() {
        for token in ["NaN", "nan", "Infinity", "-Infinity", "inf", "+inf", "-nan"] {
            let json = OK.replacen(
                "[1, -1, 0, 1, 1, 1]",
                &format!("[1, -1, 0, 1, {token}, 1]"),
                1,
            );
            let e = err(&json);
            assert!(
                e.contains(&format!("line 7 column 61: `{token}` is not a JSON number")),
                "{e}"
            );
        }
    }

    #[test]
    fn nan_inside_a_string_is_not_a_number_token() {
        let f = parse_scene(&with("name", "\"NaN \\\" Infinity\""), Path::new("")).unwrap();
        assert_eq!(f.scene.name(), "NaN \" Infinity");
    }

    #[test]
    fn numbers_overflowing_f32_are_rejected_naming_the_value() {
        for (token, shown) in [("1e39", "1e39"), ("-1e400", "-1e400"), ("3.5e38", "3.5e38")] {
            let json = OK.replacen(
                "[1, 1, 0, 1, 1, 0]",
                &format!("[1, 1, 0, {token}, 1, 0]"),
                1,
            );
            let e = err(&json);
            assert!(e.contains(&format!("number {shown} overflows f32")), "{e}");
            assert!(e.contains("line 7 column"), "{e}");
        }
        // Large values inside the f32 range are fine.
        let json = OK.replacen("[1, 1, 0, 1, 1, 0]", "[1, 1, 0, 3.4e38, 1, 0]", 1);
        assert!(parse_scene(&json, Path::new("")).is_ok());
    }

    #[test]
    fn truncated_json_says_where_it_ended() {
        let cut = &OK[..OK.len() - 20];
        let e = err(cut);
        assert!(
            e.contains("the JSON ends too early (truncated file?): input ended at line 7"),
            "{e}"
        );
        assert!(err("").contains("ends too early"));
    }

    #[test]
    fn syntax_errors_and_trailing_text_are_malformed_json() {
        assert!(
            err(&OK.replacen("\"wrap\": \"repeat\",", "\"wrap\": \"repeat\"", 1))
                .contains("malformed JSON")
        );
        let e = err(&format!("{OK} {{}}"));
        assert!(e.contains("trailing characters"), "{e}");
        let e = err("[1, 2]");
        assert!(e.contains("expected a scene object"), "{e}");
    }

    #[test]
    fn uv_keeps_full_f64_precision() {
        let json = OK.replacen(
            "[1, 1, 0, 1, 1, 0]",
            "[1, 1, 0, 1, 10000000.12345679, 0]",
            1,
        );
        let f = parse_scene(&json, Path::new("")).unwrap();
        assert_eq!(f.scene.triangles()[0][1].uv[0], 10_000_000.123_456_79);
    }

    #[test]
    fn written_scene_reads_back_identically() {
        let v = |a| Vertex::from_array(a);
        let tri = [
            v([-0.1, 0.3, 0.25, 1.0, 1e7 + 0.1, -2.5]),
            v([1.0 / 3.0, 1.0, 0.5, 2.0, 0.7, 1e-9]),
            v([1.0, -1.0, -0.5, 1.5, 1.0, 1.0]),
        ];
        let wrap = Wrap {
            u: WrapMode::Mirror,
            v: WrapMode::Clamp,
        };
        let scene = Scene::new(
            "round \"trip\"",
            33,
            17,
            wrap,
            [0.1, 0.2, 0.3, 1.0],
            vec![tri, tri],
        )
        .unwrap();
        let json = write_scene(&scene, "textures/t.png");
        let back = parse_scene(&json, Path::new("d")).unwrap();
        assert_eq!(back.scene, scene);
        assert_eq!(back.texture_path, Path::new("d").join("textures/t.png"));
        let empty = Scene::new(
            "e",
            1,
            1,
            Wrap::both(WrapMode::Clamp),
            DEFAULT_CLEAR,
            vec![],
        )
        .unwrap();
        assert_eq!(
            parse_scene(&write_scene(&empty, "t.png"), Path::new(""))
                .unwrap()
                .scene,
            empty
        );
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("x", 0), (1, 1));
    }
}
