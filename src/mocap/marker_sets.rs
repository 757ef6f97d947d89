//! The marker sets labs actually use, as their vendors document them, and how a file's
//! labels are matched against them. Labels are compared by a key that ignores case and the
//! separators writers disagree on (`L_IAS`, `L.TO`, `l-asis`), after a subject or skeleton
//! prefix is removed (`Subject:LASI`, `Skeleton_1_WaistLFront`, `Matt:`). The prefix is not
//! guessed from separators alone: the prefix shared by the file's labels that makes them
//! match a known set best is the one taken, so a prefix without a separator (a subject
//! called `L` in front of `LASI`) is found too.
//!
//! Recognition names the set for `odori info` and for a useful refusal; the landmarks
//! themselves come from per-landmark alternatives (`marker_map`), so a lab's own additions
//! and omissions still map.

use std::collections::HashMap;

/// A documented marker set: `{s}` stands for the side letter (L, R); a slot with `|` is
/// satisfied by any of its names.
#[derive(Debug)]
pub struct MarkerSet {
    pub name: &'static str,
    /// Where the labels come from.
    pub source: &'static str,
    slots: &'static [&'static str],
}

impl MarkerSet {
    /// The set's markers, both sides written out (alternatives joined by `|`).
    pub fn markers(&self) -> Vec<String> {
        let mut out = Vec::new();
        for s in self.slots {
            if s.contains("{s}") {
                out.push(s.replace("{s}", "L"));
                out.push(s.replace("{s}", "R"));
            } else {
                out.push(s.to_string());
            }
        }
        out
    }
}

/// Vicon Plug-in Gait, CMU, Helen Hayes, OptiTrack Motive's and Qualisys' sets.
pub const SETS: [MarkerSet; 8] = [
    MarkerSet {
        name: "Vicon Plug-in Gait full body",
        source: "Vicon Plug-in Gait Reference Guide, marker placement (full body)",
        slots: &[
            "{s}FHD",
            "{s}BHD",
            "C7",
            "T10",
            "CLAV",
            "STRN",
            "RBAK",
            "{s}SHO",
            "{s}UPA",
            "{s}ELB",
            "{s}FRM|{s}FRA",
            "{s}WRA",
            "{s}WRB",
            "{s}FIN",
            "{s}ASI",
            "{s}PSI|SACR",
            "{s}THI",
            "{s}KNE",
            "{s}TIB",
            "{s}ANK",
            "{s}HEE",
            "{s}TOE",
        ],
    },
    MarkerSet {
        name: "Vicon Plug-in Gait lower body",
        source: "Vicon Plug-in Gait Reference Guide, marker placement (lower body)",
        slots: &[
            "{s}ASI",
            "{s}PSI|SACR",
            "{s}THI",
            "{s}KNE",
            "{s}TIB",
            "{s}ANK",
            "{s}HEE",
            "{s}TOE",
        ],
    },
    MarkerSet {
        name: "CMU Graphics Lab (41 markers)",
        source:
            "CMU Graphics Lab Motion Capture Database, marker placement guide (mocap.cs.cmu.edu)",
        slots: &[
            "{s}FHD", "{s}BHD", "C7", "T10", "CLAV", "STRN", "RBAC", "{s}SHO", "{s}UPA", "{s}ELB",
            "{s}FRM", "{s}WRA", "{s}WRB", "{s}FIN", "{s}FWT", "{s}BWT", "{s}THI", "{s}KNE",
            "{s}SHN", "{s}ANK", "{s}HEE", "{s}TOE", "{s}MT5",
        ],
    },
    MarkerSet {
        name: "Helen Hayes (Motion Analysis)",
        source: "Kadaba et al. 1990; Motion Analysis Corporation sample files",
        slots: &[
            "{s}ASI",
            "SACR|VSAC",
            "{s}THI",
            "{s}KNE",
            "{s}TIB|{s}SHA",
            "{s}ANK",
            "{s}HEE",
            "{s}TOE|{s}.TO",
        ],
    },
    MarkerSet {
        name: "OptiTrack Motive Baseline (41)",
        source: "OptiTrack Motive documentation, Marker Sets › Full Body › Baseline (41)",
        slots: &[
            "HeadTop",
            "HeadFront",
            "HeadSide",
            "BackTop",
            "Chest",
            "BackLeft",
            "BackRight",
            "Waist{s}Front",
            "Waist{s}Back",
            "{s}ShoulderBack",
            "{s}ShoulderTop",
            "{s}ElbowOut",
            "{s}UArmHigh",
            "{s}WristOut",
            "{s}WristIn",
            "{s}HandOut",
            "{s}ThighFront",
            "{s}KneeOut",
            "{s}Shin",
            "{s}AnkleOut",
            "{s}ToeOut",
            "{s}ToeIn",
            "{s}Heel",
            "{s}ToeTip",
        ],
    },
    MarkerSet {
        name: "OptiTrack Motive Conventional (39)",
        source: "OptiTrack Motive documentation, Marker Sets › Full Body › Conventional (39)",
        slots: &[
            "{s}AH", "{s}PH", "SJN", "SXS", "CV7", "TV2", "TV7", "{s}IAS", "{s}IPS", "{s}CAJ",
            "{s}HLE", "{s}UA", "{s}HM2", "{s}USP", "{s}RSP", "{s}FLE", "{s}TH", "{s}SK", "{s}TTC",
            "{s}FAL", "{s}FM2", "{s}FCC",
        ],
    },
    MarkerSet {
        name: "Qualisys Sports Marker Set",
        source: "Qualisys QTM skeleton solver, Sports Marker Set guide",
        slots: &[
            "HeadFront",
            "HeadL",
            "HeadR",
            "{s}ShoulderTop",
            "Chest",
            "{s}ElbowIn",
            "{s}ElbowOut",
            "{s}WristOut",
            "{s}WristIn",
            "Waist{s}Front",
            "{s}ThighFrontLow",
            "{s}KneeIn",
            "{s}KneeOut",
            "{s}ShinFrontHigh",
            "{s}AnkleOut",
            "{s}Forefoot5",
            "{s}Forefoot2",
            "SpineThoracic2",
            "SpineThoracic12",
            "{s}Arm",
            "WaistL",
            "WaistR",
            "WaistBack",
            "{s}Hand2",
            "{s}HeelBack",
        ],
    },
    MarkerSet {
        name: "Qualisys Animation Marker Set",
        source: "Qualisys QTM skeleton solver, Animation Marker Set guide",
        slots: &[
            "HeadL",
            "HeadTop",
            "HeadR",
            "HeadFront",
            "{s}ShoulderTop",
            "{s}ShoulderBack",
            "{s}Arm",
            "{s}ElbowOut",
            "{s}WristOut",
            "{s}WristIn",
            "{s}HandOut",
            "Chest",
            "SpineTop",
            "BackL",
            "BackR",
            "Waist{s}Front",
            "Waist{s}Back",
            "{s}Thigh",
            "{s}KneeOut",
            "{s}Shin",
            "{s}AnkleOut",
            "{s}HeelBack",
            "{s}ForefootOut",
            "{s}ToeTip",
            "{s}ForefootIn",
        ],
    },
];

/// The comparison key of a label: upper case, without `_ . - ` and spaces.
pub fn key(label: &str) -> String {
    label
        .chars()
        .filter(|c| !matches!(c, '_' | '.' | '-' | ' '))
        .flat_map(|c| c.to_uppercase())
        .collect()
}

/// A file's labels, keyed for lookup after their common prefix is removed.
#[derive(Debug, Clone)]
pub struct Labels {
    /// The subject or skeleton prefix removed (after any `name:` namespace).
    pub prefix: String,
    index: HashMap<String, usize>,
}

impl Labels {
    /// Indexes `labels`; `usable[i]` false leaves label `i` out (never measured, model
    /// output). The first usable label of a key wins.
    pub fn new(labels: &[String], usable: &[bool]) -> Labels {
        let bare: Vec<(usize, &str)> = labels
            .iter()
            .enumerate()
            .filter(|(i, _)| usable.get(*i).copied().unwrap_or(true))
            .map(|(i, l)| (i, l.rsplit_once(':').map_or(l.as_str(), |(_, n)| n)))
            .collect();
        let common = common_prefix(bare.iter().map(|(_, l)| *l));
        let mut best: Option<(usize, Labels)> = None;
        // Every prefix of the shared prefix is a candidate; the one that matches a known
        // set best is taken (the shorter one on a tie).
        let cuts: Vec<usize> = (0..=common.len())
            .filter(|&k| common.is_char_boundary(k))
            .collect();
        for k in cuts {
            let mut index = HashMap::new();
            for (i, l) in &bare {
                index.entry(key(&l[k..])).or_insert(*i);
            }
            // The separators after the prefix belong to it (keys ignore them anyway).
            let end = k + common[k..]
                .find(|c: char| !matches!(c, '_' | '.' | '-' | ' ' | ':'))
                .unwrap_or(common.len() - k);
            let cand = Labels {
                prefix: common[..end].to_string(),
                index,
            };
            let score = SETS.iter().map(|s| cand.coverage(s).0).max().unwrap_or(0);
            // A prefix must earn its place: a chance match of a marker or two (`point1`
            // read as `oint1`) does not strip anything.
            if best.as_ref().is_none_or(|(b, _)| score >= *b + 3) {
                best = Some((score, cand));
            }
        }
        best.map(|(_, l)| l).unwrap_or(Labels {
            prefix: String::new(),
            index: HashMap::new(),
        })
    }

    /// The index of the label whose key is `name`'s.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.index.get(&key(name)).copied()
    }

    /// (markers of `set` present, markers in `set`, the missing ones).
    pub fn coverage(&self, set: &MarkerSet) -> (usize, usize, Vec<String>) {
        let all = set.markers();
        let mut missing = Vec::new();
        for m in &all {
            if !m.split('|').any(|n| self.find(n).is_some()) {
                missing.push(m.replace('|', " or "));
            }
        }
        (all.len() - missing.len(), all.len(), missing)
    }
}

fn common_prefix<'a>(mut it: impl Iterator<Item = &'a str>) -> String {
    let Some(first) = it.next() else {
        return String::new();
    };
    let mut p = first.to_string();
    let mut n = 1;
    for l in it {
        n += 1;
        let k = p
            .char_indices()
            .zip(l.chars())
            .take_while(|((_, a), b)| a == b)
            .count();
        let cut = p.char_indices().nth(k).map_or(p.len(), |(i, _)| i);
        p.truncate(cut);
    }
    if n < 2 {
        String::new()
    } else {
        p
    }
}

/// Which set a file uses: the best-covered one, how well, and what it lacks.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Recognition {
    pub set: &'static str,
    pub source: &'static str,
    pub found: usize,
    pub of: usize,
    pub missing: Vec<String>,
    pub prefix: String,
    /// At least 80 % of the set's markers are there.
    pub recognised: bool,
}

/// Recognises the marker set of `labels`.
pub fn recognise(labels: &Labels) -> Recognition {
    // Among the sets that are (nearly) all there, the largest: a full-body file also holds
    // every lower-body marker. Otherwise the best-covered.
    let covered = |c: &(usize, usize, Vec<String>)| c.0 * 5 >= c.1 * 4;
    let (set, (found, of, missing)) = SETS
        .iter()
        .map(|s| (s, labels.coverage(s)))
        .max_by(|a, b| {
            let fa = a.1 .0 as f64 / a.1 .1 as f64;
            let fb = b.1 .0 as f64 / b.1 .1 as f64;
            covered(&a.1)
                .cmp(&covered(&b.1))
                .then(if covered(&a.1) && covered(&b.1) {
                    a.1 .0.cmp(&b.1 .0)
                } else {
                    fa.total_cmp(&fb).then(a.1 .0.cmp(&b.1 .0))
                })
        })
        .expect("sets exist");
    Recognition {
        set: set.name,
        source: set.source,
        found,
        of,
        recognised: found * 5 >= of * 4,
        missing,
        prefix: labels.prefix.clone(),
    }
}

impl Recognition {
    /// One line for `odori info`.
    pub fn describe(&self) -> String {
        let prefix = if self.prefix.is_empty() {
            String::new()
        } else {
            format!(", labels prefixed {:?}", self.prefix)
        };
        if self.recognised {
            let lacks = if self.missing.is_empty() {
                String::new()
            } else {
                format!("; lacks {}", self.missing.join(", "))
            };
            format!(
                "{} ({} of {} markers{prefix}){lacks}",
                self.set, self.found, self.of
            )
        } else if self.found == 0 {
            format!(
                "unknown: none of the labels belongs to a set odori knows ({})",
                known_names()
            )
        } else {
            format!(
                "unknown; nearest is {} ({} of {} markers{prefix}); it lacks {}",
                self.set,
                self.found,
                self.of,
                self.missing.join(", ")
            )
        }
    }
}

/// The known sets' names, for messages.
pub fn known_names() -> String {
    SETS.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
}
