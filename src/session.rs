//! A theatre session file: the screen, the stereo settings, the display and a playlist,
//! so a show starts the same way every night, and a render or an export made for that
//! theatre sees the same screen. A mistake is reported with its file and line.

use crate::output::Size;
use crate::stereo::Layout;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SessionFile {
    #[serde(default)]
    pub screen: Screen,
    #[serde(default)]
    pub stereo: Stereo,
    #[serde(default)]
    pub display: Display,
    #[serde(default)]
    pub playlist: Playlist,
    #[serde(default)]
    pub live: Live,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields, default)]
pub struct Screen {
    pub width: f32,
    pub height: f32,
    pub distance: f32,
}

impl Default for Screen {
    fn default() -> Self {
        Screen {
            width: 3.2,
            height: 1.8,
            distance: 4.0,
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Stereo {
    pub eye_separation: Option<f32>,
    pub layout: Option<Spanned<String>>,
    #[serde(default)]
    pub swap_eyes: bool,
    #[serde(default)]
    pub sync_mark: bool,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Display {
    /// Index in the system's monitor list, or part of its name.
    pub monitor: Option<Spanned<toml::Value>>,
    #[serde(default)]
    pub fullscreen: bool,
    /// Fullscreen in the monitor's fastest video mode at its size.
    #[serde(default)]
    pub exclusive: bool,
    /// Window size when not fullscreen, "WxH".
    pub size: Option<Spanned<String>>,
}

/// `[live]`: drive the humanoid from a stream instead of the playlist.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Live {
    /// mvn://HOST:PORT or vmc://HOST:PORT.
    pub url: Option<String>,
    /// Take datagrams from this host only.
    pub from: Option<String>,
    /// Record the performance to this .bvh (relative to the session file).
    pub record: Option<String>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Playlist {
    /// Start again after the last item.
    #[serde(default, rename = "loop")]
    pub looping: bool,
    /// Seconds of stillness between items.
    #[serde(default)]
    pub pause_s: f64,
    #[serde(default)]
    pub items: Vec<Spanned<Item>>,
}

#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
pub enum Item {
    File(String),
    Detailed {
        file: String,
        /// Times to play it before the next item.
        #[serde(default = "one")]
        repeat: u32,
    },
}

fn one() -> u32 {
    1
}

/// What can be wrong with a session file; each names the file, and the line where the
/// mistake has one.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}{}: {message}", path.display(), line.map_or(String::new(), |l| format!(" line {l}")))]
    Toml {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    #[error("{}: [screen] width, height and distance must be positive metres", path.display())]
    Screen { path: PathBuf },
    #[error("{}: [playlist] pause_s must be zero or more seconds", path.display())]
    Pause { path: PathBuf },
    #[error("{} line {line}: {what}", path.display())]
    Value {
        path: PathBuf,
        line: usize,
        what: String,
    },
}

/// The monitor a show goes fullscreen on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Monitor {
    /// Its index in the system's monitor list.
    Index(usize),
    /// Part of its name ("HDMI").
    Name(String),
}

impl std::fmt::Display for Monitor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Monitor::Index(i) => write!(f, "{i}"),
            Monitor::Name(n) => f.write_str(n),
        }
    }
}

/// A session, read and checked.
#[derive(Debug)]
pub struct Session {
    pub screen: Screen,
    pub eye_separation: Option<f32>,
    pub layout: Option<Layout>,
    pub swap_eyes: bool,
    pub sync_mark: bool,
    pub monitor: Option<Monitor>,
    pub fullscreen: bool,
    pub exclusive: bool,
    pub size: Option<Size>,
    pub looping: bool,
    pub pause_s: f64,
    pub items: Vec<(PathBuf, u32)>,
    pub live_url: Option<String>,
    pub live_from: Option<String>,
    pub live_record: Option<PathBuf>,
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Reads a session file; paths in the playlist are relative to the file.
pub fn read(path: &Path) -> Result<Session, SessionError> {
    let text = std::fs::read_to_string(path).map_err(|source| SessionError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let f: SessionFile = toml::from_str(&text).map_err(|e| SessionError::Toml {
        path: path.to_path_buf(),
        line: e.span().map(|s| line_of(&text, s.start)),
        message: e.message().to_string(),
    })?;
    let wrong = |span: std::ops::Range<usize>, what: String| SessionError::Value {
        path: path.to_path_buf(),
        line: line_of(&text, span.start),
        what,
    };
    let layout = match &f.stereo.layout {
        Some(l) => Some(
            l.get_ref()
                .parse::<Layout>()
                .map_err(|e| wrong(l.span(), e.to_string()))?,
        ),
        None => None,
    };
    let size = match &f.display.size {
        Some(v) => Some(
            v.get_ref()
                .parse::<Size>()
                .map_err(|e| wrong(v.span(), format!("[display] size: {e}")))?,
        ),
        None => None,
    };
    let monitor = match &f.display.monitor {
        None => None,
        Some(m) => Some(match m.get_ref() {
            toml::Value::Integer(i) if *i >= 0 => Monitor::Index(*i as usize),
            toml::Value::String(s) => Monitor::Name(s.clone()),
            other => {
                let what =
                    format!("[display] monitor = {other}: an index (0, 1, …) or part of a name");
                return Err(wrong(m.span(), what));
            }
        }),
    };
    let s = f.screen;
    if !(s.width > 0.0 && s.height > 0.0 && s.distance > 0.0) {
        return Err(SessionError::Screen {
            path: path.to_path_buf(),
        });
    }
    if !(f.playlist.pause_s.is_finite() && f.playlist.pause_s >= 0.0) {
        return Err(SessionError::Pause {
            path: path.to_path_buf(),
        });
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut items = Vec::new();
    for it in &f.playlist.items {
        let (file, repeat) = match it.get_ref() {
            Item::File(f) => (f.clone(), 1),
            Item::Detailed { file, repeat } => (file.clone(), *repeat),
        };
        let p = dir.join(&file);
        if !p.is_file() {
            let what = format!("playlist item {file:?}: no such file ({})", p.display());
            return Err(wrong(it.span(), what));
        }
        if repeat == 0 {
            let what = format!("playlist item {file:?}: repeat must be at least 1");
            return Err(wrong(it.span(), what));
        }
        items.push((p, repeat));
    }
    Ok(Session {
        screen: s,
        eye_separation: f.stereo.eye_separation,
        layout,
        swap_eyes: f.stereo.swap_eyes,
        sync_mark: f.stereo.sync_mark,
        monitor,
        fullscreen: f.display.fullscreen,
        exclusive: f.display.exclusive,
        size,
        looping: f.playlist.looping,
        pause_s: f.playlist.pause_s,
        items,
        live_url: f.live.url,
        live_from: f.live.from,
        live_record: f.live.record.map(|r| dir.join(r)),
    })
}
