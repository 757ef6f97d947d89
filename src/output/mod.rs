//! Writing images where the user asked, never leaving a half-written file under its final
//! name: each file is written to a temporary name beside it and renamed into place.

pub mod video;

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: PNG encoding failed: {why}")]
    Encode { path: PathBuf, why: String },
    #[error("{}: video export needs ffmpeg, which was not found on PATH (Debian/Ubuntu: `sudo apt-get install ffmpeg`), or export to a PNG folder instead", path.display())]
    FfmpegMissing { path: PathBuf },
    #[error("{}: ffmpeg failed ({status}): {stderr}", path.display())]
    Ffmpeg {
        path: PathBuf,
        status: String,
        stderr: String,
    },
}

/// An image size `WxH` in pixels, as the commands and a session file write it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Size, String> {
        let (w, h) = s
            .split_once(['x', 'X'])
            .ok_or(format!("{s:?}: expected WxH, e.g. 960x540"))?;
        let p = |v: &str| {
            v.trim()
                .parse::<u32>()
                .map_err(|e| format!("{s:?}: {v:?}: {e}"))
        };
        Ok(Size(p(w)?, p(h)?))
    }
}

/// A tightly packed 8-bit RGBA image (sRGB-encoded), rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbaImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl RgbaImage {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [
            self.pixels[i],
            self.pixels[i + 1],
            self.pixels[i + 2],
            self.pixels[i + 3],
        ]
    }

    /// The sub-image `w × h` at (`x`, `y`).
    pub fn crop(&self, x: u32, y: u32, w: u32, h: u32) -> RgbaImage {
        let mut pixels = Vec::with_capacity(4 * (w * h) as usize);
        for row in y..y + h {
            let start = 4 * (row as usize * self.width as usize + x as usize);
            pixels.extend_from_slice(&self.pixels[start..start + 4 * w as usize]);
        }
        RgbaImage {
            width: w,
            height: h,
            pixels,
        }
    }
}

/// Name of the `i`-th image of a sequence folder.
pub fn sequence_name(i: usize) -> String {
    format!("{i:06}.png")
}

/// Writes `image` as an 8-bit sRGB RGBA PNG at `path`, atomically.
pub fn write_png(path: &Path, image: &RgbaImage) -> Result<(), OutputError> {
    let mut bytes = Vec::new();
    let enc = image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Adaptive,
    );
    image::ImageEncoder::write_image(
        enc,
        &image.pixels,
        image.width,
        image.height,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|e| OutputError::Encode {
        path: path.to_path_buf(),
        why: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Writes bytes to a temporary file next to `path`, then renames it over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads a PNG into an 8-bit RGBA image.
pub fn read_png(path: &Path) -> Result<RgbaImage, OutputError> {
    let img = image::open(path)
        .map_err(|e| OutputError::Encode {
            path: path.to_path_buf(),
            why: e.to_string(),
        })?
        .to_rgba8();
    Ok(RgbaImage {
        width: img.width(),
        height: img.height(),
        pixels: img.into_raw(),
    })
}
