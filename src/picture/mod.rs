//! One drawing path for every picture with words in it (the analysis timeline, the search
//! plot, the player's heads-up text): a small vector scene written as SVG, so text stays
//! text in any script and a figure scales for a paper, and rasterised from that same SVG
//! with resvg when a PNG or a screen overlay is wanted. A fallback font travels inside the
//! binary (a subset of Noto Sans Mono CJK JP, SIL OFL 1.1, `fonts/OFL.txt`), so a dance
//! archive's Japanese names draw as Japanese on a machine with no fonts installed; system
//! fonts fill in whatever it lacks. The font is monospaced, which lets layout measure text
//! without shaping it: half-width characters take half an em, wide ones a whole em.

pub mod band;

use std::fmt::Write as _;
use std::path::Path;
use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use crate::output::{self, OutputError, RgbaImage};

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// The bundled font's family, named first in every text element.
pub const FAMILY: &str = "Noto Sans Mono CJK JP";
const FONT: &[u8] = include_bytes!("fonts/NotoSansMonoCJKjp-odori.otf");

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PictureError {
    #[error("the picture is empty ({width}×{height} pixels)")]
    Empty { width: u32, height: u32 },
    #[error("the picture's SVG could not be read back: {0}")]
    Svg(#[from] usvg::Error),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Where a text's x lies along it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// A picture being drawn: pixel coordinates, y down, painted in the order drawn.
///
/// ```
/// use odori::picture::{Anchor, Picture};
/// let mut p = Picture::new(200, 40, Some([255, 255, 255]));
/// p.text(4.0, 8.0, "郡上おどり", [0, 0, 0], 20.0, Anchor::Start);
/// assert!(p.to_svg().contains(">郡上おどり</text>")); // text stays text in the SVG
/// let png = p.raster()?; // and the same SVG rasterised
/// assert_eq!((png.width, png.height), (200, 40));
/// # Ok::<(), odori::picture::PictureError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Picture {
    width: u32,
    height: u32,
    body: String,
}

impl Picture {
    /// A `width × height` picture filled with `background` (or transparent).
    pub fn new(width: u32, height: u32, background: Option<Rgb>) -> Picture {
        let mut p = Picture {
            width,
            height,
            body: String::new(),
        };
        if let Some(bg) = background {
            p.rect(0.0, 0.0, width as f32, height as f32, bg);
        }
        p
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// A filled rectangle from (x0, y0) to (x1, y1); nothing when it has no area.
    pub fn rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, fill: Rgb) {
        let (w, h) = (x1 - x0, y1 - y0);
        if w > 0.0 && h > 0.0 {
            let _ = writeln!(
                self.body,
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
                num(x0),
                num(y0),
                num(w),
                num(h),
                hex(fill)
            );
        }
    }

    /// `s` in a line box `size` pixels high whose top is at `y`, anchored at `x`. Returns
    /// the x where the text ends (for [`Anchor::Start`]).
    pub fn text(&mut self, x: f32, y: f32, s: &str, fill: Rgb, size: f32, anchor: Anchor) -> f32 {
        if !s.is_empty() {
            let anchor_name = match anchor {
                Anchor::Start => "start",
                Anchor::Middle => "middle",
                Anchor::End => "end",
            };
            let _ = writeln!(
                self.body,
                r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{anchor_name}">{}</text>"#,
                num(x),
                num(y + 0.8 * size),
                num(size),
                hex(fill),
                escape(s)
            );
        }
        x + text_width(s, size)
    }

    /// The picture as an SVG document.
    pub fn to_svg(&self) -> String {
        format!(
            concat!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" "#,
                r#"viewBox="0 0 {w} {h}" xml:space="preserve" "#,
                r#"font-family="{family}, monospace">"#,
                "\n{body}</svg>\n"
            ),
            w = self.width,
            h = self.height,
            family = FAMILY,
            body = self.body
        )
    }

    /// The picture rasterised (straight, not premultiplied, alpha).
    pub fn raster(&self) -> Result<RgbaImage, PictureError> {
        let empty = PictureError::Empty {
            width: self.width,
            height: self.height,
        };
        let mut pixmap = tiny_skia::Pixmap::new(self.width, self.height).ok_or(empty)?;
        let options = usvg::Options {
            fontdb: fonts(),
            font_family: FAMILY.to_string(),
            ..Default::default()
        };
        let tree = usvg::Tree::from_str(&self.to_svg(), &options)?;
        resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
        let pixels = pixmap
            .pixels()
            .iter()
            .flat_map(|p| {
                let c = p.demultiply();
                [c.red(), c.green(), c.blue(), c.alpha()]
            })
            .collect();
        Ok(RgbaImage {
            width: self.width,
            height: self.height,
            pixels,
        })
    }

    /// Writes the picture to `path`: SVG when the name ends in `.svg`, PNG otherwise.
    /// Written to a temporary name and renamed, like every output.
    pub fn save(&self, path: &Path) -> Result<(), PictureError> {
        if is_svg(path) {
            output::write_atomic(path, self.to_svg().as_bytes())?;
        } else {
            output::write_png(path, &self.raster()?)?;
        }
        Ok(())
    }
}

/// Whether `path` names an SVG file (by its extension, in any case).
pub fn is_svg(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
}

/// How wide `s` draws at `size` pixels in the bundled monospaced font: half an em per
/// half-width character, a whole em per wide one (CJK, kana, full-width forms).
pub fn text_width(s: &str, size: f32) -> f32 {
    columns(s) as f32 * 0.5 * size
}

/// `s` in half-width columns: 2 for a wide character, 1 for any other.
pub fn columns(s: &str) -> usize {
    s.chars().map(|c| if is_wide(c) { 2 } else { 1 }).sum()
}

/// `s` cut to at most `max` columns, with `…` where it was cut; never inside a character.
pub fn shorten(s: &str, max: usize) -> String {
    if columns(s) <= max {
        return s.to_string();
    }
    let mut out = String::new();
    let mut used = 0;
    for c in s.chars() {
        let w = if is_wide(c) { 2 } else { 1 };
        if used + w + 1 > max {
            break;
        }
        out.push(c);
        used += w;
    }
    out.push('…');
    out
}

fn is_wide(c: char) -> bool {
    matches!(c as u32,
        0x1100..=0x115F | 0x2E80..=0x303E | 0x3041..=0x33FF | 0x3400..=0x4DBF
        | 0x4E00..=0x9FFF | 0xA000..=0xA4CF | 0xAC00..=0xD7A3 | 0xF900..=0xFAFF
        | 0xFE30..=0xFE4F | 0xFF00..=0xFF60 | 0xFFE0..=0xFFE6 | 0x20000..=0x3FFFD)
}

/// The fonts text is drawn with: the bundled one first, then the system's.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.load_system_fonts();
        db.set_monospace_family(FAMILY);
        db.set_sans_serif_family(FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// A coordinate to a hundredth of a pixel, without float noise (26.4, not 26.400002).
fn num(v: f32) -> f64 {
    (v as f64 * 100.0).round() / 100.0
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c if c.is_control() => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inked(img: &RgbaImage, x0: u32, y0: u32, x1: u32, y1: u32) -> usize {
        let mut n = 0;
        for y in y0..y1 {
            for x in x0..x1 {
                n += (img.pixel(x, y)[0] < 128) as usize;
            }
        }
        n
    }

    #[test]
    fn japanese_text_is_drawn_with_glyphs_not_boxes_or_question_marks() {
        // Each of three different kanji must ink its own em box, and differently: a
        // missing glyph would draw the same .notdef box (or nothing) for all three.
        let mut p = Picture::new(120, 40, Some([255, 255, 255]));
        p.text(4.0, 4.0, "盆踊り", [0, 0, 0], 32.0, Anchor::Start);
        let img = p.raster().unwrap();
        let cells: Vec<RgbaImage> = (0..3).map(|k| img.crop(4 + 32 * k, 4, 32, 32)).collect();
        for (k, c) in cells.iter().enumerate() {
            assert!(inked(c, 0, 0, 32, 32) > 40, "glyph {k} has no ink");
        }
        assert_ne!(cells[0], cells[1]);
        assert_ne!(cells[1], cells[2]);
        assert_eq!(text_width("盆踊り", 32.0), 96.0);
    }

    #[test]
    fn text_stays_text_in_the_svg_and_is_escaped() {
        let mut p = Picture::new(50, 20, None);
        p.text(0.0, 0.0, "a<b & 踊", [1, 2, 3], 10.0, Anchor::Start);
        let svg = p.to_svg();
        assert!(svg.contains(">a&lt;b &amp; 踊</text>"), "{svg}");
        assert!(svg.contains("fill=\"#010203\""));
    }

    #[test]
    fn shortening_counts_columns_and_never_cuts_a_character() {
        assert_eq!(shorten("abcdef", 6), "abcdef");
        assert_eq!(shorten("abcdefg", 6), "abcde…");
        assert_eq!(shorten("盆踊り大会", 6), "盆踊…");
        assert_eq!(columns("盆踊…"), 5);
    }

    #[test]
    fn an_empty_picture_is_an_error_not_a_panic() {
        assert!(matches!(
            Picture::new(0, 10, None).raster(),
            Err(PictureError::Empty { .. })
        ));
    }
}
