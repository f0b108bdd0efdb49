//! [`FitProgress`]: how far the local fits of an [`MpuField`](crate::MpuField) build are,
//! reported to a callback that can cancel the build.

use std::ops::ControlFlow;

/// The local fits done so far, reported after each batch of fits (and once before the first,
/// with `done == 0`) by
/// [`MpuField::from_octree_with_progress`](crate::MpuField::from_octree_with_progress).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct FitProgress {
    /// Local fits done.
    pub done: usize,
    /// Local fits in all (the field's nodes).
    pub total: usize,
}

/// The fit progress callback: return [`ControlFlow::Break`] to cancel the build.
pub type FitProgressFn<'a> = dyn FnMut(&FitProgress) -> ControlFlow<()> + 'a;

/// The fits of one batch between two progress reports: about a hundredth of `total`, at
/// least [`MIN_FIT_BATCH`], so that a report comes about once per percent and the batches
/// are long enough for every thread to stay busy.
pub(crate) fn fit_batch(total: usize) -> usize {
    (total / 100).max(MIN_FIT_BATCH)
}

/// The fewest fits in a batch: a few milliseconds of work per thread.
pub(crate) const MIN_FIT_BATCH: usize = 2048;

/// Calls `progress`, if any, with `done` of `total`.
pub(crate) fn report(
    progress: &mut Option<&mut FitProgressFn<'_>>,
    done: usize,
    total: usize,
) -> Result<(), crate::InterpError> {
    let stop = progress
        .as_deref_mut()
        .is_some_and(|f| f(&FitProgress { done, total }).is_break());
    if stop {
        Err(crate::InterpError::Cancelled { done, total })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_are_a_hundredth_and_never_tiny() {
        assert_eq!(fit_batch(0), MIN_FIT_BATCH);
        assert_eq!(fit_batch(10_000), MIN_FIT_BATCH);
        assert_eq!(fit_batch(2_000_000), 20_000);
    }

    #[test]
    fn a_break_is_a_cancellation_with_the_counts() {
        let mut f = |p: &FitProgress| {
            if p.done >= 5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        };
        let mut progress: Option<&mut FitProgressFn<'_>> = Some(&mut f);
        assert_eq!(report(&mut progress, 4, 9), Ok(()));
        assert_eq!(
            report(&mut progress, 5, 9),
            Err(crate::InterpError::Cancelled { done: 5, total: 9 })
        );
        assert_eq!(report(&mut None, 5, 9), Ok(()));
    }
}
