//! The database file, its schema and its migrations. Every schema change is one step in
//! [`MIGRATIONS`]; opening an older archive applies the missing steps in one transaction,
//! and a newer one is refused rather than misread.

use super::ArchiveError;
use rusqlite::{Connection, OptionalExtension};
use std::path::{Path, PathBuf};

/// The database's name inside an archive folder.
pub const FILE: &str = "archive.sqlite";
/// The format name stored in every archive.
pub const FORMAT: &str = "odori-archive";
/// The schema this odori writes.
pub const SCHEMA_VERSION: i64 = 2;

/// Schema steps: step k takes an archive from version k to k + 1.
pub const MIGRATIONS: [&str; 2] = [
    // 0 → 1: captures, their analysis and their search trajectories.
    "CREATE TABLE captures (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        path TEXT NOT NULL,
        sha256 TEXT NOT NULL UNIQUE,
        format TEXT NOT NULL,
        frames INTEGER NOT NULL,
        frame_rate REAL NOT NULL,
        added_at TEXT NOT NULL
    );
    CREATE TABLE segments (
        capture_id INTEGER NOT NULL REFERENCES captures(id) ON DELETE CASCADE,
        effector TEXT NOT NULL,
        start_frame INTEGER NOT NULL,
        end_frame INTEGER NOT NULL,
        label TEXT NOT NULL
    );
    CREATE INDEX segments_by_capture ON segments(capture_id);
    CREATE TABLE primitives (
        capture_id INTEGER NOT NULL REFERENCES captures(id) ON DELETE CASCADE,
        name TEXT NOT NULL,
        members TEXT NOT NULL,
        occurrences INTEGER NOT NULL
    );
    CREATE TABLE trajectories (
        capture_id INTEGER NOT NULL REFERENCES captures(id) ON DELETE CASCADE,
        effector TEXT NOT NULL,
        rate REAL NOT NULL,
        samples INTEGER NOT NULL,
        data BLOB NOT NULL,
        PRIMARY KEY (capture_id, effector)
    );",
    // 1 → 2: the analysis library of each capture, for search by primitive and for tools.
    "ALTER TABLE captures ADD COLUMN library TEXT;",
];

/// An open archive.
pub struct Archive {
    pub(super) conn: Connection,
    pub(super) file: PathBuf,
}

impl Archive {
    pub(super) fn sql(&self) -> impl Fn(rusqlite::Error) -> ArchiveError + '_ {
        move |source| ArchiveError::Sql {
            file: self.file.clone(),
            source,
        }
    }

    /// Creates a new archive in `dir` (created if needed).
    pub fn init(dir: &Path) -> Result<Archive, ArchiveError> {
        let file = dir.join(FILE);
        if file.exists() {
            return Err(ArchiveError::Exists {
                dir: dir.to_path_buf(),
            });
        }
        std::fs::create_dir_all(dir).map_err(|source| ArchiveError::Io {
            dir: dir.to_path_buf(),
            source,
        })?;
        Self::create(&file, SCHEMA_VERSION)
    }

    /// A new database at `file` with the schema of `version` (tests build old archives so).
    pub fn create(file: &Path, version: i64) -> Result<Archive, ArchiveError> {
        let sql = |source| ArchiveError::Sql {
            file: file.to_path_buf(),
            source,
        };
        let mut conn = Connection::open(file).map_err(sql)?;
        let tx = conn.transaction().map_err(sql)?;
        tx.execute_batch("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);")
            .map_err(sql)?;
        tx.execute("INSERT INTO meta VALUES ('format', ?1)", [FORMAT])
            .map_err(sql)?;
        for step in &MIGRATIONS[..version as usize] {
            tx.execute_batch(step).map_err(sql)?;
        }
        tx.execute(
            "INSERT INTO meta VALUES ('schema_version', ?1)",
            [version.to_string()],
        )
        .map_err(sql)?;
        tx.commit().map_err(sql)?;
        Self::configure(conn, file)
    }

    fn configure(conn: Connection, file: &Path) -> Result<Archive, ArchiveError> {
        conn.execute_batch("PRAGMA foreign_keys = ON;")
            .map_err(|source| ArchiveError::Sql {
                file: file.to_path_buf(),
                source,
            })?;
        Ok(Archive {
            conn,
            file: file.to_path_buf(),
        })
    }

    /// Opens the archive in `dir`, migrating an older schema.
    pub fn open(dir: &Path) -> Result<Archive, ArchiveError> {
        let file = dir.join(FILE);
        if !file.is_file() {
            return Err(ArchiveError::Missing {
                dir: dir.to_path_buf(),
            });
        }
        Self::open_file(&file)
    }

    /// Opens an archive database file.
    pub fn open_file(file: &Path) -> Result<Archive, ArchiveError> {
        let foreign = |what: String| ArchiveError::Foreign {
            file: file.to_path_buf(),
            what,
        };
        let mut conn = Connection::open_with_flags(
            file,
            rusqlite::OpenFlags::SQLITE_OPEN_READ_WRITE | rusqlite::OpenFlags::SQLITE_OPEN_NO_MUTEX,
        )
        .map_err(|e| foreign(e.to_string()))?;
        let get = |conn: &Connection, key: &str| -> Result<Option<String>, ArchiveError> {
            conn.query_row("SELECT value FROM meta WHERE key = ?1", [key], |r| r.get(0))
                .optional()
                .map_err(|e| foreign(e.to_string()))
        };
        if get(&conn, "format")?.as_deref() != Some(FORMAT) {
            return Err(foreign(format!(
                "its meta table does not say format = {FORMAT}"
            )));
        }
        let version: i64 = get(&conn, "schema_version")?
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| foreign("no schema_version".into()))?;
        if version > SCHEMA_VERSION {
            return Err(ArchiveError::TooNew {
                file: file.to_path_buf(),
                found: version,
                supported: SCHEMA_VERSION,
            });
        }
        if version < SCHEMA_VERSION {
            let sql = |source| ArchiveError::Sql {
                file: file.to_path_buf(),
                source,
            };
            let tx = conn.transaction().map_err(sql)?;
            for step in &MIGRATIONS[version.max(0) as usize..SCHEMA_VERSION as usize] {
                tx.execute_batch(step).map_err(sql)?;
            }
            tx.execute(
                "UPDATE meta SET value = ?1 WHERE key = 'schema_version'",
                [SCHEMA_VERSION.to_string()],
            )
            .map_err(sql)?;
            tx.commit().map_err(sql)?;
        }
        Self::configure(conn, file)
    }

    /// The schema version of the open database.
    pub fn schema_version(&self) -> Result<i64, ArchiveError> {
        let v: String = self
            .conn
            .query_row(
                "SELECT value FROM meta WHERE key = 'schema_version'",
                [],
                |r| r.get(0),
            )
            .map_err(self.sql())?;
        Ok(v.parse().unwrap_or(0))
    }

    pub fn file(&self) -> &Path {
        &self.file
    }
}
