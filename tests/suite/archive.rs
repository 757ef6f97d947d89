//! The archive on the real files: persistence, duplicates, migration, transactions, and
//! search by example — a snippet finds itself, a mirrored copy is found and marked, a
//! time-stretched copy is found, and pruned search equals brute force.

use odori::analysis::frames::EFFECTORS;
use odori::archive::search::search;
use odori::archive::{prepare, query_trajectory, Archive, ArchiveError, Query, SearchParams};
use odori::humanoid::{Model, Motion};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| Model::builtin().unwrap())
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn fresh(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

const FILES: [&str; 4] = [
    "01_01.bvh",
    "cmu_05_02_pirouette.bvh",
    "test_mocapbank.bvh",
    "treadmill_events.c3d",
];

fn motion(name: &str) -> Motion {
    odori::pipeline::load_motion(model(), &data(name), None)
        .unwrap()
        .motion
}

fn add_file(a: &mut Archive, name: &str) -> String {
    let bytes = std::fs::read(data(name)).unwrap();
    let p = prepare(
        model(),
        &motion(name),
        name,
        &data(name).display().to_string(),
        "bvh",
        &bytes,
    )
    .unwrap();
    a.add(&p).unwrap()
}

fn add_motion(a: &mut Archive, name: &str, m: &Motion) {
    let bytes = odori::humanoid::export::to_csv(model(), m);
    let p = prepare(model(), m, name, name, "csv", bytes.as_bytes()).unwrap();
    a.add(&p).unwrap();
}

/// The real files, added once.
fn real_archive() -> &'static Path {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        let d = fresh("archive-real");
        let mut a = Archive::init(&d).unwrap();
        for f in FILES {
            add_file(&mut a, f);
        }
        d
    })
}

fn query(file: &str, effector: usize, frames: std::ops::Range<usize>) -> Query {
    let effector = EFFECTORS[effector];
    let t = query_trajectory(model(), &motion(file), effector, frames).unwrap();
    Query {
        effector,
        points: t.points,
        rate: t.rate,
    }
}

fn run(a: &Archive, q: &Query, top: usize, brute: bool) -> Vec<odori::archive::Match> {
    let stored = a.trajectories(q.effector.is_hand()).unwrap();
    let p = SearchParams {
        top,
        brute_force: brute,
        ..SearchParams::default()
    };
    search(q, &stored, &p).unwrap().0
}

#[test]
fn captures_persist_and_duplicates_are_refused() {
    let d = real_archive();
    let mut a = Archive::open(d).unwrap();
    let list = a.list().unwrap();
    assert_eq!(list.len(), 4);
    let hops = list.iter().find(|c| c.name == "01_01.bvh").unwrap();
    assert_eq!(hops.frames, 2752);
    assert!(hops.segments > 100 && hops.primitives > 0, "{hops:?}");
    assert_eq!(hops.sha256.len(), 64);
    let lib = a.library("01_01.bvh").unwrap().unwrap();
    assert_eq!(lib.primitives.len(), hops.primitives);
    // The same bytes again: refused, by name.
    let bytes = std::fs::read(data("01_01.bvh")).unwrap();
    let p = prepare(
        model(),
        &motion("01_01.bvh"),
        "copy.bvh",
        "copy",
        "bvh",
        &bytes,
    )
    .unwrap();
    match a.add(&p) {
        Err(ArchiveError::Duplicate { existing, .. }) => assert_eq!(existing, "01_01.bvh"),
        other => panic!("{other:?}"),
    }
    assert_eq!(a.list().unwrap().len(), 4);
    assert!(matches!(
        a.remove("nope"),
        Err(ArchiveError::UnknownCapture { .. })
    ));
}

#[test]
fn remove_takes_everything_of_a_capture_with_it() {
    let d = fresh("archive-remove");
    let mut a = Archive::init(&d).unwrap();
    add_file(&mut a, "test_mocapbank.bvh");
    add_file(&mut a, "cmu_05_02_pirouette.bvh");
    a.remove("test_mocapbank.bvh").unwrap();
    let names: Vec<String> = a.list().unwrap().into_iter().map(|c| c.name).collect();
    assert_eq!(names, ["cmu_05_02_pirouette.bvh"]);
    let t = a.trajectories(true).unwrap();
    assert!(t.iter().all(|s| s.capture == "cmu_05_02_pirouette.bvh") && t.len() == 2);
}

#[test]
fn a_snippet_is_found_at_its_own_place_first_with_distance_zero() {
    let a = Archive::open(real_archive()).unwrap();
    for (file, effector, frames) in [
        ("01_01.bvh", 0, 240..480),
        ("cmu_05_02_pirouette.bvh", 1, 100..400),
        ("treadmill_events.c3d", 2, 300..500),
    ] {
        let q = query(file, effector, frames.clone());
        let m = run(&a, &q, 5, false);
        let first = &m[0];
        let rate = motion(file).frame_rate as f64;
        println!("{file} {frames:?}: first {first:?}");
        assert_eq!(first.capture, file);
        assert_eq!(first.effector, EFFECTORS[effector]);
        assert!(!first.mirrored);
        assert_eq!(first.distance, 0.0);
        assert!(
            (first.start_s - frames.start as f64 / rate).abs() < 0.04,
            "{}",
            first.start_s
        );
    }
}

fn stretch(m: &Motion, factor: f32) -> Motion {
    // Frame k of the copy shows the original at time k / (factor · rate).
    let n = ((m.len() - 1) as f32 * factor) as usize + 1;
    let frames = m.retime(n, |k| k as f32 / factor);
    Motion {
        name: format!("{} ×{factor}", m.name),
        frame_rate: m.frame_rate,
        frames,
    }
}

#[test]
fn a_mirrored_copy_is_found_and_marked_and_a_stretched_one_is_in_the_top_three() {
    let d = fresh("archive-variants");
    let mut a = Archive::init(&d).unwrap();
    for f in FILES {
        add_file(&mut a, f);
    }
    let dance = motion("cmu_05_02_pirouette.bvh");
    add_motion(
        &mut a,
        "pirouette mirrored",
        &odori::humanoid::mirror::mirror(model(), &dance).unwrap(),
    );
    add_motion(&mut a, "pirouette slower", &stretch(&dance, 1.2));
    // The left hand over 2.5 s of the dance.
    let q = query("cmu_05_02_pirouette.bvh", 0, 120..420);
    let m = run(&a, &q, 5, false);
    for x in &m {
        println!("{x:?}");
    }
    assert_eq!(m[0].capture, "cmu_05_02_pirouette.bvh");
    let mirrored = m
        .iter()
        .position(|x| x.capture == "pirouette mirrored")
        .expect("the mirrored copy");
    assert!(m[mirrored].mirrored && m[mirrored].effector.name() == "right_hand");
    assert!(m[mirrored].distance < 1e-4, "{}", m[mirrored].distance);
    assert!((m[mirrored].start_s - 1.0).abs() < 0.04);
    let slow = m
        .iter()
        .position(|x| x.capture == "pirouette slower")
        .expect("the stretched copy");
    assert!(slow < 3, "the stretched copy is #{}", slow + 1);
    assert!(!m[slow].mirrored);
    // Where the stretched copy has the query: 1.0 s × 1.2 (give or take the window slack).
    assert!((m[slow].start_s - 1.2).abs() < 0.5, "{}", m[slow].start_s);
}

#[test]
fn pruned_search_equals_brute_force_on_random_queries() {
    let a = Archive::open(real_archive()).unwrap();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    for _ in 0..6 {
        let file = FILES[next(FILES.len())];
        let m = motion(file);
        let len = (m.frame_rate as usize) * (1 + next(3));
        let start = next(m.len() - len);
        let effector = next(4);
        let q = query(file, effector, start..start + len);
        let top = 1 + next(8);
        let (fast, slow) = (run(&a, &q, top, false), run(&a, &q, top, true));
        println!(
            "{file} {} {start}+{len} top {top}: {} matches",
            EFFECTORS[effector].name(),
            fast.len()
        );
        assert_eq!(fast, slow, "{file} {effector} {start}+{len}");
    }
}

#[test]
fn pruning_skips_most_of_the_work() {
    let a = Archive::open(real_archive()).unwrap();
    let q = query("01_01.bvh", 2, 600..900);
    let stored = a.trajectories(false).unwrap();
    let (_, stats) = search(&q, &stored, &SearchParams::default()).unwrap();
    println!("{stats:?}, pruned {:.3}", stats.pruned_fraction());
    assert!(stats.pruned_fraction() > 0.3, "{}", stats.pruned_fraction());
}

#[test]
fn an_older_archive_is_migrated_and_keeps_its_captures() {
    let d = fresh("archive-v1");
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("archive.sqlite");
    drop(Archive::create(&file, 1).unwrap());
    let conn = rusqlite::Connection::open(&file).unwrap();
    conn.execute(
        "INSERT INTO captures (name, path, sha256, format, frames, frame_rate, added_at)
         VALUES ('old.bvh', '/x/old.bvh', 'abc', 'bvh', 10, 30.0, 'then')",
        [],
    )
    .unwrap();
    drop(conn);
    let mut a = Archive::open(&d).unwrap();
    assert_eq!(a.schema_version().unwrap(), odori::archive::SCHEMA_VERSION);
    assert_eq!(a.list().unwrap()[0].name, "old.bvh");
    assert_eq!(a.library("old.bvh").unwrap(), None);
    add_file(&mut a, "test_mocapbank.bvh");
    assert_eq!(a.list().unwrap().len(), 2);
    // A newer archive is refused, not misread.
    let conn = rusqlite::Connection::open(&file).unwrap();
    conn.execute(
        "UPDATE meta SET value = '99' WHERE key = 'schema_version'",
        [],
    )
    .unwrap();
    drop(conn);
    assert!(matches!(
        Archive::open(&d),
        Err(ArchiveError::TooNew { found: 99, .. })
    ));
}

#[test]
fn a_failed_add_leaves_nothing_behind() {
    let d = fresh("archive-abort");
    let mut a = Archive::init(&d).unwrap();
    // Make the last insert of an add fail, as a crash or a full disk would.
    let conn = rusqlite::Connection::open(d.join("archive.sqlite")).unwrap();
    conn.execute_batch(
        "CREATE TRIGGER boom BEFORE INSERT ON trajectories WHEN NEW.effector = 'right_foot'
         BEGIN SELECT RAISE(ABORT, 'simulated failure'); END;",
    )
    .unwrap();
    drop(conn);
    let bytes = std::fs::read(data("test_mocapbank.bvh")).unwrap();
    let p = prepare(
        model(),
        &motion("test_mocapbank.bvh"),
        "m.bvh",
        "m",
        "bvh",
        &bytes,
    )
    .unwrap();
    let e = a.add(&p).unwrap_err();
    assert!(e.to_string().contains("simulated failure"), "{e}");
    assert!(a.list().unwrap().is_empty());
    let conn = rusqlite::Connection::open(d.join("archive.sqlite")).unwrap();
    for table in ["captures", "segments", "primitives", "trajectories"] {
        let n: i64 = conn
            .query_row(&format!("SELECT COUNT(*) FROM {table}"), [], |r| r.get(0))
            .unwrap();
        assert_eq!(n, 0, "{table}");
    }
}

#[test]
fn bad_archives_and_queries_are_clear_errors_and_change_nothing() {
    // Not a database at all.
    let d = fresh("archive-garbage");
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("archive.sqlite");
    std::fs::write(
        &file,
        b"this is not a database, just text that is long enough to look like one",
    )
    .unwrap();
    let before = std::fs::read(&file).unwrap();
    let e = Archive::open(&d).err().expect("refused");
    assert!(matches!(e, ArchiveError::Foreign { .. }), "{e}");
    assert!(e.to_string().contains("archive.sqlite"), "{e}");
    assert_eq!(
        std::fs::read(&file).unwrap(),
        before,
        "the file was changed"
    );
    // Somebody else's SQLite database.
    let d = fresh("archive-foreign");
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("archive.sqlite");
    let conn = rusqlite::Connection::open(&file).unwrap();
    conn.execute_batch("CREATE TABLE songs (title TEXT); INSERT INTO songs VALUES ('x');")
        .unwrap();
    drop(conn);
    let before = std::fs::read(&file).unwrap();
    let e = Archive::open(&d).err().expect("refused");
    assert!(matches!(e, ArchiveError::Foreign { .. }), "{e}");
    assert_eq!(
        std::fs::read(&file).unwrap(),
        before,
        "the file was changed"
    );
    // No archive in the folder.
    assert!(matches!(
        Archive::open(&fresh("archive-none")),
        Err(ArchiveError::Missing { .. })
    ));
    // An empty archive has nothing to search.
    let d = fresh("archive-empty");
    let a = Archive::init(&d).unwrap();
    let q = query("01_01.bvh", 0, 0..120);
    let e = search(&q, &a.trajectories(true).unwrap(), &SearchParams::default()).unwrap_err();
    assert!(matches!(e, ArchiveError::NothingToSearch { .. }), "{e}");
    // A query outside its file.
    let e = query_trajectory(model(), &motion("01_01.bvh"), EFFECTORS[0], 5000..5100).unwrap_err();
    assert!(e.to_string().contains("5000"), "{e}");
}
