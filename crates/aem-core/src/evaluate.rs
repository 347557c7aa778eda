//! Populations: every individual's episode in parallel, results in population order.

use crate::controller::{GENOME_SIZE, Network};
use crate::episode::{RawMemo, RolloutOptions, simulate_with};
use crate::error::{Error, Result};
use crate::parallel::{check_threads, pool};
use crate::room::Room;
use std::ops::Deref;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub use crate::parallel::MAX_THREADS;

/// Most rows (individuals) of one evaluation: a population, or the trials of a test, which
/// are evaluated as rows of one genome (`MAX_POPULATION × GENOME_SIZE` numbers are 46 MB).
pub const MAX_POPULATION: usize = 100_000;

/// Most seeds (trials per individual) of one [`Evaluation`].
pub const MAX_TRIALS: usize = 1000;

/// How often the calling thread of an evaluation asks whether to stop.
pub const POLL: Duration = Duration::from_millis(50);

/// Fitness of each genome of a population, `genomes` being `P × GENOME_SIZE` row-major.
///
/// Individual `i` runs with `RolloutOptions { index: i, ..opts }`, so its result equals its
/// own rollout bit for bit, whatever the number of `threads` (`None`: as many as rayon's
/// global pool has, one per core; `Some(n)`: `n`, the calling thread and a kept pool of
/// `n - 1`).
pub fn evaluate(
    room: &Room,
    genomes: &[f64],
    opts: &RolloutOptions,
    threads: Option<usize>,
) -> Result<Vec<f64>> {
    evaluate_interruptible(room, genomes, opts, threads, &mut || false)
}

/// [`evaluate`] that stops early with [`Error::Cancelled`] once `interrupt` returns true.
///
/// The calling thread asks between its individuals, and while it waits for the other
/// threads, at most every [`POLL`] (never during a call of under 50 ms) and until it says
/// yes; no thread then starts another individual. A finished call's results are unaffected.
pub fn evaluate_interruptible(
    room: &Room,
    genomes: &[f64],
    opts: &RolloutOptions,
    threads: Option<usize>,
    interrupt: &mut dyn FnMut() -> bool,
) -> Result<Vec<f64>> {
    let (job, total) = Job::new(room, genomes, opts, 0, vec![opts.seed], threads)?;
    if total == 1 {
        return job.finish(interrupt);
    }
    pool(total - 1)?.in_place_scope(|s| {
        s.spawn_broadcast(|_, _| job.work());
        job.finish(interrupt)
    })
}

/// An evaluation under way on a pool's threads while the calling thread does other work;
/// [`Evaluation::join`] then joins in and gives the results.
///
/// Row `r` runs as individual `first_index + r`, once per seed, and its fitness is the
/// mean over the seeds, summed in their order from 0 and divided by their number (what a
/// loop of [`evaluate`] calls adding into zeros gives, bit for bit). Evaluations started
/// one after another run in that order on the pool. Dropped unjoined, it is cancelled.
#[derive(Debug)]
pub struct Evaluation {
    job: Arc<Job<Arc<Room>, Vec<f64>>>,
}

impl Evaluation {
    /// Starts evaluating `genomes` (`P × GENOME_SIZE`) on `threads - 1` pool threads.
    pub fn start(
        room: Arc<Room>,
        genomes: Vec<f64>,
        opts: &RolloutOptions,
        first_index: u64,
        seeds: Vec<u64>,
        threads: Option<usize>,
    ) -> Result<Self> {
        let (job, total) = Job::new(room, genomes, opts, first_index, seeds, threads)?;
        let job = Arc::new(job);
        if total > 1 {
            let helper = Arc::clone(&job);
            pool(total - 1)?.spawn_broadcast(move |_| helper.work());
        }
        Ok(Evaluation { job })
    }

    /// Evaluates what is left with the calling thread too; the mean fitness of each row.
    ///
    /// `interrupt` is asked as by [`evaluate_interruptible`].
    pub fn join(self, interrupt: &mut dyn FnMut() -> bool) -> Result<Vec<f64>> {
        self.job.finish(interrupt)
    }
}

impl Drop for Evaluation {
    fn drop(&mut self) {
        self.job.cancelled.store(true, Ordering::Relaxed);
    }
}

/// One evaluation's work, shared by its threads: each takes the next row until none is
/// left (individuals differ 10-100x in cost, so no thread idles while another holds a run
/// of dear ones).
#[derive(Debug)]
struct Job<R, G> {
    room: R,
    genomes: G,
    opts: RolloutOptions,
    first_index: u64,
    seeds: Vec<u64>,
    rows: usize,
    next: AtomicUsize,
    finished: AtomicUsize,
    fitness: Vec<AtomicU64>,
    failure: Mutex<Option<Error>>,
    cancelled: AtomicBool,
}

impl<R: Deref<Target = Room>, G: Deref<Target = [f64]>> Job<R, G> {
    /// The checked job and the number of threads to run it on.
    fn new(
        room: R,
        genomes: G,
        opts: &RolloutOptions,
        first_index: u64,
        seeds: Vec<u64>,
        threads: Option<usize>,
    ) -> Result<(Self, usize)> {
        if genomes.is_empty() || !genomes.len().is_multiple_of(GENOME_SIZE) {
            return Err(Error::genome(format!(
                "genomes must be a non-empty P x {GENOME_SIZE} array, got {} numbers",
                genomes.len()
            )));
        }
        if let Some(k) = genomes.iter().position(|w| !w.is_finite()) {
            return Err(Error::genome(format!(
                "genomes[{}, {}] is {}, expected a finite number",
                k / GENOME_SIZE,
                k % GENOME_SIZE,
                genomes[k]
            )));
        }
        if genomes.len() / GENOME_SIZE > MAX_POPULATION {
            return Err(Error::genome(format!(
                "genomes must have at most {MAX_POPULATION} rows (individuals), got {}",
                genomes.len() / GENOME_SIZE
            )));
        }
        if seeds.is_empty() || seeds.len() > MAX_TRIALS {
            return Err(Error::argument(format!(
                "seeds must hold 1 to {MAX_TRIALS} seeds (one per trial), got {}",
                seeds.len()
            )));
        }
        let total = check_threads(threads.unwrap_or_else(rayon::current_num_threads))?;
        let rows = genomes.len() / GENOME_SIZE;
        let job = Job {
            room,
            genomes,
            opts: *opts,
            first_index,
            seeds,
            rows,
            next: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
            fitness: (0..rows).map(|_| AtomicU64::new(0)).collect(),
            failure: Mutex::new(None),
            cancelled: AtomicBool::new(false),
        };
        Ok((job, total))
    }

    /// Row `r`'s mean fitness over the seeds, reading through the thread's `memo`.
    fn row(&self, r: usize, memo: &mut Option<Box<RawMemo>>) -> Result<f64> {
        let genome = &self.genomes[r * GENOME_SIZE..(r + 1) * GENOME_SIZE];
        let mut sum = 0.0;
        for &seed in &self.seeds {
            let o = RolloutOptions {
                seed,
                index: self.first_index + r as u64,
                ..self.opts
            };
            let net = &mut Network::new(genome)?;
            sum += simulate_with(&self.room, net, &o, None, None, memo)?
                .0
                .fitness;
        }
        Ok(sum / self.seeds.len() as f64)
    }

    /// Takes and runs the next row (skips it once cancelled); false when none is left.
    fn take(&self, memo: &mut Option<Box<RawMemo>>) -> bool {
        let r = self.next.fetch_add(1, Ordering::Relaxed);
        if r >= self.rows {
            return false;
        }
        if !self.cancelled.load(Ordering::Relaxed) {
            match self.row(r, memo) {
                Ok(f) => self.fitness[r].store(f.to_bits(), Ordering::Relaxed),
                Err(e) => {
                    let mut slot = self.failure.lock().unwrap_or_else(|p| p.into_inner());
                    slot.get_or_insert(e);
                    self.cancelled.store(true, Ordering::Relaxed);
                }
            }
        }
        self.finished.fetch_add(1, Ordering::Release);
        true
    }

    /// A pool thread's part: rows until none is left.
    fn work(&self) {
        let memo = &mut Some(Box::default());
        while self.take(memo) {}
    }

    /// The calling thread's part: rows until none is left, then (awake: a thread that
    /// sleeps comes back to cold caches, and so does the Python code after it) the other
    /// threads' last rows; asking `interrupt` every [`POLL`] meanwhile.
    fn finish(&self, interrupt: &mut dyn FnMut() -> bool) -> Result<Vec<f64>> {
        let mut last_poll = Instant::now();
        let mut poll = || {
            if last_poll.elapsed() >= POLL && !self.cancelled.load(Ordering::Relaxed) {
                last_poll = Instant::now();
                if interrupt() {
                    self.cancelled.store(true, Ordering::Relaxed);
                }
            }
        };
        let memo = &mut Some(Box::default());
        while self.take(memo) {
            poll();
        }
        while self.finished.load(Ordering::Acquire) < self.rows {
            std::thread::yield_now();
            poll();
        }
        let failure = self
            .failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take();
        if let Some(e) = failure {
            return Err(e);
        }
        if self.cancelled.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        Ok(self
            .fitness
            .iter()
            .map(|f| f64::from_bits(f.load(Ordering::Relaxed)))
            .collect())
    }
}
