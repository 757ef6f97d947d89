//! The C3D file format itself (c3d.org, "The C3D File Format User Guide"), as far as odori
//! needs it: the header, the parameter section as a list of typed records, and the 3-D
//! point samples with their residual words, for Intel, DEC and SGI/MIPS files.
//!
//! Why odori reads these bytes itself rather than through `c3dio` (kept as a
//! dev-dependency, to cross-check positions in the tests): c3dio 0.8 interprets every group
//! it knows (force platforms, analog, events) before it returns anything, so one odd group
//! refuses the whole file — 17 of the 98 c3d.org sample files, a Motion Analysis EVaRT file
//! among them — and it decodes a float file's residual word as a signed byte multiplied by
//! the (negative) scale, which marks good samples of CMU's captures as missing and missing
//! ones as good. Here only the POINT samples are decoded; every other group is kept as raw
//! parameters, and a damaged record ends the parameter walk with a warning, not an error.

/// Byte order and float format of a file (parameter section byte 4: 84, 85, 86).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn from_byte(b: u8) -> Option<Processor> {
        match b {
            84 => Some(Processor::Intel),
            85 => Some(Processor::Dec),
            86 => Some(Processor::Mips),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Processor::Intel => "Intel",
            Processor::Dec => "DEC",
            Processor::Mips => "SGI/MIPS",
        }
    }

    pub fn u16(self, b: &[u8]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes([b[0], b[1]]),
            _ => u16::from_le_bytes([b[0], b[1]]),
        }
    }

    pub fn i16(self, b: &[u8]) -> i16 {
        self.u16(b) as i16
    }

    /// DEC (VAX F) floats are IEEE bit patterns with the 16-bit words swapped and an
    /// exponent bias two higher: swap, then divide by 4.
    pub fn f32(self, b: &[u8]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Mips => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        }
    }
}

/// The 512-byte header's fields that odori uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    pub parameter_block: usize,
    pub points: usize,
    /// Analog samples stored after each frame's points (all channels).
    pub analog_per_frame: usize,
    pub first_frame: usize,
    pub last_frame: usize,
    /// Negative: samples are floats; positive: 16-bit integers times this.
    pub scale: f32,
    pub data_block: usize,
    pub rate: f32,
}

/// One parameter record: `GROUP:NAME`, its type (-1 char, 1 byte, 2 int16, 4 float),
/// dimensions, and raw data bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub group: String,
    pub name: String,
    pub kind: i8,
    pub dims: Vec<usize>,
    pub data: Vec<u8>,
}

/// A parsed file: header, processor, parameters and the raw data section.
#[derive(Debug, Clone)]
pub struct C3dFile<'a> {
    pub header: Header,
    pub processor: Processor,
    pub params: Vec<Param>,
    pub data: &'a [u8],
    /// Where the data section starts in the file.
    pub data_offset: usize,
    /// Problems in the parameter section that did not stop the read.
    pub warnings: Vec<String>,
}

/// What went wrong, and at which byte.
#[derive(Debug, Clone, PartialEq)]
pub struct FormatError {
    pub byte: u64,
    pub what: String,
}

fn fail<T>(byte: usize, what: impl Into<String>) -> Result<T, FormatError> {
    Err(FormatError {
        byte: byte as u64,
        what: what.into(),
    })
}

/// Reads the header and the parameter section; the point data is decoded by [`points`].
pub fn parse(bytes: &[u8]) -> Result<C3dFile<'_>, FormatError> {
    if bytes.len() < 512 || bytes[1] != 0x50 {
        return fail(1, "no C3D header (byte 2 must be 0x50): not a C3D file");
    }
    let parameter_block = bytes[0] as usize;
    let pstart = parameter_block.saturating_sub(1) * 512;
    if parameter_block == 0 || bytes.len() < pstart + 512 {
        return fail(
            0,
            format!("the parameter section (block {parameter_block}) lies outside the file"),
        );
    }
    let processor = Processor::from_byte(bytes[pstart + 3]).ok_or(FormatError {
        byte: (pstart + 3) as u64,
        what: format!(
            "unknown processor type {} (84 Intel, 85 DEC, 86 SGI/MIPS)",
            bytes[pstart + 3]
        ),
    })?;
    let p = processor;
    let header = Header {
        parameter_block,
        points: p.u16(&bytes[2..4]) as usize,
        analog_per_frame: p.u16(&bytes[4..6]) as usize,
        first_frame: p.u16(&bytes[6..8]) as usize,
        last_frame: p.u16(&bytes[8..10]) as usize,
        scale: p.f32(&bytes[12..16]),
        data_block: p.u16(&bytes[16..18]) as usize,
        rate: p.f32(&bytes[20..24]),
    };
    // The parameter section runs up to the data; its own block count (byte 3) is wrong in
    // some writers' files, so it is used only when the data block is not after it.
    let blocks = bytes[pstart + 2] as usize;
    let data_offset = header.data_block.saturating_sub(1) * 512;
    let pend = if header.data_block > parameter_block && data_offset <= bytes.len() {
        data_offset
    } else {
        (pstart + blocks.max(1) * 512).min(bytes.len())
    };
    if header.data_block == 0 || data_offset > bytes.len() {
        return fail(
            16,
            format!(
                "the data section (block {}) lies outside the file of {} bytes",
                header.data_block,
                bytes.len()
            ),
        );
    }
    let (params, warnings) = parameters(&bytes[..pend], pstart + 4, p);
    Ok(C3dFile {
        header,
        processor,
        params,
        data: &bytes[data_offset..],
        data_offset,
        warnings,
    })
}

/// Walks the parameter records from `start`. A record that runs past the section ends the
/// walk: what came before is kept and the damage is reported.
fn parameters(b: &[u8], start: usize, p: Processor) -> (Vec<Param>, Vec<String>) {
    let mut groups: Vec<(i8, String)> = Vec::new();
    let mut raw: Vec<(i8, Param)> = Vec::new();
    let mut warnings = Vec::new();
    let mut i = start;
    let damaged = |i: usize, what: &str| {
        format!(
            "parameter section damaged at byte {i} ({what}); the parameters after it are ignored"
        )
    };
    while i + 2 <= b.len() {
        let n = (b[i] as i8).unsigned_abs() as usize;
        let id = b[i + 1] as i8;
        if n == 0 || id == 0 {
            break;
        }
        let off = i + 2 + n;
        if off + 2 > b.len() {
            warnings.push(damaged(i, "a name runs past the section"));
            break;
        }
        let name = String::from_utf8_lossy(&b[i + 2..off]).trim().to_string();
        let next = p.i16(&b[off..off + 2]);
        let body = off + 2;
        if id > 0 {
            match param_body(b, body, p) {
                Some((kind, dims, data)) => raw.push((
                    id,
                    Param {
                        group: String::new(),
                        name,
                        kind,
                        dims,
                        data,
                    },
                )),
                None => {
                    warnings.push(damaged(
                        i,
                        &format!("parameter {name} runs past the section"),
                    ));
                    break;
                }
            }
        } else {
            groups.push((-id, name));
        }
        if next <= 0 {
            break;
        }
        i = off + next as usize;
    }
    let params = raw
        .into_iter()
        .map(|(id, mut prm)| {
            prm.group = groups
                .iter()
                .find(|(g, _)| *g == id)
                .map(|(_, n)| n.clone())
                .unwrap_or_else(|| format!("GROUP{id}"));
            prm
        })
        .collect();
    (params, warnings)
}

type Body = (i8, Vec<usize>, Vec<u8>);

fn param_body(b: &[u8], at: usize, _p: Processor) -> Option<Body> {
    let kind = *b.get(at)? as i8;
    let ndims = *b.get(at + 1)? as usize;
    let dims: Vec<usize> = b
        .get(at + 2..at + 2 + ndims)?
        .iter()
        .map(|&d| d as usize)
        .collect();
    let width = match kind {
        -1 | 1 => 1,
        2 => 2,
        4 => 4,
        _ => return None,
    };
    let count: usize = dims.iter().product();
    let start = at + 2 + ndims;
    let data = b.get(start..start + count * width)?.to_vec();
    Some((kind, dims, data))
}

impl C3dFile<'_> {
    pub fn param(&self, group: &str, name: &str) -> Option<&Param> {
        self.params
            .iter()
            .find(|p| p.group.eq_ignore_ascii_case(group) && p.name.eq_ignore_ascii_case(name))
    }

    /// A character parameter as strings (first dimension is the string length), trimmed of
    /// spaces and NULs.
    pub fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        let prm = self.param(group, name)?;
        if prm.kind != -1 {
            return None;
        }
        let len = prm.dims.first().copied().unwrap_or(prm.data.len()).max(1);
        Some(
            prm.data
                .chunks(len)
                .map(|c| {
                    String::from_utf8_lossy(c)
                        .trim_matches(|ch: char| ch == '\0' || ch.is_whitespace())
                        .to_string()
                })
                .collect(),
        )
    }

    /// A numeric parameter as numbers, whatever its stored type.
    pub fn numbers(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        let prm = self.param(group, name)?;
        let p = self.processor;
        Some(match prm.kind {
            1 => prm.data.iter().map(|&v| v as f64).collect(),
            2 => prm.data.chunks(2).map(|c| p.i16(c) as f64).collect(),
            4 => prm.data.chunks(4).map(|c| p.f32(c) as f64).collect(),
            _ => return None,
        })
    }

    /// Labels of `POINT:LABELS` and its continuations `LABELS2`, `LABELS3`… (files with
    /// more than 255 points).
    pub fn point_labels(&self) -> Vec<String> {
        let mut out = self.strings("POINT", "LABELS").unwrap_or_default();
        for k in 2..100 {
            match self.strings("POINT", &format!("LABELS{k}")) {
                Some(more) => out.extend(more),
                None => break,
            }
        }
        out
    }
}

/// One decoded sample: position in file units, and whether the file marks it measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub position: [f32; 3],
    pub measured: bool,
    /// Residual in file units (0 where none is stored).
    pub residual: f32,
}

/// The point layout decided from header and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub points: usize,
    pub frames: usize,
    pub float: bool,
    /// Integer samples are multiplied by this (positive).
    pub scale: f32,
    pub bytes_per_frame: usize,
}

/// Decodes the point samples, frame by frame. A sample is measured unless its residual word
/// is negative (the C3D convention), it is not finite, or it is exactly (0, 0, 0) — the way
/// several systems write a marker they did not see.
pub fn points(file: &C3dFile<'_>, layout: &Layout) -> Vec<Vec<Sample>> {
    let p = file.processor;
    let w = if layout.float { 4 } else { 2 };
    let mut out = Vec::with_capacity(layout.frames);
    for f in 0..layout.frames {
        let frame = &file.data[f * layout.bytes_per_frame..];
        let mut row = Vec::with_capacity(layout.points);
        for m in 0..layout.points {
            let s = &frame[m * 4 * w..(m + 1) * 4 * w];
            let (xyz, word) = if layout.float {
                let v = [p.f32(&s[0..4]), p.f32(&s[4..8]), p.f32(&s[8..12])];
                (v, p.f32(&s[12..16]))
            } else {
                let v = [
                    p.i16(&s[0..2]) as f32 * layout.scale,
                    p.i16(&s[2..4]) as f32 * layout.scale,
                    p.i16(&s[4..6]) as f32 * layout.scale,
                ];
                (v, p.i16(&s[6..8]) as f32)
            };
            let finite = xyz.iter().all(|v| v.is_finite()) && word.is_finite();
            let zero = xyz == [0.0, 0.0, 0.0];
            let measured = finite && word >= 0.0 && !zero;
            let residual = if measured {
                ((word as i32) & 0xff) as f32 * layout.scale.abs()
            } else {
                0.0
            };
            row.push(Sample {
                position: xyz,
                measured,
                residual,
            });
        }
        out.push(row);
    }
    out
}
