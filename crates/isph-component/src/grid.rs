//! The coupling grid: the times k·G at which the component always ends a sub-step.
//!
//! With CFL steps the sub-steps of a coupling step depend on where that step ends; were
//! they chosen only from the call's own end, a master coupling every 0.02 s would step
//! differently from one coupling every 0.01 s, and a master that sums its clock
//! (t += h) differently in the last bit from one that multiplies (t = k·h). Cutting
//! every sub-step sequence at the grid points, whose times are computed from their
//! integer index alone, makes the state at a grid point a function of the state at the
//! previous one: any coupling sequence whose points lie on the grid gives the same
//! numbers bit for bit.

/// The grid of spacing G (s): the points k·G, k = 0, 1, 2, …
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TimeGrid {
    spacing: f64,
    /// 1/G when it is an integer (G = 1e-3: 1000), so that a point's time is k / n,
    /// the double nearest to the decimal time (370 / 1000 = 0.37, while 370 · 0.001 =
    /// 0.37000000000000005).
    per_second: Option<f64>,
}

impl TimeGrid {
    /// The grid of spacing `spacing` (s, positive and finite).
    pub(crate) fn new(spacing: f64) -> Self {
        let n = (1.0 / spacing).round();
        let per_second = (n >= 1.0 && (1.0 / spacing - n).abs() <= 1e-9 * n).then_some(n);
        Self {
            spacing,
            per_second,
        }
    }

    /// The time of point `k` (s).
    pub(crate) fn at(&self, k: f64) -> f64 {
        match self.per_second {
            Some(n) => k / n,
            None => k * self.spacing,
        }
    }

    /// How far apart two times may lie and count as one (s): round-off of a summed
    /// clock (a relative 1e-9, as `Component::do_step` allows for `t`), at most a
    /// thousandth of the spacing.
    pub(crate) fn tolerance(&self, t: f64) -> f64 {
        (1e-9 * t.abs().max(1.0)).min(1e-3 * self.spacing)
    }

    /// The index of the point `t` lies on, within `tolerance`, if any.
    pub(crate) fn index_of(&self, t: f64) -> Option<f64> {
        let k = match self.per_second {
            Some(n) => (t * n).round(),
            None => (t / self.spacing).round(),
        };
        ((t - self.at(k)).abs() <= self.tolerance(t)).then_some(k)
    }

    /// The first point after `t` by more than `tolerance` (s).
    pub(crate) fn next_after(&self, t: f64) -> f64 {
        let k = match self.index_of(t) {
            Some(k) => k + 1.0,
            None => (t / self.spacing).ceil(),
        };
        self.at(k)
    }

    /// `t` snapped to the point it lies on, or `t` itself off the grid (s).
    pub(crate) fn snap(&self, t: f64) -> f64 {
        self.index_of(t).map_or(t, |k| self.at(k))
    }
}

#[cfg(test)]
mod tests {
    use super::TimeGrid;

    #[test]
    fn points_are_the_decimal_times_and_summed_clocks_snap_to_them() {
        let g = TimeGrid::new(1e-3);
        assert_eq!(g.at(370.0), 0.37);
        let (mut summed, mut k) = (0.0f64, 0u32);
        while k < 1000 {
            summed += 0.01;
            k += 1;
            assert_eq!(g.snap(summed), g.at(10.0 * k as f64), "{summed}");
            assert_eq!(g.snap(summed), k as f64 * 10.0 / 1000.0);
        }
        assert_ne!(summed, 10.0, "the summed clock is off in its last bits");
        // Off the grid: the next point, and no snapping.
        assert_eq!(g.next_after(0.3705), 0.371);
        assert_eq!(g.snap(0.3705), 0.3705);
        // On a point (or within round-off of it): the one after.
        assert_eq!(g.next_after(0.37), 0.371);
        assert_eq!(g.next_after(0.37 - 1e-15), 0.371);
        // A spacing whose inverse is not an integer.
        let g = TimeGrid::new(0.003);
        assert_eq!(g.at(3.0), 3.0 * 0.003);
        assert_eq!(g.next_after(0.0), 0.003);
        assert_eq!(g.index_of(0.009 + 1e-14), Some(3.0));
    }
}
