//! The key list the player shows and the README repeats; the heads-up images are drawn by
//! [`odori::picture::band`].

pub use odori::picture::band::{square, text_image, wrap};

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
