//! Text on a dark band for the theatre window's heads-up line and key list, wrapped to
//! fit one eye's image, and the solid square of the sync mark: small images the window
//! copies over the picture, drawn through the same [`Picture`] as every other text.

use super::{columns, shorten, Anchor, Picture};
use crate::output::RgbaImage;

/// Lines of text on a dark band, `16 × scale` px high each (a half-width character is
/// `8 × scale` px wide), drawn through [`Picture`] like every other text.
pub fn text_image(lines: &[String], max_width: u32, scale: u32) -> RgbaImage {
    let size = 16.0 * scale as f32;
    let cols = lines.iter().map(|l| columns(l)).max().unwrap_or(0) as u32;
    let w = (cols * 8 * scale + 12).clamp(1, max_width.max(1));
    let line = 16 * scale + 4;
    let h = lines.len() as u32 * line + 8;
    let mut p = Picture::new(w, h, Some([10, 10, 14]));
    for (row, text) in lines.iter().enumerate() {
        let y = (4 + row as u32 * line) as f32;
        p.text(6.0, y, text, [235, 235, 225], size, Anchor::Start);
    }
    p.raster().unwrap_or_else(|e| {
        log::warn!("heads-up text not drawn: {e}");
        square(1, false)
    })
}

/// `text` broken at spaces into lines of at most `width` columns (a wide character takes
/// two; a word longer than a line is cut), so the whole heads-up line fits one eye's image.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let cut = |word: &str| shorten(word, width);
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line");
        let n = columns(last);
        if n > 0 && n + 1 + columns(word) > width {
            lines.push(cut(word));
        } else {
            if n > 0 {
                last.push(' ');
            }
            last.push_str(&cut(word));
        }
    }
    lines
}

/// A solid square (the sync mark).
pub fn square(side: u32, white: bool) -> RgbaImage {
    let v = if white { 255 } else { 0 };
    RgbaImage {
        width: side,
        height: side,
        pixels: [v, v, v, 255].repeat((side * side) as usize),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_heads_up_line_wraps_by_columns_and_every_line_fits_the_band() {
        // 20 columns: wide characters count two, so ten kanji fill a line.
        let lines = wrap("盆踊り 郡上おどり 0.00/22.93 s frame 0 dropped 29", 20);
        assert!(lines.iter().all(|l| columns(l) <= 20), "{lines:?}");
        assert_eq!(lines[0], "盆踊り 郡上おどり");
        let img = text_image(&lines, 8 * 20 + 12, 1);
        assert_eq!(img.width, 8 * 20 + 12);
        assert_eq!(img.height, lines.len() as u32 * 20 + 8);
    }
}
