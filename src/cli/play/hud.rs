//! The heads-up line and the key list, drawn with the 8×8 bitmap font into small images the
//! window copies over the picture.

use odori::output::RgbaImage;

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

/// Lines of text on a dark band, `scale` × 8 px high each.
pub fn text_image(lines: &[String], max_width: u32, scale: u32) -> RgbaImage {
    let chars = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    let w = (chars * 8 * scale + 12).clamp(1, max_width.max(1));
    let h = lines.len() as u32 * (8 * scale + 4) + 8;
    let mut pixels = Vec::with_capacity((w * h * 4) as usize);
    for _ in 0..w * h {
        pixels.extend_from_slice(&[10, 10, 14, 255]);
    }
    let mut img = RgbaImage {
        width: w,
        height: h,
        pixels,
    };
    use font8x8::UnicodeFonts;
    for (row, line) in lines.iter().enumerate() {
        let y0 = 4 + row as u32 * (8 * scale + 4);
        for (k, ch) in line.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (gy, bits) in glyph.iter().enumerate() {
                for gx in 0..8u32 {
                    if bits & (1 << gx) == 0 {
                        continue;
                    }
                    for sy in 0..scale {
                        for sx in 0..scale {
                            let (x, y) = (
                                6 + (k as u32 * 8 + gx) * scale + sx,
                                y0 + gy as u32 * scale + sy,
                            );
                            if x < w && y < h {
                                let i = 4 * (y * w + x) as usize;
                                img.pixels[i..i + 3].copy_from_slice(&[235, 235, 225]);
                            }
                        }
                    }
                }
            }
        }
    }
    img
}

/// `text` broken at spaces into lines of at most `width` characters (a word longer than a
/// line is cut), so the whole heads-up line fits one eye's image.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line");
        let n = last.chars().count();
        if n > 0 && n + 1 + word.chars().count() > width {
            lines.push(word.chars().take(width).collect());
        } else {
            if n > 0 {
                last.push(' ');
            }
            last.extend(word.chars().take(width));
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
