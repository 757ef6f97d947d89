//! The answer to a search drawn on the captures' timelines: for each capture that has a
//! match, two lanes over its whole duration — the query's own side, and the other side
//! (mirrored matches) — each match a block at its time with its rank, and a time axis in
//! seconds. Hops and steps match on both feet at once, so the lanes keep them apart.

use super::search::Match;
use super::CaptureInfo;
use crate::analysis::plot::{Sheet, BG, GRID, INK};
use crate::picture::{self, Anchor, Picture};

const W: u32 = 1400;
const LEFT: u32 = 260;
const RIGHT: u32 = 30;
const LANE: u32 = 26;
const ROW: u32 = 2 * LANE + 14;

/// The timeline image of `matches` over `captures` (those without a match are left out).
pub fn matches_timeline(query: &str, matches: &[Match], captures: &[CaptureInfo]) -> Picture {
    let rows: Vec<&CaptureInfo> = captures
        .iter()
        .filter(|c| matches.iter().any(|m| m.capture == c.name))
        .collect();
    let h = 60 + ROW * rows.len().max(1) as u32 + 30;
    let mut c = Sheet(Picture::new(W, h, Some(BG)));
    let title = format!("matches of {query}");
    c.0.text(16.0, 12.0, &title, INK, 18.0, Anchor::Start);
    let longest = rows.iter().map(|r| r.duration_s()).fold(1.0f64, f64::max);
    let span = (W - LEFT - RIGHT) as f64;
    let x_of = |t: f64| LEFT + (t / longest * span).round().clamp(0.0, span) as u32;
    for (i, cap) in rows.iter().enumerate() {
        let y = 50 + ROW * i as u32;
        // The name in full where it fits the margin (wide characters count twice).
        let name = picture::shorten(&cap.name, 25);
        c.text(16, y + 4, &name, INK);
        for (lane, mirrored) in [(0u32, false), (1, true)] {
            let ly = y + lane * LANE;
            c.text(
                150,
                ly + 9,
                if mirrored { "mirrored" } else { "same side" },
                INK,
            );
            c.rect(LEFT, ly + 4, x_of(cap.duration_s()), ly + LANE - 6, GRID);
            // Worst first, so a better match is drawn over one it overlaps.
            let mut lane_matches: Vec<(usize, &Match)> = matches
                .iter()
                .enumerate()
                .filter(|(_, m)| m.capture == cap.name && m.mirrored == mirrored)
                .collect();
            lane_matches.reverse();
            for (rank, m) in lane_matches {
                let colour = if mirrored {
                    [230, 120, 20]
                } else {
                    [40, 70, 160]
                };
                let (a, b) = (x_of(m.start_s), x_of(m.end_s).max(x_of(m.start_s) + 2));
                c.rect(a, ly + 2, b, ly + LANE - 4, colour);
                // Adjacent matches stay apart: a light edge where each begins.
                c.rect(a, ly + 2, a + 1, ly + LANE - 4, [250, 250, 247]);
                c.text(a + 3, ly + 8, &format!("{}", rank + 1), [255, 255, 255]);
            }
        }
    }
    let axis = 50 + ROW * rows.len().max(1) as u32 + 4;
    c.rect(LEFT, axis, W - RIGHT, axis + 1, INK);
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0]
        .into_iter()
        .find(|s| longest / s <= 12.0)
        .unwrap_or(1200.0);
    let mut t = 0.0;
    while t <= longest + 1e-9 {
        let x = x_of(t);
        c.rect(x, axis, x + 1, axis + 6, INK);
        let tick = format!("{t:.0}s");
        c.0.text(
            x as f32,
            (axis + 9) as f32,
            &tick,
            INK,
            10.0,
            Anchor::Middle,
        );
        t += step;
    }
    c.0
}

#[cfg(test)]
mod tests {
    use crate::picture::{columns, shorten};

    #[test]
    fn names_are_cut_by_characters_not_bytes() {
        // 34 characters, 102 bytes: cutting at byte 29 falls inside a character.
        let name = "盆踊り・郡上おどり・かわさき・春駒・やっちく・三百・げんげんばらばら・まつ.bvh";
        let short = shorten(name, 25);
        assert!(columns(&short) <= 25, "{short}");
        assert!(short.ends_with('…'));
        assert!(name.starts_with(short.trim_end_matches('…')));
        assert_eq!(shorten("01_01.bvh", 25), "01_01.bvh");
    }
}
