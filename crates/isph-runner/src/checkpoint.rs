//! Restart files of a run (`isph run --checkpoint-interval S`, `isph run --resume DIR`).
//!
//! Layout: magic `ISPHRUN1`, u64 length and the [`Record`] as JSON, u64 length and the
//! component's state buffer (`Component::save_state`), and a u64 FNV-1a checksum of
//! everything before it; all integers little-endian. The file is written beside its
//! place and renamed over it (`isph_io::write_replacing`), so a run killed at any
//! moment leaves the last complete restart file.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The restart file's name in a run's output folder.
pub const FILE: &str = "restart.isph";
const MAGIC: &[u8; 8] = b"ISPHRUN1";

/// What a run had done at a restart point, besides the component's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// The case as run (TOML: overrides and `--plugin` entries applied).
    pub case: String,
    /// The folder the case's relative paths are taken from.
    pub case_dir: Option<PathBuf>,
    /// Simulated seconds between restart points (s).
    pub checkpoint_interval: f64,
    /// Simulated time of the restart point (s).
    pub time: f64,
    /// Solver steps so far.
    pub steps: u64,
    /// CG iterations so far, summed.
    pub cg_total: u64,
    /// Largest CG iteration count of a step so far.
    pub cg_max: usize,
    /// Wall time spent so far (s), over every earlier part of the run.
    pub wall_time_s: f64,
    /// Wall time per phase so far (s): neighbours, assembly, CG, other.
    pub phase_seconds: [f64; 4],
    /// Length of probes.csv at the restart point (bytes).
    pub probes_len: u64,
    /// Length of loads.csv at the restart point (bytes), when the case has bodies.
    pub loads_len: Option<u64>,
    /// frames.pvd at the restart point, when the run writes frames.
    pub frames_pvd: Option<String>,
}

/// A restart point: the record and the component's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// What the run had done.
    pub record: Record,
    /// `Component::save_state` at the restart point.
    pub state: Vec<u8>,
}

/// A restart file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("cannot resume from {path}: {why}")]
pub struct RestartError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub why: String,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Checkpoint {
    /// The file's bytes; fails when the record does not serialise (a case folder whose
    /// path is not UTF-8).
    pub fn encode(&self) -> Result<Vec<u8>, serde_json::Error> {
        let json = serde_json::to_vec(&self.record)?;
        let mut b = Vec::with_capacity(json.len() + self.state.len() + 32);
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&(json.len() as u64).to_le_bytes());
        b.extend_from_slice(&json);
        b.extend_from_slice(&(self.state.len() as u64).to_le_bytes());
        b.extend_from_slice(&self.state);
        let sum = fnv1a(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        Ok(b)
    }

    /// Read bytes from [`Checkpoint::encode`]; `path` names them in the error.
    pub fn decode(b: &[u8], path: &Path) -> Result<Self, RestartError> {
        let bad = |why: &str| RestartError {
            path: path.to_path_buf(),
            why: why.to_string(),
        };
        if b.len() < MAGIC.len() + 24 || &b[..8] != MAGIC {
            return Err(bad("not a restart file of isph run"));
        }
        let (body, sum) = b.split_at(b.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
            return Err(bad("checksum mismatch (a damaged or truncated file)"));
        }
        let mut at = 8usize;
        let mut take = |what: &str| -> Result<&[u8], RestartError> {
            let n = body
                .get(at..at + 8)
                .map(|s| u64::from_le_bytes(s.try_into().expect("8 bytes")))
                .ok_or_else(|| bad(&format!("no length of the {what}")))?;
            let n = usize::try_from(n).map_err(|_| bad("a length out of range"))?;
            let s = at
                .checked_add(8)
                .and_then(|s| Some((s, s.checked_add(n)?)))
                .and_then(|(s, e)| body.get(s..e))
                .ok_or_else(|| bad(&format!("the {what} runs past the end")))?;
            at += 8 + n;
            Ok(s)
        };
        let json = take("record")?;
        let record: Record = serde_json::from_slice(json)
            .map_err(|e| bad(&format!("its record does not read: {e}")))?;
        let state = take("state")?.to_vec();
        if at != body.len() {
            return Err(bad("bytes after the state"));
        }
        Ok(Self { record, state })
    }

    /// Write to `dir`/[`FILE`] (beside it, then renamed).
    pub fn write(&self, dir: &Path) -> Result<(), isph_io::IoError> {
        let path = dir.join(FILE);
        let bytes = self.encode().map_err(|e| isph_io::IoError {
            path: path.clone(),
            source: std::io::Error::other(e),
        })?;
        isph_io::write_replacing(&path, &bytes)
    }

    /// Read `dir`/[`FILE`].
    pub fn read(dir: &Path) -> Result<Self, RestartError> {
        let path = dir.join(FILE);
        let b = std::fs::read(&path).map_err(|e| RestartError {
            path: path.clone(),
            why: e.to_string(),
        })?;
        Self::decode(&b, &path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint {
        Checkpoint {
            record: Record {
                case: "name = \"x\"\n".into(),
                case_dir: Some("/cases".into()),
                checkpoint_interval: 0.1,
                time: 0.2,
                steps: 42,
                cg_total: 420,
                cg_max: 12,
                wall_time_s: 3.5,
                phase_seconds: [1.0, 1.0, 1.0, 0.5],
                probes_len: 1234,
                loads_len: Some(99),
                frames_pvd: None,
            },
            state: (0..=255).collect(),
        }
    }

    #[test]
    fn a_restart_file_reads_back_and_a_damaged_one_is_refused() {
        let c = sample();
        let b = c.encode().unwrap();
        let p = Path::new("restart.isph");
        assert_eq!(Checkpoint::decode(&b, p).unwrap(), c);
        // Every truncation and every flipped byte is refused with a message.
        for n in [0, 7, 8, 20, b.len() / 2, b.len() - 1] {
            let e = Checkpoint::decode(&b[..n], p).unwrap_err();
            assert!(e.to_string().starts_with("cannot resume from restart.isph"));
        }
        for k in (0..b.len()).step_by(37) {
            let mut d = b.clone();
            d[k] ^= 0x10;
            assert!(Checkpoint::decode(&d, p).is_err(), "byte {k} flipped");
        }
    }
}
