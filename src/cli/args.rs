//! Argument groups the commands share: the motion they read (with its landmark mapping),
//! and the theatre every command that renders is made for, so a PNG, a video and the
//! theatre window see the same screen with the same flags and the same session file.

use anyhow::Context;
use odori::session::{self, Session};
use odori::stereo::{Layout, StereoRig};
use std::path::PathBuf;

/// The motion a command reads.
#[derive(clap::Args, Debug, Clone)]
pub struct MotionIn {
    /// A capture (BVH, C3D, marker CSV, glTF) or a humanoid motion (odori's BVH or CSV).
    pub motion: PathBuf,
    /// TOML file mapping the capture's joints or markers to body landmarks (see README).
    #[arg(long)]
    pub mapping: Option<PathBuf>,
}

impl MotionIn {
    /// The motion read and retargeted.
    pub fn load(&self, model: &odori::humanoid::Model) -> anyhow::Result<odori::pipeline::Loaded> {
        super::load(model, &self.motion, self.mapping.as_deref())
    }
}

/// A motion to show, or the built-in dance.
#[derive(clap::Args, Debug, Clone)]
pub struct MotionOrDance {
    /// A capture (BVH, C3D, marker CSV, glTF) or a humanoid motion; without one, the
    /// built-in dance (CMU 05_02, a pirouette).
    pub motion: Option<PathBuf>,
    /// TOML file mapping the capture's joints or markers to body landmarks (see README).
    #[arg(long)]
    pub mapping: Option<PathBuf>,
}

impl MotionOrDance {
    /// The motion read and retargeted, or the built-in dance.
    pub fn load(&self, model: &odori::humanoid::Model) -> anyhow::Result<odori::humanoid::Motion> {
        Ok(match &self.motion {
            Some(p) => super::load(model, p, self.mapping.as_deref())?.motion,
            None => odori::pipeline::default_dance(model)?,
        })
    }
}

/// The theatre: screen geometry, eyes, layout and the session file that can hold them.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct StereoArgs {
    /// A theatre session file (TOML): its [screen] and [stereo] settings apply here too;
    /// a flag given on the command line wins over the file.
    #[arg(long)]
    pub session: Option<PathBuf>,
    /// Stereo layout: mono, sbs, sbs-half, tb, tb-half, frame-seq, anaglyph, frame-packing
    /// (default: the session's, else sbs; frame-seq for play).
    #[arg(long)]
    pub layout: Option<Layout>,
    /// Physical width of the projection screen, metres (default 3.2).
    #[arg(long, allow_negative_numbers = true)]
    pub screen_width: Option<f32>,
    /// Physical height of the projection screen, metres (default 1.8).
    #[arg(long, allow_negative_numbers = true)]
    pub screen_height: Option<f32>,
    /// Distance from the viewer's eyes to the screen, metres (default 4.0).
    #[arg(long, allow_negative_numbers = true)]
    pub screen_distance: Option<f32>,
    /// Separation of the two eye cameras, metres (default 0.065).
    #[arg(long, allow_negative_numbers = true)]
    pub eye_sep: Option<f32>,
    /// Show each eye the other's image (for a projector or glasses that are the wrong
    /// way round).
    #[arg(long)]
    pub swap_eyes: bool,
}

impl StereoArgs {
    /// The session file, read, when one was given.
    pub fn session(&self) -> anyhow::Result<Option<Session>> {
        self.session
            .as_deref()
            .map(session::read)
            .transpose()
            .context("--session")
    }

    /// The rig: each value from its flag, else the session, else the default.
    pub fn rig(&self, s: Option<&Session>) -> anyhow::Result<StereoRig> {
        let d = StereoRig::default();
        let screen = s.map(|s| s.screen);
        StereoRig {
            screen_width: self
                .screen_width
                .or(screen.map(|s| s.width))
                .unwrap_or(d.screen_width),
            screen_height: self
                .screen_height
                .or(screen.map(|s| s.height))
                .unwrap_or(d.screen_height),
            viewer_distance: self
                .screen_distance
                .or(screen.map(|s| s.distance))
                .unwrap_or(d.viewer_distance),
            eye_separation: self
                .eye_sep
                .or(s.and_then(|s| s.eye_separation))
                .unwrap_or(d.eye_separation),
            ..d
        }
        .check()
        .map_err(super::rig_error)
    }

    /// The layout: the flag, else the session's, else `default`.
    pub fn layout(&self, s: Option<&Session>, default: Layout) -> Layout {
        self.layout.or(s.and_then(|s| s.layout)).unwrap_or(default)
    }

    /// Whether the eyes are swapped (by the flag or the session).
    pub fn swap(&self, s: Option<&Session>) -> bool {
        self.swap_eyes || s.is_some_and(|s| s.swap_eyes)
    }
}

/// `--belt`: a treadmill's belt, found in the motion or given as its surface velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Belt {
    Auto,
    Velocity(glam::Vec2),
}

impl std::str::FromStr for Belt {
    type Err = String;
    fn from_str(s: &str) -> Result<Belt, String> {
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Belt::Auto);
        }
        let v: Vec<f32> = s
            .split(',')
            .map(|x| x.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("{s:?}: give auto, or the belt's velocity VX,VY in m/s"))?;
        match v[..] {
            [x, y] if x.is_finite() && y.is_finite() => Ok(Belt::Velocity(glam::Vec2::new(x, y))),
            _ => Err(format!(
                "{s:?}: give auto, or the belt's velocity VX,VY in m/s"
            )),
        }
    }
}

impl Belt {
    /// The motion carried off the belt (printed), or as it was where no belt is found.
    pub fn apply(
        belt: Option<Belt>,
        model: &odori::humanoid::Model,
        motion: odori::humanoid::Motion,
    ) -> anyhow::Result<odori::humanoid::Motion> {
        use odori::synthesis::belt::{belt_velocity, off_the_belt};
        let v = match belt {
            None => {
                // A floor that moves under the standing feet is a treadmill's: played on a
                // floor that stands, its feet slide back at walking speed.
                if let Some(v) = belt_velocity(model, &motion)? {
                    eprintln!(
                        "odori: the standing feet move at {:.2} m/s, as on a treadmill; `--belt auto` plays the walk off its belt, on a floor that stands",
                        v.length()
                    );
                }
                return Ok(motion);
            }
            Some(Belt::Velocity(v)) => Some(v),
            Some(Belt::Auto) => belt_velocity(model, &motion)?,
        };
        Ok(match v {
            Some(v) => {
                eprintln!(
                    "odori: off the treadmill: the belt moves at ({:+.3}, {:+.3}) m/s ({:.3} m/s); the walk is carried along it",
                    v.x,
                    v.y,
                    v.length()
                );
                off_the_belt(&motion, v)
            }
            None => {
                eprintln!("odori: --belt auto: the standing feet do not move; no belt, the motion is unchanged");
                motion
            }
        })
    }
}
