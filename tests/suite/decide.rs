//! SPEC §2.6: where a repeated unit starts is the user's to decide. `--explain` numbers the
//! ambiguities; `--decide` re-runs the later steps with the user's cuts and the library
//! records them. On the real hops capture, which has ambiguities in its feet.

use crate::common;

use common::odori;
use odori::analysis::library::{Ambiguity, Library};
use odori::analysis::params::AnalysisParams;
use std::collections::BTreeMap;
use std::path::Path;

use common::data;

fn analyse(decisions: &[(&str, u8)]) -> Result<Library, odori::analysis::AnalysisError> {
    let model = odori::humanoid::Model::builtin().unwrap();
    let path = data("01_01.bvh");
    let m = odori::pipeline::load_motion(&model, &path, None)
        .unwrap()
        .motion;
    let p = AnalysisParams {
        decisions: decisions.iter().map(|&(k, v)| (k.to_string(), v)).collect(),
        ..Default::default()
    };
    odori::analysis::analyze(&model, &m, "01_01.bvh", b"", p)
}

/// Every ambiguity with its effector.
fn ambiguities(lib: &Library) -> Vec<(String, Ambiguity)> {
    lib.effectors
        .iter()
        .flat_map(|(e, ea)| ea.ambiguities.iter().map(move |a| (e.clone(), a.clone())))
        .collect()
}

fn registered(lib: &Library, effector: &str, labels: &[String]) -> bool {
    lib.effectors[effector]
        .sequences
        .iter()
        .find(|s| s.labels == labels)
        .unwrap_or_else(|| panic!("{labels:?} is no sequence of {effector}"))
        .registered
}

#[test]
fn a_decision_keeps_the_other_alternative_and_the_library_records_it() {
    let base = analyse(&[]).unwrap();
    let all = ambiguities(&base);
    assert!(all.len() >= 2, "the hops capture has ambiguities: {all:?}");
    // Numbered A1… in order, each new.
    let ids: Vec<&str> = all.iter().map(|(_, a)| a.id.as_str()).collect();
    let want: Vec<String> = (1..=all.len()).map(|n| format!("A{n}")).collect();
    assert_eq!(ids, want);
    let (eff, first) = &all[0];
    assert_eq!(first.kept, first.a);
    assert!(!first.decided);
    assert!(registered(&base, eff, &first.a) && !registered(&base, eff, &first.b));
    // Rules name labels as the library does, not by an effector's internal numbering.
    for ea in base.effectors.values() {
        for s in &ea.sequences {
            assert!(!s.rule.contains(['[', '#']), "{}", s.rule);
        }
    }

    let lib = analyse(&[("A1", 2)]).unwrap();
    let decided = ambiguities(&lib);
    let (_, a1) = &decided[0];
    assert_eq!(a1.id, "A1");
    assert!(a1.decided);
    assert_eq!(a1.kept, first.b);
    assert!(
        registered(&lib, eff, &first.b),
        "the chosen alternative is registered"
    );
    assert!(!registered(&lib, eff, &first.a), "the other one is not");
    assert_eq!(
        lib.params.decisions,
        BTreeMap::from([("A1".to_string(), 2)])
    );
    // The same ambiguities, numbered the same: a decision changes what is kept, not what
    // is ambiguous.
    assert_eq!(decided.len(), all.len());
    for ((_, x), (_, y)) in decided.iter().zip(&all) {
        assert_eq!((&x.id, &x.a, &x.b), (&y.id, &y.a, &y.b));
    }
    // Choosing 1 is what was kept anyway, now recorded as decided.
    let same = analyse(&[("A1", 1)]).unwrap();
    let (_, s1) = &ambiguities(&same)[0];
    assert!(s1.decided && s1.kept == first.a);
    assert_eq!(same.primitives.len(), base.primitives.len());
}

#[test]
fn decisions_naming_no_ambiguity_or_no_alternative_are_refused() {
    let n = ambiguities(&analyse(&[]).unwrap()).len();
    let e = analyse(&[(&format!("A{}", n + 1), 1)])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!("A{}", n + 1)) && e.contains(&format!("A1–A{n}")),
        "{e}"
    );
    let e = analyse(&[("A1", 3)]).unwrap_err().to_string();
    assert!(e.contains("A1") && e.contains("1 or 2"), "{e}");
    let e = analyse(&[("X1", 1)]).unwrap_err().to_string();
    assert!(e.contains("X1"), "{e}");
}

#[test]
fn the_cli_takes_a_list_or_a_toml_file_and_explain_numbers_the_alternatives() {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("decide");
    std::fs::create_dir_all(&d).unwrap();
    let file = data("01_01.bvh");
    let file = file.to_str().unwrap();
    let (ok, text) = odori(&["analyze", file, "--explain"]);
    assert!(ok, "{text}");
    assert!(
        text.contains("A1 ambiguous at") && text.contains(" 1) ") && text.contains(" 2) "),
        "{text}"
    );
    let lib_list = d.join("list.json");
    let (ok, text) = odori(&[
        "analyze",
        file,
        "--decide",
        "A1=2, A2=1",
        "--out",
        lib_list.to_str().unwrap(),
        "--explain",
    ]);
    assert!(ok && text.contains("keeping 2 (your decision"), "{text}");
    let toml = d.join("cuts.toml");
    std::fs::write(&toml, "# my cuts\nA1 = 2\nA2 = 1\n").unwrap();
    let lib_toml = d.join("toml.json");
    let (ok, text) = odori(&[
        "analyze",
        file,
        "--decide",
        toml.to_str().unwrap(),
        "--out",
        lib_toml.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let read = |p: &Path| -> Library {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (a, b) = (read(&lib_list), read(&lib_toml));
    assert_eq!(a.params.decisions.len(), 2);
    assert_eq!(a.params.decisions, b.params.decisions);
    assert_eq!(a.primitives, b.primitives);
    std::fs::write(&toml, "A1 = 7\n").unwrap();
    let (ok, text) = odori(&["analyze", file, "--decide", toml.to_str().unwrap()]);
    assert!(
        !ok && text.contains("A1 = 7") && text.contains("1 or 2"),
        "{text}"
    );
}
