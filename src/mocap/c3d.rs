//! C3D, the optical systems' standard, through the maintained `c3dio` crate: labels, rate,
//! units and residuals; samples with a negative residual (the C3D convention for "not
//! reconstructed") are gaps, reported and filled (see `markers`).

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
    if bytes.len() < 512 || bytes[1] != 0x50 {
        return Err(err(
            Location::Byte(1),
            "no C3D header (byte 2 must be 0x50): not a C3D file".into(),
        ));
    }
    // c3dio is careful, but a parser of binary input from the wild is exactly where a panic
    // would hurt; contain one as an error.
    let parsed =
        std::panic::catch_unwind(|| c3dio::C3d::from_bytes(bytes).map_err(|e| format!("{e:?}")));
    let c3d = match parsed {
        Ok(Ok(c)) => c,
        Ok(Err(e)) => return Err(err(Location::File, format!("invalid C3D: {e}"))),
        Err(_) => {
            return Err(err(
                Location::File,
                "invalid C3D (the reader gave up on its structure)".into(),
            ))
        }
    };
    let p = &c3d.points;
    let (rows, cols) = (p.rows(), p.cols());
    if rows == 0 || cols == 0 {
        return Err(err(Location::File, "the file holds no 3-D points".into()));
    }
    let rate = p.frame_rate as f64;
    if !rate.is_finite() || rate <= 0.0 {
        return Err(err(
            Location::Byte(20),
            format!("point rate {rate} Hz must be positive"),
        ));
    }
    let unit: String = p
        .units
        .iter()
        .collect::<String>()
        .trim()
        .to_ascii_lowercase();
    let (to_m, unit_name) = match unit.as_str() {
        "mm" | "" => (0.001, "millimetres"),
        "cm" => (0.01, "centimetres"),
        "m" => (1.0, "metres"),
        "in" | "inch" => (0.0254, "inches"),
        other => {
            return Err(err(
                Location::File,
                format!("POINT:UNITS {other:?} is not a length unit odori knows"),
            ))
        }
    };
    let mut labels: Vec<String> = p.labels.iter().map(|l| l.trim().to_string()).collect();
    labels.resize_with(cols, String::new);
    for (i, l) in labels.iter_mut().enumerate() {
        if l.is_empty() {
            *l = format!("point{i}");
        }
    }
    // Labels that the POINT group lists as model outputs.
    let mut outputs: Vec<String> = Vec::new();
    for group in ["ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS"] {
        if let Some(param) = c3d.parameters.get("POINT", group) {
            let list: Vec<String> = param.try_into().unwrap_or_default();
            outputs.extend(list.into_iter().map(|s| s.trim().to_string()));
        }
    }
    let kinds: Vec<PointKind> = labels.iter().map(|l| kind_of(l, &outputs)).collect();
    let mut frames = vec![vec![Vec3::ZERO; cols]; rows];
    let mut measured = vec![vec![false; cols]; rows];
    let mut residual_sum = vec![0.0f64; cols];
    let mut residual_n = vec![0usize; cols];
    for f in 0..rows {
        for m in 0..cols {
            let mp = &p[(f, m)];
            let v = Vec3::from(mp.point);
            let ok = mp.residual >= 0.0 && v.is_finite();
            if ok {
                frames[f][m] = v * to_m as f32;
                measured[f][m] = true;
                residual_sum[m] += mp.residual as f64 * to_m;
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
    let mut conversions = vec![format!(
        "units: {unit_name} (POINT:UNITS {unit:?}) → metres"
    )];
    conversions.push("axes: Z up (C3D lab frame, kept)".into());
    let mut warnings = Vec::new();
    if !never_seen.is_empty() {
        let names: Vec<&str> = never_seen.iter().map(|&m| labels[m].as_str()).collect();
        warnings.push(format!("never measured, ignored: {}", names.join(", ")));
    }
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
        residuals,
        conversions,
        warnings,
    })
}
