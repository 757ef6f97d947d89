//! A theatre session file: the screen, the stereo settings, the display and a playlist,
//! so a show starts the same way every night. A mistake is reported with its line.

use odori::stereo::Layout;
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
    pub size: Option<String>,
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

/// A session, read and checked.
#[derive(Debug)]
pub struct Session {
    pub screen: Screen,
    pub eye_separation: Option<f32>,
    pub layout: Option<Layout>,
    pub swap_eyes: bool,
    pub sync_mark: bool,
    pub monitor: Option<toml::Value>,
    pub fullscreen: bool,
    pub exclusive: bool,
    pub size: Option<String>,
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
pub fn read(path: &Path) -> anyhow::Result<Session> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let f: SessionFile = toml::from_str(&text).map_err(|e| {
        let line = e.span().map(|s| line_of(&text, s.start));
        anyhow::anyhow!(
            "{}{}: {}",
            path.display(),
            line.map_or(String::new(), |l| format!(" line {l}")),
            e.message()
        )
    })?;
    let at = |span: std::ops::Range<usize>| {
        format!("{} line {}", path.display(), line_of(&text, span.start))
    };
    let layout = match &f.stereo.layout {
        Some(l) => Some(
            l.get_ref()
                .parse::<Layout>()
                .map_err(|e| anyhow::anyhow!("{}: {e}", at(l.span())))?,
        ),
        None => None,
    };
    let s = f.screen;
    if !(s.width > 0.0 && s.height > 0.0 && s.distance > 0.0) {
        anyhow::bail!(
            "{}: [screen] width, height and distance must be positive metres",
            path.display()
        );
    }
    if !(f.playlist.pause_s.is_finite() && f.playlist.pause_s >= 0.0) {
        anyhow::bail!(
            "{}: [playlist] pause_s must be zero or more seconds",
            path.display()
        );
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
            anyhow::bail!(
                "{}: playlist item {file:?}: no such file ({})",
                at(it.span()),
                p.display()
            );
        }
        if repeat == 0 {
            anyhow::bail!(
                "{}: playlist item {file:?}: repeat must be at least 1",
                at(it.span())
            );
        }
        items.push((p, repeat));
    }
    Ok(Session {
        screen: s,
        eye_separation: f.stereo.eye_separation,
        layout,
        swap_eyes: f.stereo.swap_eyes,
        sync_mark: f.stereo.sync_mark,
        monitor: f.display.monitor.map(|m| m.into_inner()),
        fullscreen: f.display.fullscreen,
        exclusive: f.display.exclusive,
        size: f.display.size,
        looping: f.playlist.looping,
        pause_s: f.playlist.pause_s,
        items,
        live_url: f.live.url,
        live_from: f.live.from,
        live_record: f.live.record.map(|r| dir.join(r)),
    })
}
