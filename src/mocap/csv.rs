//! Plain CSV of named markers: a time column, then `NAME_x, NAME_y, NAME_z` per marker. An
//! empty cell or `NaN` is a gap. Units come from an optional first line `# units=mm up=z`
//! (metres and Z up otherwise; millimetres are recognised from the values and reported).

use super::clip::MarkerClip;
use super::error::{Location, MocapError};
use super::markers::{fill_gaps, kind_of, FILL_METHOD};
use glam::Vec3;
use std::path::Path;

pub fn read(path: &Path) -> Result<MarkerClip, MocapError> {
    let bytes = super::read_file(path)?;
    parse(&bytes, path)
}

pub fn parse(bytes: &[u8], file: &Path) -> Result<MarkerClip, MocapError> {
    let err = |line: usize, what: String| MocapError::parse(file, Location::Line(line), what);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(MocapError::parse(file, Location::File, "the file is empty"));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        MocapError::parse(
            file,
            Location::Byte(e.valid_up_to() as u64),
            "not a text file (invalid UTF-8): not CSV",
        )
    })?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .peekable();
    let mut to_m: Option<f32> = None;
    let mut y_up = false;
    if let Some((_, l)) = lines.peek() {
        if let Some(rest) = l.trim().strip_prefix('#') {
            for kv in rest.split_whitespace() {
                match kv.split_once('=') {
                    Some(("units", u)) => {
                        to_m = Some(match u {
                            "m" => 1.0,
                            "cm" => 0.01,
                            "mm" => 0.001,
                            other => {
                                return Err(err(1, format!("units={other}: expected m, cm or mm")))
                            }
                        })
                    }
                    Some(("up", a)) => y_up = a.eq_ignore_ascii_case("y"),
                    _ => {}
                }
            }
            lines.next();
        }
    }
    let (hl, header) = lines.next().ok_or_else(|| err(1, "no header row".into()))?;
    let cols: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
    if cols.len() < 4 || !(cols.len() - 1).is_multiple_of(3) {
        return Err(err(
            hl + 1,
            format!(
                "{} columns: expected time then NAME_x,NAME_y,NAME_z triples",
                cols.len()
            ),
        ));
    }
    let mut labels = Vec::new();
    for (k, tri) in cols[1..].chunks(3).enumerate() {
        let name = tri[0]
            .strip_suffix("_x")
            .or_else(|| tri[0].strip_suffix("_X"));
        let ok = name.is_some_and(|n| {
            !n.is_empty()
                && [format!("{n}_y"), format!("{n}_Y")]
                    .iter()
                    .any(|y| y == tri[1])
                && [format!("{n}_z"), format!("{n}_Z")]
                    .iter()
                    .any(|z| z == tri[2])
        });
        if !ok {
            return Err(err(
                hl + 1,
                format!(
                    "columns {}–{} {:?}: expected NAME_x, NAME_y, NAME_z",
                    2 + 3 * k,
                    4 + 3 * k,
                    tri
                ),
            ));
        }
        labels.push(name.unwrap_or_default().to_string());
    }
    let n = labels.len();
    let mut times = Vec::new();
    let mut frames = Vec::new();
    let mut measured = Vec::new();
    for (li, l) in lines {
        let line = li + 1;
        let cells: Vec<&str> = l.split(',').map(|c| c.trim()).collect();
        if cells.len() != cols.len() {
            return Err(err(
                line,
                format!(
                    "{} cells, but the header has {} columns",
                    cells.len(),
                    cols.len()
                ),
            ));
        }
        let t: f64 = cells[0]
            .parse()
            .map_err(|_| err(line, format!("time {:?} is not a number", cells[0])))?;
        if !t.is_finite() {
            return Err(err(line, format!("time {:?} is not finite", cells[0])));
        }
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(err(
                    line,
                    format!("time {t} does not increase (previous {prev})"),
                ));
            }
        }
        let mut row = vec![Vec3::ZERO; n];
        let mut ok = vec![false; n];
        for m in 0..n {
            let mut v = [0.0f32; 3];
            let mut gap = false;
            for (c, slot) in v.iter_mut().enumerate() {
                let cell = cells[1 + 3 * m + c];
                if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                    gap = true;
                    continue;
                }
                *slot = cell.parse().map_err(|_| {
                    err(
                        line,
                        format!("{}: {cell:?} is not a number", cols[1 + 3 * m + c]),
                    )
                })?;
                if !slot.is_finite() {
                    return Err(err(
                        line,
                        format!("{}: {cell:?} is not finite", cols[1 + 3 * m + c]),
                    ));
                }
            }
            if !gap {
                row[m] = if y_up {
                    Vec3::new(v[2], v[0], v[1])
                } else {
                    Vec3::from(v)
                };
                ok[m] = true;
            }
        }
        times.push(t);
        frames.push(row);
        measured.push(ok);
    }
    if frames.len() < 2 {
        return Err(MocapError::parse(
            file,
            Location::File,
            format!(
                "{} data rows: at least 2 are needed for a rate",
                frames.len()
            ),
        ));
    }
    let span = times[times.len() - 1] - times[0];
    let rate = (frames.len() - 1) as f64 / span;
    let mut conversions = Vec::new();
    let scale = match to_m {
        Some(s) => {
            conversions.push(format!("units: declared, × {s} → metres"));
            s
        }
        None => {
            let zmax = frames
                .iter()
                .flatten()
                .zip(measured.iter().flatten())
                .filter(|(_, &ok)| ok)
                .map(|(p, _)| p.z.abs())
                .fold(0.0f32, f32::max);
            if zmax > 20.0 {
                conversions.push(format!(
                    "units: millimetres (largest height {zmax:.0}) → metres"
                ));
                0.001
            } else {
                conversions.push("units: metres (assumed)".into());
                1.0
            }
        }
    };
    conversions.push(if y_up {
        "axes: Y up → Z up".into()
    } else {
        "axes: Z up (kept)".into()
    });
    for row in &mut frames {
        for p in row.iter_mut() {
            *p *= scale;
        }
    }
    let (gaps, never_seen) = fill_gaps(&mut frames, &measured, n);
    let kinds = labels.iter().map(|l| kind_of(l, &[])).collect();
    Ok(MarkerClip {
        source: file.to_path_buf(),
        labels,
        kinds,
        frame_rate: rate,
        frames,
        measured,
        gaps,
        never_seen,
        fill_method: FILL_METHOD,
        residuals: None,
        conversions,
        warnings: Vec::new(),
    })
}
