//! [`AxisPlan`]: the windows of one axis and their owned intervals, the part of a stencil plan
//! that does not depend on the dimension (shared by the 3D [`StencilPlan`](super::StencilPlan)
//! and the plane's [`StencilPlan2`](crate::plane::StencilPlan2), whose stencils are products of
//! one window per axis).

use std::ops::Range;

/// The windows along one axis, with per window the owned interval `[lo, hi)` between the
/// centres of its first and last cell (closed at `hi` where `hi` is the far end `t_max` of T).
#[derive(Clone, Debug)]
pub(crate) struct AxisPlan {
    pub(crate) windows: Vec<Range<usize>>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    t_max: f64,
}

impl AxisPlan {
    /// The axis of `windows`; `centre(k)` is the coordinate of the centre of cell `k`, and
    /// `t_max` the centre of the last cell.
    pub(crate) fn new(
        windows: Vec<Range<usize>>,
        centre: impl Fn(usize) -> f64,
        t_max: f64,
    ) -> Self {
        let lo = windows.iter().map(|r| centre(r.start)).collect();
        let hi = windows.iter().map(|r| centre(r.end - 1)).collect();
        Self {
            windows,
            lo,
            hi,
            t_max,
        }
    }

    /// Why hand-made `windows` over `cells` cells are malformed, if they are.
    pub(crate) fn check(windows: &[Range<usize>], cells: usize) -> Result<(), &'static str> {
        if windows.is_empty() {
            return Err("no window");
        }
        for (i, r) in windows.iter().enumerate() {
            if r.end > cells {
                return Err("a window reaches past the grid");
            }
            if r.end < r.start + 2 {
                return Err("a window narrower than 2 cells");
            }
            if i > 0 && r.start <= windows[i - 1].start {
                return Err("window starts do not increase");
            }
        }
        Ok(())
    }

    /// Why this axis is broken, if it is: the windows malformed ([`check`](Self::check)),
    /// a pair of neighbouring cells inside no window, or owned intervals that do not tile
    /// `[lo of the first, t_max]` (each starting where the one before ends, the last closed
    /// at `t_max` and no other).
    pub(crate) fn sanity_check(&self, cells: usize) -> Result<(), String> {
        Self::check(&self.windows, cells).map_err(str::to_string)?;
        if let Some(k) = self.uncovered_pair(cells) {
            return Err(format!("cells {k} and {} lie in no window together", k + 1));
        }
        let n = self.len();
        for j in 0..n {
            let (lo, hi) = self.owned(j);
            if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
                return Err(format!("window {j} owns the empty interval [{lo}, {hi})"));
            }
            if j + 1 < n && self.lo[j + 1] != hi {
                return Err(format!("windows {j} and {} leave a gap or overlap", j + 1));
            }
            if self.closed_max(j) != (j + 1 == n) {
                return Err(format!("window {j}: closed at the top iff it is the last"));
            }
        }
        Ok(())
    }

    /// Number of windows.
    pub(crate) fn len(&self) -> usize {
        self.windows.len()
    }

    /// The owned interval of window `j`.
    pub(crate) fn owned(&self, j: usize) -> (f64, f64) {
        (self.lo[j], self.hi[j])
    }

    /// Whether window `j`'s interval is closed at its upper end (it ends at the far end of T).
    pub(crate) fn closed_max(&self, j: usize) -> bool {
        self.hi[j] == self.t_max
    }

    /// Whether window `j` owns the coordinate `x` by the half-open rule.
    #[inline]
    pub(crate) fn owns(&self, j: usize, x: f64) -> bool {
        let (lo, hi) = (self.lo[j], self.hi[j]);
        lo <= x && (x < hi || (x == hi && hi == self.t_max))
    }

    /// The window owning `x`, or `None` outside T (or in a gap of a hand-made plan).
    pub(crate) fn owner(&self, x: f64) -> Option<usize> {
        let j = self.lo.partition_point(|&l| l <= x).checked_sub(1)?;
        let hi = self.hi[j];
        (x < hi || (x == hi && hi == self.t_max)).then_some(j)
    }

    /// A range of window indices that holds every window containing `cell` (exactly those
    /// for `regular` windows, whose ends increase too; callers filter hand-made ones).
    pub(crate) fn candidates(&self, cell: usize, regular: bool) -> Range<usize> {
        let last = self.windows.partition_point(|r| r.start <= cell);
        let first = if regular {
            self.windows.partition_point(|r| r.end <= cell)
        } else {
            0
        };
        first..last.max(first)
    }

    /// The first pair of neighbouring cells `(k, k + 1)` among `cells` inside no window.
    pub(crate) fn uncovered_pair(&self, cells: usize) -> Option<usize> {
        (0..cells.saturating_sub(1))
            .find(|&k| !self.windows.iter().any(|r| r.start <= k && k + 2 <= r.end))
    }

    /// The cells that are a window's first or last cell, ascending, without repeats: one
    /// axis of the lattice of corner cells that regularization values.
    pub(crate) fn corner_cells(&self) -> Vec<usize> {
        let mut ks: Vec<usize> = self
            .windows
            .iter()
            .flat_map(|r| [r.start, r.end - 1])
            .collect();
        ks.sort_unstable();
        ks.dedup();
        ks
    }
}
