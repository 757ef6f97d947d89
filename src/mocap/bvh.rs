//! BVH, the skeletal exchange format every mocap tool writes: reader and writer. The reader
//! takes any channel order per joint, End Sites, tabs, Windows line ends, and a declared
//! frame count that disagrees with the rows (a warning; the rows win). It never trusts a
//! number from the file for an allocation and never recurses, so no input can make it
//! panic or exhaust memory; every error names the line.

use super::clip::{Axes, Channel, SkelJoint, SkeletonClip};
use super::error::{Location, MocapError};
use super::units;
use std::fmt::Write as _;
use std::path::Path;

/// At most this many joints (real skeletons have < 200).
const MAX_JOINTS: usize = 10_000;

struct Tokens<'a> {
    items: Vec<(&'a str, usize)>,
    pos: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self) -> Option<(&'a str, usize)> {
        let t = self.items.get(self.pos).copied();
        self.pos += 1;
        t
    }
    fn last_line(&self) -> usize {
        self.items.last().map_or(1, |t| t.1)
    }
}

/// Parses BVH text. `file` names the source in messages.
pub fn parse(bytes: &[u8], file: &Path) -> Result<SkeletonClip, MocapError> {
    let err = |at, what: String| MocapError::parse(file, at, what);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(err(Location::File, "the file is empty".into()));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        err(
            Location::Byte(e.valid_up_to() as u64),
            "not a text file (invalid UTF-8): not BVH".into(),
        )
    })?;
    if let Some(i) = text.find('\0') {
        return Err(err(
            Location::Byte(i as u64),
            "binary data (NUL byte): not BVH".into(),
        ));
    }
    let lines: Vec<&str> = text.lines().collect();
    // The hierarchy runs up to the line that starts with MOTION.
    let motion_line = lines
        .iter()
        .position(|l| l.trim_start().to_ascii_uppercase().starts_with("MOTION"));
    let hier_end = motion_line.unwrap_or(lines.len());
    let mut items = Vec::new();
    for (i, l) in lines[..hier_end].iter().enumerate() {
        for t in l.split_whitespace() {
            items.push((t, i + 1));
        }
    }
    let mut tk = Tokens { items, pos: 0 };
    let (joints, channels) = parse_hierarchy(&mut tk, file)?;
    let motion_line = motion_line.ok_or_else(|| {
        err(
            Location::Line(lines.len()),
            "no MOTION section: the file ends after the hierarchy".into(),
        )
    })?;
    let mut clip = SkeletonClip {
        source: file.to_path_buf(),
        joints,
        frame_time: 0.0,
        frames: Vec::new(),
        declared_frames: 0,
        to_metres: 1.0,
        axes: Axes::y_up(),
        conversions: Vec::new(),
        warnings: Vec::new(),
    };
    parse_motion(&lines, motion_line, channels, &mut clip)?;
    units::normalise_skeleton(&mut clip);
    Ok(clip)
}

fn parse_hierarchy(
    tk: &mut Tokens<'_>,
    file: &Path,
) -> Result<(Vec<SkelJoint>, usize), MocapError> {
    let err = |line, what: String| MocapError::parse(file, Location::Line(line), what);
    let eof = |tk: &Tokens<'_>, what: &str| {
        err(
            tk.last_line(),
            format!("unexpected end of the hierarchy: expected {what}"),
        )
    };
    match tk.next() {
        Some((t, _)) if t.eq_ignore_ascii_case("HIERARCHY") => {}
        Some((t, l)) => {
            return Err(err(
                l,
                format!("expected HIERARCHY, found {t:?}: not a BVH file"),
            ))
        }
        None => return Err(err(1, "expected HIERARCHY: not a BVH file".into())),
    }
    let mut joints: Vec<SkelJoint> = Vec::new();
    // Stack of open blocks: Some(joint index) or None for an End Site.
    let mut stack: Vec<Option<usize>> = Vec::new();
    let mut channels = 0usize;
    let mut roots = 0;
    loop {
        let Some((t, line)) = tk.next() else {
            if stack.is_empty() && !joints.is_empty() {
                break;
            }
            return Err(eof(tk, "'}' closing a joint"));
        };
        let upper = t.to_ascii_uppercase();
        match upper.as_str() {
            "ROOT" | "JOINT" => {
                if upper == "ROOT" {
                    roots += 1;
                    if roots > 1 || !stack.is_empty() {
                        return Err(err(
                            line,
                            "a second ROOT: odori reads one skeleton per file".into(),
                        ));
                    }
                } else if stack.is_empty() {
                    return Err(err(line, "JOINT outside the ROOT's braces".into()));
                }
                if matches!(stack.last(), Some(None)) {
                    return Err(err(line, "a JOINT inside an End Site".into()));
                }
                let (name, _) = tk.next().ok_or_else(|| eof(tk, "a joint name"))?;
                if name == "{" {
                    return Err(err(line, format!("{t} without a name")));
                }
                expect(tk, "{", file)?;
                if joints.len() >= MAX_JOINTS {
                    return Err(err(line, format!("more than {MAX_JOINTS} joints")));
                }
                if joints.iter().any(|j| j.name == name) {
                    return Err(err(line, format!("joint name {name:?} used twice")));
                }
                let parent = stack.last().copied().flatten();
                joints.push(SkelJoint {
                    name: name.to_string(),
                    parent,
                    offset: [0.0; 3],
                    channels: Vec::new(),
                    end_site: None,
                    first_channel: channels,
                });
                stack.push(Some(joints.len() - 1));
            }
            "END" => {
                let (site, _) = tk.next().ok_or_else(|| eof(tk, "Site"))?;
                if !site.eq_ignore_ascii_case("SITE") {
                    return Err(err(
                        line,
                        format!("expected 'End Site', found 'End {site}'"),
                    ));
                }
                let Some(Some(_)) = stack.last() else {
                    return Err(err(line, "End Site outside a joint".into()));
                };
                expect(tk, "{", file)?;
                stack.push(None);
            }
            "OFFSET" => {
                let mut v = [0.0; 3];
                for c in &mut v {
                    *c = number(tk, file, "an OFFSET value")?;
                }
                match stack.last() {
                    Some(Some(j)) => joints[*j].offset = v,
                    Some(None) => {
                        let owner = stack
                            .iter()
                            .rev()
                            .find_map(|s| *s)
                            .expect("End Site has an owner");
                        joints[owner].end_site = Some(v);
                    }
                    None => return Err(err(line, "OFFSET outside a joint".into())),
                }
            }
            "CHANNELS" => {
                let Some(Some(j)) = stack.last().copied() else {
                    return Err(err(line, "CHANNELS outside a joint".into()));
                };
                let (n, nl) = tk.next().ok_or_else(|| eof(tk, "a channel count"))?;
                let n: usize = n
                    .parse()
                    .map_err(|_| err(nl, format!("channel count {n:?} is not a whole number")))?;
                if n > 6 {
                    return Err(err(
                        nl,
                        format!("{n} channels on joint {:?}: at most 6", joints[j].name),
                    ));
                }
                if !joints[j].channels.is_empty() {
                    return Err(err(
                        line,
                        format!("joint {:?} has two CHANNELS lines", joints[j].name),
                    ));
                }
                for _ in 0..n {
                    let (c, cl) = tk.next().ok_or_else(|| eof(tk, "a channel name"))?;
                    let ch = Channel::parse(c).ok_or_else(|| {
                        err(
                            cl,
                            format!(
                                "{c:?} is not a channel (CHANNELS {n} on {:?} lists fewer names?)",
                                joints[j].name
                            ),
                        )
                    })?;
                    joints[j].channels.push(ch);
                }
                joints[j].first_channel = channels;
                channels += n;
            }
            "}" => {
                if stack.pop().is_none() {
                    return Err(err(line, "'}' without an open joint".into()));
                }
                if stack.is_empty() {
                    // The ROOT closed; anything but the end of the hierarchy is an error.
                    if let Some((t, l)) = tk.next() {
                        return Err(err(l, format!("{t:?} after the ROOT's closing brace")));
                    }
                    break;
                }
            }
            _ => return Err(err(line, format!("unexpected {t:?} in the hierarchy"))),
        }
    }
    if joints.is_empty() {
        return Err(err(tk.last_line(), "the hierarchy has no joints".into()));
    }
    // Channel indices follow declaration order (joints appear in file order).
    let mut next = 0;
    for j in &mut joints {
        j.first_channel = next;
        next += j.channels.len();
    }
    Ok((joints, channels))
}

fn expect(tk: &mut Tokens<'_>, want: &str, file: &Path) -> Result<(), MocapError> {
    match tk.next() {
        Some((t, _)) if t == want => Ok(()),
        Some((t, l)) => Err(MocapError::parse(
            file,
            Location::Line(l),
            format!("expected {want:?}, found {t:?}"),
        )),
        None => Err(MocapError::parse(
            file,
            Location::Line(tk.last_line()),
            format!("unexpected end: expected {want:?}"),
        )),
    }
}

fn number(tk: &mut Tokens<'_>, file: &Path, what: &str) -> Result<f64, MocapError> {
    let (t, l) = tk.next().ok_or_else(|| {
        MocapError::parse(
            file,
            Location::Line(tk.last_line()),
            format!("unexpected end: expected {what}"),
        )
    })?;
    let v: f64 = t.parse().map_err(|_| {
        MocapError::parse(
            file,
            Location::Line(l),
            format!("expected {what}, found {t:?}"),
        )
    })?;
    if !v.is_finite() {
        return Err(MocapError::parse(
            file,
            Location::Line(l),
            format!("{what} {t:?} is not a finite number"),
        ));
    }
    Ok(v)
}

fn parse_motion(
    lines: &[&str],
    start: usize,
    channels: usize,
    clip: &mut SkeletonClip,
) -> Result<(), MocapError> {
    let file = clip.source.clone();
    let err = |line: usize, what: String| MocapError::parse(&file, Location::Line(line + 1), what);
    let mut i = start + 1;
    let header = |i: &mut usize, key: &str| -> Result<String, MocapError> {
        while *i < lines.len() && lines[*i].trim().is_empty() {
            *i += 1;
        }
        let l = lines
            .get(*i)
            .ok_or_else(|| err(*i, format!("the file ends before '{key}'")))?;
        let t = l.trim();
        let (k, v) = t
            .split_once(':')
            .ok_or_else(|| err(*i, format!("expected '{key}: …', found {t:?}")))?;
        let norm = |s: &str| {
            s.split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
                .to_ascii_lowercase()
        };
        if norm(k) != key.to_ascii_lowercase() {
            return Err(err(*i, format!("expected '{key}: …', found {t:?}")));
        }
        *i += 1;
        Ok(v.trim().to_string())
    };
    let frames_text = header(&mut i, "Frames")?;
    let declared: u64 = frames_text.parse().map_err(|_| {
        err(
            i - 1,
            format!("frame count {frames_text:?} is not a whole number"),
        )
    })?;
    let time_text = header(&mut i, "Frame Time")?;
    let frame_time: f64 = time_text
        .parse()
        .map_err(|_| err(i - 1, format!("frame time {time_text:?} is not a number")))?;
    if !frame_time.is_finite() || frame_time <= 0.0 {
        return Err(err(
            i - 1,
            format!("frame time {time_text} s must be a positive number"),
        ));
    }
    if frame_time < 1e-5 {
        return Err(err(
            i - 1,
            format!("frame time {time_text} s means over 100 000 frames/s"),
        ));
    }
    clip.frame_time = frame_time;
    clip.declared_frames = declared;
    clip.frames.reserve(declared.min(100_000) as usize);
    for (k, l) in lines.iter().enumerate().skip(i) {
        let t = l.trim();
        if t.is_empty() {
            continue;
        }
        let frame = clip.frames.len();
        let mut row = Vec::with_capacity(channels);
        for (c, tok) in t.split_whitespace().enumerate() {
            let v: f64 = tok.parse().map_err(|_| {
                err(
                    k,
                    format!("frame {frame}, value {}: {tok:?} is not a number", c + 1),
                )
            })?;
            if !v.is_finite() {
                return Err(err(
                    k,
                    format!(
                        "frame {frame}, value {}: {tok:?} is not a finite number",
                        c + 1
                    ),
                ));
            }
            if row.len() == channels {
                row.push(v); // counted below
                break;
            }
            row.push(v);
        }
        if row.len() != channels {
            let found = t.split_whitespace().count();
            return Err(err(
                k,
                format!(
                    "frame {frame}: {found} values, but the hierarchy declares {channels} channels"
                ),
            ));
        }
        clip.frames.push(row);
    }
    if clip.frames.is_empty() {
        return Err(err(
            lines.len().saturating_sub(1),
            format!("no frames (the header declares {declared})"),
        ));
    }
    if clip.frames.len() as u64 != declared {
        clip.warnings.push(format!(
            "the header declares {declared} frames but the file has {}; using the {} present",
            clip.frames.len(),
            clip.frames.len()
        ));
    }
    Ok(())
}

/// Reads a BVH file.
pub fn read(path: &Path) -> Result<SkeletonClip, MocapError> {
    let bytes = super::read_file(path)?;
    parse(&bytes, path)
}

/// Writes a clip as BVH text in its file units and axes. Values are written in Rust's
/// shortest round-trip form, so reading the text back gives the same numbers exactly.
pub fn write(clip: &SkeletonClip) -> String {
    let mut s = String::from("HIERARCHY\n");
    let children = |p: usize| {
        clip.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == Some(p))
            .map(|(i, _)| i)
    };
    // Iterative depth-first walk: (joint, depth, opened?).
    let mut stack: Vec<(usize, usize, bool)> = clip
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.parent.is_none())
        .map(|(i, _)| (i, 0, false))
        .collect();
    while let Some((j, depth, opened)) = stack.pop() {
        let pad = "  ".repeat(depth);
        let joint = &clip.joints[j];
        if opened {
            if let Some(e) = joint.end_site {
                let _ = writeln!(
                    s,
                    "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {} {} {}\n{pad}  }}",
                    e[0], e[1], e[2]
                );
            }
            let _ = writeln!(s, "{pad}}}");
            continue;
        }
        let kw = if joint.parent.is_none() {
            "ROOT"
        } else {
            "JOINT"
        };
        let o = joint.offset;
        let _ = writeln!(
            s,
            "{pad}{kw} {}\n{pad}{{\n{pad}  OFFSET {} {} {}",
            joint.name, o[0], o[1], o[2]
        );
        if !joint.channels.is_empty() {
            let names: Vec<&str> = joint.channels.iter().map(|c| c.name()).collect();
            let _ = writeln!(s, "{pad}  CHANNELS {} {}", names.len(), names.join(" "));
        }
        stack.push((j, depth, true));
        let kids: Vec<usize> = children(j).collect();
        for k in kids.into_iter().rev() {
            stack.push((k, depth + 1, false));
        }
    }
    let _ = writeln!(
        s,
        "MOTION\nFrames: {}\nFrame Time: {}",
        clip.frames.len(),
        clip.frame_time
    );
    for row in &clip.frames {
        let vals: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        s.push_str(&vals.join(" "));
        s.push('\n');
    }
    s
}
