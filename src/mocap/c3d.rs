//! C3D, the optical systems' standard: labels, rate, units and residuals of the 3-D points,
//! read by `c3d_format`. Samples the file flags as not reconstructed (negative residual
//! word) are gaps, reported and filled (see `markers`). Groups odori does not use (force
//! platforms, analog channels, events) never stop a file: an odd one gets a warning.

use super::c3d_format::{self, C3dFile, Layout};
use super::clip::{MarkerClip, PointKind};
use super::error::{Location, MocapError};
use super::markers::{fill_gaps, kind_of, FILL_METHOD};
use glam::Vec3;
use std::path::Path;

/// Reads a C3D file.
pub fn read(path: &Path) -> Result<MarkerClip, MocapError> {
    let bytes = super::read_file(path)?;
    parse(&bytes, path)
}

/// Parses C3D bytes.
pub fn parse(bytes: &[u8], file: &Path) -> Result<MarkerClip, MocapError> {
    let err = |at, what: String| MocapError::parse(file, at, what);
    if bytes.is_empty() {
        return Err(err(Location::File, "the file is empty".into()));
    }
    let c3d = c3d_format::parse(bytes).map_err(|e| err(Location::Byte(e.byte), e.what))?;
    let mut warnings = c3d.warnings.clone();
    let layout = layout(&c3d, &mut warnings).map_err(|(at, what)| err(at, what))?;
    let rate = frame_rate(&c3d, &mut warnings).map_err(|w| err(Location::Byte(20), w))?;
    let (to_m, unit_name, unit) = units(&c3d, &mut warnings).map_err(|w| err(Location::File, w))?;
    warnings.extend(odd_groups(&c3d));

    let cols = layout.points;
    let mut labels = c3d.point_labels();
    labels.resize_with(cols, String::new);
    for (i, l) in labels.iter_mut().enumerate() {
        if l.is_empty() {
            *l = format!("point{i}");
        }
    }
    // Labels that the POINT group lists as model outputs.
    let mut outputs: Vec<String> = Vec::new();
    for group in ["ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS"] {
        outputs.extend(c3d.strings("POINT", group).unwrap_or_default());
    }
    let kinds: Vec<PointKind> = labels.iter().map(|l| kind_of(l, &outputs)).collect();
    let samples = c3d_format::points(&c3d, &layout);
    let rows = samples.len();
    let mut frames = vec![vec![Vec3::ZERO; cols]; rows];
    let mut measured = vec![vec![false; cols]; rows];
    let mut residual_sum = vec![0.0f64; cols];
    let mut residual_n = vec![0usize; cols];
    for (f, row) in samples.iter().enumerate() {
        for (m, s) in row.iter().enumerate() {
            if s.measured {
                frames[f][m] = Vec3::from(s.position) * to_m as f32;
                measured[f][m] = true;
                residual_sum[m] += s.residual as f64 * to_m;
                residual_n[m] += 1;
            }
        }
    }
    let (gaps, never_seen) = fill_gaps(&mut frames, &measured, cols);
    let residuals = Some(
        residual_sum
            .iter()
            .zip(&residual_n)
            .map(|(s, &n)| {
                if n > 0 {
                    (s / n as f64) as f32
                } else {
                    f32::NAN
                }
            })
            .collect(),
    );
    let conversions = vec![
        format!("units: {unit_name} (POINT:UNITS {unit:?}) → metres"),
        format!(
            "samples: {} {} ({})",
            if layout.float {
                "float"
            } else {
                "16-bit integer"
            },
            if layout.float {
                String::new()
            } else {
                format!("× {}", layout.scale)
            },
            c3d.processor.name()
        ),
    ];
    if !never_seen.is_empty() {
        let names: Vec<&str> = never_seen.iter().map(|&m| labels[m].as_str()).collect();
        warnings.push(format!("never measured, ignored: {}", names.join(", ")));
    }
    let hint = c3d
        .strings("POINT", "Y_SCREEN")
        .and_then(|v| v.into_iter().next());
    let mut clip = MarkerClip {
        source: file.to_path_buf(),
        labels,
        kinds,
        frame_rate: rate,
        frames,
        measured,
        gaps,
        never_seen,
        fill_method: FILL_METHOD,
        residuals,
        conversions,
        warnings,
    };
    super::upright::make_upright(&mut clip, hint.as_deref());
    Ok(clip)
}

/// Points, frames and sample format. The header describes the data block's layout, so it
/// wins where a parameter disagrees (with a warning); the frame count is cut to the
/// complete frames the file holds.
fn layout(c3d: &C3dFile<'_>, warnings: &mut Vec<String>) -> Result<Layout, (Location, String)> {
    let h = &c3d.header;
    if h.points == 0 {
        return Err((Location::Byte(2), "the file holds no 3-D points".into()));
    }
    if let Some(used) = c3d
        .numbers("POINT", "USED")
        .and_then(|v| v.first().copied())
    {
        if used as usize != h.points {
            warnings.push(format!(
                "POINT:USED says {used} points, the header {}; the header's count is read",
                h.points
            ));
        }
    }
    let float = h.scale < 0.0;
    let mut scale = h.scale.abs();
    if let Some(s) = c3d
        .numbers("POINT", "SCALE")
        .and_then(|v| v.first().copied())
    {
        let s = s as f32;
        // Float samples carry their own units: the scale then only sizes the residual.
        if !float && (s.abs() - scale).abs() > 1e-6 * scale.max(1e-6) {
            warnings.push(format!(
                "POINT:SCALE {s} differs from the header's {}; the parameter is used",
                h.scale
            ));
        }
        if s != 0.0 {
            scale = s.abs();
        }
    }
    if !float && (scale == 0.0 || !scale.is_finite()) {
        return Err((
            Location::Byte(12),
            format!("integer samples with scale {}", h.scale),
        ));
    }
    let w = if float { 4 } else { 2 };
    let bytes_per_frame = (4 * h.points + h.analog_per_frame) * w;
    let mut declared = if h.last_frame >= h.first_frame && h.first_frame > 0 {
        h.last_frame - h.first_frame + 1
    } else {
        0
    };
    // Long captures overflow the header's 16-bit frame numbers; only then do the
    // parameters say how many frames there are (some writers' POINT:FRAMES is one off).
    let overflowed = declared == 0 || h.last_frame == 65535;
    if let Some(n) = c3d
        .numbers("POINT", "FRAMES")
        .and_then(|v| v.first().copied())
        .filter(|_| overflowed)
    {
        let n = if n < 0.0 { n + 65536.0 } else { n } as usize;
        if n > declared {
            declared = n;
        }
    }
    if let (Some(s), Some(e), true) = (
        c3d.numbers("TRIAL", "ACTUAL_START_FIELD"),
        c3d.numbers("TRIAL", "ACTUAL_END_FIELD"),
        overflowed,
    ) {
        let field = |v: &[f64]| -> usize {
            let word = |x: f64| (x as i64 as u16) as usize;
            word(v[0]) + v.get(1).map_or(0, |&hi| word(hi) << 16)
        };
        if !s.is_empty() && !e.is_empty() && field(&e) >= field(&s) {
            declared = declared.max(field(&e) - field(&s) + 1);
        }
    }
    let available = c3d.data.len() / bytes_per_frame;
    if available == 0 {
        return Err((
            Location::Byte(c3d.data_offset as u64),
            format!(
                "the data section holds no complete frame ({} bytes, a frame is {bytes_per_frame})",
                c3d.data.len()
            ),
        ));
    }
    let frames = if declared == 0 {
        warnings.push(format!(
            "no frame count in the header; {available} frames read from the data"
        ));
        available
    } else if available < declared {
        warnings.push(format!(
            "truncated: the header declares {declared} frames, the file holds {available} complete ones"
        ));
        available
    } else {
        declared
    };
    Ok(Layout {
        points: h.points,
        frames,
        float,
        scale,
        bytes_per_frame,
    })
}

fn frame_rate(c3d: &C3dFile<'_>, warnings: &mut Vec<String>) -> Result<f64, String> {
    let header = c3d.header.rate as f64;
    let param = c3d
        .numbers("POINT", "RATE")
        .and_then(|v| v.first().copied());
    if header.is_finite() && header > 0.0 {
        if let Some(p) = param.filter(|p| (p - header).abs() > 1e-3 * header) {
            warnings.push(format!(
                "POINT:RATE {p} differs from the header's {header} Hz; the header is read"
            ));
        }
        return Ok(header);
    }
    match param {
        Some(p) if p.is_finite() && p > 0.0 => Ok(p),
        _ => Err(format!("point rate {header} Hz must be positive")),
    }
}

/// POINT:UNITS as a factor to metres. Writers pad with NULs and some cut "meters" to its
/// first four letters; a file without units is read as millimetres, the default of every
/// system, with a warning.
fn units(
    c3d: &C3dFile<'_>,
    warnings: &mut Vec<String>,
) -> Result<(f64, &'static str, String), String> {
    let Some(raw) = c3d
        .strings("POINT", "UNITS")
        .and_then(|v| v.into_iter().next())
    else {
        warnings.push("no POINT:UNITS; millimetres assumed".into());
        return Ok((0.001, "millimetres", String::new()));
    };
    let unit = raw.to_ascii_lowercase();
    let (to_m, name) = match unit.as_str() {
        "mm" | "" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => {
            (0.001, "millimetres")
        }
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => (0.01, "centimetres"),
        "m" | "mete" | "meter" | "meters" | "metre" | "metres" => (1.0, "metres"),
        "in" | "inch" | "inches" => (0.0254, "inches"),
        other => {
            return Err(format!(
                "POINT:UNITS {other:?} is not a length unit odori knows"
            ))
        }
    };
    Ok((to_m, name, raw))
}

/// Shapes of the force-platform group that other readers insist on; odori does not read
/// force platforms, so a mismatch is a warning that says the markers are unaffected.
fn odd_groups(c3d: &C3dFile<'_>) -> Vec<String> {
    let Some(used) = c3d
        .numbers("FORCE_PLATFORM", "USED")
        .and_then(|v| v.first().copied())
    else {
        return Vec::new();
    };
    let used = used.max(0.0) as usize;
    let mut out = Vec::new();
    for (name, ok) in [
        (
            "CAL_MATRIX",
            (|d: &[usize], n: usize| n == 0 || (d.len() == 3 && d[0] == d[1] && d[2] == n))
                as fn(&[usize], usize) -> bool,
        ),
        ("CORNERS", |d, n| {
            n == 0 || (d.len() == 3 && d[0] == 3 && d[1] == 4 && d[2] == n)
        }),
        ("ORIGIN", |d, n| {
            n == 0 || (d.len() == 2 && d[0] == 3 && d[1] == n)
        }),
        ("CHANNEL", |d, n| n == 0 || (d.len() == 2 && d[1] == n)),
    ] {
        if let Some(p) = c3d.param("FORCE_PLATFORM", name) {
            if !ok(&p.dims, used) {
                out.push(format!(
                    "FORCE_PLATFORM:{name} has dimensions {:?} for {used} platforms; force platforms are not read, the markers are unaffected",
                    p.dims
                ));
            }
        }
    }
    out
}
