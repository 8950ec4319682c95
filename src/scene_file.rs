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
//!
//! The optional `bump` object (docs/scene-format.md, "Bump mapping") is
//! read as strictly: its keys are checked against its `method`, its values
//! validated by [`Emboss::new`] and [`Embm::new`], and an `embm` scene's
//! vertices carry 8 numbers (the environment coordinates `s, t` last).

use crate::bump::{self, BumpMethod, BumpTextures, Embm, Emboss};
use crate::error::{Error, Result};
use crate::sampler::{Wrap, WrapMode};
use crate::scene::{MAX_TARGET_SIDE, Scene, Triangle, Vertex};
use crate::texture::{ColorEncoding, Texture};
use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde_json::Value;
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

/// The clear colour when a file has no `clear` field (docs/scene-format.md).
pub const DEFAULT_CLEAR: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// The fields a scene file may have; anything else is an error.
pub const SCENE_FIELDS: [&str; 8] = [
    "name",
    "width",
    "height",
    "texture",
    "wrap",
    "clear",
    "triangles",
    "bump",
];

/// The keys of an `emboss` bump object (docs/scene-format.md).
pub const EMBOSS_KEYS: [&str; 5] = ["method", "height", "light", "scale", "ambient"];

/// The keys of an `embm` bump object (docs/scene-format.md).
pub const EMBM_KEYS: [&str; 6] = ["method", "dudv", "env", "matrix", "reflect", "luminance"];

/// The default `bump.scale` of an emboss bump.
pub const DEFAULT_EMBOSS_SCALE: f64 = 1.0;

/// The default `bump.ambient` of an emboss bump.
pub const DEFAULT_EMBOSS_AMBIENT: f64 = 0.1;

/// The default `bump.reflect` of an embm bump.
pub const DEFAULT_EMBM_REFLECT: f64 = 0.5;

/// A scene file's `bump` object, validated, with its texture paths resolved
/// against the scene file's folder (as [`SceneFile::texture_path`] is).
/// [`SceneFile::load_bump`] reads the textures.
#[derive(Debug, Clone, PartialEq)]
pub enum BumpSpec {
    /// `"method": "emboss"`.
    Emboss {
        /// The `height` field, resolved.
        height: PathBuf,
        /// `scale`, `light` (normalised) and `ambient`, defaults applied.
        params: Emboss,
    },
    /// `"method": "embm"`; the scene's vertices carry `(s, t)`
    /// ([`Scene::env_coords`]).
    Embm {
        /// The `dudv` field, resolved.
        dudv: PathBuf,
        /// The `env` field, resolved.
        env: PathBuf,
        /// `matrix`, `reflect` and `luminance`, defaults applied.
        params: Embm,
    },
}

impl BumpSpec {
    /// The method (`emboss` or `embm`).
    pub fn method(&self) -> BumpMethod {
        match self {
            Self::Emboss { .. } => BumpMethod::Emboss,
            Self::Embm { .. } => BumpMethod::Embm,
        }
    }
}

/// A loaded scene file: the validated scene and where its textures are.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFile {
    /// The scene (target size, wrap, clear colour, triangles; for an
    /// `embm` bump, the environment coordinates too).
    pub scene: Scene,
    /// The `texture` field resolved against the scene file's folder.
    pub texture_path: PathBuf,
    /// The `bump` field, when the scene has one.
    pub bump: Option<BumpSpec>,
}

impl SceneFile {
    /// Loads the scene's texture from [`Self::texture_path`] with texels in
    /// `encoding`; an error says it is the scene's texture and names the
    /// path ([`Error::SceneTexture`]).
    pub fn load_texture(&self, encoding: ColorEncoding) -> Result<Texture> {
        crate::texture::load_png(&self.texture_path, encoding)
            .map_err(|e| Error::SceneTexture { path: self.texture_path.clone(), source: Box::new(e) })
    }

    /// The scene's bump method ([`BumpMethod::None`] without `bump`).
    pub fn bump_method(&self) -> BumpMethod {
        self.bump.as_ref().map_or(BumpMethod::None, BumpSpec::method)
    }

    /// Loads the textures of the scene's `bump` (`None` without one): the
    /// height map ([`bump::load_height`]), or the du/dv map
    /// ([`bump::load_dudv`], keeping its third channel when the bump has
    /// `luminance`) and the environment map (a colour texture with texels
    /// in `encoding`; `encoding` never applies to heights or du/dv). An
    /// error names the field and the path ([`Error::SceneBumpTexture`]).
    pub fn load_bump(&self, encoding: ColorEncoding) -> Result<Option<BumpTextures>> {
        fn named<T>(field: &'static str, path: &Path, r: Result<T>) -> Result<T> {
            r.map_err(|e| Error::SceneBumpTexture { field, path: path.to_path_buf(), source: Box::new(e) })
        }
        Ok(Some(match &self.bump {
            None => return Ok(None),
            Some(BumpSpec::Emboss { height, params }) => {
                BumpTextures::Emboss(named("bump.height", height, bump::load_height(height))?, *params)
            }
            Some(BumpSpec::Embm { dudv, env, params }) => {
                let d = named("bump.dudv", dudv, bump::load_dudv(dudv, params.luminance.is_some()))?;
                let e = named("bump.env", env, crate::texture::load_png(env, encoding))?;
                BumpTextures::Embm(d, e, *params)
            }
        }))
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
    let embm = matches!(raw.bump, Some(RawBump::Embm { .. }));
    let method = match raw.bump {
        Some(RawBump::Emboss { .. }) => "an emboss bump",
        Some(RawBump::Embm { .. }) => "an embm bump",
        None => "no bump",
    };
    for (t, tri) in raw.triangles.0.iter().enumerate() {
        for (k, v) in tri.iter().enumerate() {
            if embm && v.len == 6 {
                return Err(fail(format!(
                    "triangle {t} vertex {k} has 6 numbers, but an embm scene needs 8 [x, y, z, w, u, v, s, t] \
                     ((s, t): the environment map's coordinates)"
                )));
            }
            if !embm && v.len == 8 {
                return Err(fail(format!(
                    "triangle {t} vertex {k} has 8 numbers, expected 6 [x, y, z, w, u, v]: (s, t) are only for \
                     an embm bump and this scene has {method}"
                )));
            }
        }
    }
    let triangles: Vec<Triangle> = raw.triangles.0.iter().map(|tri| tri.map(|v| v.vertex())).collect();
    let invalid = |e: Error| match e {
        Error::InvalidScene(m) | Error::InvalidTarget(m) => fail(m),
        other => fail(other.to_string()),
    };
    let mut scene = Scene::new(
        raw.name,
        raw.width,
        raw.height,
        raw.wrap.0,
        raw.clear,
        triangles,
    )
    .map_err(invalid)?;
    if embm {
        let env = raw.triangles.0.iter().map(|tri| tri.map(|v| v.env())).collect();
        scene = scene.with_env_coords(env).map_err(invalid)?;
    }
    let bump = raw.bump.map(|b| match b {
        RawBump::Emboss { height, params } => BumpSpec::Emboss { height: base_dir.join(height), params },
        RawBump::Embm { dudv, env, params } => {
            BumpSpec::Embm { dudv: base_dir.join(dudv), env: base_dir.join(env), params }
        }
    });
    Ok(SceneFile {
        scene,
        texture_path: base_dir.join(raw.texture),
        bump,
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
    expecting = "a scene object with fields name, width, height, texture, wrap, triangles and optional clear and bump"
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
    #[serde(default, deserialize_with = "bump_object")]
    bump: Option<RawBump>,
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

/// `bump`, validated, its texture paths as written.
enum RawBump {
    Emboss { height: String, params: Emboss },
    Embm { dudv: String, env: String, params: Embm },
}

/// `bump`: an object (present means a bump; `null` is not one).
fn bump_object<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<RawBump>, D::Error> {
    struct BumpVisitor;
    impl<'de> Visitor<'de> for BumpVisitor {
        type Value = RawBump;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("`bump` as an object with a `method` (\"emboss\" or \"embm\") and its keys")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<RawBump, A::Error> {
            let mut entries: Vec<(String, Value)> = Vec::new();
            while let Some(key) = map.next_key::<String>()? {
                if entries.iter().any(|(k, _)| *k == key) {
                    return Err(de::Error::custom(format!("duplicate key `bump.{key}`")));
                }
                let value = map.next_value::<Value>()?;
                entries.push((key, value));
            }
            raw_bump(&entries).map_err(de::Error::custom)
        }
    }
    d.deserialize_map(BumpVisitor).map(Some)
}

/// Checks a bump object's keys against its method, reads its values and
/// validates them (messages name the key as `bump.KEY`).
fn raw_bump(entries: &[(String, Value)]) -> std::result::Result<RawBump, String> {
    let get = |key: &str| entries.iter().find(|(k, _)| k == key).map(|(_, v)| v);
    let method = match get("method") {
        None => return Err("missing key `bump.method` (\"emboss\" or \"embm\")".into()),
        Some(Value::String(m)) => m.as_str(),
        Some(v) => return Err(format!("bump.method must be \"emboss\" or \"embm\", not {v}")),
    };
    let (keys, required, other, other_keys): (&[&str], &[&str], &str, &[&str]) = match method {
        "emboss" => (&EMBOSS_KEYS, &["height", "light"], "embm", &EMBM_KEYS),
        "embm" => (&EMBM_KEYS, &["dudv", "env", "matrix"], "emboss", &EMBOSS_KEYS),
        m => return Err(format!("unknown bump method \"{m}\" (expected \"emboss\" or \"embm\")")),
    };
    let takes = format!("an {method} bump takes {}", keys.join(", "));
    for (k, _) in entries {
        if other_keys.contains(&k.as_str()) && !keys.contains(&k.as_str()) {
            return Err(format!("`bump.{k}` is a key of the {other} method, not of {method} ({takes})"));
        }
        if !keys.contains(&k.as_str()) {
            return Err(format!("unknown key `bump.{k}` ({takes})"));
        }
    }
    if let Some(k) = required.iter().find(|k| get(k).is_none()) {
        return Err(format!("missing key `bump.{k}` (an {method} bump needs {})", required.join(", ")));
    }
    let string = |key: &str| match get(key) {
        Some(Value::String(s)) => Ok(s.clone()),
        Some(v) => Err(format!("bump.{key} must be a path (a string), not {v}")),
        None => Err(format!("missing key `bump.{key}`")),
    };
    let number = |key: &str, default: f64| match get(key) {
        None => Ok(default),
        Some(v) => v.as_f64().ok_or_else(|| format!("bump.{key} must be a number, not {v}")),
    };
    let numbers = |key: &str, v: &Value, n: usize, shape: &str| -> std::result::Result<Vec<f64>, String> {
        let bad = || format!("bump.{key} must be an array of {n} numbers {shape}, not {v}");
        let a = v.as_array().filter(|a| a.len() == n).ok_or_else(bad)?;
        a.iter().map(|x| x.as_f64().ok_or_else(bad)).collect()
    };
    let invalid = |e: Error| match e {
        Error::InvalidScene(m) => m,
        other => other.to_string(),
    };
    if method == "emboss" {
        let light = match get("light") {
            Some(v) => numbers("light", v, 3, "[x, y, z]")?,
            None => return Err("missing key `bump.light`".into()),
        };
        let params = Emboss::new(
            number("scale", DEFAULT_EMBOSS_SCALE)?,
            [light[0], light[1], light[2]],
            number("ambient", DEFAULT_EMBOSS_AMBIENT)?,
        )
        .map_err(invalid)?;
        Ok(RawBump::Emboss { height: string("height")?, params })
    } else {
        let matrix = match get("matrix") {
            Some(v) => {
                let shape = "[[m00, m01], [m10, m11]]";
                let bad = || format!("bump.matrix must be 2 rows of 2 numbers {shape}, not {v}");
                let rows = v.as_array().filter(|r| r.len() == 2).ok_or_else(bad)?;
                let mut m = [[0.0; 2]; 2];
                for (row, r) in m.iter_mut().zip(rows) {
                    let r = r.as_array().filter(|r| r.len() == 2).ok_or_else(bad)?;
                    for (x, e) in row.iter_mut().zip(r) {
                        *x = e.as_f64().ok_or_else(bad)?;
                    }
                }
                m
            }
            None => return Err("missing key `bump.matrix`".into()),
        };
        let luminance = match get("luminance") {
            Some(v) => {
                let l = numbers("luminance", v, 2, "[scale, offset]")?;
                Some([l[0], l[1]])
            }
            None => None,
        };
        let params = Embm::new(matrix, number("reflect", DEFAULT_EMBM_REFLECT)?, luminance).map_err(invalid)?;
        Ok(RawBump::Embm { dudv: string("dudv")?, env: string("env")?, params })
    }
}

/// One vertex as written: 6 numbers, or 8 with `s, t` (an embm scene's);
/// which count a scene needs is checked once its `bump` is known.
#[derive(Clone, Copy)]
struct RawVertex {
    a: [f64; 8],
    len: usize,
}

impl RawVertex {
    fn vertex(&self) -> Vertex {
        let a = &self.a;
        Vertex::from_array([a[0], a[1], a[2], a[3], a[4], a[5]])
    }
    fn env(&self) -> [f64; 2] {
        [self.a[6], self.a[7]]
    }
}

type RawTriangle = [RawVertex; 3];

/// `triangles`: an array of triangles, each 3 vertices of 6 (or 8)
/// numbers; the visitors carry indices so errors name the triangle and
/// vertex.
struct Triangles(Vec<RawTriangle>);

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
    type Value = RawTriangle;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<RawTriangle, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for TriangleSeed {
    type Value = RawTriangle;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "triangle {} as an array of 3 vertices", self.0)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<RawTriangle, A::Error> {
        let t = self.0;
        let mut tri = [RawVertex { a: [0.0; 8], len: 6 }; 3];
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

/// The names of a vertex's numbers, in file order (`s, t` only in an
/// embm scene).
const COMPONENTS: [&str; 8] = ["x", "y", "z", "w", "u", "v", "s", "t"];

impl<'de> DeserializeSeed<'de> for VertexSeed {
    type Value = RawVertex;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<RawVertex, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for VertexSeed {
    type Value = RawVertex;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "triangle {} vertex {} as an array of 6 numbers [x, y, z, w, u, v] \
             (8 [x, y, z, w, u, v, s, t] in an embm scene)",
            self.0, self.1
        )
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<RawVertex, A::Error> {
        let VertexSeed(t, k) = self;
        let mut v = RawVertex { a: [0.0; 8], len: 0 };
        while v.len < 8 {
            match seq.next_element_seed(NumberSeed(VertexPlace(t, k, v.len)))? {
                Some(x) => {
                    v.a[v.len] = x;
                    v.len += 1;
                }
                None => break,
            }
        }
        let expected = "expected 6 [x, y, z, w, u, v] (8 [x, y, z, w, u, v, s, t] in an embm scene)";
        if v.len == 8 && seq.next_element::<IgnoredAny>()?.is_some() {
            return Err(de::Error::custom(format!(
                "triangle {t} vertex {k} has more than 8 numbers, {expected}"
            )));
        }
        if v.len != 6 && v.len != 8 {
            return Err(de::Error::custom(format!(
                "triangle {t} vertex {k} has {} numbers, {expected}",
                v.len
            )));
        }
        Ok(v)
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
/// same f64 (the clear colour to the same f32). A plain scene only: no
/// `bump` is written and environment coordinates are left out
/// ([`write_bump_scene`] writes both).
pub fn write_scene(scene: &Scene, texture_rel_path: &str) -> String {
    scene_json(scene, texture_rel_path, None, false)
}

/// Writes `scene` as [`write_scene`] does, with `bump` as its `bump`
/// object: the texture paths as they are in `bump` (give them relative to
/// where the file will be saved; [`parse_scene`] resolves them against its
/// `base_dir`), every parameter written (`light` as stored, i.e.
/// normalised; `luminance` only when set). An `embm` bump writes 8-number
/// vertices `[x, y, z, w, u, v, s, t]` from [`Scene::env_coords`] and is
/// an error when the scene has none; otherwise environment coordinates
/// are left out (no other scene may have 8-number vertices).
pub fn write_bump_scene(scene: &Scene, texture_rel_path: &str, bump: Option<&BumpSpec>) -> Result<String> {
    let embm = matches!(bump, Some(BumpSpec::Embm { .. }));
    if embm && scene.env_coords().is_none() {
        return Err(Error::InvalidScene(format!(
            "scene '{}': an embm bump needs environment coordinates (s, t) on every vertex \
             (Scene::with_env_coords), and the scene has none",
            scene.name()
        )));
    }
    Ok(scene_json(scene, texture_rel_path, bump, embm))
}

/// The writer behind [`write_scene`] and [`write_bump_scene`]; `with_env`
/// writes 8-number vertices (the scene has environment coordinates).
fn scene_json(scene: &Scene, texture_rel_path: &str, bump: Option<&BumpSpec>, with_env: bool) -> String {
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
    if let Some(b) = bump {
        let path = |p: &Path| string(&p.to_string_lossy());
        let nums = |xs: &[f64]| xs.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ");
        let body = match b {
            BumpSpec::Emboss { height, params } => format!(
                "\"method\": \"emboss\", \"height\": {}, \"light\": [{}], \"scale\": {}, \"ambient\": {}",
                path(height),
                nums(&params.light),
                num(params.scale),
                num(params.ambient)
            ),
            BumpSpec::Embm { dudv, env, params } => {
                let m = params.matrix;
                let mut t = format!(
                    "\"method\": \"embm\", \"dudv\": {}, \"env\": {}, \"matrix\": [[{}], [{}]], \"reflect\": {}",
                    path(dudv),
                    path(env),
                    nums(&m[0]),
                    nums(&m[1]),
                    num(params.reflect)
                );
                if let Some(l) = params.luminance {
                    let _ = write!(t, ", \"luminance\": [{}]", nums(&l));
                }
                t
            }
        };
        let _ = writeln!(out, "  \"bump\": {{{body}}},");
    }
    let env = scene.env_coords().filter(|_| with_env);
    let tris = scene.triangles();
    if tris.is_empty() {
        let _ = writeln!(out, "  \"triangles\": []");
    } else {
        let _ = writeln!(out, "  \"triangles\": [");
        for (t, tri) in tris.iter().enumerate() {
            let verts: Vec<String> = tri
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    let st = env.map_or(&[][..], |e| &e[t][k][..]);
                    let n: Vec<String> = v.clip.iter().chain(&v.uv).chain(st).map(|&x| num(x)).collect();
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
            e.contains("triangle 0 vertex 1 has 7 numbers, expected 6 [x, y, z, w, u, v]"),
            "{e}"
        );
        let e = err(&with(
            "triangles",
            "[[[0,0,0,1,0,0],[0,0,0,1,0,0],[0,0,0,1,0,0,1,2,3]]]",
        ));
        assert!(
            e.contains("triangle 0 vertex 2 has more than 8 numbers"),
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

    // ---- bump ----

    const OK_TRI: &str = "[[-1, 1, 0, 1, 0, 0], [1, 1, 0, 1, 1, 0], [1, -1, 0, 1, 1, 1]]";
    const EMBM_TRI: &str =
        "[[-1, 1, 0, 1, 0, 0, 0.25, 0.5], [1, 1, 0, 1, 1, 0, 0.75, 0.5], [1, -1, 0, 1, 1, 1, 0.75, 1]]";
    const EMBOSS: &str = r#"{"method": "emboss", "height": "maps/h.png", "light": [0, 0, 2]}"#;
    const EMBM: &str =
        r#"{"method": "embm", "dudv": "maps/d.png", "env": "sky.png", "matrix": [[0.05, 0.5], [-1, 2]]}"#;

    /// OK with `bump` (JSON text) and its one triangle replaced.
    fn bumped(bump: &str, triangle: &str) -> String {
        OK.replacen("\"wrap\": \"repeat\",", &format!("\"wrap\": \"repeat\",\n  \"bump\": {bump},"), 1)
            .replacen(OK_TRI, triangle, 1)
    }

    /// The bump object `base` with `key` set to `value` (JSON) or removed.
    fn bump_with(base: &str, key: &str, value: Option<&str>) -> String {
        let mut v: serde_json::Value = serde_json::from_str(base).unwrap();
        let o = v.as_object_mut().unwrap();
        match value {
            Some(x) => o.insert(key.into(), serde_json::from_str(x).unwrap()),
            None => o.remove(key),
        };
        v.to_string()
    }

    fn emboss_err(key: &str, value: Option<&str>) -> String {
        err(&bumped(&bump_with(EMBOSS, key, value), OK_TRI))
    }

    fn embm_err(key: &str, value: Option<&str>) -> String {
        err(&bumped(&bump_with(EMBM, key, value), EMBM_TRI))
    }

    #[test]
    fn plain_scene_has_no_bump_and_no_env_coords() {
        let f = parse_scene(OK, Path::new("base")).unwrap();
        assert_eq!(f.bump, None);
        assert_eq!(f.bump_method(), BumpMethod::None);
        assert_eq!(f.scene.env_coords(), None);
        assert!(f.load_bump(ColorEncoding::Linear).unwrap().is_none());
        assert!(SCENE_FIELDS.contains(&"bump"));
    }

    #[test]
    fn emboss_bump_loads_with_defaults_and_resolved_path() {
        let f = parse_scene(&bumped(EMBOSS, OK_TRI), Path::new("base")).unwrap();
        let want = Emboss::new(DEFAULT_EMBOSS_SCALE, [0.0, 0.0, 1.0], DEFAULT_EMBOSS_AMBIENT).unwrap();
        assert_eq!(f.bump, Some(BumpSpec::Emboss { height: Path::new("base").join("maps/h.png"), params: want }));
        assert_eq!((want.scale, want.ambient, want.light), (1.0, 0.1, [0.0, 0.0, 1.0]));
        assert_eq!(f.bump_method(), BumpMethod::Emboss);
        assert_eq!(f.bump_method().to_string(), "emboss");
        assert_eq!(f.scene.env_coords(), None);
        assert_eq!(f.scene.triangles().len(), 1);
        // Every key given: light normalised on load.
        let all = r#"{"ambient": 0.15, "scale": 4.0, "light": [3, 0, 4], "height": "h.png", "method": "emboss"}"#;
        let f = parse_scene(&bumped(all, OK_TRI), Path::new("")).unwrap();
        let Some(BumpSpec::Emboss { params, .. }) = f.bump else { panic!("{:?}", f.bump) };
        assert_eq!((params.scale, params.ambient), (4.0, 0.15));
        assert!((params.light[0] - 0.6).abs() < 1e-15 && (params.light[2] - 0.8).abs() < 1e-15);
        // The boundaries are allowed.
        for (k, v) in [("scale", "0"), ("ambient", "0"), ("ambient", "1")] {
            parse_scene(&bumped(&bump_with(EMBOSS, k, Some(v)), OK_TRI), Path::new("")).unwrap();
        }
    }

    #[test]
    fn embm_bump_loads_with_defaults_and_env_coords() {
        let f = parse_scene(&bumped(EMBM, EMBM_TRI), Path::new("base")).unwrap();
        let want = Embm::new([[0.05, 0.5], [-1.0, 2.0]], DEFAULT_EMBM_REFLECT, None).unwrap();
        assert_eq!(
            f.bump,
            Some(BumpSpec::Embm {
                dudv: Path::new("base").join("maps/d.png"),
                env: Path::new("base").join("sky.png"),
                params: want
            })
        );
        assert_eq!((want.reflect, want.luminance), (0.5, None));
        assert_eq!(f.bump_method().to_string(), "embm");
        let tri = f.scene.triangles()[0];
        assert_eq!(tri[1].clip, [1.0, 1.0, 0.0, 1.0]);
        assert_eq!(tri[1].uv, [1.0, 0.0]);
        assert_eq!(f.scene.env_coords(), Some(&[[[0.25, 0.5], [0.75, 0.5], [0.75, 1.0]]][..]));
        let f = parse_scene(
            &bumped(&bump_with(&bump_with(EMBM, "luminance", Some("[2, -0.5]")), "reflect", Some("1")), EMBM_TRI),
            Path::new(""),
        )
        .unwrap();
        let Some(BumpSpec::Embm { params, .. }) = f.bump else { panic!("{:?}", f.bump) };
        assert_eq!((params.reflect, params.luminance), (1.0, Some([2.0, -0.5])));
        // (s, t) keep full f64 precision, like (u, v).
        let precise = EMBM_TRI.replacen("0.25, 0.5]", "10000000.12345679, 0.5]", 1);
        let f = parse_scene(&bumped(EMBM, &precise), Path::new("")).unwrap();
        assert_eq!(f.scene.env_coords().unwrap()[0][0][0], 10_000_000.123_456_79);
        // An empty triangle list is a valid embm scene.
        let f = parse_scene(&bumped(EMBM, OK_TRI).replacen(&format!("[\n    {OK_TRI}\n  ]"), "[]", 1), Path::new(""));
        assert_eq!(f.unwrap().scene.env_coords(), Some(&[][..]));
    }

    #[test]
    fn bump_field_order_does_not_matter() {
        let json = OK.replacen("{", &format!("{{\"bump\": {EMBM},"), 1).replacen(OK_TRI, EMBM_TRI, 1);
        let f = parse_scene(&json, Path::new("")).unwrap();
        assert_eq!(f.bump_method(), BumpMethod::Embm);
        assert!(f.scene.env_coords().is_some());
    }

    #[test]
    fn unknown_bump_key_is_rejected_naming_it() {
        let e = emboss_err("shine", Some("2"));
        assert!(e.contains("unknown key `bump.shine`") && e.contains("an emboss bump takes"), "{e}");
        let e = embm_err("Reflect", Some("0.5"));
        assert!(e.contains("unknown key `bump.Reflect`"), "{e}");
        assert!(e.starts_with("invalid scene: scene JSON: ") && e.contains("line"), "{e}");
    }

    #[test]
    fn a_key_of_the_other_method_is_rejected_naming_it() {
        for (key, value) in [("dudv", "\"d.png\""), ("env", "\"e.png\""), ("matrix", "[[1, 0], [0, 1]]"), ("reflect", "0.5"), ("luminance", "[1, 0]")] {
            let e = emboss_err(key, Some(value));
            assert!(e.contains(&format!("`bump.{key}` is a key of the embm method, not of emboss")), "{e}");
        }
        for (key, value) in [("height", "\"h.png\""), ("light", "[0, 0, 1]"), ("scale", "1"), ("ambient", "0.1")] {
            let e = embm_err(key, Some(value));
            assert!(e.contains(&format!("`bump.{key}` is a key of the emboss method, not of embm")), "{e}");
        }
    }

    #[test]
    fn each_missing_required_bump_key_is_named() {
        for key in ["method", "height", "light"] {
            let e = emboss_err(key, None);
            assert!(e.contains(&format!("missing key `bump.{key}`")), "{key}: {e}");
        }
        for key in ["method", "dudv", "env", "matrix"] {
            let e = embm_err(key, None);
            assert!(e.contains(&format!("missing key `bump.{key}`")), "{key}: {e}");
        }
    }

    #[test]
    fn unknown_bump_method_is_rejected_naming_it() {
        let e = emboss_err("method", Some("\"phong\""));
        assert!(e.contains("unknown bump method \"phong\" (expected \"emboss\" or \"embm\")"), "{e}");
        let e = emboss_err("method", Some("\"Emboss\""));
        assert!(e.contains("unknown bump method \"Emboss\""), "{e}");
        let e = emboss_err("method", Some("1"));
        assert!(e.contains("bump.method must be \"emboss\" or \"embm\", not 1"), "{e}");
    }

    #[test]
    fn light_needs_a_positive_third_component() {
        for light in ["[0, 0, 0]", "[0.4, -0.3, -0.87]", "[1, 0, -0.0]"] {
            let e = emboss_err("light", Some(light));
            assert!(e.contains("bump.light") && e.contains("third component > 0"), "{light}: {e}");
        }
        for light in ["[0, 1]", "[0, 0, 1, 0]", "\"up\"", "[0, \"0\", 1]"] {
            let e = emboss_err("light", Some(light));
            assert!(e.contains("bump.light must be an array of 3 numbers [x, y, z]"), "{light}: {e}");
        }
    }

    #[test]
    fn non_finite_bump_numbers_are_rejected() {
        let cases = [
            (EMBOSS, OK_TRI, "\"light\": [0, 0, 2]", "\"light\": [0, NaN, 2]", "`NaN` is not a JSON number"),
            (EMBOSS, OK_TRI, "\"light\": [0, 0, 2]", "\"light\": [0, 0, 2], \"scale\": Infinity", "`Infinity` is not a JSON number"),
            (EMBOSS, OK_TRI, "\"light\": [0, 0, 2]", "\"light\": [0, 0, 1e39]", "number 1e39 overflows f32"),
            (EMBM, EMBM_TRI, "[-1, 2]", "[-inf, 2]", "`-inf` is not a JSON number"),
            (EMBM, EMBM_TRI, "\"matrix\"", "\"reflect\": -1e400, \"matrix\"", "number -1e400 overflows f32"),
            (EMBM, EMBM_TRI, "\"matrix\"", "\"luminance\": [nan, 0], \"matrix\"", "`nan` is not a JSON number"),
        ];
        for (bump, tri, from, to, want) in cases {
            let json = bumped(&bump.replacen(from, to, 1), tri);
            let e = err(&json);
            assert!(e.contains(want) && e.contains("line 6 column"), "{to}: {e}");
        }
        // In (s, t) as in (u, v).
        let e = err(&bumped(EMBM, &EMBM_TRI.replacen("0.75, 1]", "0.75, NaN]", 1)));
        assert!(e.contains("`NaN` is not a JSON number"), "{e}");
        let e = err(&bumped(EMBM, &EMBM_TRI.replacen("0.25, 0.5]", "3.5e38, 0.5]", 1)));
        assert!(e.contains("number 3.5e38 overflows f32"), "{e}");
    }

    #[test]
    fn bump_scale_ambient_and_reflect_are_range_checked() {
        let e = emboss_err("scale", Some("-1"));
        assert!(e.contains("bump.scale -1 must be finite and >= 0"), "{e}");
        let e = emboss_err("scale", Some("-1e-300"));
        assert!(e.contains("bump.scale"), "{e}");
        for a in ["1.5", "-0.1"] {
            let e = emboss_err("ambient", Some(a));
            assert!(e.contains(&format!("bump.ambient {a} is outside [0, 1]")), "{e}");
        }
        for r in ["2", "-0.5", "1.0000001"] {
            let e = embm_err("reflect", Some(r));
            assert!(e.contains("bump.reflect") && e.contains("outside [0, 1]"), "{r}: {e}");
        }
        for (k, v) in [("scale", "\"4\""), ("ambient", "null"), ("reflect", "[0.5]")] {
            let e = if k == "reflect" { embm_err(k, Some(v)) } else { emboss_err(k, Some(v)) };
            assert!(e.contains(&format!("bump.{k} must be a number")), "{e}");
        }
    }

    #[test]
    fn bump_shapes_are_checked_naming_the_key() {
        for m in ["[[1, 0]]", "[[1, 0], [0]]", "[[1, 0], [0, 1], [0, 0]]", "[1, 0, 0, 1]", "[[1, 0], [0, \"1\"]]"] {
            let e = embm_err("matrix", Some(m));
            assert!(e.contains("bump.matrix must be 2 rows of 2 numbers [[m00, m01], [m10, m11]]"), "{m}: {e}");
        }
        for l in ["[1]", "[1, 0, 0]", "null", "1"] {
            let e = embm_err("luminance", Some(l));
            assert!(e.contains("bump.luminance must be an array of 2 numbers [scale, offset]"), "{l}: {e}");
        }
        for k in ["dudv", "env"] {
            let e = embm_err(k, Some("3"));
            assert!(e.contains(&format!("bump.{k} must be a path (a string), not 3")), "{e}");
        }
        let e = emboss_err("height", Some("[\"h.png\"]"));
        assert!(e.contains("bump.height must be a path"), "{e}");
        for b in ["null", "1", "\"emboss\"", "[]"] {
            let e = err(&bumped(b, OK_TRI));
            assert!(e.contains("expected `bump` as an object"), "{b}: {e}");
        }
        let e = err(&bumped(&EMBOSS.replacen("{", "{\"scale\": 1, \"scale\": 2, ", 1), OK_TRI));
        assert!(e.contains("duplicate key `bump.scale`"), "{e}");
        let e = err(&bumped(&EMBOSS.replacen("{", "{\"bump\": 1, ", 1), OK_TRI));
        assert!(e.contains("unknown key `bump.bump`"), "{e}");
    }

    #[test]
    fn eight_number_vertices_need_an_embm_bump() {
        let tri = "[[-1, 1, 0, 1, 0, 0], [1, 1, 0, 1, 1, 0, 0.5, 0.5], [1, -1, 0, 1, 1, 1]]";
        for scene in [OK.replacen(OK_TRI, tri, 1), bumped(EMBOSS, tri)] {
            let e = err(&scene);
            assert!(e.contains("triangle 0 vertex 1 has 8 numbers, expected 6 [x, y, z, w, u, v]"), "{e}");
        }
        assert!(err(&bumped(EMBOSS, tri)).contains("this scene has an emboss bump"));
        assert!(err(&OK.replacen(OK_TRI, tri, 1)).contains("this scene has no bump"));
    }

    #[test]
    fn six_number_vertices_are_an_error_in_an_embm_scene() {
        let tri = EMBM_TRI.replacen("[1, -1, 0, 1, 1, 1, 0.75, 1]", "[1, -1, 0, 1, 1, 1]", 1);
        let e = err(&bumped(EMBM, &tri));
        assert!(e.contains("triangle 0 vertex 2 has 6 numbers, but an embm scene needs 8 [x, y, z, w, u, v, s, t]"), "{e}");
        let e = err(&bumped(EMBM, OK_TRI));
        assert!(e.contains("triangle 0 vertex 0 has 6 numbers"), "{e}");
        let e = err(&bumped(EMBM, &EMBM_TRI.replacen(", 0.75, 1]", ", 0.75]", 1)));
        assert!(e.contains("triangle 0 vertex 2 has 7 numbers"), "{e}");
        let e = err(&bumped(EMBM, &EMBM_TRI.replacen(", 0.75, 1]", ", 0.75, \"t\"]", 1)));
        assert!(e.contains("expected a number for triangle 0 vertex 2 t"), "{e}");
    }

    /// A fresh folder under the system's temporary directory.
    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("texrast_scene_file_{}_{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn load_bump_reads_each_map_and_names_the_field_on_failure() {
        let dir = temp_dir("load_bump");
        std::fs::create_dir_all(dir.join("maps")).unwrap();
        image::ImageBuffer::<image::Luma<u16>, _>::from_fn(4, 2, |x, _| image::Luma([x as u16 * 1000]))
            .save(dir.join("maps/h.png"))
            .unwrap();
        image::RgbImage::from_pixel(2, 2, image::Rgb([128, 255, 7])).save(dir.join("maps/d.png")).unwrap();
        image::RgbaImage::from_pixel(8, 4, image::Rgba([200, 100, 50, 255])).save(dir.join("sky.png")).unwrap();

        let f = parse_scene(&bumped(EMBOSS, OK_TRI), &dir).unwrap();
        let Some(BumpTextures::Emboss(h, p)) = f.load_bump(ColorEncoding::Srgb).unwrap() else { panic!() };
        assert_eq!(p.light, [0.0, 0.0, 1.0]);
        assert_eq!(h.texture().encoding(), ColorEncoding::Pair16, "heights are never sRGB-decoded");
        assert!((h.texture().reference_image().texel(3, 0).x - 3000.0 / 65535.0).abs() < 1e-7, "16 bits kept");

        let lum = bump_with(EMBM, "luminance", Some("[1, 0]"));
        for (bump, with_l) in [(EMBM, false), (lum.as_str(), true)] {
            let f = parse_scene(&bumped(bump, EMBM_TRI), &dir).unwrap();
            let Some(BumpTextures::Embm(d, env, _)) = f.load_bump(ColorEncoding::Srgb).unwrap() else { panic!() };
            assert_eq!(d.luminance().is_some(), with_l);
            assert_eq!(d.bits(), 8);
            assert_eq!(env.encoding(), ColorEncoding::Srgb, "env is a colour texture");
            assert_eq!((env.size().width(), env.size().height()), (8, 4));
        }
        let f = parse_scene(&bumped(EMBM, EMBM_TRI), &dir).unwrap();
        let Some(BumpTextures::Embm(_, env, _)) = f.load_bump(ColorEncoding::Linear).unwrap() else { panic!() };
        assert_eq!(env.encoding(), ColorEncoding::Linear);

        // Missing files: the field and the path, once.
        for (bump, tri, key, file) in [
            (bump_with(EMBOSS, "height", Some("\"nope_h.png\"")), OK_TRI, "bump.height", "nope_h.png"),
            (bump_with(EMBM, "dudv", Some("\"nope_d.png\"")), EMBM_TRI, "bump.dudv", "nope_d.png"),
            (bump_with(EMBM, "env", Some("\"nope_e.png\"")), EMBM_TRI, "bump.env", "nope_e.png"),
        ] {
            let f = parse_scene(&bumped(&bump, tri), &dir).unwrap();
            let e = f.load_bump(ColorEncoding::Linear).unwrap_err();
            assert!(matches!(&e, Error::SceneBumpTexture { field, .. } if *field == key), "{e:?}");
            let msg = e.to_string();
            assert!(msg.starts_with(&format!("the scene's bump texture (field `{key}`) ")), "{msg}");
            assert!(msg.contains(&format!("{file}: cannot be read: ")), "{msg}");
            assert_eq!(msg.matches(file).count(), 1, "the path once: {msg}");
        }
        // A du/dv map that is not RGB: the field, the path once, the reason.
        let f = parse_scene(&bumped(&bump_with(EMBM, "dudv", Some("\"maps/h.png\"")), EMBM_TRI), &dir).unwrap();
        let msg = f.load_bump(ColorEncoding::Linear).unwrap_err().to_string();
        assert!(msg.contains("(field `bump.dudv`)") && msg.contains("cannot be used: a du/dv map must be RGB"), "{msg}");
        assert_eq!(msg.matches("h.png").count(), 1, "the path once: {msg}");
        // A corrupt PNG.
        std::fs::write(dir.join("bad.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
        let f = parse_scene(&bumped(&bump_with(EMBM, "env", Some("\"bad.png\"")), EMBM_TRI), &dir).unwrap();
        let msg = f.load_bump(ColorEncoding::Linear).unwrap_err().to_string();
        assert!(msg.contains("(field `bump.env`)") && msg.contains("bad.png: cannot be decoded"), "{msg}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn written_bump_scenes_read_back_with_the_same_scene_and_parameters() {
        use crate::scenes::{bump_embm_params, bump_embm_scene, bump_emboss_params, bump_emboss_scene};
        let emboss = bump_emboss_scene(40, 30).unwrap();
        let spec = BumpSpec::Emboss { height: "textures/h.png".into(), params: bump_emboss_params().unwrap() };
        let json = write_bump_scene(&emboss, "textures/b.png", Some(&spec)).unwrap();
        let back = parse_scene(&json, Path::new("d")).unwrap();
        assert_eq!(back.scene, emboss);
        assert_eq!(back.texture_path, Path::new("d").join("textures/b.png"));
        let (Some(BumpSpec::Emboss { height, params: got }), BumpSpec::Emboss { params: want, .. }) = (&back.bump, &spec)
        else {
            panic!("{:?}", back.bump)
        };
        assert_eq!(height, &Path::new("d").join("textures/h.png"));
        assert_eq!((got.scale, got.ambient), (want.scale, want.ambient));
        // The light is normalised again on load: equal to the last bit or two.
        for (a, b) in got.light.iter().zip(want.light) {
            assert!((a - b).abs() <= 4.0 * f64::EPSILON, "{:?} vs {:?}", got.light, want.light);
        }

        let embm = bump_embm_scene(40, 30).unwrap();
        let mut params = bump_embm_params().unwrap();
        for luminance in [params.luminance, None] {
            params.luminance = luminance;
            let spec = BumpSpec::Embm { dudv: "t/d.png".into(), env: "t/sky.png".into(), params };
            let json = write_bump_scene(&embm, "t/w.png", Some(&spec)).unwrap();
            assert!(json.contains("\"luminance\"") == luminance.is_some(), "{json}");
            let back = parse_scene(&json, Path::new("")).unwrap();
            assert_eq!(back.scene, embm);
            assert_eq!(back.scene.env_coords(), embm.env_coords());
            assert_eq!(back.bump, Some(spec));
        }
        // Without a bump, or with emboss, no (s, t) are written: the file stays valid.
        assert!(parse_scene(&write_bump_scene(&embm, "t/w.png", None).unwrap(), Path::new("")).is_ok());
        assert!(parse_scene(&write_scene(&embm, "t/w.png"), Path::new("")).is_ok());
        let on_emboss = write_bump_scene(&embm, "t.png", Some(&BumpSpec::Emboss { height: "h.png".into(), params: bump_emboss_params().unwrap() }));
        assert!(parse_scene(&on_emboss.unwrap(), Path::new("")).is_ok());
        // embm needs (s, t).
        let spec = BumpSpec::Embm { dudv: "d.png".into(), env: "e.png".into(), params };
        let e = write_bump_scene(&emboss, "t.png", Some(&spec)).unwrap_err().to_string();
        assert!(e.contains("needs environment coordinates"), "{e}");
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("x", 0), (1, 1));
    }
}
