//! Running a case for the validation: the recorder plugin (probes, kinetic energy,
//! containment after every coupling step), restart checkpoints, and `run_case`.

use super::*;

/// Records probes, kinetic energy and containment after every coupling step.
pub(crate) struct Recorder {
    rows: Rc<RefCell<Vec<Vec<f64>>>>,
    mass: f64,
    /// Tank box (lower and upper corner, up to 3 components).
    tank: (Vec<f64>, Vec<f64>),
}

impl Recorder {
    /// Kinetic energy of the fluid and the count of fluid particles outside the tank's
    /// sides and floor.
    fn measure<const D: usize>(&self, p: &isph_core::Particles<D>) -> (f64, f64) {
        let mut ke = 0.0;
        let mut outside = 0.0;
        let (lo, hi) = &self.tank;
        for i in 0..p.len() {
            if p.kind[i] != isph_core::Kind::Fluid {
                continue;
            }
            ke += 0.5 * self.mass * p.vel[i].norm_squared();
            let x = p.pos[i];
            let side = (0..D - 1).any(|k| x[k] < lo[k] || x[k] > hi[k]);
            if side || x[D - 1] < lo[D - 1] {
                outside += 1.0;
            }
        }
        (ke, outside)
    }
}

impl Plugin for Recorder {
    fn name(&self) -> &str {
        "validation_recorder"
    }
    fn initialize(
        &mut self,
        m: &Metadata,
        o: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.after_step(m, o, p)
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        o: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let (ke, outside) = match p {
            ParticleView::D2(p) => self.measure(p),
            ParticleView::D3(p) => self.measure(p),
        };
        let mut row = vec![o.time];
        row.extend_from_slice(&o.probes);
        row.push(ke);
        row.push(outside);
        // Body forces, averaged over the sample interval (impulse / interval).
        let dim = match p {
            ParticleView::D2(_) => 2,
            ParticleView::D3(_) => 3,
        };
        for l in &o.mean_loads {
            row.extend_from_slice(&l.force[..dim]);
        }
        self.rows.borrow_mut().push(row);
        Ok(())
    }
}

/// One CSV row of a run file.
pub(crate) fn csv_line(r: &[f64]) -> String {
    let s: Vec<String> = r.iter().map(|v| format!("{v:.10e}")).collect();
    s.join(",")
}

/// Column names, rows, the error that stopped the run (if any), lost particles.
pub(crate) type RunResult = (Vec<String>, Vec<Vec<f64>>, Option<String>, u64);

/// Restart options of a run (`--checkpoint-interval`, `--resume`).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Restart {
    /// Simulated seconds between restart files; `None`: none written.
    pub(crate) interval: Option<f64>,
    /// Continue from the restart file if there is one.
    pub(crate) resume: bool,
}

/// Restart file: magic, the component's state buffer, the recorded rows.
pub(crate) const CKPT_MAGIC: &[u8; 8] = b"ISPHVCK1";

pub(crate) fn write_checkpoint(path: &Path, state: &[u8], rows: &[Vec<f64>]) -> Result<()> {
    let ncols = rows.first().map_or(0, Vec::len);
    let mut b = Vec::with_capacity(state.len() + 8 * rows.len() * ncols + 32);
    b.extend_from_slice(CKPT_MAGIC);
    b.extend_from_slice(&(state.len() as u64).to_le_bytes());
    b.extend_from_slice(state);
    b.extend_from_slice(&(rows.len() as u64).to_le_bytes());
    b.extend_from_slice(&(ncols as u64).to_le_bytes());
    for r in rows {
        if r.len() != ncols {
            bail!("ragged rows, cannot write {}", path.display());
        }
        for v in r {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    // Written beside and renamed, so that an interruption leaves the previous file.
    let tmp = path.with_extension("ckpt.tmp");
    std::fs::write(&tmp, &b).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

pub(crate) type Checkpoint = (Vec<u8>, Vec<Vec<f64>>);

pub(crate) fn read_checkpoint(path: &Path) -> Result<Checkpoint> {
    let b = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let bad = || anyhow::anyhow!("{} is not an isph-validate restart file", path.display());
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8]> {
        let end = at.checked_add(n).ok_or_else(bad)?;
        let s = b.get(at..end).ok_or_else(bad)?;
        at = end;
        Ok(s)
    };
    if take(8)? != CKPT_MAGIC {
        return Err(bad());
    }
    let u64_of = |s: &[u8]| u64::from_le_bytes(s.try_into().expect("8 bytes")) as usize;
    let n_state = u64_of(take(8)?);
    let state = take(n_state)?.to_vec();
    let nrows = u64_of(take(8)?);
    let ncols = u64_of(take(8)?);
    // The sizes must account for the rest of the file exactly (a damaged header must
    // not ask for a huge allocation); every recorded row has at least its time.
    let rest = nrows
        .checked_mul(ncols)
        .and_then(|k| k.checked_mul(8))
        .ok_or_else(bad)?;
    if ncols == 0 && nrows > 0 {
        return Err(bad());
    }
    let body = take(rest)?;
    let rows: Vec<Vec<f64>> = if nrows == 0 {
        Vec::new()
    } else {
        body.chunks_exact(8 * ncols)
            .map(|r| {
                r.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                    .collect()
            })
            .collect()
    };
    if at != b.len() {
        return Err(bad());
    }
    Ok((state, rows))
}

pub(crate) fn run_case(
    text: &str,
    set: &[String],
    h: f64,
    out: &Path,
    name: &str,
    restart: Restart,
) -> Result<RunResult> {
    let mut c = Component::from_toml(text, set)?;
    let d0 = c.case().particles.d0;
    let rho0 = c.case().constants.rho0;
    let tank = (c.case().tank.min.clone(), c.case().tank.max.clone());
    let rows = Rc::new(RefCell::new(Vec::new()));
    c.add_plugin(Box::new(Recorder {
        rows: rows.clone(),
        mass: rho0 * d0.powi(i32::from(c.case().dimension)),
        tank,
    }))?;
    c.initialize()?;
    let ckpt = out.join(format!("{name}.ckpt"));
    if restart.resume && ckpt.exists() {
        let (state, saved) = read_checkpoint(&ckpt)?;
        c.restore_state(&state)
            .with_context(|| format!("cannot resume from {}", ckpt.display()))?;
        if saved.last().map(|r| r[0]) != Some(c.time()) {
            bail!(
                "{}: the recorded rows do not end at the saved time",
                ckpt.display()
            );
        }
        *rows.borrow_mut() = saved;
        eprintln!(
            "{name}: resumed from {} at t = {} s",
            ckpt.display(),
            c.time()
        );
    }
    let mut names: Vec<String> = vec!["t".into()];
    names.extend(c.metadata().probes.iter().map(|p| p.name.clone()));
    names.push("kinetic_energy".into());
    names.push("fluid_outside_tank".into());
    let dim = usize::from(c.case().dimension);
    for b in &c.metadata().bodies {
        for axis in ["fx", "fy", "fz"].iter().take(dim) {
            names.push(format!("{}.{axis}", b.name));
        }
    }
    let end = c.case().time.end;
    let started = std::time::Instant::now();
    // The rows go to disk as they come (flushed every 50 samples), so that a long run
    // stopped or failing half-way keeps what it computed; the header line records the
    // outcome only once known, so it is written last into a fresh file.
    std::fs::create_dir_all(out)?;
    let path = out.join(format!("{name}.csv"));
    let partial = out.join(format!("{name}.csv.partial"));
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(&partial)
            .with_context(|| format!("cannot write {}", partial.display()))?,
    );
    writeln!(f, "# isph-validate {name}; overrides {set:?}; running")?;
    writeln!(f, "{}", names.join(","))?;
    let mut written = 0;
    let flush = |f: &mut std::io::BufWriter<std::fs::File>, written: &mut usize| -> Result<()> {
        let rows = rows.borrow();
        for r in &rows[*written..] {
            writeln!(f, "{}", csv_line(r))?;
        }
        *written = rows.len();
        f.flush()?;
        Ok(())
    };
    let mut error = None;
    // Restart files at whole sample counts, so that a resumed run couples (and averages
    // the loads) at the same times as a straight one.
    let every = restart.interval.map(|s| ((s / h).round() as u64).max(1));
    let save = |c: &Component| -> Result<()> {
        let state = c.save_state()?;
        write_checkpoint(&ckpt, &state, &rows.borrow())
    };
    while c.time() < end - 1e-9 {
        let t = c.time();
        if let Err(e) = c.do_step(t, h.min(end - t)) {
            error = Some(e.to_string());
            break;
        }
        let k = (c.time() / h).round() as u64;
        if every.is_some_and(|n| k.is_multiple_of(n)) {
            save(&c)?;
        }
        if k.is_multiple_of(50) {
            flush(&mut f, &mut written)?;
            eprintln!(
                "{name}: t = {:.2} s ({:.0} s wall)",
                c.time(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    flush(&mut f, &mut written)?;
    drop(f);
    // A finished run keeps its final state, so that it can be extended with --resume;
    // a failed one keeps the last periodic restart file from before the failure.
    if every.is_some() && error.is_none() {
        save(&c)?;
    }
    let lost = c.lost_particles();
    let rows = rows.borrow().clone();
    let mut f = std::fs::File::create(&path)?;
    writeln!(
        f,
        "# isph-validate {name}; overrides {set:?}; error: {error:?}; lost particles: {lost}"
    )?;
    writeln!(f, "{}", names.join(","))?;
    for r in &rows {
        writeln!(f, "{}", csv_line(r))?;
    }
    std::fs::remove_file(&partial)?;
    eprintln!(
        "{name}: done in {:.0} s, error {error:?}, lost {lost}",
        started.elapsed().as_secs_f64()
    );
    Ok((names, rows, error, lost))
}
