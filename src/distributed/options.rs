//! [`DistributedOptions`]: how a distributed run distributes, beyond the one-process
//! [`Options`](crate::Options); [`FirstMargin`]: how far the ranks' first parts of the
//! interpolant reach.

#[cfg(doc)]
use super::{region, DistributedError, DistributedReport};

/// The margin by which a distributed run's first attempt grows each rank's region beyond the
/// windows of its stencils (the region a rank builds its part of the interpolant for).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum FirstMargin {
    /// As far as any value of the contouring reaches ([`region::margin`]: 2.17 binning cells
    /// with the default parameters): never a second build.
    #[default]
    Safe,
    /// As far as a block's tracking and meshing reach ([`region::tracking_margin`]: 1.08
    /// binning cells with the default parameters): smaller parts, for runs whose memory is
    /// tight at a few ranks. A seed's Newton iterates may go farther; where one did on any
    /// rank, the ranks see it between the contouring's two passes, before any block reaches
    /// the sink, and build their parts again with `Safe` ([`DistributedReport::restarted`];
    /// the progress callbacks then see the first attempt's seeding, then the whole run
    /// again). On the head set the parts hold 1.233 times the whole field's local RBFs at 2
    /// ranks and 1.622 at 4, against 1.298 and 1.800 with `Safe`, and no run restarted; 1 M
    /// uniform points restart at 4 ranks (even with 1.75 cells), where two ranges are two
    /// layers of windows thin. The more cuts and the more surface near them, the likelier a
    /// restart: at many ranks expect one, and its second build.
    Tracking,
    /// This many binning cells, for tests and experiments. A seed beyond it restarts the run
    /// as with `Tracking`; below the tracking margin a block may ask for a value outside its
    /// region, and the run fails with [`DistributedError::OutsideRegion`] (never another
    /// surface).
    Cells(f64),
}

/// Options of a distributed run beyond the one-process [`Options`](crate::Options).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct DistributedOptions {
    /// The margin of the first attempt at the ranks' parts of the interpolant.
    pub first_margin: FirstMargin,
}
