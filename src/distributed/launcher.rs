//! Robustness around the MPI job: the launcher's size checked against MPI's world, and a
//! panic on any rank turned into an abort of the whole job.

use super::error::DistributedError;
use mpi::topology::{Communicator, SimpleCommunicator};
use std::sync::{Arc, Mutex};

/// The environment variables in which launchers give the number of processes they started:
/// Open MPI's `mpirun`, MPICH's and Intel MPI's Hydra (PMI), MVAPICH2.
pub const SIZE_VARIABLES: [&str; 3] = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "MV2_COMM_WORLD_SIZE"];

/// The launcher's size from `lookup` (an environment), with the variable that gave it: the
/// first of [`SIZE_VARIABLES`] that is set to a number.
pub fn launcher_size_from(
    lookup: impl Fn(&str) -> Option<String>,
) -> Option<(&'static str, usize)> {
    SIZE_VARIABLES
        .iter()
        .find_map(|&v| Some((v, lookup(v)?.trim().parse().ok()?)))
}

/// Checks the launcher's size (from this process's environment) against the size of MPI's
/// world. Without a launcher variable (a process started alone, a singleton) there is
/// nothing to check.
///
/// # Errors
/// [`DistributedError::LauncherMismatch`] when they differ: the binary was built against
/// another MPI library than the launcher's (each process then is rank 0 of a world of 1).
pub fn check_launcher_size() -> Result<(), DistributedError> {
    let world = SimpleCommunicator::world().size() as usize;
    check_sizes(launcher_size_from(|v| std::env::var(v).ok()), world)
}

/// [`check_launcher_size`] with the launcher's size given.
///
/// # Errors
/// As [`check_launcher_size`].
pub fn check_sizes(
    launcher: Option<(&'static str, usize)>,
    world: usize,
) -> Result<(), DistributedError> {
    match launcher {
        Some((variable, launcher)) if launcher != world => {
            Err(DistributedError::LauncherMismatch {
                variable,
                launcher,
                world,
            })
        }
        _ => Ok(()),
    }
}

/// The exit code MPI's abort is given after a panic (that of `SIGABRT`, 128 + 6).
pub const PANIC_EXIT_CODE: i32 = 134;

type Hook = Box<dyn Fn(&std::panic::PanicHookInfo<'_>) + Sync + Send + 'static>;

/// Installs, for the whole process, a panic hook that prints the panic as the previous hook
/// does, then calls `MPI_Abort` on the world: a panic on one rank (any thread) ends the
/// whole job at once instead of leaving the other ranks waiting in a collective. Call it
/// once, after MPI is initialized. [`extract_into`](super::extract_into) installs one for
/// the time of its call ([`AbortOnPanic`]) in any case.
pub fn abort_on_panic() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        previous(info);
        abort_world();
    }));
}

fn abort_world() {
    if mpi::environment::is_initialized() && !mpi::environment::is_finalized() {
        SimpleCommunicator::world().abort(PANIC_EXIT_CODE);
    }
}

/// A panic hook that aborts the MPI job, installed while this guard lives; dropping it puts
/// back the hook that was there before.
pub struct AbortOnPanic {
    previous: Arc<Mutex<Option<Hook>>>,
}

impl std::fmt::Debug for AbortOnPanic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AbortOnPanic").finish_non_exhaustive()
    }
}

impl AbortOnPanic {
    /// Installs the hook (see [`abort_on_panic`]).
    pub fn install() -> Self {
        let previous: Arc<Mutex<Option<Hook>>> =
            Arc::new(Mutex::new(Some(std::panic::take_hook())));
        let prev = Arc::clone(&previous);
        std::panic::set_hook(Box::new(move |info| {
            if let Ok(p) = prev.lock() {
                if let Some(h) = p.as_ref() {
                    h(info);
                }
            }
            abort_world();
        }));
        Self { previous }
    }
}

impl Drop for AbortOnPanic {
    fn drop(&mut self) {
        if std::thread::panicking() {
            return;
        }
        let _ours = std::panic::take_hook();
        if let Ok(mut p) = self.previous.lock() {
            if let Some(h) = p.take() {
                std::panic::set_hook(h);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_numeric_variable_gives_the_size() {
        let env = |v: &str| match v {
            "OMPI_COMM_WORLD_SIZE" => Some("x".to_string()),
            "PMI_SIZE" => Some(" 3 ".to_string()),
            _ => None,
        };
        assert_eq!(launcher_size_from(env), Some(("PMI_SIZE", 3)));
        assert_eq!(launcher_size_from(|_| None), None);
    }

    #[test]
    fn a_mismatch_is_an_error_and_a_match_or_no_launcher_is_not() {
        assert!(check_sizes(None, 1).is_ok());
        assert!(check_sizes(Some(("PMI_SIZE", 2)), 2).is_ok());
        let e = check_sizes(Some(("OMPI_COMM_WORLD_SIZE", 3)), 1).unwrap_err();
        assert!(matches!(
            e,
            DistributedError::LauncherMismatch {
                launcher: 3,
                world: 1,
                ..
            }
        ));
        assert!(e.to_string().contains("OMPI_COMM_WORLD_SIZE"), "{e}");
    }
}
