//! The few collectives the driver needs, on its own (duplicated) communicator, and a wait
//! that does not hold a core.
//!
//! MPI's blocking calls wait by polling (Open MPI spins, with `sched_yield` under
//! `mpi_yield_when_idle`): a rank that waits for a slower one burns a core for as long, and
//! where the ranks (or a rank's own rayon threads) share cores, it takes them from the ranks
//! that work. Every wait of the driver is therefore an immediate operation completed by
//! [`complete`]: it tests, and sleeps between tests (from [`FIRST_PAUSE`] doubling up to
//! [`LONGEST_PAUSE`]), so a waiting rank costs no CPU and answers within a millisecond.

use mpi::collective::SystemOperation;
use mpi::datatype::PartitionMut;
use mpi::request::{Request, Scope};
use mpi::topology::{Communicator, Process, SimpleCommunicator};
use mpi::traits::*;
use mpi::Count;
use std::time::Duration;

/// The first sleep of a wait that did not complete at once.
pub const FIRST_PAUSE: Duration = Duration::from_micros(20);
/// The longest sleep between two tests of a wait: the latency a waiting rank may add.
pub const LONGEST_PAUSE: Duration = Duration::from_millis(1);

/// The sleeps between the tests of one wait.
struct Backoff(Duration);

impl Backoff {
    fn new() -> Self {
        Self(FIRST_PAUSE)
    }
    fn pause(&mut self) {
        std::thread::sleep(self.0);
        self.0 = (self.0 * 2).min(LONGEST_PAUSE);
    }
}

/// Completes `request`, sleeping between tests instead of polling on a core.
pub fn complete<'a, D: ?Sized, S: Scope<'a>>(mut request: Request<'a, D, S>) {
    let mut backoff = Backoff::new();
    loop {
        match request.test() {
            Ok(_) => return,
            Err(pending) => {
                request = pending;
                backoff.pause();
            }
        }
    }
}

/// The next message from `from`, whole: probes, and sleeps between probes (the receive that
/// follows a successful probe finds its data on the way).
pub fn receive_vec<T: Equivalence>(from: &Process<'_>) -> Vec<T> {
    let mut backoff = Backoff::new();
    loop {
        if let Some(message) = from.immediate_matched_probe() {
            return message.matched_receive_vec().0;
        }
        backoff.pause();
    }
}

/// `op` over every rank's `mine`, element by element, on every rank.
pub fn all_reduce<T: Equivalence + Copy + Default>(
    comm: &SimpleCommunicator,
    mine: &[T],
    op: SystemOperation,
) -> Vec<T> {
    let mut all = vec![T::default(); mine.len()];
    mpi::request::scope(|scope| {
        complete(comm.immediate_all_reduce_into(scope, mine, &mut all[..], op));
    });
    all
}

/// The lowest rank for which `failed` is true, on every rank (one all-reduce).
pub fn first_failure(comm: &SimpleCommunicator, failed: bool) -> Option<usize> {
    let size = comm.size();
    let mine: i32 = if failed { comm.rank() } else { size };
    let lowest = all_reduce(comm, &[mine], SystemOperation::min())[0];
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
    mpi::request::scope(|scope| {
        complete(comm.immediate_all_gather_into(scope, &n, &mut counts[..]));
    });
    let mut displs: Vec<Count> = Vec::with_capacity(size);
    let mut at: Count = 0;
    for &c in &counts {
        displs.push(at);
        at = at.checked_add(c).expect("fewer than 2^31 values in all");
    }
    let mut all = vec![0u64; at as usize];
    {
        let mut part = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
        mpi::request::scope(|scope| {
            complete(comm.immediate_all_gather_varcount_into(scope, mine, &mut part));
        });
    }
    counts
        .iter()
        .zip(&displs)
        .map(|(&c, &d)| all[d as usize..(d + c) as usize].to_vec())
        .collect()
}

/// Sends `buf` to `to` ([`complete`]: the sender of a large message waits for its receiver).
pub fn send<T: Equivalence>(to: &Process<'_>, buf: &[T]) {
    mpi::request::scope(|scope| complete(to.immediate_send(scope, buf)));
}

/// Sends `outgoing[q]` to every other rank `q` and returns what each sent this rank
/// (`incoming[q]`; empty for this rank): immediate sends, then the receives, in rank order.
pub fn exchange_u64s(comm: &SimpleCommunicator, outgoing: &[Vec<u64>]) -> Vec<Vec<u64>> {
    let rank = comm.rank() as usize;
    let size = comm.size() as usize;
    let mut incoming = vec![Vec::new(); size];
    mpi::request::scope(|scope| {
        let sends: Vec<_> = (0..size)
            .filter(|&q| q != rank)
            .map(|q| {
                comm.process_at_rank(q as i32)
                    .immediate_send(scope, &outgoing[q][..])
            })
            .collect();
        for (q, slot) in incoming.iter_mut().enumerate() {
            if q != rank {
                *slot = receive_vec(&comm.process_at_rank(q as i32));
            }
        }
        for s in sends {
            complete(s);
        }
    });
    incoming
}
