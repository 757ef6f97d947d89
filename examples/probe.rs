fn main() {
    for f in ["01_01.bvh", "cmu_05_02_pirouette.bvh", "test_mocapbank.bvh"] {
        let p = std::path::PathBuf::from("/work/shared/data/bvh").join(f);
        let c = odori::mocap::bvh::read(&p).unwrap();
        let (pos, _) = c.positions(0);
        let zmin = pos.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
        let zmax = pos.iter().map(|p| p.z).fold(f32::NEG_INFINITY, f32::max);
        println!("{f}: {} joints {} frames {:.1} fps ch {} conv {:?} warn {:?} z {zmin:.2}..{zmax:.2}", c.joints.len(), c.frames.len(), c.frame_rate(), c.channel_count(), c.conversions, c.warnings);
        let text = odori::mocap::bvh::write(&c);
        let c2 = odori::mocap::bvh::parse(text.as_bytes(), &p).unwrap();
        println!("  roundtrip equal frames: {}", c2.frames == c.frames && c2.joints == c.joints);
    }
    let m = odori::mocap::c3d::read(std::path::Path::new("/work/shared/data/c3d/treadmill_events.c3d")).unwrap();
    println!("c3d: {} labels {} markers, {} frames, {} Hz, gaps {:?} never {:?} conv {:?}", m.labels.len(), m.marker_count(), m.frames.len(), m.frame_rate, odori::mocap::markers::gap_summary(&m), m.never_seen.len(), m.conversions);
    let gapped: std::collections::BTreeSet<_> = m.gaps.iter().map(|g| m.labels[g.marker].clone()).collect();
    println!("gapped markers {:?}", gapped);
}
