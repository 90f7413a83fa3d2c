//! The background thread of [`OceanWaves`](super::OceanWaves): evaluates the newest requested
//! time within a share of one core.
//!
//! Takes requests (a sea, a resolution, a time) through a mutex-guarded [`Exchange`]; produces
//! the newest fields there and what they cost ([`OceanWaveQueryStats`]). Nothing waits on it but
//! its own drop, which stops it within one evaluation.

use std::{
    sync::{Arc, Condvar, Mutex},
    thread::JoinHandle,
    time::Instant,
};

use bevy::log::warn;

use super::{evaluate::Evaluator, sample::OceanWaveFields};
use crate::{sea::OceanSea, settings::ranges};

/// What the worker thread shares with [`OceanWaves`](super::OceanWaves).
#[derive(Default)]
pub(super) struct Exchange {
    /// The newest time asked for, with its sea and resolution.
    pub(super) request: Option<(Arc<OceanSea>, u32, f64)>,
    /// The newest fields evaluated, with their sea's revision and resolution.
    pub(super) result: Option<(u64, u32, Arc<OceanWaveFields>)>,
    /// The share of a core the worker may use.
    pub(super) cpu_share: f32,
    /// Seconds spent evaluating, and evaluations done, since the start.
    busy: f64,
    evaluations: u64,
    stop: bool,
}

/// The background thread of [`OceanWaves`](super::OceanWaves): evaluates the newest requested
/// time, then rests long enough to stay within its CPU share. Nothing ever waits on it but its
/// own drop.
pub(super) struct Worker {
    shared: Arc<(Mutex<Exchange>, Condvar)>,
    handle: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the thread, to use `cpu_share` of a core.
    pub(super) fn start(cpu_share: f32) -> Self {
        let shared = Arc::new((
            Mutex::new(Exchange {
                cpu_share,
                ..Exchange::default()
            }),
            Condvar::new(),
        ));
        let thread_shared = Arc::clone(&shared);
        let handle = std::thread::Builder::new()
            .name("bevy_ocean waves".into())
            .spawn(move || Self::run(&thread_shared))
            .ok();
        if handle.is_none() {
            warn!("bevy_ocean: no thread for the wave queries; OceanWaves answers still water");
        }
        Self { shared, handle }
    }

    fn run(shared: &(Mutex<Exchange>, Condvar)) {
        let (lock, wake) = shared;
        let mut evaluator: Option<(u64, u32, Evaluator)> = None;
        loop {
            // The newest request, once there is one.
            let (sea, resolution, time, share) = {
                let Ok(mut exchange) = lock.lock() else {
                    return;
                };
                loop {
                    if exchange.stop {
                        return;
                    }
                    if let Some(request) = exchange.request.take() {
                        break (request.0, request.1, request.2, exchange.cpu_share);
                    }
                    exchange = match wake.wait(exchange) {
                        Ok(guard) => guard,
                        Err(_) => return,
                    };
                }
            };
            let start = Instant::now();
            if evaluator
                .as_ref()
                .is_none_or(|(revision, r, _)| *revision != sea.revision || *r != resolution)
            {
                evaluator = Some((sea.revision, resolution, Evaluator::new(&sea, resolution)));
            }
            let fields = evaluator
                .as_mut()
                .map(|(_, _, e)| (sea.revision, resolution, Arc::new(e.evaluate(time))));
            let busy = start.elapsed();
            let Ok(mut exchange) = lock.lock() else {
                return;
            };
            exchange.result = fields;
            exchange.busy += busy.as_secs_f64();
            exchange.evaluations += 1;
            // Rest so that busy / (busy + rest) ≤ share.
            let share = f64::from(ranges::QUERY_CPU_SHARE.clamp(share));
            let rest = busy.mul_f64(1.0 / share - 1.0);
            let deadline = Instant::now() + rest;
            while !exchange.stop {
                let now = Instant::now();
                if now >= deadline {
                    break;
                }
                exchange = match wake.wait_timeout(exchange, deadline - now) {
                    Ok((guard, _)) => guard,
                    Err(_) => return,
                };
            }
        }
    }

    /// Runs `f` on the exchange and wakes the thread (`None`: the thread panicked holding it).
    pub(super) fn with<R>(&self, f: impl FnOnce(&mut Exchange) -> R) -> Option<R> {
        let (lock, wake) = &*self.shared;
        let mut exchange = lock.lock().ok()?;
        let result = f(&mut exchange);
        wake.notify_all();
        Some(result)
    }

    /// What the evaluation has cost so far.
    pub(super) fn stats(&self) -> Option<OceanWaveQueryStats> {
        self.with(|e| OceanWaveQueryStats {
            evaluations: e.evaluations,
            busy_seconds: e.busy,
        })
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.with(|exchange| exchange.stop = true);
        if let Some(handle) = self.handle.take() {
            // It stops within one evaluation (its rest is interrupted).
            let _ = handle.join();
        }
    }
}

/// How much CPU [`OceanWaves`](super::OceanWaves)' background evaluation has used
/// ([`OceanWaves::stats`](super::OceanWaves::stats)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OceanWaveQueryStats {
    /// Times evaluated since the queries started.
    pub evaluations: u64,
    /// CPU seconds spent evaluating them (one thread).
    pub busy_seconds: f64,
}
