//! `isph bench`: prints figures (particle-steps per second, CG iterations per step, the
//! wall-time split by phase, peak memory). It asserts nothing about speed.

use anyhow::{Context, Result};
use isph_core::Solver;
use std::path::Path;
use std::time::Instant;

/// Peak resident memory of this process (VmHWM), in MiB, where /proc reports it.
fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// [`peak_rss_mib`] for a line of figures.
fn peak_rss_text() -> String {
    peak_rss_mib()
        .map(|m| format!("{m:.0} MiB"))
        .unwrap_or_else(|| "n/a".into())
}

/// `steps` steps of `solver` without an external Δt limit: (wall s, CG iterations,
/// simulated s).
fn timed_steps<const D: usize>(solver: &mut Solver<D>, steps: u64) -> Result<(f64, usize, f64)> {
    let (mut cg, mut sim) = (0usize, 0.0);
    let started = Instant::now();
    for _ in 0..steps {
        let r = solver.step(f64::INFINITY)?;
        cg += r.cg_iterations;
        sim += r.dt;
    }
    Ok((started.elapsed().as_secs_f64(), cg, sim))
}

fn one<const D: usize>(label: &str, case: &isph_case::LoadedCase, steps: u64) -> Result<()> {
    let setup = case.build::<D>()?;
    let n = setup.particles.len();
    let mut solver = Solver::new(setup.params.clone(), setup.particles)?;
    // Warm-up: fills the scratch buffers and the warm-start pressure.
    for _ in 0..10 {
        solver.step(f64::INFINITY)?;
    }
    let t0 = solver.phase_times();
    let (wall, cg, _) = timed_steps(&mut solver, steps)?;
    let ph = solver.phase_times().shares_since(&t0);
    println!(
        "{label:<34} N = {n:>8}  {:>10.3e} particle-steps/s  CG {:>6.1} it/step  \
         split: neighbours {:>4.1}% assembly {:>4.1}% cg {:>4.1}% other {:>4.1}%  peak RSS {}",
        n as f64 * steps as f64 / wall,
        cg as f64 / steps as f64,
        ph[0],
        ph[1],
        ph[2],
        ph[3],
        peak_rss_text(),
    );
    Ok(())
}

/// Memory-copy bandwidth (bytes/s, read + write) of a 256 MiB buffer, best of 5.
fn memcpy_bandwidth() -> f64 {
    let n = 32 << 20; // f64s: 256 MiB
    let src = vec![1.0f64; n];
    let mut dst = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        // The same parallel split as the solver's kernels.
        use rayon::prelude::*;
        dst.par_chunks_mut(1 << 16)
            .zip(src.par_chunks(1 << 16))
            .for_each(|(d, s)| d.copy_from_slice(s));
        std::hint::black_box(&dst);
        best = best.min(t.elapsed().as_secs_f64());
    }
    2.0 * 8.0 * n as f64 / best
}

/// The standard case (cases/bench_dam_break_2d.toml): wall time per simulated second
/// for each configuration over the same first `steps` steps, as ratios in one run, the
/// phase split, CG iterations, and the SpMV bandwidth against memcpy.
pub fn standard(cases: &Path, steps: u64, threads: usize) -> Result<()> {
    compare::<2>(&cases.join("bench_dam_break_2d.toml"), &[], steps, threads)
}

/// SPHERIC Test 2 (cases/spheric_test2.toml) at d0 = 0.02 m: the 3D figures.
pub fn spheric(cases: &Path, steps: u64, threads: usize) -> Result<()> {
    compare::<3>(
        &cases.join("spheric_test2.toml"),
        &["particles.d0=0.02"],
        steps,
        threads,
    )
}

fn compare<const D: usize>(
    case: &Path,
    base_set: &[&str],
    steps: u64,
    threads: usize,
) -> Result<()> {
    println!(
        "isph bench: {} {base_set:?}, {steps} steps from t = 0, {threads} threads",
        case.display()
    );
    // The fast set: AMG, CG to 1e-6, Δt × 1.25 with α × 1.25² so that α/Δt² (the
    // relaxed source) stays the same (spec 4.4); docs/performance.md measures its front
    // and wall loads against the baseline (Δt × 1.5 moves the front too far).
    let (alpha, dt) = alpha_and_dt(case, base_set)?;
    let fast_alpha = format!("ppe.alpha={}", alpha * 1.5625);
    let fast_dt = format!("time.dt={}", dt * 1.25);
    let (l_base, l_amg, l_tol, l_fast) = (
        format!("baseline: Jacobi-PCG to 1e-9, dt {dt:e}"),
        format!("AMG-PCG to 1e-9, dt {dt:e}"),
        format!("AMG-PCG to 1e-6, dt {dt:e}"),
        format!("AMG-PCG to 1e-6, dt {:e}", dt * 1.25),
    );
    let amg = "ppe.preconditioner=\"amg\"";
    let tol = "ppe.tolerance=1e-6";
    // The baseline and the AMG run keep the tolerance these figures started from (the
    // shipped default is now 1e-6), so that the third run still measures that lever.
    let tight = "ppe.tolerance=1e-9";
    let jacobi = "ppe.preconditioner=\"jacobi\"";
    let configs: [(&str, Vec<&str>); 4] = [
        (&l_base, vec![jacobi, tight]),
        (&l_amg, vec![amg, tight]),
        (&l_tol, vec![amg, tol]),
        (&l_fast, vec![amg, tol, &fast_dt, &fast_alpha]),
    ];
    let mut base = None;
    let mut spmvs = Vec::new();
    for (label, set) in &configs {
        let ov: Vec<String> = base_set
            .iter()
            .chain(set.iter())
            .map(|s| s.to_string())
            .collect();
        let lc = isph_case::load_file(case, &ov).with_context(|| case.display().to_string())?;
        let setup = lc.build::<D>()?;
        let n = setup.particles.len();
        let mut solver = Solver::new(setup.params.clone(), setup.particles)?;
        let t0 = solver.phase_times();
        let (wall, cg, sim) = timed_steps(&mut solver, steps)?;
        let ph = solver.phase_times().shares_since(&t0);
        let per_sim_s = wall / sim;
        let ratio = base.map(|b: f64| b / per_sim_s).unwrap_or(1.0);
        base.get_or_insert(per_sim_s);
        let (spmv, bytes) = solver.spmv_benchmark(20);
        spmvs.push(bytes / spmv);
        println!(
            "{label:<28} N = {n}  {per_sim_s:>8.0} s wall per simulated s (×{ratio:.2} vs baseline)  \
             {:.3e} particle-steps/s  CG {:.1} it/step  split: neighbours {:.1}% assembly {:.1}% \
             cg {:.1}% other {:.1}%  SpMV {:.2} GB/s  peak RSS {}",
            n as f64 * steps as f64 / wall,
            cg as f64 / steps as f64,
            ph[0],
            ph[1],
            ph[2],
            ph[3],
            bytes / spmv / 1e9,
            peak_rss_text()
        );
    }
    // After the runs, so that its buffers do not count in their peak memory.
    let bw = memcpy_bandwidth();
    let shares: Vec<String> = spmvs
        .iter()
        .map(|b| format!("{:.0}%", 100.0 * b / bw))
        .collect();
    println!(
        "memcpy bandwidth {:.2} GB/s (read + write, 256 MiB); the SpMVs above run at {} of it",
        bw / 1e9,
        shares.join(" / ")
    );
    Ok(())
}

/// The case's α and Δt (s), with the overrides.
fn alpha_and_dt(case: &Path, set: &[&str]) -> Result<(f64, f64)> {
    let ov: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let lc = isph_case::load_file(case, &ov).with_context(|| case.display().to_string())?;
    Ok((lc.ppe.alpha, lc.dt()))
}

/// One line of `isph bench --scaling`: `steps` steps of the case as shipped (with
/// `set`) after 5 warm-up steps, from t = 0.
fn scaling_row<const D: usize>(label: &str, case: &Path, set: &[String], steps: u64) -> Result<()> {
    let lc = isph_case::load_file(case, set).with_context(|| case.display().to_string())?;
    let setup = lc.build::<D>()?;
    let n = setup.particles.len();
    let mut solver = Solver::new(setup.params.clone(), setup.particles)?;
    for _ in 0..5 {
        solver.step(f64::INFINITY)?;
    }
    let t0 = solver.phase_times();
    let (wall, cg, sim) = timed_steps(&mut solver, steps)?;
    let t1 = solver.phase_times();
    let ms = |a: f64, b: f64| 1e3 * (a - b) / steps as f64;
    println!(
        "{label:<24} N = {n:>7}  {:>6.2} µs per particle-step  {:>8.1} ms/step (neighbours {:.1}, \
         assembly {:.1}, cg {:.1}, other {:.1})  CG {:>4.1} it/step  pairs/particle {:>5.1}  \
         mean dt {:.2e} s  peak RSS {}",
        1e6 * wall / (n as f64 * steps as f64),
        1e3 * wall / steps as f64,
        ms(t1.neighbours, t0.neighbours),
        ms(t1.assembly, t0.assembly),
        ms(t1.cg, t0.cg),
        ms(t1.other, t0.other),
        cg as f64 / steps as f64,
        solver.n_pairs() as f64 / n as f64,
        sim / steps as f64,
        peak_rss_text(),
    );
    Ok(())
}

/// The cost against N as shipped (issue 32): the standard case's layout
/// (cases/bench_dam_break_2d.toml) from 6 800 to 174 000 particles, then SPHERIC Test 2
/// (3D) at d0 = 0.02 and 0.0125 m. A cost that grows as N keeps its µs per
/// particle-step. The rows run from t = 0 (the column's first steps), one after
/// another, so the peak memory is the largest so far.
pub fn scaling(cases: &Path, steps: u64, threads: usize) -> Result<()> {
    println!("isph bench --scaling: {steps} steps after 5 warm-up steps each, from t = 0, {threads} threads");
    let std2d = cases.join("bench_dam_break_2d.toml");
    for d0 in [0.02, 0.014, 0.01, 0.007, 0.005, 0.0035] {
        let set = [format!("particles.d0={d0}")];
        scaling_row::<2>(&format!("2D dam break d0={d0}"), &std2d, &set, steps)?;
    }
    let spheric = cases.join("spheric_test2.toml");
    for d0 in [0.02, 0.0125] {
        let set = [format!("particles.d0={d0}")];
        scaling_row::<3>(
            &format!("3D SPHERIC d0={d0}"),
            &spheric,
            &set,
            (steps / 4).max(2),
        )?;
    }
    Ok(())
}

/// Run the standard benchmark set.
pub fn bench(cases: &Path, steps: u64, threads: usize) -> Result<()> {
    println!("isph bench: {steps} steps after 10 warm-up steps, {threads} threads");
    let load = |name: &str, set: &[&str]| {
        let ov: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        isph_case::load_file(&cases.join(name), &ov).with_context(|| format!("case {name}"))
    };
    one::<2>(
        "dam_break_2d d0=0.01",
        &load("dam_break_2d.toml", &[])?,
        steps,
    )?;
    one::<2>(
        "dam_break_2d d0=0.005",
        &load(
            "dam_break_2d.toml",
            &["particles.d0=0.005", "ppe.alpha=0.001"],
        )?,
        steps,
    )?;
    one::<3>(
        "hydrostatic_3d d0=0.02",
        &load(
            "hydrostatic_3d.toml",
            &["particles.d0=0.02", "time.dt=2e-4"],
        )?,
        (steps / 4).max(1),
    )?;
    Ok(())
}

/// The project against its speed peer in one run: the shipped standard case
/// (cases/bench_dam_break_2d.toml, its own settings, the whole simulated time), then the
/// peer script (SPlisHSPlasH DFSPH on the same flow, `../shared/peers/
/// run_splishsplash.sh`), and the ratio of their wall times per simulated second. The
/// peer's own figure is its solver loop ("Time sum: SimStep"), so ours is the stepping
/// loop alone: setup and output excluded on both sides.
pub fn versus_peer(cases: &Path, threads: usize, peer: &Path, work: &Path) -> Result<()> {
    let case = cases.join("bench_dam_break_2d.toml");
    let lc = isph_case::load_file(&case, &[]).with_context(|| case.display().to_string())?;
    let end = lc.time.end;
    let setup = lc.build::<2>()?;
    let n = setup.particles.len();
    println!(
        "isph bench --versus-peer: {} as shipped, {end} s simulated, {threads} threads, then {}",
        case.display(),
        peer.display()
    );
    let mut solver = Solver::new(setup.params.clone(), setup.particles)?;
    let (mut steps, mut cg) = (0u64, 0usize);
    let t0 = solver.phase_times();
    let started = Instant::now();
    while solver.time() < end - 1e-12 {
        let r = solver.step(end - solver.time())?;
        steps += 1;
        cg += r.cg_iterations;
    }
    let wall = started.elapsed().as_secs_f64();
    let t1 = solver.phase_times();
    let ms = |a: f64, b: f64| 1e3 * (a - b) / steps as f64;
    let ours = wall / end;
    println!(
        "isph:  N = {n}  {ours:.1} s wall per simulated s  {:.0} steps per simulated s (mean dt {:.2e} s)  \
         {:.1} ms/step (neighbours {:.1}, assembly {:.1}, cg {:.1}, other {:.1})  CG {:.1} it/step  \
         {} lost  peak RSS {}",
        steps as f64 / end,
        end / steps as f64,
        1e3 * wall / steps as f64,
        ms(t1.neighbours, t0.neighbours),
        ms(t1.assembly, t0.assembly),
        ms(t1.cg, t0.cg),
        ms(t1.other, t0.other),
        cg as f64 / steps as f64,
        solver.state().n_lost,
        peak_rss_text(),
    );
    if !peer.exists() {
        anyhow::bail!(
            "the peer script {} does not exist (pass --peer-script)",
            peer.display()
        );
    }
    std::fs::create_dir_all(work).with_context(|| work.display().to_string())?;
    // The script changes into its folder before it writes there: pass it absolute.
    let work = std::fs::canonicalize(work).with_context(|| work.display().to_string())?;
    let out = std::process::Command::new("bash")
        .arg(peer)
        .arg("dfsph")
        .arg(&work)
        .output()
        .with_context(|| format!("running {}", peer.display()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        anyhow::bail!(
            "the peer script {} failed ({}): {}{}",
            peer.display(),
            out.status,
            text,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for line in text.lines() {
        println!("peer:  {}", line.trim());
    }
    let peer_ms = parse_simstep_ms(&text).with_context(|| {
        format!(
            "no 'Time sum: SimStep: X ms' in the peer's output (log: {})",
            work.join("log").display()
        )
    })?;
    let theirs = peer_ms / 1e3;
    println!(
        "ratio: isph {ours:.1} s / DFSPH {theirs:.1} s per simulated s = {:.2} (goal: at most 1, then 0.33)",
        ours / theirs
    );
    Ok(())
}

/// X from the peer's line `... Time sum: SimStep: X ms ...` (SPlisHSPlasH's timing
/// summary; the milliseconds of its solver loop).
fn parse_simstep_ms(text: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.contains("Time sum"))?;
    let after = line.split("SimStep").nth(1)?;
    after
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .find(|s| !s.is_empty() && s.parse::<f64>().is_ok())?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::parse_simstep_ms;

    #[test]
    fn the_peers_timing_line_is_read() {
        assert_eq!(
            parse_simstep_ms("[12:00:01] [INFO] Time sum: SimStep: 44412.3 ms\nother"),
            Some(44412.3)
        );
        assert_eq!(parse_simstep_ms("nothing here"), None);
    }
}
