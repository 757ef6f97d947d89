use odori::mocap::{self, marker_sets, markers, Capture, PointKind};
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// A capture file (BVH, C3D or CSV).
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: InfoArgs) -> anyhow::Result<()> {
    let cap = mocap::load(&a.file)?;
    let v = describe(&cap);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("{}", a.file.display());
    println!("  format:      {}", v["format"].as_str().unwrap_or(""));
    println!(
        "  frames:      {} at {:.3} frames/s ({:.2} s)",
        v["frames"],
        v["frame_rate"].as_f64().unwrap_or(0.0),
        v["duration_s"].as_f64().unwrap_or(0.0)
    );
    match &cap {
        Capture::Skeleton(c) => {
            println!(
                "  joints:      {} ({} channels)",
                c.joints.len(),
                c.channel_count()
            );
            let names: Vec<&str> = c.joints.iter().map(|j| j.name.as_str()).collect();
            println!("               {}", names.join(" "));
            if c.declared_frames != c.frames.len() as u64 {
                println!("  declared:    {} frames in the header", c.declared_frames);
            }
        }
        Capture::Markers(m) => {
            println!(
                "  markers:     {} (+ {} model outputs)",
                m.marker_count(),
                m.labels.len() - m.marker_count()
            );
            let names: Vec<&str> = m
                .labels
                .iter()
                .zip(&m.kinds)
                .filter(|(_, k)| **k == PointKind::Marker)
                .map(|(l, _)| l.as_str())
                .collect();
            println!("               {}", names.join(" "));
            if let Some(set) = v["marker_set"]["line"].as_str() {
                println!("  marker set:  {set}");
            }
            let (n, samples, longest) = markers::gap_summary(m);
            println!(
                "  gaps:        {n} gaps, {samples} samples filled, longest {longest} frames ({})",
                m.fill_method
            );
            if let Some(line) = unmeasured_line(m) {
                println!("  unmeasured:  {line}");
            }
            if let Some(line) = held_line(m) {
                println!("  held:        {line}");
            }
            for g in v["gaps_by_point"].as_array().into_iter().flatten() {
                println!(
                    "               {}: {} gaps, {} samples",
                    g["point"].as_str().unwrap_or(""),
                    g["gaps"],
                    g["samples"]
                );
            }
        }
    }
    for c in v["conversions"].as_array().into_iter().flatten() {
        println!("  converted:   {}", c.as_str().unwrap_or(""));
    }
    for w in v["warnings"].as_array().into_iter().flatten() {
        println!("  warning:     {}", w.as_str().unwrap_or(""));
    }
    Ok(())
}

/// The facts `odori info` shows, as JSON.
pub fn describe(cap: &Capture) -> serde_json::Value {
    match cap {
        Capture::Skeleton(c) => json!({
            "format": if c.source.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf")) { "glTF animation (skeletal)" } else { "BVH (skeletal)" },
            "frames": c.frames.len(),
            "declared_frames": c.declared_frames,
            "frame_rate": c.frame_rate(),
            "duration_s": c.frames.len() as f64 * c.frame_time,
            "joints": c.joints.iter().map(|j| &j.name).collect::<Vec<_>>(),
            "channels": c.channel_count(),
            "to_metres": c.to_metres,
            "conversions": c.conversions,
            "warnings": c.warnings,
        }),
        Capture::Markers(m) => {
            let mut by: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
            for g in &m.gaps {
                let e = by.entry(m.labels[g.marker].as_str()).or_default();
                e.0 += 1;
                e.1 += g.len;
            }
            let (n, samples, longest) = markers::gap_summary(m);
            let unmeasured = markers::unmeasured_ends(m);
            let usable: Vec<bool> = (0..m.labels.len())
                .map(|i| m.kinds[i] == PointKind::Marker && !m.never_seen.contains(&i))
                .collect();
            let set = marker_sets::recognise(&marker_sets::Labels::new(&m.labels, &usable));
            json!({
                "marker_set": { "line": set.describe(), "set": set.set, "source": set.source, "found": set.found, "of": set.of, "recognised": set.recognised, "missing": set.missing, "prefix": set.prefix },
                "format": if m.source.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")) { "C3D (markers)" } else { "CSV (markers)" },
                "frames": m.frames.len(),
                "frame_rate": m.frame_rate,
                "duration_s": m.frames.len() as f64 / m.frame_rate,
                "markers": m.labels.iter().zip(&m.kinds).filter(|(_, k)| **k == PointKind::Marker).map(|(l, _)| l).collect::<Vec<_>>(),
                "model_outputs": m.labels.iter().zip(&m.kinds).filter(|(_, k)| **k == PointKind::ModelOutput).map(|(l, _)| l).collect::<Vec<_>>(),
                "gaps": { "count": n, "samples": samples, "longest_frames": longest, "fill": m.fill_method },
                "gaps_by_point": by.iter().map(|(k, (g, s))| json!({"point": k, "gaps": g, "samples": s})).collect::<Vec<_>>(),
                "unmeasured_ends": { "leading_frames": unmeasured.0, "trailing_frames": unmeasured.1 },
                "held_ends": held_ends(m).map(|(_, h)| json!({ "leading_frames": h.leading, "trailing_frames": h.trailing, "leading_markers": h.leading_markers, "trailing_markers": h.trailing_markers })),
                "never_measured": m.never_seen.iter().map(|&i| &m.labels[i]).collect::<Vec<_>>(),
                "conversions": m.conversions,
                "warnings": m.warnings,
            })
        }
    }
}

/// What `info` says of a take's frames with no measured marker at its ends.
pub fn unmeasured_line(m: &odori::mocap::MarkerClip) -> Option<String> {
    let (lead, trail) = markers::unmeasured_ends(m);
    let n = m.frames.len();
    if lead == n {
        return (n > 0).then(|| "no frame has a measured marker".to_string());
    }
    super::ends_named(lead, trail, n).map(|ends| {
        format!(
            "{ends} have no measured marker: gap filling holds the body still there, frozen in the nearest measured frame; every other command cuts them when it reads the take"
        )
    })
}

/// Of the frames left once the unmeasured ends are cut (how many), those at the ends in
/// which a marker the motion is made of is held (see `markers::held_ends`); none for a
/// take the landmarks cannot be found in.
fn held_ends(m: &odori::mocap::MarkerClip) -> Option<(usize, markers::HeldEnds)> {
    let mut cut = m.clone();
    markers::cut_unmeasured_ends(&mut cut);
    let used = odori::mocap::mapping::used_markers(&cut, None).ok()?;
    Some((cut.frames.len(), markers::held_ends(&cut, &used)))
}

/// What `info` says of them.
fn held_line(m: &odori::mocap::MarkerClip) -> Option<String> {
    let (n, h) = held_ends(m)?;
    let kept = n - h.leading - h.trailing;
    let then = "every other command cuts them when it reads the take, leaving its";
    super::held_line(&h, kept, then)
}
