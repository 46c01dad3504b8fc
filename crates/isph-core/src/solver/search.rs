//! Neighbours (spec §8 step 1): the particles sorted by cell (a stable counting sort,
//! so the order depends on the positions and the previous order alone), fluid that left
//! the domain cut off and counted, and the neighbour list built within the kernel's
//! support.
//!
//! Reads the positions and kinds; writes the particle order (every per-particle array
//! of the state permuted), `State::n_lost`, the grid's cell starts and the neighbour
//! list.

use super::*;

impl<const D: usize> Solver<D> {
    /// Step 1 (spec §8): sort the particles by cell and rebuild the neighbour list.
    pub(super) fn sort_and_search(&mut self) -> Result<(), SolverError> {
        let st = &mut self.state;
        let p = &mut st.particles;
        let sc = &mut self.scratch;
        let grid = &mut self.grid;
        let n = p.len();
        sc.cells.resize(n, [0; D]);
        // Cell coordinates. A fluid particle that has left the domain (a splash thrown
        // out of an open tank) is removed below and counted in `State::n_lost`; a
        // non-finite position, or a wall particle outside, is an error.
        const OUT: usize = usize::MAX;
        let bad = sc
            .cells
            .par_iter_mut()
            .zip(p.pos.par_iter())
            .enumerate()
            .filter_map(|(i, (c, x))| match grid.coords(x) {
                Some(cc) => {
                    *c = cc;
                    None
                }
                None => {
                    *c = [OUT; D];
                    let finite = x.iter().all(|v| v.is_finite());
                    (!finite || p.kind[i] != Kind::Fluid).then_some(i)
                }
            })
            .min();
        if let Some(i) = bad {
            let x = p.pos[i];
            let quantity_bad = x.iter().any(|v| !v.is_finite());
            return Err(if quantity_bad {
                SolverError::NonFinite {
                    step: st.step,
                    time: st.time,
                    particle: p.id[i],
                    quantity: "position",
                }
            } else {
                SolverError::LeftDomain {
                    step: st.step,
                    time: st.time,
                    particle: p.id[i],
                    position: pad3(&x),
                }
            });
        }
        // Stable counting sort by linear cell index; lost particles go to an extra
        // bucket at the end and are cut off.
        let nc = grid.n_cells();
        sc.cell_id.resize(n, 0);
        let mut live_fluid = 0usize;
        for i in 0..n {
            sc.cell_id[i] = if sc.cells[i][0] == OUT {
                nc as u32
            } else {
                live_fluid += usize::from(p.kind[i] == Kind::Fluid);
                grid.linear(&sc.cells[i]) as u32
            };
        }
        // With no fluid left in the domain there is nothing to step: an error, raised
        // before the grid or the particles are touched, so the state stays the last
        // committed one.
        if live_fluid == 0 {
            return Err(SolverError::FluidLost {
                step: st.step,
                time: st.time,
                remaining: p.kind.iter().filter(|k| **k == Kind::Fluid).count(),
                lost: st.n_lost,
            });
        }
        sc.cursor.clear();
        sc.cursor.resize(nc + 2, 0);
        for &c in &sc.cell_id {
            sc.cursor[c as usize + 1] += 1;
        }
        for c in 0..=nc {
            sc.cursor[c + 1] += sc.cursor[c];
        }
        let cs = &mut grid.cell_start;
        cs.copy_from_slice(&sc.cursor[..=nc]);
        let n_live = cs[nc] as usize;
        sc.perm.resize(n, 0);
        for i in 0..n {
            let c = sc.cell_id[i] as usize;
            sc.perm[sc.cursor[c] as usize] = i as u32;
            sc.cursor[c] += 1;
        }
        let already_sorted = sc.perm.iter().enumerate().all(|(k, &i)| k == i as usize);
        if !already_sorted {
            permute(&mut p.pos, &sc.perm, &mut sc.tmp_v);
            permute(&mut p.vel, &sc.perm, &mut sc.tmp_v);
            permute(&mut p.rho, &sc.perm, &mut sc.tmp_f);
            permute(&mut p.p, &sc.perm, &mut sc.tmp_f);
            permute(&mut p.p_alpha, &sc.perm, &mut sc.tmp_f);
            permute(&mut p.kind, &sc.perm, &mut sc.tmp_kind);
            permute(&mut p.body, &sc.perm, &mut sc.tmp_u16);
            permute(&mut p.id, &sc.perm, &mut sc.tmp_u32);
            permute(&mut p.free_surface, &sc.perm, &mut sc.tmp_bool);
            permute(&mut p.rho_ref, &sc.perm, &mut sc.tmp_f);
            permute(&mut sc.cells, &sc.perm, &mut sc.tmp_cells);
            if sc.nu_t.len() == n {
                permute(&mut sc.nu_t, &sc.perm, &mut sc.tmp_f);
            }
        }
        if n_live < n {
            st.n_lost += (n - n_live) as u64;
            p.truncate(n_live);
            sc.cells.truncate(n_live);
            sc.nu_t.truncate(n_live);
        }
        sc.nl.build(grid, &p.pos, &sc.cells, &self.kernel);
        Ok(())
    }
}
