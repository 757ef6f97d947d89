//! `--record FILE.bvh`: the live performance as it arrives, on the humanoid's own skeleton
//! (what `odori archive add` takes). Each frame is one line written whole and flushed, so a
//! killed player leaves a readable file of whole frames; the header's frame count is a
//! fixed-width field rewritten every second and at the end (a file cut short says fewer
//! frames than it holds, which the BVH reader reports as a warning, the rows winning).

use crate::humanoid::export::to_skeleton_clip;
use crate::humanoid::{Model, Motion, Pose};
use crate::mocap::bvh;
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

const COUNT_WIDTH: usize = 10;

/// Writes a humanoid BVH frame by frame.
pub struct Recorder {
    model: Model,
    file: File,
    path: PathBuf,
    count_at: u64,
    frames: u64,
    frame_rate: f32,
    last_count_write: Instant,
}

impl Recorder {
    /// Creates `path` (a `.bvh`) for a stream of about `frame_rate` frames per second.
    pub fn create(model: &Model, path: &Path, frame_rate: f32) -> std::io::Result<Recorder> {
        let empty = Motion {
            name: "live".into(),
            frame_rate,
            frames: Vec::new(),
        };
        let header = bvh::write(&to_skeleton_clip(model, &empty));
        let marker = "Frames: 0\n";
        let at = header
            .find(marker)
            .ok_or_else(|| std::io::Error::other("BVH header without a frame count"))?;
        let header = header.replacen(
            marker,
            &format!("Frames: {:0width$}\n", 0, width = COUNT_WIDTH),
            1,
        );
        let mut file = File::create(path)?;
        file.write_all(header.as_bytes())?;
        file.flush()?;
        Ok(Recorder {
            model: model.clone(),
            file,
            path: path.to_path_buf(),
            count_at: (at + "Frames: ".len()) as u64,
            frames: 0,
            frame_rate,
            last_count_write: Instant::now(),
        })
    }

    /// Appends one frame (one whole line, flushed).
    pub fn push(&mut self, pose: &Pose) -> std::io::Result<()> {
        let one = Motion {
            name: "live".into(),
            frame_rate: self.frame_rate,
            frames: vec![pose.clone()],
        };
        let clip = to_skeleton_clip(&self.model, &one);
        let row = clip
            .frames
            .first()
            .ok_or_else(|| std::io::Error::other("no frame"))?;
        let mut line: String = row
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(" ");
        line.push('\n');
        self.file.write_all(line.as_bytes())?;
        self.file.flush()?;
        self.frames += 1;
        if self.last_count_write.elapsed().as_secs_f64() >= 1.0 {
            self.write_count()?;
        }
        Ok(())
    }

    fn write_count(&mut self) -> std::io::Result<()> {
        self.file.seek(SeekFrom::Start(self.count_at))?;
        write!(self.file, "{:0width$}", self.frames, width = COUNT_WIDTH)?;
        self.file.seek(SeekFrom::End(0))?;
        self.file.flush()?;
        self.last_count_write = Instant::now();
        Ok(())
    }

    /// Writes the final frame count.
    pub fn finish(&mut self) -> std::io::Result<()> {
        self.write_count()?;
        self.file.sync_all()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}
