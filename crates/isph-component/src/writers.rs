//! The output writers of `isph run`, as plugins.

use crate::{Metadata, Outputs, ParticleView, Plugin, PluginError};
pub use isph_io::VtpEncoding;
use isph_io::{ProbeCsv, PvdCollection};
use std::path::PathBuf;

/// Whether a row is due at `time` (a multiple `next × interval` reached, or the end
/// time); if so, `next` moves past `time`.
fn due(next: &mut u64, interval: f64, time: f64, end_time: f64) -> bool {
    let tol = 1e-9 * interval;
    if time >= *next as f64 * interval - tol || time >= end_time - tol {
        while *next as f64 * interval <= time + tol {
            *next += 1;
        }
        true
    } else {
        false
    }
}

/// The first multiple `k ≥ 1` of `interval` beyond `time` (the writers' `next` once
/// every row due up to `time` is written; as `due` leaves it): computed, then moved by
/// at most a step or two to the exact boundary of the tolerance test.
pub fn next_after(interval: f64, time: f64) -> u64 {
    let tol = 1e-9 * interval;
    let guess = ((time + tol) / interval).floor();
    let mut next = if guess.is_finite() && guess >= 0.0 {
        (guess as u64).saturating_add(1)
    } else {
        1
    };
    while next > 1 && (next - 1) as f64 * interval > time + tol {
        next -= 1;
    }
    while next as f64 * interval <= time + tol {
        next += 1;
    }
    next
}

/// Where a resumed run's writer picks up: the simulated time of the restart point (s)
/// and what its file held then.
#[derive(Debug, Clone)]
pub struct ResumeAt<T> {
    /// Simulated time of the restart point (s).
    pub time: f64,
    /// The writer's file at that point: the CSV's length in bytes, or the collection's
    /// text.
    pub file: T,
}

/// Writes `probes.csv` (column `t`, then one per probe) at t = 0 and after every step
/// that reaches a multiple of the interval (and at the end time).
pub struct ProbeCsvWriter {
    path: PathBuf,
    interval: f64,
    next: u64,
    csv: Option<ProbeCsv>,
    resume: Option<u64>,
}

impl ProbeCsvWriter {
    /// Write to `path` every `interval` seconds of simulated time.
    pub fn new(path: PathBuf, interval: f64) -> Self {
        Self {
            path,
            interval,
            next: 1,
            csv: None,
            resume: None,
        }
    }

    /// Continue the file of a run resumed at `at` (its rows after the restart point
    /// cut off, no header or first row written again).
    pub fn resuming(path: PathBuf, interval: f64, at: ResumeAt<u64>) -> Self {
        Self {
            path,
            interval,
            next: next_after(interval, at.time),
            csv: None,
            resume: Some(at.file),
        }
    }
}

impl Plugin for ProbeCsvWriter {
    fn name(&self) -> &str {
        "probe_csv"
    }
    fn initialize(
        &mut self,
        meta: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        if let Some(len) = self.resume {
            self.csv = Some(ProbeCsv::append(&self.path, len)?);
            return Ok(());
        }
        let names: Vec<&str> = meta.probes.iter().map(|p| p.name.as_str()).collect();
        let mut csv = ProbeCsv::create(&self.path, &names)?;
        csv.write_row(out.time, &out.probes)?;
        self.csv = Some(csv);
        Ok(())
    }
    fn after_step(
        &mut self,
        meta: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        if due(&mut self.next, self.interval, out.time, meta.end_time) {
            let csv = self.csv.as_mut().ok_or("not initialized")?;
            csv.write_row(out.time, &out.probes)?;
        }
        Ok(())
    }
}

/// Writes `loads.csv`: column `t`, then per body (in index order) its force and moment
/// averaged over the last coupling step, as in [`Outputs::mean_loads`] (in `isph run`
/// the coupling step is the probe interval): `NAME.fx`, `NAME.fy`, `NAME.mz`
/// in 2D (N/m and N m/m, per metre of span), `NAME.fx` … `NAME.fz`, `NAME.mx` …
/// `NAME.mz` in 3D (N and N m), moments about the body's current reference point.
/// Rows at t = 0 and after every step that reaches a multiple of the interval (and at
/// the end time), like [`ProbeCsvWriter`].
pub struct LoadsCsvWriter {
    path: PathBuf,
    interval: f64,
    next: u64,
    csv: Option<ProbeCsv>,
    row: Vec<f64>,
    resume: Option<u64>,
}

impl LoadsCsvWriter {
    /// Write to `path` every `interval` seconds of simulated time.
    pub fn new(path: PathBuf, interval: f64) -> Self {
        Self {
            path,
            interval,
            next: 1,
            csv: None,
            row: Vec::new(),
            resume: None,
        }
    }

    /// Continue the file of a run resumed at `at` (as [`ProbeCsvWriter::resuming`]).
    pub fn resuming(path: PathBuf, interval: f64, at: ResumeAt<u64>) -> Self {
        Self {
            next: next_after(interval, at.time),
            resume: Some(at.file),
            ..Self::new(path, interval)
        }
    }

    fn write(&mut self, meta: &Metadata, out: &Outputs) -> Result<(), PluginError> {
        self.row.clear();
        for l in &out.mean_loads {
            if meta.dimension == 2 {
                self.row.extend([l.force[0], l.force[1], l.moment[2]]);
            } else {
                self.row.extend(l.force);
                self.row.extend(l.moment);
            }
        }
        let csv = self.csv.as_mut().ok_or("not initialized")?;
        csv.write_row(out.time, &self.row)?;
        Ok(())
    }
}

impl Plugin for LoadsCsvWriter {
    fn name(&self) -> &str {
        "loads_csv"
    }
    fn initialize(
        &mut self,
        meta: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let comps: &[&str] = if meta.dimension == 2 {
            &["fx", "fy", "mz"]
        } else {
            &["fx", "fy", "fz", "mx", "my", "mz"]
        };
        let names: Vec<String> = meta
            .bodies
            .iter()
            .flat_map(|b| comps.iter().map(move |c| format!("{}.{c}", b.name)))
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        self.row.reserve(names.len());
        if let Some(len) = self.resume {
            self.csv = Some(ProbeCsv::append(&self.path, len)?);
            return Ok(());
        }
        self.csv = Some(ProbeCsv::create(&self.path, &names)?);
        self.write(meta, out)
    }
    fn after_step(
        &mut self,
        meta: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        if due(&mut self.next, self.interval, out.time, meta.end_time) {
            self.write(meta, out)?;
        }
        Ok(())
    }
}

/// Writes VTK PolyData frames `frames/frame_NNNNN.vtp` and the `frames.pvd` collection
/// at t = 0 and every `interval` seconds.
pub struct VtpFrameWriter {
    dir: PathBuf,
    interval: f64,
    next: u64,
    pvd: Option<PvdCollection>,
    resume: Option<ResumeAt<String>>,
    encoding: VtpEncoding,
}

impl VtpFrameWriter {
    /// Write under `dir` every `interval` seconds, binary frames
    /// ([`VtpEncoding::Binary`]).
    pub fn new(dir: PathBuf, interval: f64) -> Self {
        Self {
            dir,
            interval,
            next: 1,
            pvd: None,
            resume: None,
            encoding: VtpEncoding::Binary,
        }
    }

    /// The same writer with frames in `encoding`.
    pub fn with_encoding(mut self, encoding: VtpEncoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// Continue the frames of a run resumed at `at`, whose `frames.pvd` read
    /// `at.file` then: its entries after the restart point are dropped, and the frames
    /// after it are written again under their numbers.
    pub fn resuming(dir: PathBuf, interval: f64, at: ResumeAt<String>) -> Self {
        Self {
            next: next_after(interval, at.time),
            resume: Some(at),
            ..Self::new(dir, interval)
        }
    }
    fn write(&mut self, k: u64, t: f64, p: ParticleView<'_>) -> Result<(), PluginError> {
        let name = format!("frames/frame_{k:05}.vtp");
        let path = self.dir.join(&name);
        match p {
            ParticleView::D2(p) => isph_io::write_vtp(&path, p, self.encoding)?,
            ParticleView::D3(p) => isph_io::write_vtp(&path, p, self.encoding)?,
        }
        self.pvd.as_mut().ok_or("not initialized")?.add(t, &name)?;
        Ok(())
    }
}

impl Plugin for VtpFrameWriter {
    fn name(&self) -> &str {
        "vtp_frames"
    }
    fn initialize(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        std::fs::create_dir_all(self.dir.join("frames"))?;
        let path = self.dir.join("frames.pvd");
        if let Some(at) = &self.resume {
            // The recorded text is the collection as it stood at the restart point.
            let pvd = PvdCollection::resume(&path, &at.file)?;
            pvd.write()?;
            self.pvd = Some(pvd);
            return Ok(());
        }
        self.pvd = Some(PvdCollection::new(&path));
        self.write(0, out.time, p)
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let tol = 1e-9 * self.interval;
        if out.time >= self.next as f64 * self.interval - tol {
            let k = self.next;
            self.write(k, out.time, p)?;
            while self.next as f64 * self.interval <= out.time + tol {
                self.next += 1;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::next_after;

    /// `next_after` computes what counting up from 1 gives, also for a tiny interval
    /// (which the count would take 10¹² steps for) and at the tolerance's edge.
    #[test]
    fn next_after_is_the_count_without_counting() {
        let count = |interval: f64, t: f64| {
            let tol = 1e-9 * interval;
            let mut k = 1u64;
            while k as f64 * interval <= t + tol {
                k += 1;
            }
            k
        };
        for interval in [0.005, 0.01, 1.0 / 30.0, 0.1, 0.37] {
            for j in 0..2000 {
                let t = j as f64 * 0.001 * 3.7;
                for t in [t, t + 1e-12, t - 1e-12, (j / 7) as f64 * interval] {
                    assert_eq!(
                        next_after(interval, t),
                        count(interval, t),
                        "{interval} {t}"
                    );
                }
            }
        }
        assert_eq!(next_after(1e-12, 1.0), 1_000_000_000_001);
        assert_eq!(next_after(0.1, 0.0), 1);
    }
}
