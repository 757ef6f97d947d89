//! Adding, listing and removing captures. Each add is one transaction: an interrupted or
//! failed add leaves the archive as it was.

use super::db::Archive;
use super::prepare::Prepared;
use super::ArchiveError;
use crate::analysis::frames::EFFECTORS;
use glam::DVec3;
use rusqlite::{params, OptionalExtension};

/// A capture as `odori archive list` shows it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CaptureInfo {
    pub name: String,
    pub path: String,
    pub sha256: String,
    pub format: String,
    pub frames: usize,
    pub frame_rate: f64,
    pub added_at: String,
    pub segments: usize,
    pub primitives: usize,
}

impl CaptureInfo {
    pub fn duration_s(&self) -> f64 {
        self.frames as f64 / self.frame_rate
    }
}

/// A stored search trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Stored {
    pub capture: String,
    /// Index into [`EFFECTORS`].
    pub effector: usize,
    pub rate: f64,
    pub points: Vec<DVec3>,
}

impl Archive {
    /// The name of the capture with this hash, if the archive has it.
    pub fn find_sha(&self, sha256: &str) -> Result<Option<String>, ArchiveError> {
        self.conn
            .query_row(
                "SELECT name FROM captures WHERE sha256 = ?1",
                [sha256],
                |r| r.get(0),
            )
            .optional()
            .map_err(self.sql())
    }

    /// Stores a prepared capture in one transaction; returns the name it was stored under
    /// (`name`, or `name (2)`… when another capture already has that name).
    pub fn add(&mut self, p: &Prepared) -> Result<String, ArchiveError> {
        if let Some(existing) = self.find_sha(&p.sha256)? {
            return Err(ArchiveError::Duplicate {
                name: p.name.clone(),
                existing,
            });
        }
        let file = self.file.clone();
        let sql = |source| ArchiveError::Sql {
            file: file.clone(),
            source,
        };
        let tx = self.conn.transaction().map_err(sql)?;
        let mut name = p.name.clone();
        let mut k = 2;
        while tx
            .query_row(
                "SELECT 1 FROM captures WHERE name = ?1",
                [&name],
                |_| Ok(()),
            )
            .optional()
            .map_err(sql)?
            .is_some()
        {
            name = format!("{} ({k})", p.name);
            k += 1;
        }
        let library = p
            .library
            .as_ref()
            .map(|l| serde_json::to_string(l).expect("plain values serialise"));
        tx.execute(
            "INSERT INTO captures (name, path, sha256, format, frames, frame_rate, added_at, library)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, datetime('now'), ?7)",
            params![name, p.path, p.sha256, p.format, p.frames as i64, p.frame_rate, library],
        )
        .map_err(sql)?;
        let id = tx.last_insert_rowid();
        if let Some(lib) = &p.library {
            let mut seg = tx
                .prepare("INSERT INTO segments VALUES (?1, ?2, ?3, ?4, ?5)")
                .map_err(sql)?;
            for (e, a) in &lib.effectors {
                for s in &a.segments {
                    seg.execute(params![
                        id,
                        e,
                        s.span.start_frame as i64,
                        s.span.end_frame as i64,
                        s.label
                    ])
                    .map_err(sql)?;
                }
            }
            let mut prim = tx
                .prepare("INSERT INTO primitives VALUES (?1, ?2, ?3, ?4)")
                .map_err(sql)?;
            for pr in &lib.primitives {
                let members = serde_json::to_string(&pr.members).expect("plain values serialise");
                prim.execute(params![id, pr.name, members, pr.occurrences.len() as i64])
                    .map_err(sql)?;
            }
        }
        {
            let mut traj = tx
                .prepare("INSERT INTO trajectories VALUES (?1, ?2, ?3, ?4, ?5)")
                .map_err(sql)?;
            for (k, t) in p.trajectories.iter().enumerate() {
                let flat: Vec<f32> = t
                    .points
                    .iter()
                    .flat_map(|v| [v.x as f32, v.y as f32, v.z as f32])
                    .collect();
                traj.execute(params![
                    id,
                    EFFECTORS[k].name(),
                    t.rate,
                    t.points.len() as i64,
                    bytemuck::cast_slice::<f32, u8>(&flat)
                ])
                .map_err(sql)?;
            }
        }
        tx.commit().map_err(sql)?;
        Ok(name)
    }

    /// Every capture, in the order they were added.
    pub fn list(&self) -> Result<Vec<CaptureInfo>, ArchiveError> {
        let mut st = self
            .conn
            .prepare(
                "SELECT c.name, c.path, c.sha256, c.format, c.frames, c.frame_rate, c.added_at,
                    (SELECT COUNT(*) FROM segments s WHERE s.capture_id = c.id),
                    (SELECT COUNT(*) FROM primitives p WHERE p.capture_id = c.id)
                 FROM captures c ORDER BY c.id",
            )
            .map_err(self.sql())?;
        let rows = st
            .query_map([], |r| {
                Ok(CaptureInfo {
                    name: r.get(0)?,
                    path: r.get(1)?,
                    sha256: r.get(2)?,
                    format: r.get(3)?,
                    frames: r.get::<_, i64>(4)? as usize,
                    frame_rate: r.get(5)?,
                    added_at: r.get(6)?,
                    segments: r.get::<_, i64>(7)? as usize,
                    primitives: r.get::<_, i64>(8)? as usize,
                })
            })
            .map_err(self.sql())?;
        rows.collect::<Result<_, _>>().map_err(self.sql())
    }

    fn unknown(&self, name: &str) -> ArchiveError {
        let known = self
            .list()
            .map(|l| {
                l.iter()
                    .map(|c| c.name.clone())
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default();
        ArchiveError::UnknownCapture {
            name: name.into(),
            known: if known.is_empty() {
                "nothing".into()
            } else {
                known
            },
        }
    }

    /// One capture by name.
    pub fn capture(&self, name: &str) -> Result<CaptureInfo, ArchiveError> {
        self.list()?
            .into_iter()
            .find(|c| c.name == name)
            .ok_or_else(|| self.unknown(name))
    }

    /// Removes a capture and everything stored for it.
    pub fn remove(&mut self, name: &str) -> Result<(), ArchiveError> {
        let n = self
            .conn
            .execute("DELETE FROM captures WHERE name = ?1", [name])
            .map_err(self.sql())?;
        if n == 0 {
            return Err(self.unknown(name));
        }
        Ok(())
    }

    /// The search trajectories of hands (`hands`) or feet, every capture.
    pub fn trajectories(&self, hands: bool) -> Result<Vec<Stored>, ArchiveError> {
        let names: Vec<&str> = EFFECTORS
            .iter()
            .filter(|e| e.is_hand() == hands)
            .map(|e| e.name())
            .collect();
        let mut st = self
            .conn
            .prepare(
                "SELECT c.name, t.effector, t.rate, t.samples, t.data FROM trajectories t
                 JOIN captures c ON c.id = t.capture_id
                 WHERE t.effector IN (?1, ?2) ORDER BY c.id, t.effector",
            )
            .map_err(self.sql())?;
        let rows = st
            .query_map(params![names[0], names[1]], |r| {
                Ok((
                    r.get::<_, String>(0)?,
                    r.get::<_, String>(1)?,
                    r.get::<_, f64>(2)?,
                    r.get::<_, i64>(3)?,
                    r.get::<_, Vec<u8>>(4)?,
                ))
            })
            .map_err(self.sql())?;
        let mut out = Vec::new();
        for row in rows {
            let (capture, effector, rate, samples, data) = row.map_err(self.sql())?;
            let damaged = |what: String| ArchiveError::Damaged {
                name: capture.clone(),
                what,
            };
            let k = EFFECTORS
                .iter()
                .position(|e| e.name() == effector)
                .ok_or_else(|| damaged(format!("unknown effector {effector}")))?;
            if data.len() != samples.max(0) as usize * 12 {
                return Err(damaged(format!(
                    "{effector}: {} bytes for {samples} samples",
                    data.len()
                )));
            }
            let points = data
                .chunks_exact(12)
                .map(|c| {
                    let f =
                        |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]) as f64;
                    DVec3::new(f(0), f(4), f(8))
                })
                .collect();
            out.push(Stored {
                capture,
                effector: k,
                rate,
                points,
            });
        }
        Ok(out)
    }

    /// The analysis library stored with a capture, if any.
    pub fn library(
        &self,
        name: &str,
    ) -> Result<Option<crate::analysis::library::Library>, ArchiveError> {
        let text: Option<Option<String>> = self
            .conn
            .query_row(
                "SELECT library FROM captures WHERE name = ?1",
                [name],
                |r| r.get(0),
            )
            .optional()
            .map_err(self.sql())?;
        let Some(text) = text else {
            return Err(self.unknown(name));
        };
        text.map(|t| {
            crate::analysis::library::Library::from_json(&t, &self.file).map_err(ArchiveError::from)
        })
        .transpose()
    }
}
