//! The planner worker thread: runs the GA generation by generation and reports each one.

use super::Waker;
use crate::planning::{self, GaConfig, GenerationReport, Plan, Problem};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// Commands to the planner.
#[derive(Debug, Clone)]
pub enum PlanCmd {
    /// Plan this problem; `pace_ms` is a pause after each generation so that a person can watch
    /// the population evolve (0 = full speed).
    Start {
        /// The leg to plan.
        problem: Problem,
        /// GA configuration.
        cfg: GaConfig,
        /// Pause per generation, milliseconds.
        pace_ms: u64,
    },
    /// End the thread.
    Shutdown,
}

/// Events from the planner.
#[derive(Debug, Clone)]
pub enum PlanEvent {
    /// One generation finished.
    GenerationDone(GenerationReport),
    /// The plan is ready (or failed, with the reason in words).
    PlanFinished(Result<Plan, String>),
    /// The run was cancelled by STOP.
    Cancelled,
}

/// Handle to the planner thread.
pub struct PlannerWorker {
    tx: Sender<PlanCmd>,
    /// Events for the UI.
    pub rx: Receiver<PlanEvent>,
    cancel: Arc<AtomicBool>,
    join: Option<JoinHandle<()>>,
}

impl PlannerWorker {
    /// Start the thread.
    ///
    /// # Errors
    /// When the OS cannot start a thread.
    pub fn spawn(waker: Waker) -> std::io::Result<Self> {
        let (tx, cmd_rx) = mpsc::channel::<PlanCmd>();
        let (ev_tx, rx) = mpsc::channel::<PlanEvent>();
        let cancel = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&cancel);
        let join = std::thread::Builder::new()
            .name("planner".into())
            .spawn(move || run(&cmd_rx, &ev_tx, &flag, &waker))?;
        Ok(Self {
            tx,
            rx,
            cancel,
            join: Some(join),
        })
    }

    /// Queue a command. A closed channel means the thread is gone; the UI then shows no progress,
    /// which is the visible symptom, so the error is dropped here on purpose.
    pub fn send(&self, cmd: PlanCmd) {
        self.cancel.store(false, Ordering::SeqCst);
        self.tx.send(cmd).ok();
    }

    /// Stop the running GA now, bypassing the queue.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }
}

impl Drop for PlannerWorker {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::SeqCst);
        self.tx.send(PlanCmd::Shutdown).ok();
        if let Some(j) = self.join.take() {
            j.join().ok();
        }
    }
}

fn run(rx: &Receiver<PlanCmd>, tx: &Sender<PlanEvent>, cancel: &AtomicBool, wake: &Waker) {
    let send = |e: PlanEvent| {
        let ok = tx.send(e).is_ok();
        wake();
        ok
    };
    while let Ok(cmd) = rx.recv() {
        let (problem, cfg, pace_ms) = match cmd {
            PlanCmd::Start {
                problem,
                cfg,
                pace_ms,
            } => (problem, cfg, pace_ms),
            PlanCmd::Shutdown => return,
        };
        let mut alive = true;
        let result = planning::plan_with_progress(&problem, &cfg, |report| {
            if cancel.load(Ordering::SeqCst) {
                return false;
            }
            alive = send(PlanEvent::GenerationDone(report.clone()));
            if pace_ms > 0 {
                std::thread::sleep(Duration::from_millis(pace_ms));
            }
            alive && !cancel.load(Ordering::SeqCst)
        });
        if !alive {
            return;
        }
        let event = if cancel.load(Ordering::SeqCst) {
            PlanEvent::Cancelled
        } else {
            PlanEvent::PlanFinished(result.map_err(|e| e.to_string()))
        };
        if !send(event) {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem() -> Problem {
        Problem::paper_example()
    }

    /// The worker reports every generation, then the plan, and wakes the UI each time.
    #[test]
    fn reports_generations_then_plan() {
        let wakes = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let w = Arc::clone(&wakes);
        let worker = PlannerWorker::spawn(Arc::new(move || {
            w.fetch_add(1, Ordering::SeqCst);
        }))
        .unwrap();
        worker.send(PlanCmd::Start {
            problem: problem(),
            cfg: GaConfig::default(),
            pace_ms: 0,
        });
        let mut gens = 0;
        loop {
            match worker.rx.recv_timeout(Duration::from_secs(20)).unwrap() {
                PlanEvent::GenerationDone(r) => {
                    gens += 1;
                    assert_eq!(r.generation, gens, "in order");
                }
                PlanEvent::PlanFinished(p) => {
                    assert!(p.unwrap().length_m < 12.5, "a plan");
                    break;
                }
                PlanEvent::Cancelled => panic!("not cancelled"),
            }
        }
        assert_eq!(gens, 200);
        // The worker wakes the UI right after each send; give the last wake a moment.
        for _ in 0..100 {
            if wakes.load(Ordering::SeqCst) == 201 {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(wakes.load(Ordering::SeqCst), 201, "woken after every event");
    }

    /// Cancel stops a slow run early.
    #[test]
    fn cancel_stops_the_run() {
        let worker = PlannerWorker::spawn(Arc::new(|| {})).unwrap();
        worker.send(PlanCmd::Start {
            problem: problem(),
            cfg: GaConfig::default(),
            pace_ms: 20,
        });
        match worker.rx.recv_timeout(Duration::from_secs(5)).unwrap() {
            PlanEvent::GenerationDone(_) => {}
            e => panic!("unexpected {e:?}"),
        }
        worker.cancel();
        let mut gens = 1;
        loop {
            match worker.rx.recv_timeout(Duration::from_secs(5)).unwrap() {
                PlanEvent::GenerationDone(_) => gens += 1,
                PlanEvent::Cancelled => break,
                PlanEvent::PlanFinished(_) => panic!("should have been cancelled"),
            }
        }
        assert!(gens < 10, "stopped after {gens} generations");
    }
}
