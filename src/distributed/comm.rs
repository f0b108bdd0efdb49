//! The few collectives the driver needs, on its own (duplicated) communicator.

use mpi::datatype::PartitionMut;
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::*;
use mpi::Count;

/// The lowest rank for which `failed` is true, on every rank (one all-reduce).
pub fn first_failure(comm: &SimpleCommunicator, failed: bool) -> Option<usize> {
    let size = comm.size();
    let mine: i32 = if failed { comm.rank() } else { size };
    let mut lowest: i32 = size;
    comm.all_reduce_into(&mine, &mut lowest, mpi::collective::SystemOperation::min());
    (lowest < size).then_some(lowest as usize)
}

/// Every rank's `mine`, in rank order, on every rank (two all-gathers: the lengths, then the
/// values).
///
/// # Panics
/// If the total length exceeds MPI's count limit (2^31 − 1 values).
pub fn all_gather_u64s(comm: &SimpleCommunicator, mine: &[u64]) -> Vec<Vec<u64>> {
    let size = comm.size() as usize;
    let n: Count = Count::try_from(mine.len()).expect("fewer than 2^31 values per rank");
    let mut counts: Vec<Count> = vec![0; size];
    comm.all_gather_into(&n, &mut counts[..]);
    let mut displs: Vec<Count> = Vec::with_capacity(size);
    let mut at: Count = 0;
    for &c in &counts {
        displs.push(at);
        at = at.checked_add(c).expect("fewer than 2^31 values in all");
    }
    let mut all = vec![0u64; at as usize];
    {
        let mut part = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
        comm.all_gather_varcount_into(mine, &mut part);
    }
    counts
        .iter()
        .zip(&displs)
        .map(|(&c, &d)| all[d as usize..(d + c) as usize].to_vec())
        .collect()
}
