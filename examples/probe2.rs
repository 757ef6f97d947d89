use odori::humanoid::{retarget::retarget, Model};
use odori::mocap::{self, mapping, Capture};
fn main() {
    let model = Model::builtin().unwrap();
    for f in ["bvh/01_01.bvh", "bvh/cmu_05_02_pirouette.bvh", "bvh/test_mocapbank.bvh", "c3d/treadmill_events.c3d"] {
        let p = std::path::PathBuf::from("/work/shared/data").join(f);
        let cap = mocap::load(&p).unwrap();
        let track = match &cap { Capture::Skeleton(c) => mapping::skeleton_landmarks(c, None).unwrap(), Capture::Markers(m) => mapping::marker_landmarks(m, None).unwrap() };
        let t0 = std::time::Instant::now();
        let (motion, rep) = retarget(&model, &track, f).unwrap();
        let dt = t0.elapsed().as_secs_f64();
        println!("{f}: preset {} scale {:.3} shift {:.3} frames {} {:.0} fps", rep.preset, rep.scale, rep.floor_shift_m, motion.len(), motion.len() as f64 / dt);
        for (k, s) in &rep.per_effector { println!("   {k}: median {:.1} mm p95 {:.1} mm max {:.1} mm", s.median_m*1e3, s.p95_m*1e3, s.max_m*1e3); }
        if let Some(a) = &rep.all { println!("   all: median {:.1} p95 {:.1}", a.median_m*1e3, a.p95_m*1e3); }
    }
}
