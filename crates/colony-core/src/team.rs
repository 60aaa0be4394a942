//! A team of threads that runs the phases of one force pass in a single parallel region.
//!
//! At the paper's sizes (400–5000 particles) a force pass is a few hundred microseconds,
//! and the rayon loops it is made of (cell terms, own terms, the two parities of the pair
//! stripes) each wake a sleeping worker: measured on a 2-core VM, two threads were then no
//! faster than one. A team belongs to one backend; its helper threads spin briefly between
//! passes (then park), take the items of a phase one at a time from an atomic counter, and
//! meet at a spinning barrier between phases (the pair stripes' two parities wait only for
//! their neighbours, [`Team::stripes`]). Which thread computes an item never changes what
//! is computed: the results are the same bits on any number of threads.

use std::cell::UnsafeCell;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::thread::JoinHandle;

/// The work of a team: called once on every member with its index.
type Job<'a> = dyn Fn(usize) + Sync + 'a;

/// Spins of a waiting thread before it yields, and yields before a helper parks (about
/// 0.1 ms in all: longer than the gaps between the passes of a small system's step).
const SPINS: u32 = 2_000;
const YIELDS: u32 = 50;

struct Shared {
    /// The job of the current epoch; only read between its publication and `done`.
    job: UnsafeCell<Option<*const Job<'static>>>,
    epoch: AtomicU64,
    done: AtomicUsize,
    panicked: AtomicBool,
    stop: AtomicBool,
}

// SAFETY: `job` is written only by `Team::run` while no helper reads it (before the epoch
// is published and after every helper reported done), and the job itself is `Sync`.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// Waits for `ready`, spinning, then yielding, then (if `park`) parking.
fn wait_until(ready: impl Fn() -> bool, park: bool) {
    let mut n = 0u32;
    while !ready() {
        if n < SPINS {
            std::hint::spin_loop();
        } else if n < SPINS + YIELDS || !park {
            std::thread::yield_now();
        } else {
            // `run` unparks every helper after publishing, so a park that starts after
            // the publication returns at once (the token) and one before it is woken.
            std::thread::park();
        }
        n = n.saturating_add(1);
    }
}

/// `n` threads: the caller and `n − 1` helpers.
pub(crate) struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Team({} threads)", self.size())
    }
}

impl Team {
    /// A team of `n` threads (at least 1). None if the helper threads cannot be made.
    pub fn new(n: usize) -> Option<Team> {
        let shared = Arc::new(Shared {
            job: UnsafeCell::new(None),
            epoch: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
        });
        let mut helpers = Vec::new();
        for k in 1..n.max(1) {
            let s = shared.clone();
            let h = std::thread::Builder::new()
                .name(format!("colony-team-{k}"))
                .spawn(move || helper(&s, k))
                .ok()?;
            helpers.push(h);
        }
        Some(Team { shared, helpers })
    }

    pub fn size(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Runs `job(k)` on every member k (the caller is 0) and returns when all are done.
    /// A panic in any member is raised here once every member has stopped.
    pub fn run(&self, job: &Job<'_>) {
        if self.helpers.is_empty() {
            job(0);
            return;
        }
        let s = &*self.shared;
        // SAFETY: the lifetime is erased for the helpers, which call the job only
        // between the publication below and their `done`, and this function does not
        // return (nor unwind) before every helper is done.
        unsafe {
            let p: *const Job<'_> = job;
            *s.job.get() = Some(std::mem::transmute::<*const Job<'_>, *const Job<'static>>(
                p,
            ));
        }
        s.done.store(0, Ordering::Relaxed);
        s.epoch.fetch_add(1, Ordering::Release);
        for h in &self.helpers {
            h.thread().unpark();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| job(0)));
        if mine.is_err() {
            // Releases the others from the barrier.
            s.panicked.store(true, Ordering::Release);
        }
        let n = self.helpers.len();
        wait_until(|| s.done.load(Ordering::Acquire) == n, false);
        // SAFETY: every helper is done with the job.
        unsafe { *s.job.get() = None };
        let panicked = s.panicked.swap(false, Ordering::Relaxed);
        if let Err(e) = mine {
            resume_unwind(e);
        }
        if panicked {
            panic!("a thread of the force team panicked");
        }
    }

    /// Runs the phases in order, each over its items `0..count` (each item exactly
    /// once, on whichever member takes it), a phase starting when every member has
    /// finished the one before.
    pub fn phases(&self, phases: &[(usize, &(dyn Fn(usize) + Sync))]) {
        if self.helpers.is_empty() {
            for (count, f) in phases {
                (0..*count).for_each(f);
            }
            return;
        }
        let next: Vec<AtomicUsize> = phases.iter().map(|_| AtomicUsize::new(0)).collect();
        let barrier = Barrier::new(self.size(), &self.shared.panicked);
        self.run(&|_| {
            for (p, (count, f)) in phases.iter().enumerate() {
                loop {
                    let i = next[p].fetch_add(1, Ordering::Relaxed);
                    if i >= *count {
                        break;
                    }
                    f(i);
                }
                if p + 1 < phases.len() {
                    barrier.wait();
                }
            }
        });
    }

    /// Runs `f(s)` once for every stripe s of `0..n`: a stripe s touches the particles of
    /// rows s and s + 1 (the last one's s + 1 may be row 0, across a periodic wrap), so
    /// stripes of one parity share none. The even stripes are handed out first; an odd
    /// one starts as soon as the even stripes beside it are done (the last odd one also
    /// waits for stripe 0, its neighbour across a wrap, the first handed out), with no
    /// barrier between the parities. A particle thus still receives its even stripe's
    /// pairs before its odd one's, as with a barrier: the same bits, without every thread
    /// waiting for the slowest even stripe.
    pub fn stripes(&self, n: usize, f: &(dyn Fn(usize) + Sync)) {
        let n_even = n.div_ceil(2);
        let stripe = |k: usize| {
            if k < n_even {
                2 * k
            } else {
                2 * (k - n_even) + 1
            }
        };
        if self.helpers.is_empty() {
            (0..n).map(stripe).for_each(f);
            return;
        }
        let done: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
        let next = AtomicUsize::new(0);
        let panicked = &self.shared.panicked;
        self.run(&|_| {
            loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= n {
                    break;
                }
                let s = stripe(k);
                if s % 2 == 1 {
                    let after = if s + 1 < n { s + 1 } else { 0 };
                    let ready = |t: usize| done[t].load(Ordering::Acquire);
                    wait_until(
                        || (ready(s - 1) && ready(after)) || panicked.load(Ordering::Acquire),
                        false,
                    );
                    if panicked.load(Ordering::Acquire) {
                        // A member died in an even stripe: its pairs are missing, and
                        // `run` raises the panic.
                        break;
                    }
                }
                f(s);
                done[s].store(true, Ordering::Release);
            }
        });
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        for h in &self.helpers {
            h.thread().unpark();
        }
        for h in self.helpers.drain(..) {
            let _ = h.join();
        }
    }
}

fn helper(s: &Shared, k: usize) {
    let mut seen = 0u64;
    loop {
        wait_until(
            || s.stop.load(Ordering::Acquire) || s.epoch.load(Ordering::Acquire) != seen,
            true,
        );
        if s.stop.load(Ordering::Acquire) {
            return;
        }
        seen = s.epoch.load(Ordering::Acquire);
        // SAFETY: published before the epoch (Release/Acquire), valid until `done`.
        let job = unsafe { (*s.job.get()).map(|p| &*p) };
        if let Some(job) = job
            && catch_unwind(AssertUnwindSafe(|| job(k))).is_err()
        {
            s.panicked.store(true, Ordering::Release);
        }
        s.done.fetch_add(1, Ordering::Release);
    }
}

/// A spinning barrier for the members of one job. A member that panicked never
/// arrives: the others then pass (their results are dropped, as `run` panics).
struct Barrier<'a> {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
    panicked: &'a AtomicBool,
}

impl<'a> Barrier<'a> {
    fn new(n: usize, panicked: &'a AtomicBool) -> Self {
        Barrier {
            n,
            count: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            panicked,
        }
    }

    fn wait(&self) {
        let g = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
        } else {
            wait_until(
                || {
                    self.generation.load(Ordering::Acquire) != g
                        || self.panicked.load(Ordering::Acquire)
                },
                false,
            );
        }
    }
}

/// Calls `f(start, len)` for the blocks of `block` items of `0..n`: on the team's threads
/// if there is one, else on rayon's (with at least `rayon_min` items per task).
pub(crate) fn for_blocks(
    team: Option<&Team>,
    n: usize,
    block: usize,
    rayon_min: usize,
    f: impl Fn(usize, usize) + Sync,
) {
    use rayon::prelude::*;
    let one = |b: usize| {
        let start = b * block;
        f(start, block.min(n - start));
    };
    let blocks = n.div_ceil(block);
    match team {
        Some(t) => t.phases(&[(blocks, &one)]),
        None => (0..blocks)
            .into_par_iter()
            .with_min_len((rayon_min / block).max(1))
            .for_each(one),
    }
}

/// The largest of `f(start, len)` over the blocks of [`for_blocks`], and 0 (a maximum
/// is exact, so the order does not matter).
pub(crate) fn max_over_blocks(
    team: Option<&Team>,
    n: usize,
    block: usize,
    rayon_min: usize,
    f: impl Fn(usize, usize) -> f64 + Sync,
) -> f64 {
    use rayon::prelude::*;
    match team {
        Some(_) => {
            let mut m = vec![0.0f64; n.div_ceil(block)];
            let out = crate::forces::Shared::new(&mut m);
            for_blocks(team, n, block, rayon_min, |start, len| {
                // SAFETY: one block writes one slot.
                unsafe { *out.at(start / block) = f(start, len) };
            });
            m.into_iter().fold(0.0, f64::max)
        }
        None => (0..n.div_ceil(block))
            .into_par_iter()
            .with_min_len((rayon_min / block).max(1))
            .map(|b| {
                let start = b * block;
                f(start, block.min(n - start))
            })
            .reduce(|| 0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::Team;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_item_runs_once_and_phases_are_ordered() {
        for n in 1..=3 {
            let team = Team::new(n).unwrap();
            assert_eq!(team.size(), n);
            for _ in 0..50 {
                let a: Vec<AtomicUsize> = (0..100).map(|_| AtomicUsize::new(0)).collect();
                let b: Vec<AtomicUsize> = (0..37).map(|_| AtomicUsize::new(0)).collect();
                let first = |i: usize| {
                    a[i].fetch_add(1, Ordering::Relaxed);
                };
                // Every item of the first phase is done before any of the second.
                let second = |i: usize| {
                    assert!(a.iter().all(|x| x.load(Ordering::Relaxed) == 1));
                    b[i].fetch_add(1, Ordering::Relaxed);
                };
                team.phases(&[(a.len(), &first), (b.len(), &second)]);
                assert!(a.iter().chain(&b).all(|x| x.load(Ordering::Relaxed) == 1));
            }
        }
    }

    #[test]
    fn stripes_run_once_and_odd_ones_after_their_even_neighbours() {
        use std::sync::atomic::AtomicBool;
        for size in 1..=3 {
            let team = Team::new(size).unwrap();
            for n in 0..=9 {
                for _ in 0..20 {
                    let finished: Vec<AtomicBool> =
                        (0..n).map(|_| AtomicBool::new(false)).collect();
                    let runs: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    team.stripes(n, &|s| {
                        if s % 2 == 0 {
                            // Long enough that an odd stripe started early would see it.
                            let t = std::time::Instant::now();
                            while t.elapsed() < std::time::Duration::from_micros(20) {}
                        } else {
                            // The even stripes sharing its rows (the last's s + 1 is row
                            // 0 across a wrap) are done, and never run meanwhile.
                            let after = if s + 1 < n { s + 1 } else { 0 };
                            assert!(finished[s - 1].load(Ordering::Acquire));
                            assert!(finished[after].load(Ordering::Acquire));
                        }
                        runs[s].fetch_add(1, Ordering::Relaxed);
                        finished[s].store(true, Ordering::Release);
                    });
                    assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
                }
            }
        }
    }

    #[test]
    fn a_panic_in_a_member_reaches_the_caller() {
        let team = Team::new(2).unwrap();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            team.run(&|k| {
                if k == 1 {
                    panic!("member 1");
                }
            })
        }));
        assert!(r.is_err());
        // The team still works afterwards.
        let c = AtomicUsize::new(0);
        team.run(&|_| {
            c.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(c.load(Ordering::Relaxed), 2);
        // A panic in a phase does not leave the others at the barrier.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            team.phases(&[(4, &|i| assert_ne!(i, 2)), (4, &|_| {})]);
        }));
        assert!(r.is_err());
        // Nor one in an even stripe the odd stripes beside it wait for.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            team.stripes(8, &|s| assert_ne!(s, 2));
        }));
        assert!(r.is_err());
    }
}
