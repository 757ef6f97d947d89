//! The heads-up line and the key list, drawn into small images the window copies over the
//! picture.

use odori::output::RgbaImage;
use odori::picture::{self, Anchor, Picture};

/// Every key the player takes, as `?` and the README list them.
pub const KEYS: [(&str, &str); 16] = [
    ("Space", "play / pause"),
    ("Left / Right", "seek 1 s back / forward (Shift: 10 s)"),
    (", / .", "one frame back / forward"),
    ("Home", "back to the start of the motion"),
    ("[ / ]", "slower / faster (0.1x to 4x)"),
    ("L", "loop the current motion on / off"),
    ("S", "swap the eyes"),
    ("- / =", "eye separation 5 mm less / more"),
    ("Tab", "next layout (Shift+Tab: previous)"),
    ("N / P", "next / previous motion of the playlist"),
    ("H", "hide / show the heads-up line"),
    ("M", "sync mark on / off (white square on left-eye frames)"),
    ("F", "fullscreen on / off"),
    ("0", "reset speed and eye separation"),
    ("?", "show / hide this list"),
    ("Esc / Q", "quit"),
];

/// Lines of text on a dark band, `16 × scale` px high each (a half-width character is
/// `8 × scale` px wide), drawn through [`Picture`] like every other text.
pub fn text_image(lines: &[String], max_width: u32, scale: u32) -> RgbaImage {
    let size = 16.0 * scale as f32;
    let cols = lines.iter().map(|l| picture::columns(l)).max().unwrap_or(0) as u32;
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
    let cut = |word: &str| picture::shorten(word, width);
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line");
        let n = picture::columns(last);
        if n > 0 && n + 1 + picture::columns(word) > width {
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
