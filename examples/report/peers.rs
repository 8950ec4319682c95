//! Peers' images scored against the same truth as ours.
//!
//! SCENES.md ("How held-out scenes are judged") asks, for every mode with
//! default options, for an RMSE against the truth at most 1.1x the peer's:
//! llvmpipe's for point, bilinear, the mip modes and trilinear; softpipe's
//! anisoN for anisoN (llvmpipe ignores the anisotropy limit); softpipe's
//! aniso16 (an EWA) for ewa; on bump-mapped scenes ("Bump mapping"),
//! llvmpipe running the same formulas as GLSL shaders in the same mode,
//! the anisotropic modes included (its aniso16 for our ewa); on edge
//! scenes ("Anti-aliasing"), trilinear msaa4 against llvmpipe's
//! `trilinear_msaa4`. The peers' PNGs come from
//! ../shared/peers/render.py (`<scene name>__<mode>.png`, row 0 at the top);
//! `tools/peer_truth.py` renders them and runs the report with them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use texrast::reference::{Truth, compare};

use crate::Res;

/// The largest ratio ours / judged peer that SCENES.md accepts.
pub const MAX_RATIO: f64 = 1.1;

/// render.py's name of `--mode trilinear --aa msaa4` (our row's label too),
/// judged against llvmpipe's on edge scenes.
pub const MSAA4_MODE: &str = "trilinear_msaa4";

/// The modes render.py names, looked for in every peer folder.
const PEER_MODES: [&str; 11] = [
    "point",
    "bilinear",
    "mip_point",
    "mip_bilinear",
    "mip_linear",
    "trilinear",
    "aniso2",
    "aniso4",
    "aniso8",
    "aniso16",
    MSAA4_MODE,
];

/// A peer's folder of PNGs: `--peer NAME=DIR`.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerDir {
    pub name: String,
    pub dir: PathBuf,
}

impl FromStr for PeerDir {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, dir) = s.split_once('=').ok_or_else(|| format!("`{s}` is not NAME=DIR"))?;
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(format!("peer name `{name}` must be letters, digits, `_` or `-`"));
        }
        if dir.is_empty() {
            return Err(format!("peer `{name}` has an empty folder"));
        }
        Ok(Self { name: name.into(), dir: dir.into() })
    }
}

/// One peer image scored against the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerScore {
    /// The report's scene name.
    pub scene: String,
    pub peer: String,
    /// The peer's mode name (render.py's).
    pub mode: String,
    pub rmse: f64,
    pub psnr: f64,
    pub max_err: f64,
}

/// The peer and peer mode that a mode of ours is judged against, on a
/// bump-mapped scene (`bump`) or a plain one.
pub fn judged_against(mode: &str, bump: bool) -> Option<(&'static str, &str)> {
    if bump {
        return match mode {
            "ewa" => Some(("llvmpipe", "aniso16")),
            m if PEER_MODES.contains(&m) => Some(("llvmpipe", m)),
            _ => None,
        };
    }
    match mode {
        "point" | "bilinear" | "mip_point" | "mip_bilinear" | "mip_linear" | "trilinear" | MSAA4_MODE => {
            Some(("llvmpipe", mode))
        }
        "aniso2" | "aniso4" | "aniso8" | "aniso16" => Some(("softpipe", mode)),
        "ewa" => Some(("softpipe", "aniso16")),
        _ => None,
    }
}

/// Scores every image of every peer found for the scene named `file_name`
/// (the scene's `name` field, which render.py names its PNGs by). A
/// missing image is skipped; an unreadable one or one of the wrong size is
/// an error naming the file.
pub fn score(peers: &[PeerDir], report_scene: &str, file_name: &str, truth: &Truth) -> Res<Vec<PeerScore>> {
    let mut v = Vec::new();
    for p in peers {
        for mode in PEER_MODES {
            let path = p.dir.join(format!("{file_name}__{mode}.png"));
            if !path.exists() {
                continue;
            }
            let bytes = load_rgba8(&path, truth.width(), truth.height())?;
            let stats = compare(&bytes, truth)?;
            v.push(PeerScore {
                scene: report_scene.into(),
                peer: p.name.clone(),
                mode: mode.into(),
                rmse: stats.rmse,
                psnr: stats.psnr,
                max_err: stats.max_abs,
            });
        }
    }
    Ok(v)
}

fn load_rgba8(path: &Path, width: u32, height: u32) -> Res<Vec<u8>> {
    let img = image::open(path).map_err(|e| format!("{}: {e}", path.display()))?.to_rgba8();
    if img.dimensions() != (width, height) {
        return Err(format!(
            "{}: {}x{} pixels, the scene is {width}x{height}",
            path.display(),
            img.width(),
            img.height()
        )
        .into());
    }
    Ok(img.into_raw())
}

/// One of our modes next to the peers, with its verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict<'a> {
    pub mode: &'a str,
    pub ours: f64,
    /// The judged peer's name, mode and RMSE, when its image was found.
    pub judged: Option<(&'static str, &'a str, f64)>,
}

impl Verdict<'_> {
    pub fn ratio(&self) -> Option<f64> {
        self.judged.map(|(_, _, peer)| if peer > 0.0 { self.ours / peer } else if self.ours > 0.0 { f64::INFINITY } else { 1.0 })
    }
    pub fn passes(&self) -> Option<bool> {
        self.ratio().map(|r| r <= MAX_RATIO)
    }
}

/// Verdicts for one scene: `ours` is (mode, RMSE) of our default-option
/// rows; `bump` for a bump-mapped scene.
pub fn verdicts<'a>(ours: &[(&'a str, f64)], scores: &'a [PeerScore], bump: bool) -> Vec<Verdict<'a>> {
    ours.iter()
        .map(|&(mode, rmse)| {
            let judged = judged_against(mode, bump).and_then(|(peer, pmode)| {
                scores.iter().find(|s| s.peer == peer && s.mode == pmode).map(|s| (peer, s.mode.as_str(), s.rmse))
            });
            Verdict { mode, ours: rmse, judged }
        })
        .collect()
}

/// The markdown table of one scene: our RMSE, every peer's for the same
/// mode name, the judged peer and the ratio.
pub fn table(peers: &[PeerDir], ours: &[(&str, f64)], scores: &[PeerScore], bump: bool) -> String {
    let mut s = String::from("| mode | ours |");
    for p in peers {
        write!(s, " {} |", p.name).ok();
    }
    s.push_str(" judged against | ours / judged | within 1.1x |\n|---|---:|");
    s.push_str(&"---:|".repeat(peers.len()));
    s.push_str("---|---:|---|\n");
    for v in verdicts(ours, scores, bump) {
        write!(s, "| {} | {:.2} |", v.mode, v.ours).ok();
        for p in peers {
            let cell = scores
                .iter()
                .find(|x| x.peer == p.name && x.mode == v.mode)
                .map_or_else(|| "-".to_string(), |x| format!("{:.2}", x.rmse));
            write!(s, " {cell} |").ok();
        }
        match (v.judged, v.ratio(), v.passes()) {
            (Some((peer, pmode, rmse)), Some(r), Some(ok)) => {
                writeln!(s, " {peer} {pmode} ({rmse:.2}) | {r:.2} | {} |", if ok { "yes" } else { "**no**" }).ok()
            }
            _ => writeln!(s, " - | - | - |").ok(),
        };
    }
    s
}

/// One line over every scene: how many judged modes pass, and the worst.
pub fn summary(all: &[(String, Vec<Verdict<'_>>)]) -> String {
    let judged: Vec<(&str, &Verdict<'_>, f64)> = all
        .iter()
        .flat_map(|(scene, vs)| vs.iter().filter_map(move |v| Some((scene.as_str(), v, v.ratio()?))))
        .collect();
    if judged.is_empty() {
        return "No peer image was found for any judged mode.".into();
    }
    let pass = judged.iter().filter(|(_, _, r)| *r <= MAX_RATIO).count();
    let (ws, wv, wr) = judged.iter().max_by(|a, b| a.2.total_cmp(&b.2)).copied().unwrap_or(judged[0]);
    let below = judged.iter().filter(|(_, _, r)| *r < 1.0).count();
    let mut s = format!(
        "{pass} of {} judged (scene, mode) pairs are within {MAX_RATIO}x of the judged peer's RMSE; {below} are below 1x. \
         Worst: {} on {ws}, {wr:.2}x.",
        judged.len(),
        wv.mode
    );
    let failing: Vec<String> = judged
        .iter()
        .filter(|(_, _, r)| *r > MAX_RATIO)
        .map(|(sc, v, r)| format!("{sc} {} ({r:.2}x)", v.mode))
        .collect();
    if !failing.is_empty() {
        write!(s, " Above {MAX_RATIO}x: {}.", failing.join(", ")).ok();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sc(peer: &str, mode: &str, rmse: f64) -> PeerScore {
        PeerScore { scene: "s".into(), peer: peer.into(), mode: mode.into(), rmse, psnr: 0.0, max_err: 0.0 }
    }

    #[test]
    fn peer_dir_parses_name_and_folder_and_rejects_the_rest() {
        let p: PeerDir = "llvmpipe=target/peers/l".parse().unwrap();
        assert_eq!((p.name.as_str(), p.dir.as_path()), ("llvmpipe", Path::new("target/peers/l")));
        assert!("llvmpipe".parse::<PeerDir>().is_err());
        assert!("=dir".parse::<PeerDir>().is_err());
        assert!("a b=dir".parse::<PeerDir>().is_err());
        assert!("soft=".parse::<PeerDir>().is_err());
    }

    #[test]
    fn modes_are_judged_against_the_peers_scenes_md_names() {
        assert_eq!(judged_against("trilinear", false), Some(("llvmpipe", "trilinear")));
        assert_eq!(judged_against("mip_linear", false), Some(("llvmpipe", "mip_linear")));
        assert_eq!(judged_against("aniso8", false), Some(("softpipe", "aniso8")));
        assert_eq!(judged_against("ewa", false), Some(("softpipe", "aniso16")));
        assert_eq!(judged_against("trilinear_exact", false), None);
        // Edge scenes: msaa4 against llvmpipe's MSAA, not its plain trilinear.
        assert_eq!(judged_against("trilinear_msaa4", false), Some(("llvmpipe", "trilinear_msaa4")));
        assert_eq!(judged_against("trilinear_msaa16", false), None);
    }

    #[test]
    fn bump_scenes_are_judged_against_llvmpipe_in_every_mode() {
        for m in PEER_MODES {
            assert_eq!(judged_against(m, true), Some(("llvmpipe", m)), "{m}");
        }
        assert_eq!(judged_against("ewa", true), Some(("llvmpipe", "aniso16")));
        assert_eq!(judged_against("trilinear_exact", true), None);
        let scores = [sc("llvmpipe", "aniso16", 2.0), sc("softpipe", "aniso16", 4.0)];
        let v = verdicts(&[("aniso16", 2.1)], &scores, true);
        assert_eq!(v[0].judged, Some(("llvmpipe", "aniso16", 2.0)));
        assert_eq!(v[0].passes(), Some(true));
    }

    #[test]
    fn verdicts_use_the_judged_peer_not_the_other_one() {
        let scores = [sc("llvmpipe", "aniso16", 1.0), sc("softpipe", "aniso16", 4.0), sc("llvmpipe", "trilinear", 2.0)];
        let v = verdicts(&[("aniso16", 4.2), ("ewa", 5.0), ("trilinear", 2.0), ("mip_point", 3.0)], &scores, false);
        assert_eq!(v[0].ratio(), Some(1.05));
        assert_eq!(v[0].passes(), Some(true));
        assert_eq!(v[1].ratio(), Some(1.25));
        assert_eq!(v[1].passes(), Some(false));
        assert_eq!(v[2].ratio(), Some(1.0));
        assert_eq!(v[3].ratio(), None, "no mip_point image: not judged");
    }

    #[test]
    fn table_and_summary_show_failures() {
        let peers = ["llvmpipe=a".parse().unwrap(), "softpipe=b".parse().unwrap()];
        let scores = vec![sc("llvmpipe", "point", 10.0), sc("softpipe", "aniso16", 2.0)];
        let ours = [("point", 9.0), ("ewa", 3.0)];
        let t = table(&peers, &ours, &scores, false);
        assert!(t.contains("| point | 9.00 | 10.00 | - | llvmpipe point (10.00) | 0.90 | yes |"), "{t}");
        assert!(t.contains("| ewa | 3.00 | - | - | softpipe aniso16 (2.00) | 1.50 | **no** |"), "{t}");
        let all = vec![("s".to_string(), verdicts(&ours, &scores, false))];
        let s = summary(&all);
        assert!(s.starts_with("1 of 2 judged"), "{s}");
        assert!(s.contains("Above 1.1x: s ewa (1.50x)"), "{s}");
    }
}
