//! The paper's Fig. 5 for a capture: one band per end effector over time, each minimum
//! segment coloured by its label, the registered label sequences bracketed under their
//! band, the primitives on rows of their own, a time axis and a legend. Drawn as a
//! [`Picture`], so it can be written as SVG for a paper or as a PNG, with the capture's
//! name in whatever script it was given.

use super::library::Library;
use crate::picture::{self, Anchor, Picture, Rgb};

const W: u32 = 1600;
/// Height of a pattern's row under its band: its 9-pixel name and a gap (closer, the
/// margin's names ran into each other).
const PATTERN_ROW: u32 = 11;
/// Text sizes in pixels: the title, and everything else.
const TITLE: f32 = 18.0;
const SMALL: f32 = 10.0;
/// The pattern names in the margin.
const MARGIN: f32 = 9.0;
/// Primitive rows drawn before the rest are summed up in one line.
const MAX_PRIMITIVE_ROWS: usize = 40;
const LEFT: u32 = 130;
const RIGHT: u32 = 24;
const BAND: u32 = 34;
pub(crate) const BG: Rgb = [250, 250, 247];
pub(crate) const INK: Rgb = [30, 30, 34];
pub(crate) const GRID: Rgb = [215, 215, 210];

/// A [`Picture`] in whole pixels with one text size: the plots' grid is integral.
pub(crate) struct Sheet(pub(crate) Picture);

impl Sheet {
    pub(crate) fn rect(&mut self, x0: u32, y0: u32, x1: u32, y1: u32, c: Rgb) {
        self.0.rect(x0 as f32, y0 as f32, x1 as f32, y1 as f32, c);
    }

    /// Small text whose line box is centred where an 8-pixel line at `y` would be.
    pub(crate) fn text(&mut self, x: u32, y: u32, s: &str, c: Rgb) {
        let top = y as f32 + 4.0 - SMALL / 2.0;
        self.0.text(x as f32, top, s, c, SMALL, Anchor::Start);
    }
}

/// A distinct colour per label: hue by golden-ratio steps; hands bright, feet darker.
fn colour(label: &str) -> Rgb {
    let k: usize = label[1..].parse().unwrap_or(0);
    let h = (k as f64 * 0.618_033_988_75).fract();
    let (s, v) = if label.starts_with('H') {
        (0.55, 0.95)
    } else {
        (0.6, 0.75)
    };
    hsv(h, s, v)
}

fn hsv(h: f64, s: f64, v: f64) -> Rgb {
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - f * s), v * (1.0 - (1.0 - f) * s));
    let (r, g, b) = match i as i32 % 6 {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// Renders the timeline of a library.
pub fn timeline(lib: &Library) -> Picture {
    let duration = lib.source.frames as f64 / lib.source.frame_rate;
    let effectors = ["left_hand", "right_hand", "left_foot", "right_foot"];
    let pattern_rows = 3u32;
    let band_block = BAND + 8 + pattern_rows * PATTERN_ROW + 14;
    // A row per primitive, up to a page of them; past that one line says how many more
    // (`--explain` lists them all) rather than dropping them silently.
    let shown = lib.primitives.len().min(MAX_PRIMITIVE_ROWS);
    let more = lib.primitives.len() - shown;
    let prims = (shown + usize::from(more > 0)) as u32;
    let legend_rows = (lib.labels.len() as u32).div_ceil(12).max(1);
    let h = 60 + 4 * band_block + 24 + prims * 18 + 50 + legend_rows * 22 + 20;
    let mut c = Sheet(Picture::new(W, h, Some(BG)));
    let x_of =
        |t: f64| LEFT + ((t / duration.max(1e-9)) * (W - LEFT - RIGHT) as f64).round() as u32;
    let segs: usize = lib.effectors.values().map(|e| e.segments.len()).sum();
    c.0.text(
        16.0,
        12.0,
        &format!(
            "{}  {:.1} s  {} segments  {} labels  {} primitives",
            lib.source.file,
            duration,
            segs,
            lib.labels.len(),
            lib.primitives.len()
        ),
        INK,
        TITLE,
        Anchor::Start,
    );
    // Time grid.
    let step = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0]
        .into_iter()
        .find(|s| duration / s <= 24.0)
        .unwrap_or(120.0);
    let top = 50;
    let bottom = top + 4 * band_block + prims * 18 + 24;
    let mut t = 0.0;
    while t <= duration + 1e-9 {
        let x = x_of(t);
        c.rect(x, top, x + 1, bottom, GRID);
        c.0.text(
            x as f32,
            (bottom + 6) as f32,
            &format!("{t}s"),
            INK,
            SMALL,
            Anchor::Middle,
        );
        t += step;
    }
    for (k, name) in effectors.iter().enumerate() {
        let y = top + k as u32 * band_block;
        c.text(12, y + BAND / 2 - 4, &name.replace('_', " "), INK);
        let Some(e) = lib.effectors.get(*name) else {
            continue;
        };
        if !e.recorded {
            c.rect(LEFT, y, x_of(duration), y + BAND, GRID);
            c.text(LEFT + 6, y + BAND / 2 - 4, "not recorded", INK);
            continue;
        }
        for s in &e.segments {
            let (x0, x1) = (
                x_of(s.span.start_s),
                x_of(s.span.end_s).max(x_of(s.span.start_s) + 1),
            );
            c.rect(x0, y, x1, y + BAND, colour(&s.label));
            c.rect(x0, y, x0 + 1, y + BAND, INK);
            if (x1 - x0) as f32 >= picture::text_width(&s.label, SMALL) + 4.0 {
                c.text(x0 + 3, y + BAND / 2 - 4, &s.label, INK);
            }
        }
        // The most prominent registered sequences, bracketed under the band.
        let mut reg: Vec<_> = e.sequences.iter().filter(|s| s.registered).collect();
        reg.sort_by_key(|s| std::cmp::Reverse(s.support * s.labels.len()));
        for (r, s) in reg.iter().take(pattern_rows as usize).enumerate() {
            let yy = y + BAND + 4 + r as u32 * PATTERN_ROW;
            let col = hsv(0.08 + 0.3 * r as f64, 0.8, 0.55);
            for o in &s.occurrences {
                let (x0, x1) = (x_of(o.start_s), x_of(o.end_s));
                c.rect(x0 + 1, yy, x1.saturating_sub(1), yy + 3, col);
                c.rect(x0 + 1, yy - 3, x0 + 2, yy + 3, col);
                c.rect(
                    x1.saturating_sub(2),
                    yy - 3,
                    x1.saturating_sub(1),
                    yy + 3,
                    col,
                );
            }
            // Its name in the margin, shortened to fit.
            let mut label = format!("{} x{}", s.labels.join(" "), s.support);
            if picture::text_width(&label, MARGIN) > (LEFT - 8) as f32 {
                label = format!("{}… x{}", &s.labels[..2].join(" "), s.support);
            }
            c.0.text(4.0, (yy - 3) as f32, &label, col, MARGIN, Anchor::Start);
        }
    }
    // Primitives.
    let py = top + 4 * band_block + 8;
    if more > 0 {
        let y = py + shown as u32 * 18;
        let note = format!("+{more} more primitives: odori analyze --explain lists them all");
        c.text(12, y + 2, &note, INK);
    }
    for (i, p) in lib.primitives.iter().take(shown).enumerate() {
        let y = py + i as u32 * 18;
        let col = hsv((i as f64 * 0.618_033_988_75 + 0.3).fract(), 0.7, 0.6);
        c.text(12, y + 2, &p.name, col);
        for o in &p.occurrences {
            // Inset so back-to-back occurrences stay apart.
            let (x0, x1) = (x_of(o.start_s) + 1, x_of(o.end_s).saturating_sub(1));
            c.rect(x0, y, x1.max(x0 + 2), y + 12, col);
        }
        // Who takes part: LH RH LF RF.
        let who: Vec<String> = p
            .members
            .iter()
            .map(|m| {
                m.effector
                    .split('_')
                    .map(|w| w[..1].to_uppercase())
                    .collect::<String>()
            })
            .collect();
        // After the name, however long it is (P10 and up would run into it at a fixed x).
        let x = 12.0 + picture::text_width(&p.name, SMALL) + 6.0;
        c.text(x as u32, y + 2, &who.join(" "), col);
    }
    // Legend.
    let ly = bottom + 24;
    c.text(12, ly, "labels:", INK);
    for (i, l) in lib.labels.iter().enumerate() {
        let (col, row) = (i as u32 % 12, i as u32 / 12);
        let (x, y) = (LEFT + col * 118, ly + row * 22);
        c.rect(x, y, x + 18, y + 12, colour(&l.name));
        c.text(x + 24, y + 2, &format!("{} x{}", l.name, l.count), INK);
    }
    c.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_primitive_gets_its_row_up_to_a_page_then_a_line_says_how_many_more() {
        let model = crate::humanoid::Model::builtin().unwrap();
        let s = crate::analysis::synthetic_body::generate(&model, 30, 120.0, 0.01, 11).unwrap();
        let mut lib =
            crate::analysis::analyze(&model, &s.motion, "synthetic", b"", Default::default())
                .unwrap();
        assert!(!lib.primitives.is_empty());
        let base = lib.primitives[0].clone();
        let with = |n: usize, lib: &mut Library| {
            lib.primitives.truncate(1);
            while lib.primitives.len() < n {
                let mut p = base.clone();
                p.name = format!("P{}", lib.primitives.len());
                lib.primitives.push(p);
            }
        };
        // The last of 21 primitives is drawn in its own row: its first occurrence's bar.
        with(21, &mut lib);
        let img = timeline(&lib).raster().unwrap();
        let band_block = BAND + 8 + 3 * PATTERN_ROW + 14;
        let py = 50 + 4 * band_block + 8;
        let duration = lib.source.frames as f64 / lib.source.frame_rate;
        let o = base.occurrences[0];
        let x = LEFT + ((o.start_s / duration) * (W - LEFT - RIGHT) as f64).round() as u32 + 3;
        let y = py + 20 * 18 + 6;
        assert_ne!(
            img.pixel(x, y),
            [BG[0], BG[1], BG[2], 255],
            "row 21 is empty"
        );
        // 45 primitives: 40 rows and one line for the other five.
        with(45, &mut lib);
        let tall = timeline(&lib);
        with(40, &mut lib);
        let page = timeline(&lib);
        assert_eq!(tall.height(), page.height() + 18);
    }

    #[test]
    fn the_pattern_names_in_the_margin_do_not_run_into_each_other() {
        let model = crate::humanoid::Model::builtin().unwrap();
        let s = crate::analysis::synthetic_body::generate(&model, 30, 120.0, 0.01, 11).unwrap();
        let lib = crate::analysis::analyze(&model, &s.motion, "synthetic", b"", Default::default())
            .unwrap();
        let img = timeline(&lib).raster().unwrap();
        let band_block = BAND + 8 + 3 * PATTERN_ROW + 14;
        let names = ["left_hand", "right_hand", "left_foot", "right_foot"];
        let mut checked = 0;
        for (k, name) in names.iter().enumerate() {
            let rows = lib.effectors[*name]
                .sequences
                .iter()
                .filter(|q| q.registered)
                .count()
                .min(3);
            if rows < 2 {
                continue;
            }
            // Margin lines with ink below the band: each name must be its own run of lines.
            let y0 = 50 + k as u32 * band_block + BAND + 1;
            let inked: Vec<bool> = (y0..y0 + 3 * PATTERN_ROW + 4)
                .map(|y| (0..LEFT - 4).any(|x| img.pixel(x, y) != [BG[0], BG[1], BG[2], 255]))
                .collect();
            let runs = inked.windows(2).filter(|w| w[1] && !w[0]).count() + usize::from(inked[0]);
            assert_eq!(
                runs, rows,
                "{name}: {rows} names drawn as {runs} runs of lines"
            );
            checked += 1;
        }
        assert!(checked > 0, "no effector had two patterns to draw");
    }
}
