//! One error type for the crate, by fault.

use std::path::PathBuf;

/// Everything that can go wrong at the API, grouped by whose input was at
/// fault. Messages name the offending value so a command can print them as-is.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene (triangles, vertices, clear colour, scene file) is malformed.
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// A texture's size or data cannot be used.
    #[error("invalid texture: {0}")]
    InvalidTexture(String),
    /// A sampler setting (mode, LOD bias, anisotropy, ...) is out of range.
    #[error("invalid sampler: {0}")]
    InvalidSampler(String),
    /// The render target (size, sample count, thread count) is unusable.
    #[error("invalid target: {0}")]
    InvalidTarget(String),
    /// A feature that the option names exists in the format but not yet here.
    #[error("not supported yet: {0}")]
    Unsupported(String),
    /// An image could not be decoded or encoded.
    #[error("image {path}: {source}")]
    Image {
        /// The file being read or written.
        path: PathBuf,
        /// What the image crate said.
        #[source]
        source: image::ImageError,
    },
    /// The texture a scene file names (its `texture` field, resolved against
    /// the scene file's folder) could not be read or decoded.
    #[error("the scene's texture (field `texture`) {path}: {}", texture_reason(source))]
    SceneTexture {
        /// The texture's path as resolved.
        path: PathBuf,
        /// Why it could not be loaded.
        #[source]
        source: Box<Error>,
    },
    /// A texture a scene file's `bump` names (`field` is `bump.height`,
    /// `bump.dudv` or `bump.env`; the path resolved against the scene
    /// file's folder) could not be read, decoded or used.
    #[error("the scene's bump texture (field `{field}`) {path}: {}", bump_reason(path, source))]
    SceneBumpTexture {
        /// The scene-file field that names the texture, e.g. `bump.height`.
        field: &'static str,
        /// The texture's path as resolved.
        path: PathBuf,
        /// Why it could not be loaded.
        #[source]
        source: Box<Error>,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file being read or written.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
}

/// What went wrong with a scene's texture, without repeating its path.
fn texture_reason(e: &Error) -> String {
    match e {
        Error::Io { source, .. } => format!("cannot be read: {source}"),
        Error::Image { source, .. } => format!("cannot be decoded: {source}"),
        Error::InvalidTexture(m) => format!("cannot be used: {m}"),
        other => other.to_string(),
    }
}

/// [`texture_reason`] for a bump texture, whose map loaders may already
/// start a message with the path.
fn bump_reason(path: &std::path::Path, e: &Error) -> String {
    let prefix = format!("{}: ", path.display());
    match e {
        Error::InvalidTexture(m) => format!("cannot be used: {}", m.strip_prefix(&prefix).unwrap_or(m)),
        other => texture_reason(other),
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Rejects NaN and infinity with an error naming `what`.
pub(crate) fn check_finite(what: &str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::InvalidScene(format!("{what} is {x}, must be finite")))
    }
}
