//! The bounded pool that runs heavy work off the async runtime, and the admission to it.
//!
//! [`Admission::run`] first runs a job inline, on the async runtime, with a work limit of
//! `LIGHT_EVALUATIONS`: an impact, a trajectory or a linearized dispersion ends there within a
//! millisecond. A job whose cost is over that limit, or whose solves run past it (a feather's
//! fall from 11 km), halts at once ([`Halt::Heavy`], or its work stopped over that limit) and
//! runs again on the heavy pool: a fixed number of threads with a bounded queue (a full queue is
//! answered 503 at once), under the full budget, the request's deadline, and a cancellation flag
//! that is set when the request's future is dropped (its client left, or the timeout answered).
//! So a light request never waits behind heavy work, and abandoned work stops within one solve.

use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use axum::http::StatusCode;
use tokio::sync::{Semaphore, oneshot};

use super::{Budgets, Halt, Meter};
use crate::api::error::Problem;
use crate::api::metrics::WorkMetrics;
use crate::ballistics::{Stop, Work};

/// The work limit of the inline attempt, evaluations of the equations of motion: about 1 to 3 ms
/// on the machines we measured. A request expected to cost more runs on the heavy pool.
const LIGHT_EVALUATIONS: u64 = 50_000;

/// Evaluations of a typical fall (the seed drop takes 195): what a request's shape suggests it
/// costs before its falls are probed.
const TYPICAL_FALL_EVALUATIONS: u64 = 200;

/// How far the counted work may run past an admitted estimate before it is stopped: the
/// estimate takes every fall to cost what the nominal one did, and perturbed falls vary.
const ESTIMATE_MARGIN: f64 = 1.5;

/// Seconds a client refused for a full queue, or shed by the intake, is told to wait.
pub const RETRY_AFTER_S: u64 = 1;

/// The share of its deadline a heavy job may expect to spend waiting for and doing its work: one
/// whose expected end is later is refused at once rather than run to be stopped at its deadline.
const WAIT_SHARE: f64 = 0.8;

/// The pool's speed before any job has been measured: evaluations per second (40 ns each).
const INITIAL_RATE: f64 = 25.0e6;

/// Jobs shorter than this are not timed for the pool's speed: their overheads dominate.
const TIMED_JOB: Duration = Duration::from_millis(20);

/// The bounded pool that runs heavy jobs, and its queue.
#[derive(Debug)]
pub struct Admission {
    pool: rayon::ThreadPool,
    /// Places for jobs running or waiting: the pool's threads plus the queue.
    places: Arc<Semaphore>,
    budgets: Budgets,
    request_timeout: Duration,
    metrics: WorkMetrics,
    backlog: Arc<Backlog>,
}

/// The heavy work admitted and not finished, and how fast the pool gets through it.
#[derive(Debug)]
struct Backlog {
    /// Estimated evaluations of the jobs admitted and not finished.
    evaluations: AtomicU64,
    /// Evaluations per second of the finished jobs, a moving average (the bits of an f64).
    rate: AtomicU64,
}

impl Backlog {
    fn new() -> Self {
        Self { evaluations: AtomicU64::new(0), rate: AtomicU64::new(INITIAL_RATE.to_bits()) }
    }

    /// Seconds until the pool has done the work admitted so far and `more`.
    fn seconds_with(&self, more: u64) -> f64 {
        let evaluations = self.evaluations.load(Ordering::Relaxed).saturating_add(more);
        evaluations as f64 / f64::from_bits(self.rate.load(Ordering::Relaxed))
    }

    /// A job of `estimate` evaluations is finished, having done `spent` of them in `run_time`.
    fn finished(&self, estimate: u64, spent: u64, run_time: Duration) {
        self.evaluations.fetch_sub(estimate, Ordering::Relaxed);
        if run_time >= TIMED_JOB && spent > 0 {
            let measured = spent as f64 / run_time.as_secs_f64();
            let average = 0.8 * f64::from_bits(self.rate.load(Ordering::Relaxed)) + 0.2 * measured;
            self.rate.store(average.to_bits(), Ordering::Relaxed);
        }
    }
}

/// What the inline attempt of a request came to.
pub enum Attempt<T> {
    /// The job's answer, within the light limit.
    Answered(T),
    /// The job needs the heavy pool, with its estimate in evaluations when one is known.
    Heavy(Option<u64>),
}

/// The settings of an [`Admission`].
#[derive(Debug, Clone, Copy)]
pub struct AdmissionSettings {
    /// Threads of the heavy pool.
    pub workers: usize,
    /// Heavy jobs that may wait for a thread.
    pub queue: usize,
    /// The budgets.
    pub budgets: Budgets,
    /// A heavy job's deadline after it is admitted.
    pub request_timeout: Duration,
}

/// Cancels a heavy job's work when dropped: the request's future (or its streamed body) went
/// away, so nobody waits for the answer.
#[derive(Debug)]
pub struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl Admission {
    /// A pool of `settings.workers` threads with a queue of `settings.queue` jobs.
    pub fn new(settings: AdmissionSettings, metrics: WorkMetrics) -> std::io::Result<Self> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(settings.workers.max(1))
            .thread_name(|i| format!("heavy-{i}"))
            .build()
            .map_err(std::io::Error::other)?;
        Ok(Self {
            pool,
            places: Arc::new(Semaphore::new(settings.workers.max(1) + settings.queue)),
            budgets: settings.budgets,
            request_timeout: settings.request_timeout,
            metrics,
            backlog: Arc::new(Backlog::new()),
        })
    }

    /// Runs `job` inline under the light limit, and again on the heavy pool if it needs more
    /// (see [`Admission::attempt`]); a job that halts is answered with its problem.
    pub async fn run<T, F>(&self, meter: &dyn Meter, falls: u64, job: F) -> Result<T, Problem>
    where
        T: Send + 'static,
        F: Fn(&Work, &Budgets) -> Result<T, Halt> + Send + 'static,
    {
        match self.attempt(meter, falls, &job)? {
            Attempt::Answered(answer) => Ok(answer),
            Attempt::Heavy(estimate) => self.run_heavy(estimate, job).await,
        }
    }

    /// The inline attempt of a request that asks for `falls` falls, as far as its shape tells
    /// (Monte Carlo samples, batch items): `meter` is charged a token per fall, then `job` runs
    /// under the light limit, unless those falls at `TYPICAL_FALL_EVALUATIONS` each are over
    /// it. A job that needs more is [`Attempt::Heavy`], its estimate charged too.
    pub fn attempt<T>(
        &self,
        meter: &dyn Meter,
        falls: u64,
        job: impl FnOnce(&Work, &Budgets) -> Result<T, Halt>,
    ) -> Result<Attempt<T>, Problem> {
        meter.charge(falls)?;
        let expected = falls.saturating_mul(TYPICAL_FALL_EVALUATIONS);
        if expected > LIGHT_EVALUATIONS {
            return Ok(Attempt::Heavy(Some(expected)));
        }
        let light = Work::new(LIGHT_EVALUATIONS, None, None);
        let estimate = match job(&light, &self.budgets) {
            Ok(answer) => return Ok(Attempt::Answered(answer)),
            Err(Halt::Heavy(estimate)) => estimate,
            Err(Halt::Stopped(Stop::OverBudget { limit: LIGHT_EVALUATIONS })) => None,
            Err(halt) => return Err(halt.into()),
        };
        meter.charge(estimate.unwrap_or(self.budgets.evaluations) / TYPICAL_FALL_EVALUATIONS)?;
        Ok(Attempt::Heavy(estimate))
    }

    /// Runs `job` on the heavy pool (see [`Admission::spawn`]), stopped when the returned future
    /// is dropped or the deadline passes.
    async fn run_heavy<T, F>(&self, estimate: Option<u64>, job: F) -> Result<T, Problem>
    where
        T: Send + 'static,
        F: Fn(&Work, &Budgets) -> Result<T, Halt> + Send + 'static,
    {
        let (answer, answered) = oneshot::channel();
        let _cancel_on_drop = self.spawn(estimate, move |work, budgets| {
            let result = job(work, budgets);
            // What the job holds (a batch's parsed items) is freed here, before the answer
            // wakes the caller: freed after it, it raced the caller's next allocations for the
            // allocator's lock (a sixth of a 1,000-item batch's time).
            drop(job);
            let stop = result.as_ref().err().and_then(Halt::stop);
            let _ = answer.send(result);
            stop
        })?;
        Ok(answered.await.map_err(|_| Problem::internal("a heavy job ended without an answer"))??)
    }

    /// Starts `job`, estimated at `estimate` evaluations (`None`: unknown, taken as the whole
    /// budget), on the heavy pool, under the full budget and the request's deadline. It is refused
    /// at once with 503 when the queue is full, or when the work admitted before it would keep it
    /// from ending within most of its deadline (so that no admitted job is starved into a 408).
    /// The job's work is cancelled when the returned guard is dropped. The job tells why it
    /// stopped, if it did, for the metrics and the log. A job that panics is logged and ends (its
    /// answer channel, if it had one, closes).
    pub fn spawn(
        &self,
        estimate: Option<u64>,
        job: impl FnOnce(&Work, &Budgets) -> Option<Stop> + Send + 'static,
    ) -> Result<CancelOnDrop, Problem> {
        // No job does more than the budget (it is stopped there, or refused when its checked
        // cost is over it), so an estimate past the budget is waited for as the budget.
        let estimate = estimate.map_or(self.budgets.evaluations, |estimate| estimate.min(self.budgets.evaluations));
        let expected_s = self.backlog.seconds_with(estimate);
        let refusal = if expected_s > WAIT_SHARE * self.request_timeout.as_secs_f64() {
            let retry_s = (expected_s - WAIT_SHARE * self.request_timeout.as_secs_f64())
                .clamp(1.0, self.request_timeout.as_secs_f64().max(1.0))
                .ceil() as u64;
            Some((
                retry_s,
                format!(
                    "the heavy work already admitted would keep this request past its deadline (about {expected_s:.1} s to its answer); retry in {retry_s} s"
                ),
            ))
        } else {
            None
        };
        let place = match refusal {
            None => self.places.clone().try_acquire_owned().map_err(|_| {
                (RETRY_AFTER_S, format!("the server's queue of heavy work is full; retry in {RETRY_AFTER_S} s"))
            }),
            Some(refusal) => Err(refusal),
        };
        let place = match place {
            Ok(place) => place,
            Err((retry_s, detail)) => {
                self.metrics.refused.inc();
                tracing::warn!(estimate, expected_s, "refusing heavy work: {detail}");
                return Err(Problem::new(StatusCode::SERVICE_UNAVAILABLE, detail).with_retry_after(retry_s));
            }
        };
        let backlog = self.backlog.clone();
        backlog.evaluations.fetch_add(estimate, Ordering::Relaxed);
        let cancelled = Arc::new(AtomicBool::new(false));
        let deadline = Instant::now() + self.request_timeout;
        let limit = (self.budgets.evaluations as f64 * ESTIMATE_MARGIN) as u64;
        let (budgets, metrics, span) = (self.budgets, self.metrics.clone(), tracing::Span::current());
        let flag = cancelled.clone();
        metrics.queued.inc();
        self.pool.spawn(move || {
            let _place = place;
            let _span = span.enter();
            metrics.queued.dec();
            metrics.running.inc();
            let started = Instant::now();
            let work = Work::new(limit, Some(deadline), Some(flag));
            let stop = std::panic::catch_unwind(AssertUnwindSafe(|| job(&work, &budgets))).unwrap_or_else(|_| {
                tracing::error!("a heavy job panicked");
                None
            });
            backlog.finished(estimate, work.spent(), started.elapsed());
            metrics.running.dec();
            if let Some(stop @ (Stop::Cancelled | Stop::DeadlinePassed)) = stop {
                metrics.cancelled.inc();
                tracing::info!(reason = ?stop, evaluations = work.spent(), "heavy work stopped before its answer");
            }
        });
        Ok(CancelOnDrop(cancelled))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A meter that lets everything through.
    struct Free;

    impl Meter for Free {
        fn charge(&self, _tokens: u64) -> Result<(), Problem> {
            Ok(())
        }
    }

    /// Sets its flag when dropped, slowly (as a large parsed body is freed).
    struct SlowToFree(Arc<AtomicBool>);

    impl Drop for SlowToFree {
        fn drop(&mut self) {
            std::thread::sleep(Duration::from_millis(50));
            self.0.store(true, Ordering::SeqCst);
        }
    }

    #[tokio::test]
    async fn a_heavy_job_is_freed_before_its_answer_arrives() {
        let settings = AdmissionSettings {
            workers: 1,
            queue: 1,
            budgets: Budgets { evaluations: 10_000_000, output_points: 1_000 },
            request_timeout: Duration::from_secs(10),
        };
        let admission = Admission::new(settings, WorkMetrics::default()).unwrap();
        let freed = Arc::new(AtomicBool::new(false));
        let held = SlowToFree(freed.clone());
        // More falls than the inline attempt takes: the job runs on the heavy pool.
        let answer = admission
            .run(&Free, 1_000, move |_work, _budgets| {
                let _held = &held;
                Ok(7)
            })
            .await
            .unwrap();
        assert_eq!(answer, 7);
        assert!(freed.load(Ordering::SeqCst), "the job's captures were still held when its answer arrived");
    }
}
