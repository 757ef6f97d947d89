//! Stereo video through ffmpeg: raw RGBA frames piped to an `ffmpeg` child that encodes
//! H.264 into Matroska or MP4, with the stereo layout written where players look for it —
//! Matroska's StereoMode (`stereo_mode` stream tag) and the H.264 frame-packing SEI
//! (x264's `frame-packing`), for both containers. The file is written under a temporary
//! name and renamed only when ffmpeg has finished cleanly, so an interrupted export never
//! leaves a truncated video under the name asked for.

use super::{OutputError, RgbaImage};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// How the two eyes sit in each video frame (or in time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stereo {
    Mono,
    /// Left eye on the left half.
    SideBySide,
    /// Left eye on the top half.
    TopBottom,
    /// Alternate frames, left first.
    FrameAlternate,
    /// Red–cyan in one picture.
    Anaglyph,
}

impl Stereo {
    /// The stereo signalling of a layout in a video file.
    pub fn of(layout: crate::stereo::Layout) -> Stereo {
        use crate::stereo::Layout;
        match layout {
            Layout::Sbs | Layout::SbsHalf => Stereo::SideBySide,
            Layout::Tb | Layout::TbHalf => Stereo::TopBottom,
            Layout::FrameSeq => Stereo::FrameAlternate,
            Layout::Anaglyph => Stereo::Anaglyph,
            // The gap of HDMI frame packing has no file signalling; it is for the cable.
            Layout::Mono | Layout::FramePacking => Stereo::Mono,
        }
    }

    /// Matroska StereoMode as ffmpeg names it.
    pub fn matroska(self) -> Option<&'static str> {
        match self {
            Stereo::Mono => None,
            Stereo::SideBySide => Some("left_right"),
            Stereo::TopBottom => Some("top_bottom"),
            Stereo::FrameAlternate => Some("block_lr"),
            Stereo::Anaglyph => Some("anaglyph_cyan_red"),
        }
    }

    /// H.264 frame-packing arrangement type (SEI), as x264 takes it.
    pub fn h264_frame_packing(self) -> Option<u8> {
        match self {
            Stereo::SideBySide => Some(3),
            Stereo::TopBottom => Some(4),
            Stereo::FrameAlternate => Some(5),
            Stereo::Mono | Stereo::Anaglyph => None,
        }
    }
}

/// A video container, by the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    Mkv,
    Mp4,
}

impl Container {
    pub fn from_path(path: &Path) -> Option<Container> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "mkv" => Some(Container::Mkv),
            "mp4" => Some(Container::Mp4),
            _ => None,
        }
    }
}

/// An ffmpeg process encoding the frames it is given.
pub struct VideoWriter {
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    temp: PathBuf,
    path: PathBuf,
    size: (u32, u32),
}

/// The name an export is written under until it is complete.
pub fn partial_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "video".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.odori-partial"))
}

impl VideoWriter {
    /// Starts ffmpeg for `width × height` frames at `fps`.
    pub fn start(
        path: &Path,
        width: u32,
        height: u32,
        fps: f64,
        stereo: Stereo,
    ) -> Result<VideoWriter, OutputError> {
        let container = Container::from_path(path).unwrap_or(Container::Mkv);
        let temp = partial_name(path);
        let mut cmd =
            Command::new(std::env::var_os("ODORI_FFMPEG").unwrap_or_else(|| "ffmpeg".into()));
        cmd.args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
        ])
        .args([
            "-s",
            &format!("{width}x{height}"),
            "-framerate",
            &format!("{fps}"),
            "-i",
            "-",
        ])
        // 4:2:0 needs even sides: an odd one gets one black line or column.
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .args([
            "-c:v", "libx264", "-preset", "veryfast", "-crf", "18", "-pix_fmt", "yuv420p",
        ]);
        if let Some(t) = stereo.h264_frame_packing() {
            cmd.args(["-x264-params", &format!("frame-packing={t}")]);
        }
        match container {
            Container::Mkv => {
                if let Some(m) = stereo.matroska() {
                    cmd.arg("-metadata:s:v:0").arg(format!("stereo_mode={m}"));
                }
                cmd.args(["-f", "matroska"]);
            }
            Container::Mp4 => {
                cmd.args(["-movflags", "+faststart", "-f", "mp4"]);
            }
        }
        cmd.arg(&temp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                OutputError::FfmpegMissing {
                    path: path.to_path_buf(),
                }
            } else {
                OutputError::Io {
                    path: path.to_path_buf(),
                    source: e,
                }
            }
        })?;
        let stdin = child.stdin.take();
        Ok(VideoWriter {
            child: Some(child),
            stdin,
            temp,
            path: path.to_path_buf(),
            size: (width, height),
        })
    }

    fn failed(&mut self) -> OutputError {
        self.stdin = None;
        let (status, stderr) = match self.child.take().map(|c| c.wait_with_output()) {
            Some(Ok(out)) => (
                out.status.to_string(),
                String::from_utf8_lossy(&out.stderr).trim().to_string(),
            ),
            Some(Err(e)) => ("not waited for".into(), e.to_string()),
            None => ("gone".into(), String::new()),
        };
        let _ = std::fs::remove_file(&self.temp);
        OutputError::Ffmpeg {
            path: self.path.clone(),
            status,
            stderr,
        }
    }

    /// Sends one frame (it must have the size given at the start).
    pub fn write(&mut self, image: &RgbaImage) -> Result<(), OutputError> {
        assert_eq!(
            (image.width, image.height),
            self.size,
            "frame size changed mid-video"
        );
        let Some(stdin) = self.stdin.as_mut() else {
            return Err(self.failed());
        };
        if stdin.write_all(&image.pixels).is_err() {
            return Err(self.failed());
        }
        Ok(())
    }

    /// Waits for ffmpeg and puts the file under its name.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        self.stdin = None;
        let out = self
            .child
            .take()
            .expect("running")
            .wait_with_output()
            .map_err(|source| OutputError::Io {
                path: self.path.clone(),
                source,
            })?;
        if !out.status.success() {
            let _ = std::fs::remove_file(&self.temp);
            return Err(OutputError::Ffmpeg {
                path: self.path.clone(),
                status: out.status.to_string(),
                stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
            });
        }
        std::fs::rename(&self.temp, &self.path).map_err(|source| OutputError::Io {
            path: self.path.clone(),
            source,
        })?;
        Ok(self.path.clone())
    }
}

impl Drop for VideoWriter {
    /// An unfinished export: stop ffmpeg and remove its partial file.
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            self.stdin = None;
            let _ = c.kill();
            let _ = c.wait();
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}
