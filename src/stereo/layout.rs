use super::{Eye, StereoError};
use std::str::FromStr;

/// How the two eyes' images are packed into output images (`--layout`). The names are the
/// variants' in kebab case (`sbs-half`, `frame-packing`), through [`clap::ValueEnum`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum, strum::IntoStaticStr)]
#[strum(serialize_all = "kebab-case")]
pub enum Layout {
    /// One image from between the eyes.
    Mono,
    /// Left eye on the left, right on the right, each full size (2W × H).
    Sbs,
    /// Side by side squeezed into W × H (each eye W/2 wide).
    SbsHalf,
    /// Left eye on top (W × 2H).
    Tb,
    /// Top-bottom squeezed into W × H.
    TbHalf,
    /// One eye per image, alternating L, R, L, … (two images per motion frame).
    FrameSeq,
    /// Red (left) / cyan (right) in one image.
    Anaglyph,
    /// HDMI 1.4a frame packing: left eye on top, then a blank gap of H/24 lines (45 for
    /// 1080p, 30 for 720p), then the right eye: 1920 × 2205 for 1080p eyes.
    FramePacking,
}

/// The blank lines between the eyes in HDMI frame packing for eyes `h` lines high.
pub fn frame_packing_gap(h: u32) -> u32 {
    (h as f64 * 45.0 / 1080.0).round() as u32
}

impl FromStr for Layout {
    type Err = StereoError;
    /// The names `--layout` takes (`sbs`, `frame-seq`…), as in a session file.
    fn from_str(s: &str) -> Result<Layout, StereoError> {
        <Layout as clap::ValueEnum>::from_str(s, false)
            .map_err(|_| StereoError::UnknownLayout(s.to_string()))
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A rectangle of an output image, in pixels from its top-left corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Viewport {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// One eye drawn into one rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct View {
    pub eye: Eye,
    pub viewport: Viewport,
}

/// What one output image holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImagePlan {
    pub width: u32,
    pub height: u32,
    pub views: Vec<View>,
    /// The two views are combined red/cyan into one image of `width × height`; the views'
    /// viewports then refer to a scratch image twice as wide.
    pub anaglyph: bool,
}

impl Layout {
    /// The name `--layout` and a session file take.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// Every layout's name, for messages.
    pub fn names() -> String {
        let all: Vec<&str> = <Layout as clap::ValueEnum>::value_variants()
            .iter()
            .map(|l| l.name())
            .collect();
        all.join(", ")
    }

    /// Output images per motion frame.
    pub fn images_per_frame(self) -> usize {
        if self == Layout::FrameSeq {
            2
        } else {
            1
        }
    }

    /// Size of each output image for an eye image of `w × h`.
    pub fn output_size(self, w: u32, h: u32) -> (u32, u32) {
        match self {
            Layout::Sbs => (2 * w, h),
            Layout::Tb => (w, 2 * h),
            _ => (w, h),
        }
    }

    /// The plans that fill a whole `w × h` window surface: per eye the largest image that
    /// fits the layout (frame-seq returns both eyes' plans), each plan sized to the surface.
    pub fn plan_surface(self, w: u32, h: u32, swap: bool) -> Result<Vec<ImagePlan>, StereoError> {
        let (ew, eh) = match self {
            Layout::Sbs => (w / 2, h),
            Layout::Tb => (w, h / 2),
            Layout::FramePacking => {
                // Largest eye height with 2·e + gap(e) ≤ h.
                let mut e = (h as f64 * 1080.0 / 2205.0).floor() as u32;
                while e > 1 && 2 * e + frame_packing_gap(e) > h {
                    e -= 1;
                }
                (w, e.max(1))
            }
            _ => (w, h),
        };
        let mut plans = self.plan(ew.max(1), eh.max(1), swap)?;
        for p in &mut plans {
            p.width = w;
            p.height = h;
        }
        Ok(plans)
    }

    /// The output images for one motion frame, in output order. With `swap`, every left
    /// view shows the right eye and vice versa.
    pub fn plan(self, w: u32, h: u32, swap: bool) -> Result<Vec<ImagePlan>, StereoError> {
        let min = match self {
            Layout::SbsHalf => (2, 1),
            Layout::TbHalf => (1, 2),
            _ => (1, 1),
        };
        if w < min.0 || h < min.1 || w > 16384 || h > 16384 {
            return Err(StereoError::BadSize {
                width: w,
                height: h,
                why: "each side must be 1..=16384 pixels (2 for a squeezed side)",
            });
        }
        let (l, r) = if swap {
            (Eye::Right, Eye::Left)
        } else {
            (Eye::Left, Eye::Right)
        };
        let vp = |x, y, width, height| Viewport {
            x,
            y,
            width,
            height,
        };
        let one = |eye, v: Viewport| ImagePlan {
            width: v.width + v.x,
            height: v.height + v.y,
            views: vec![View { eye, viewport: v }],
            anaglyph: false,
        };
        let pair = |width, height, a: Viewport, b: Viewport, anaglyph| ImagePlan {
            width,
            height,
            views: vec![
                View {
                    eye: l,
                    viewport: a,
                },
                View {
                    eye: r,
                    viewport: b,
                },
            ],
            anaglyph,
        };
        Ok(match self {
            Layout::Mono => vec![one(Eye::Centre, vp(0, 0, w, h))],
            Layout::Sbs => vec![pair(2 * w, h, vp(0, 0, w, h), vp(w, 0, w, h), false)],
            Layout::SbsHalf => {
                let a = w / 2;
                vec![pair(w, h, vp(0, 0, a, h), vp(a, 0, w - a, h), false)]
            }
            Layout::Tb => vec![pair(w, 2 * h, vp(0, 0, w, h), vp(0, h, w, h), false)],
            Layout::TbHalf => {
                let a = h / 2;
                vec![pair(w, h, vp(0, 0, w, a), vp(0, a, w, h - a), false)]
            }
            Layout::FrameSeq => vec![one(l, vp(0, 0, w, h)), one(r, vp(0, 0, w, h))],
            Layout::Anaglyph => vec![pair(w, h, vp(0, 0, w, h), vp(w, 0, w, h), true)],
            Layout::FramePacking => {
                let gap = frame_packing_gap(h);
                vec![pair(
                    w,
                    2 * h + gap,
                    vp(0, 0, w, h),
                    vp(0, h + gap, w, h),
                    false,
                )]
            }
        })
    }
}
