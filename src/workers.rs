//! The renderer's worker threads and where they run.
//!
//! Idle rayon workers spin (yielding) before they sleep, so between the
//! short parallel steps of a frame they stay runnable. Two of them that
//! share a CPU then take turns on it while another CPU idles, and the
//! scheduler's balancer, which does not move a task that ran within the
//! last half millisecond ("cache hot"), can leave them so for hundreds of
//! frames. Holding each worker to a CPU of its own removes that. It is
//! done only when the pool has exactly one worker per CPU the process may
//! use, so renderers that run side by side with fewer workers never pile
//! onto the same CPUs.

#[cfg(feature = "parallel")]
use crate::error::{Error, Result};

/// Where a [`crate::Renderer`]'s worker threads run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WorkerPlacement {
    /// Each worker held to a CPU of its own, when the pool has one worker
    /// per CPU the calling thread may run on (Linux); otherwise, and on
    /// other systems, as [`Self::Scheduler`].
    #[default]
    Spread,
    /// Wherever the operating system's scheduler puts them.
    Scheduler,
}

/// Each worker's stack. Unoptimised builds of the sixteen-lane kernels
/// keep every inlined local in its own slot, and a dependent's debug build
/// needed between 3 and 4 MiB on AVX-512 (the 2 MiB default overflowed);
/// untouched stack pages cost no memory.
#[cfg(feature = "parallel")]
const WORKER_STACK: usize = 16 << 20;

#[cfg(feature = "parallel")]
/// A pool of `threads` workers placed as `placement` asks, and whether
/// they were held to CPUs of their own.
pub(crate) fn pool(threads: usize, placement: WorkerPlacement) -> Result<(rayon::ThreadPool, bool)> {
    let cpus = match placement {
        WorkerPlacement::Spread => affinity::allowed_cpus(),
        WorkerPlacement::Scheduler => Vec::new(),
    };
    let mut builder = rayon::ThreadPoolBuilder::new().num_threads(threads).stack_size(WORKER_STACK);
    let spread = cpus.len() == threads;
    if spread {
        builder = builder.start_handler(move |worker| affinity::hold_to(cpus[worker]));
    }
    let pool = builder.build().map_err(|e| Error::InvalidTarget(format!("cannot start {threads} threads: {e}")))?;
    Ok((pool, spread))
}

#[cfg(all(feature = "parallel", target_os = "linux"))]
mod affinity {
    use std::mem::{size_of, zeroed};

    /// The CPUs of the calling thread's affinity mask, in order.
    pub(super) fn allowed_cpus() -> Vec<usize> {
        // SAFETY: cpu_set_t is plain bits; the call writes at most its size.
        unsafe {
            let mut set: libc::cpu_set_t = zeroed();
            if libc::sched_getaffinity(0, size_of::<libc::cpu_set_t>(), &mut set) != 0 {
                return Vec::new();
            }
            (0..libc::CPU_SETSIZE as usize).filter(|&c| libc::CPU_ISSET(c, &set)).collect()
        }
    }

    /// Holds the calling thread to `cpu`. Placement only affects speed, so
    /// a refusal (a mask changed since) leaves the thread where it is.
    pub(super) fn hold_to(cpu: usize) {
        // SAFETY: as above; `cpu` came from the mask, below CPU_SETSIZE.
        unsafe {
            let mut set: libc::cpu_set_t = zeroed();
            libc::CPU_SET(cpu, &mut set);
            let _ = libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set);
        }
    }
}

#[cfg(all(feature = "parallel", not(target_os = "linux")))]
mod affinity {
    pub(super) fn allowed_cpus() -> Vec<usize> {
        Vec::new()
    }

    pub(super) fn hold_to(_cpu: usize) {}
}

#[cfg(all(test, feature = "parallel", target_os = "linux"))]
mod tests {
    use super::affinity::allowed_cpus;
    use super::*;

    #[test]
    fn a_pool_of_one_worker_per_cpu_holds_each_to_a_cpu_of_its_own() {
        let cpus = allowed_cpus();
        if cpus.len() < 2 {
            eprintln!("skipped: one CPU");
            return;
        }
        let (pool, spread) = pool(cpus.len(), WorkerPlacement::Spread).unwrap();
        assert!(spread);
        let mut held: Vec<Vec<usize>> = pool.broadcast(|_| allowed_cpus());
        held.sort();
        assert_eq!(held, cpus.iter().map(|&c| vec![c]).collect::<Vec<_>>());
    }

    #[test]
    fn fewer_workers_than_cpus_or_the_scheduler_placement_hold_none() {
        let cpus = allowed_cpus();
        let all = cpus.len();
        for (threads, placement) in [(1, WorkerPlacement::Spread), (all + 1, WorkerPlacement::Spread), (all, WorkerPlacement::Scheduler)] {
            let (pool, spread) = pool(threads, placement).unwrap();
            assert!(!spread || (threads == all && all == 1));
            for mask in pool.broadcast(|_| allowed_cpus()) {
                assert_eq!(mask, cpus, "{threads} workers, {placement:?}");
            }
        }
    }
}
