//! `export`: exported images per second (render, read back, hand to ffmpeg,
//! encode — overlapped) against the encode-only bound, ffmpeg encoding the same number of
//! ready images from memory, in the same run.

use odori::output::video::{Stereo, VideoWriter};
use odori::stereo::Layout;
use std::time::Instant;

pub fn run(frames: usize, sizes: &[odori::output::Size]) -> anyhow::Result<()> {
    let mut stage = super::Stage::new()?;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-export");
    std::fs::create_dir_all(&dir)?;
    println!("adapter: {}; {frames} side-by-side images per size, H.264 (x264 veryfast, crf 18) in Matroska", stage.gpu.ctx.adapter_name());
    println!("| eye size | export images/s | encode-only images/s | export / encode-only |");
    println!("|---|---|---|---|");
    for &odori::output::Size(w, h) in sizes {
        let plan = Layout::Sbs.plan(w, h, false)?.remove(0);
        let out = dir.join(format!("export-{w}x{h}.mkv"));
        // Export: render and encode overlapped, as `odori export` does.
        let t0 = Instant::now();
        let (tx, rx) = std::sync::mpsc::sync_channel::<odori::output::RgbaImage>(4);
        let mut v = VideoWriter::start(&out, plan.width, plan.height, 30.0, Stereo::SideBySide)?;
        let writer = std::thread::spawn(move || -> anyhow::Result<()> {
            for img in rx {
                v.write(&img)?;
            }
            v.finish()?;
            Ok(())
        });
        let mut kept = Vec::with_capacity(frames);
        for i in 0..frames {
            let scene = stage.scene(i)?;
            let img = stage.gpu.render(&plan, &scene, &stage.rig)?;
            kept.push(img.clone());
            if tx.send(img).is_err() {
                break;
            }
        }
        drop(tx);
        writer
            .join()
            .map_err(|_| anyhow::anyhow!("writer panicked"))??;
        let export = frames as f64 / t0.elapsed().as_secs_f64();
        // Encode only: the same images, already in memory.
        let t1 = Instant::now();
        let mut v = VideoWriter::start(
            &dir.join(format!("encode-{w}x{h}.mkv")),
            plan.width,
            plan.height,
            30.0,
            Stereo::SideBySide,
        )?;
        for img in &kept {
            v.write(img)?;
        }
        v.finish()?;
        let encode = frames as f64 / t1.elapsed().as_secs_f64();
        println!(
            "| {w}×{h} | {export:.1} | {encode:.1} | {:.2} |",
            export / encode
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
