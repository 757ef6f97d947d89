//! The pictures odori draws with words in them: the analysis timeline on real captures.

use crate::common;
use common::analyse;

#[test]
fn timeline_plot_has_a_band_per_effector_in_label_colours() {
    let lib = analyse("treadmill_events.c3d");
    let img = odori::analysis::plot::timeline(&lib).raster().unwrap();
    assert_eq!(img.width, 1600);
    // Distinct label colours appear: at least as many distinct colours as labels.
    let mut colours = std::collections::BTreeSet::new();
    for y in (0..img.height).step_by(3) {
        for x in (130..img.width - 30).step_by(5) {
            colours.insert(img.pixel(x, y));
        }
    }
    assert!(
        colours.len() > lib.labels.len() + 3,
        "{} colours",
        colours.len()
    );
}

#[test]
fn a_timeline_of_a_capture_named_in_japanese_draws_its_name_in_japanese() {
    // A folk-dance archive names its files in Japanese. The title's first three characters
    // must each ink their own 18-px cell, all differently: the old bitmap font drew the
    // same `?` in each, and a missing font would draw the same empty box.
    let mut lib = analyse("01_01.bvh");
    lib.source.file = "盆踊り_郡上.bvh".to_string();
    let picture = odori::analysis::plot::timeline(&lib);
    assert!(picture.to_svg().contains(">盆踊り_郡上.bvh "));
    let img = picture.raster().unwrap();
    let cells: Vec<_> = (0..3).map(|k| img.crop(16 + 18 * k, 12, 18, 18)).collect();
    for (k, cell) in cells.iter().enumerate() {
        let ink = cell.pixels.chunks(4).filter(|p| p[0] < 120).count();
        assert!(ink > 20, "character {k} of the name has {ink} inked pixels");
    }
    assert_ne!(cells[0], cells[1]);
    assert_ne!(cells[1], cells[2]);
    assert_ne!(cells[0], cells[2]);
}
