//! [`DistributedError`]: what can go wrong in a distributed run, on this rank or another.

/// An error of a distributed run. Every rank returns an error when any rank fails (after the
/// phase in which it failed), so that no rank is left waiting in a collective: the rank that
/// failed returns its own error, the others [`OtherRank`](Self::OtherRank).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DistributedError {
    /// The pipeline failed on this rank (data, parameters, interpolant, domain cover,
    /// contouring, cancellation, or the root's sink).
    #[error("rank {rank}: {source}")]
    Pipeline {
        /// This rank.
        rank: usize,
        /// The pipeline's error.
        #[source]
        source: crate::Error,
    },
    /// Another rank failed in `phase`; its own error is reported there.
    #[error("rank {rank} failed during {phase}")]
    OtherRank {
        /// The lowest rank that failed.
        rank: usize,
        /// The phase: "preprocessing", "contouring" or "writing".
        phase: &'static str,
    },
    /// The launcher started more (or fewer) processes than MPI's world holds: the binary was
    /// most likely built against another MPI library than the `mpirun` that started it (each
    /// process then runs alone as rank 0 of 1, and all of them would write the output).
    #[error(
        "the launcher started {launcher} processes ({variable}) but MPI's world holds \
         {world}: is this binary built against the MPI library of this mpirun?"
    )]
    LauncherMismatch {
        /// The launcher's environment variable that gave the size.
        variable: &'static str,
        /// The size it gave.
        launcher: usize,
        /// The size of MPI's world communicator.
        world: usize,
    },
    /// The ranks were not given the same input (data, isovalues, parameters or options):
    /// every rank must pass the same, since each rebuilds the interpolant.
    #[error("rank {rank} was given other input than rank 0 ({what} differ)")]
    InputMismatch {
        /// The lowest rank whose input differs from rank 0's.
        rank: usize,
        /// Which input: "data", "isovalues" or "parameters".
        what: &'static str,
    },
    /// The contouring on this rank asked for field values outside the region its part of the
    /// interpolant was built for (a margin thinner than the contouring's reach,
    /// [`FirstMargin::Cells`](super::FirstMargin), or a bug in the region's bounds: the
    /// output would not be the one-process output, so there is none).
    #[error("rank {rank}: {evaluations} field evaluations outside its region")]
    OutsideRegion {
        /// This rank.
        rank: usize,
        /// How many.
        evaluations: u64,
    },
    /// This rank could not read back the output it had spooled to a temporary file
    /// ([`spool`](super::spool)) while sending it to the root (the root then fails too).
    #[error("rank {rank}: could not read back its spooled output: {source}")]
    Spool {
        /// This rank.
        rank: usize,
        /// The read's error.
        #[source]
        source: std::io::Error,
    },
    /// A message between ranks could not be decoded (a bug or a corrupted transfer).
    #[error("rank {from}: malformed message to rank {to}: {reason}")]
    Protocol {
        /// The sending rank.
        from: usize,
        /// The receiving rank.
        to: usize,
        /// What was wrong.
        reason: &'static str,
    },
}
