//! Seconds, not frames: the same real capture at 30, 60 and 200 frames/s (resampled from its
//! own rate by interpolating the humanoid's poses) gives the same segments — boundaries
//! within one 30 Hz frame — and the same labels (two segments share a label at one rate
//! exactly when they do at the other) as at its own rate.

use odori::analysis::library::Library;
use odori::analysis::params::AnalysisParams;
use odori::humanoid::{Model, Motion};
use std::path::Path;

/// Per effector, (start time, label) of each segment.
fn segments(lib: &Library) -> Vec<Vec<(f64, String)>> {
    lib.effectors
        .values()
        .map(|ea| {
            ea.segments
                .iter()
                .map(|s| (s.span.start_s, s.label.clone()))
                .collect()
        })
        .collect()
}

#[test]
fn in_real_time_segments_and_labels_do_not_depend_on_the_frame_rate() {
    same_at_every_rate(AnalysisParams {
        tempo: false,
        ..AnalysisParams::default()
    });
}

#[test]
fn on_the_motions_own_clock_segments_and_labels_do_not_depend_on_the_frame_rate() {
    // The default. The clock ticks at 120 Hz whatever the capture's rate; ticking at the
    // capture's own rate, the pirouette at 30 frames/s kept 32 of 36 boundaries.
    let params = AnalysisParams::default();
    assert!(params.tempo);
    same_at_every_rate(params);
}

fn same_at_every_rate(params: AnalysisParams) {
    let model = Model::builtin().unwrap();
    for file in ["cmu_05_02_pirouette.bvh", "01_01.bvh", "test_mocapbank.bvh"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(file);
        let m = odori::pipeline::load_motion(&model, &path, None)
            .unwrap()
            .motion;
        let bytes = std::fs::read(&path).unwrap();
        let analyse =
            |m: &Motion| odori::analysis::analyze(&model, m, file, &bytes, params.clone()).unwrap();
        let base = segments(&analyse(&m));
        for rate in [30.0f32, 60.0, 200.0] {
            let other = segments(&analyse(&m.resampled(rate)));
            let (mut near, mut total, mut agree, mut pairs) = (0, 0, 0, 0);
            for (a, b) in base.iter().zip(&other) {
                let matched: Vec<Option<usize>> = a
                    .iter()
                    .map(|(t, _)| {
                        b.iter()
                            .position(|(u, _)| (u - t).abs() <= 1.0 / 30.0 + 1e-6)
                    })
                    .collect();
                near += matched.iter().flatten().count();
                total += a.len();
                for i in 0..a.len() {
                    for j in i + 1..a.len() {
                        if let (Some(x), Some(y)) = (matched[i], matched[j]) {
                            pairs += 1;
                            agree += ((a[i].1 == a[j].1) == (b[x].1 == b[y].1)) as usize;
                        }
                    }
                }
            }
            let (nb, la) = (near as f64 / total as f64, agree as f64 / pairs as f64);
            eprintln!("{file} at {rate} fps: boundaries within 1/30 s {near}/{total}, label pairs agreeing {agree}/{pairs}");
            assert!(
                nb >= 0.9,
                "{file} at {rate} fps: only {near}/{total} boundaries within 1/30 s"
            );
            assert!(
                la >= 0.95,
                "{file} at {rate} fps: label pairs agree {la:.3}"
            );
        }
    }
}
