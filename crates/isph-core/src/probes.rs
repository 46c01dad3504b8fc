//! Point measurements of a running solver: pressure, density, water level, surge front.

use crate::particles::Kind;
use crate::solver::Solver;
use nalgebra::SVector;

/// What a probe measures.
#[derive(Debug, Clone, PartialEq)]
pub enum ProbeKind<const D: usize> {
    /// Pressure at a point (Pa), interpolated from fluid neighbours within 3h by a
    /// first-order (linear) moving-least-squares fit, which reproduces a hydrostatic
    /// field exactly even next to a wall; Shepard fallback where the fit is singular.
    /// 0 where the point is dry (fluid kernel weight below 0.05). With the air ghosts
    /// each particle enters as max(p, 0), the pressure that the corrector and the wall
    /// loads apply (the no-tension clamp), as sensors read the water's push.
    Pressure {
        /// The point (m).
        position: SVector<f64, D>,
    },
    /// Kernel-summed density of the particle (fluid or wall) nearest a point (kg/m³).
    Density {
        /// The point (m).
        position: SVector<f64, D>,
    },
    /// Water level above `position` along the vertical axis (the last axis), where the
    /// fluid colour function Σ V_j W crosses ½ (m). 0 when dry.
    Height {
        /// Horizontal position; its vertical component is the base the level is measured from (m).
        position: SVector<f64, D>,
    },
    /// The surge front: the largest x of the fluid, max x_j + d0/2 (m).
    Front,
}

impl<const D: usize> ProbeKind<D> {
    /// Short name of the kind, as in case files.
    pub fn name(&self) -> &'static str {
        match self {
            ProbeKind::Pressure { .. } => "pressure",
            ProbeKind::Density { .. } => "density",
            ProbeKind::Height { .. } => "height",
            ProbeKind::Front => "front",
        }
    }
    /// SI unit of the measured value.
    pub fn unit(&self) -> &'static str {
        match self {
            ProbeKind::Pressure { .. } => "Pa",
            ProbeKind::Density { .. } => "kg/m^3",
            ProbeKind::Height { .. } | ProbeKind::Front => "m",
        }
    }
    /// The probe's position, if it has one.
    pub fn position(&self) -> Option<SVector<f64, D>> {
        match self {
            ProbeKind::Pressure { position }
            | ProbeKind::Density { position }
            | ProbeKind::Height { position } => Some(*position),
            ProbeKind::Front => None,
        }
    }
}

/// A named probe.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe<const D: usize> {
    /// Name, unique within a case (column header in outputs).
    pub name: String,
    /// What it measures and where.
    pub kind: ProbeKind<D>,
}

/// Solve the n×n system (n ≤ 4) by Gaussian elimination with partial pivoting.
/// Returns `None` when a pivot is negligible against the matrix scale.
fn solve_small(mut a: [[f64; 4]; 4], mut b: [f64; 4], n: usize) -> Option<[f64; 4]> {
    let scale = (0..n).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    if scale <= 0.0 {
        return None;
    }
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].abs() < 1e-10 * scale {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        let pivot_row = a[c];
        for r in c + 1..n {
            let f = a[r][c] / pivot_row[c];
            for (ark, ack) in a[r][c..n].iter_mut().zip(&pivot_row[c..n]) {
                *ark -= f * ack;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 4];
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c][k] * x[k];
        }
        x[c] = s / a[c][c];
    }
    Some(x)
}

impl<const D: usize> Solver<D> {
    /// Evaluate one probe on the current state.
    pub fn probe_value(&self, probe: &ProbeKind<D>) -> f64 {
        match probe {
            ProbeKind::Pressure { position } => self.pressure_at(position),
            ProbeKind::Density { position } => self.density_nearest(position),
            ProbeKind::Height { position } => self.water_level(position),
            ProbeKind::Front => self.front(),
        }
    }

    /// Evaluate several probes into `out` (same length).
    pub fn evaluate_probes(&self, probes: &[Probe<D>], out: &mut [f64]) {
        for (o, pr) in out.iter_mut().zip(probes) {
            *o = self.probe_value(&pr.kind);
        }
    }

    /// Pressure at a point from the fluid particles within the kernel support (Pa):
    /// linear MLS (Dilts 1999) with kernel weights, Shepard where the fit is singular
    /// or where its value falls below every value it fits. The fit extrapolates to a
    /// wall, exactly for hydrostatics, but under a thin sheet of loaded particles the
    /// slope can carry it below all of them: Zhou's P1 read 25 ms means of −0.09 ρgH
    /// from pressures that were all ≥ 0, a suction that nothing applied.
    pub fn pressure_at(&self, x: &SVector<f64, D>) -> f64 {
        let p = self.particles();
        let k = self.kernel();
        let v = self.params().volume();
        let r2max = k.support() * k.support();
        let n = D + 1;
        let mut a = [[0.0; 4]; 4];
        let mut b = [0.0; 4];
        let mut wsum = 0.0;
        let mut lowest = f64::INFINITY;
        let no_tension = self.params().scheme.air_ghosts();
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let dx = p.pos[i] - x;
            let r2 = dx.norm_squared();
            if r2 >= r2max {
                continue;
            }
            let w = v * k.w(r2.sqrt());
            wsum += w;
            let mut basis = [1.0, 0.0, 0.0, 0.0];
            for c in 0..D {
                basis[c + 1] = dx[c] / k.h();
            }
            let pi = if no_tension { p.p[i].max(0.0) } else { p.p[i] };
            if w > 0.0 {
                lowest = lowest.min(pi);
            }
            for r in 0..n {
                for c in 0..n {
                    a[r][c] += w * basis[r] * basis[c];
                }
                b[r] += w * basis[r] * pi;
            }
        }
        if wsum < 0.05 {
            return 0.0;
        }
        match solve_small(a, b, n) {
            Some(sol) if sol[0].is_finite() && sol[0] >= lowest => sol[0],
            _ => b[0] / a[0][0],
        }
    }

    /// Density of the particle nearest `x` (kg/m³); ties go to the lowest id.
    pub fn density_nearest(&self, x: &SVector<f64, D>) -> f64 {
        let p = self.particles();
        let mut best = (f64::INFINITY, u32::MAX, 0.0);
        for i in 0..p.len() {
            let d = (p.pos[i] - x).norm_squared();
            if d < best.0 || (d == best.0 && p.id[i] < best.1) {
                best = (d, p.id[i], p.rho[i]);
            }
        }
        best.2
    }

    /// Water level above `base` along the last axis (m), where the fluid colour
    /// function Σ_j V_j W(x − x_j) first reaches ½ scanning downwards.
    pub fn water_level(&self, base: &SVector<f64, D>) -> f64 {
        let p = self.particles();
        let k = self.kernel();
        let v = self.params().volume();
        let up = D - 1;
        let rs = k.support();
        let near: Vec<SVector<f64, D>> = p
            .pos
            .iter()
            .zip(&p.kind)
            .filter(|(x, kd)| {
                **kd == Kind::Fluid && {
                    let mut h2 = 0.0;
                    for c in 0..up {
                        h2 += (x[c] - base[c]).powi(2);
                    }
                    h2 < rs * rs && x[up] >= base[up] - rs
                }
            })
            .map(|(x, _)| *x)
            .collect();
        if near.is_empty() {
            return 0.0;
        }
        let colour = |y: f64| {
            let mut q = *base;
            q[up] = y;
            near.iter().map(|xj| v * k.w((xj - q).norm())).sum::<f64>()
        };
        let top = near.iter().map(|x| x[up]).fold(f64::NEG_INFINITY, f64::max) + rs;
        let dy = self.params().d0 / 4.0;
        let mut y_prev = top;
        let mut c_prev = colour(top);
        let mut y = top - dy;
        while y >= base[up] {
            let c = colour(y);
            if c >= 0.5 {
                let f = (0.5 - c_prev) / (c - c_prev);
                return (y_prev + f * (y - y_prev)) - base[up];
            }
            y_prev = y;
            c_prev = c;
            y -= dy;
        }
        0.0
    }

    /// Surge front: the largest x of the fluid, max x_j + d0/2 (m).
    pub fn front(&self) -> f64 {
        let p = self.particles();
        p.pos
            .iter()
            .zip(&p.kind)
            .filter(|(_, k)| **k == Kind::Fluid)
            .map(|(x, _)| x[0])
            .fold(f64::NEG_INFINITY, f64::max)
            + 0.5 * self.params().d0
    }
}
