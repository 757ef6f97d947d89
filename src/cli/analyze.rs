use anyhow::Context;
use odori::analysis::{self, library::Library, params::AnalysisParams};
use odori::humanoid::Model;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub input: super::args::MotionIn,
    /// Where to write the primitive library (JSON).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw the timeline (the paper's Fig. 5): SVG when the name ends in .svg, else PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print a short human summary.
    #[arg(long)]
    pub explain: bool,
    /// Gaussian smoothing σ, seconds.
    #[arg(long, allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Label threshold: normalised DTW distance, metres.
    #[arg(long, allow_negative_numbers = true)]
    pub threshold: Option<f64>,
    /// Cut in real time instead of on the motion's own clock (the default, which cuts and
    /// labels a phrase repeated slower or faster as the original).
    #[arg(long)]
    pub no_tempo: bool,
    /// Cut the ambiguities that `--explain` numbers: `A3=2,A5=1` (1 keeps the first
    /// alternative, 2 the second), or a TOML file of such lines (`A3 = 2`).
    #[arg(long, value_name = "A3=2,… | FILE.toml")]
    pub decide: Option<String>,
    /// Which body's points are segmented and labelled: the `capture`'s own wrists and
    /// ankles (scaled to the humanoid's size), or the retargeted `humanoid`'s palms and
    /// soles; `auto` is the capture's wherever the file has them (the better on the repeats
    /// benchmark, BENCHMARKS.md). Primitives are averaged on the humanoid either way.
    #[arg(long, value_enum, default_value = "auto")]
    pub body: BodyArg,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum BodyArg {
    Auto,
    Humanoid,
    Capture,
}

/// The decisions of `--decide`: a list, or a TOML file of `A3 = 2` lines.
fn decisions(arg: &str) -> anyhow::Result<std::collections::BTreeMap<String, u8>> {
    let path = std::path::Path::new(arg);
    if !arg.contains('=') || path.is_file() {
        let text = std::fs::read_to_string(path).with_context(|| {
            format!("{arg}: neither a list such as A3=2,A5=1 nor a readable decisions file")
        })?;
        let table: toml::Table =
            toml::from_str(&text).with_context(|| format!("{arg}: not a TOML table"))?;
        return table
            .iter()
            .map(|(k, v)| match v.as_integer() {
                Some(c @ 1..=2) => Ok((k.clone(), c as u8)),
                _ => anyhow::bail!("{arg}: {k} = {v}: choose alternative 1 or 2"),
            })
            .collect();
    }
    Ok(AnalysisParams::parse_decisions(arg)?)
}

pub fn run(a: AnalyzeArgs) -> anyhow::Result<()> {
    let model = Model::builtin()?;
    let bytes = std::fs::read(&a.input.motion)
        .with_context(|| format!("{}: cannot read", a.input.motion.display()))?;
    let loaded = super::load_bytes(&model, &bytes, &a.input.motion, a.input.mapping.as_deref())?;
    let mut p = AnalysisParams::default();
    if let Some(s) = a.sigma {
        p = p.sigma_s(s);
    }
    if let Some(t) = a.threshold {
        p = p.label_threshold(t);
    }
    if let Some(d) = &a.decide {
        p.decisions = decisions(d)?;
    }
    p.tempo = !a.no_tempo;
    let name = a.input.motion.file_name().map_or_else(
        || a.input.motion.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let recorded = odori::pipeline::recorded_effectors(&loaded);
    // A long capture (a whole performance) takes seconds to minutes: say so while it runs.
    let minutes = loaded.motion.duration() as f64 / 60.0;
    let spinner = (minutes > 2.0).then(|| {
        let pb = indicatif::ProgressBar::new_spinner();
        pb.set_message(format!("analysing {minutes:.0} minutes of capture"));
        pb.enable_steady_tick(std::time::Duration::from_millis(200));
        pb
    });
    let own = match a.body {
        BodyArg::Humanoid => None,
        BodyArg::Auto => odori::pipeline::own_points(&loaded),
        BodyArg::Capture => Some(odori::pipeline::own_points(&loaded).with_context(|| {
            format!(
                "{}: --body capture: the file has no capture points of its own (a humanoid motion, or no hip landmarks)",
                a.input.motion.display()
            )
        })?),
    };
    let lib = analysis::analyze_body(
        &model,
        &loaded.motion,
        own.as_ref(),
        &name,
        &bytes,
        p,
        recorded,
    )?;
    if let Some(pb) = spinner {
        pb.finish_and_clear();
    }
    if let Some(out) = &a.out {
        let json = serde_json::to_string_pretty(&lib)?;
        odori::output::write_atomic(out, json.as_bytes())?;
        eprintln!("odori: wrote the library to {}", out.display());
    }
    if let Some(path) = &a.plot {
        analysis::plot::timeline(&lib).save(path)?;
        eprintln!("odori: wrote the timeline to {}", path.display());
    }
    if a.explain || (a.out.is_none() && a.plot.is_none()) {
        explain(&lib);
    }
    Ok(())
}

/// The short human summary of a library.
pub fn explain(lib: &Library) {
    let segs: usize = lib.effectors.values().map(|e| e.segments.len()).sum();
    println!(
        "{}: {} frames at {:.1} frames/s — {segs} minimum segments, {} labels, {} primitives",
        lib.source.file,
        lib.source.frames,
        lib.source.frame_rate,
        lib.labels.len(),
        lib.primitives.len()
    );
    for (name, e) in &lib.effectors {
        if !e.recorded {
            println!("  {name:<10} not recorded (the capture has no markers or joints for it)");
            continue;
        }
        let seq: Vec<&str> = e.segments.iter().map(|s| s.label.as_str()).collect();
        println!(
            "  {name:<10} {:>3} segments: {}",
            e.segments.len(),
            seq.join(" ")
        );
        let mut reg: Vec<_> = e.sequences.iter().filter(|s| s.registered).collect();
        reg.sort_by_key(|s| std::cmp::Reverse(s.support * s.labels.len()));
        for s in reg.iter().take(3) {
            let times: Vec<String> = s
                .occurrences
                .iter()
                .take(6)
                .map(|o| format!("{:.2}s", o.start_s))
                .collect();
            println!(
                "             pattern {} ×{} (level {}) at {}",
                s.labels.join(" "),
                s.support,
                s.level,
                times.join(", ")
            );
        }
        for amb in &e.ambiguities {
            // Each alternative with where it occurs, so the user can look before choosing.
            let alt = |labels: &[String]| {
                let at: Vec<String> = e
                    .sequences
                    .iter()
                    .find(|s| s.labels == labels)
                    .map(|s| {
                        s.occurrences
                            .iter()
                            .take(6)
                            .map(|o| format!("{:.2}s", o.start_s))
                            .collect()
                    })
                    .unwrap_or_default();
                format!("{} at {}", labels.join(" "), at.join(", "))
            };
            let which = if amb.kept == amb.a { 1 } else { 2 };
            println!(
                "             {} ambiguous at {:.2}s: 1) {}  2) {} — keeping {which} ({}; --decide {}={} keeps the other)",
                amb.id,
                amb.at.start_s,
                alt(&amb.a),
                alt(&amb.b),
                if amb.decided {
                    "your decision"
                } else if which == 1 {
                    "the more frequent"
                } else {
                    "another decision dropped the first"
                },
                amb.id,
                3 - which
            );
        }
    }
    for p in &lib.primitives {
        let members: Vec<String> = p
            .members
            .iter()
            .map(|m| format!("{} {}", m.effector, m.labels.join(" ")))
            .collect();
        let times: Vec<String> = p
            .occurrences
            .iter()
            .take(6)
            .map(|o| format!("{:.2}–{:.2}s", o.start_s, o.end_s))
            .collect();
        println!(
            "  {}: {} — ×{} at {}",
            p.name,
            members.join(" + "),
            p.occurrences.len(),
            times.join(", ")
        );
    }
}
