//! Long work that must never block a frame: simulations, the paper table, tuning, peak search.
//!
//! A [`Work`] is a resumable state machine (the core's `Tuner` is the model): each `step` does
//! one bounded piece. A [`Lane`] runs one kind of work at a time, as [`Exec`] says: on one worker
//! thread per lane, started once and reused (never a thread per request); in slices of a frame
//! (the browser); or at once (tests). A newer request cancels the older: its piece in progress
//! finishes, nothing after it runs, and its result is never delivered.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;

pub use crate::platform::Exec;

/// Where a piece of work left off.
pub enum Step<P, T> {
    /// More to do; how far it got.
    Running(P),
    Done(T),
}

/// Work done in bounded pieces.
pub trait Work: Send + 'static {
    type Progress: Send + 'static;
    type Output: Send + 'static;
    /// Do one bounded piece.
    fn step(&mut self) -> Step<Self::Progress, Self::Output>;
}

struct Task<W> {
    id: u64,
    work: W,
    cancel: Arc<AtomicBool>,
}

enum Msg<P, T> {
    Progress(u64, P),
    Done(u64, T),
}

/// The request in progress.
struct Current<W> {
    id: u64,
    cancel: Arc<AtomicBool>,
    /// The work itself when it runs in the frame (sliced), its budget per frame, and the last
    /// frame that advanced it; `None` when a worker has it.
    here: Option<(W, f64, Option<u64>)>,
}

/// One kind of work, one request at a time.
pub struct Lane<W: Work> {
    name: &'static str,
    next_id: u64,
    current: Option<Current<W>>,
    ready: Option<W::Output>,
    progress: Option<W::Progress>,
    worker: Option<Sender<Task<W>>>,
    inbox_tx: Sender<Msg<W::Progress, W::Output>>,
    inbox: Receiver<Msg<W::Progress, W::Output>>,
    cancelled: Arc<AtomicUsize>,
}

impl<W: Work> Lane<W> {
    pub fn new(name: &'static str) -> Self {
        let (inbox_tx, inbox) = channel();
        Self {
            name,
            next_id: 0,
            current: None,
            ready: None,
            progress: None,
            worker: None,
            inbox_tx,
            inbox,
            cancelled: Arc::new(AtomicUsize::new(0)),
        }
    }

    /// Start `work`, cancelling whatever this lane was doing.
    pub fn start(&mut self, mut work: W, exec: Exec, ctx: &egui::Context) {
        self.cancel();
        self.next_id += 1;
        let id = self.next_id;
        let cancel = Arc::new(AtomicBool::new(false));
        match exec {
            Exec::Inline => loop {
                if let Step::Done(out) = work.step() {
                    self.ready = Some(out);
                    return;
                }
            },
            Exec::Worker => {
                let task = Task {
                    id,
                    work,
                    cancel: cancel.clone(),
                };
                match self.send_to_worker(task, ctx) {
                    Ok(()) => {
                        self.current = Some(Current {
                            id,
                            cancel,
                            here: None,
                        });
                    }
                    // No thread to be had: work in slices instead.
                    Err(task) => self.start(task.work, crate::platform::default_exec_web(), ctx),
                }
            }
            Exec::Sliced { budget_s } => {
                self.current = Some(Current {
                    id,
                    cancel,
                    here: Some((work, budget_s, None)),
                });
                ctx.request_repaint();
            }
        }
    }

    /// Stop the request in progress (its result will not be delivered).
    pub fn cancel(&mut self) {
        if let Some(c) = self.current.take() {
            c.cancel.store(true, Ordering::Relaxed);
            if c.here.is_some() {
                self.cancelled.fetch_add(1, Ordering::Relaxed);
            }
        }
        self.ready = None;
        self.progress = None;
    }

    /// Advance sliced work by one frame's budget, collect a worker's messages; the output once
    /// the current request is done.
    pub fn poll(&mut self, ctx: &egui::Context) -> Option<W::Output> {
        if let Some(out) = self.ready.take() {
            return Some(out);
        }
        let current_id = self.current.as_ref().map(|c| c.id);
        while let Ok(msg) = self.inbox.try_recv() {
            match msg {
                Msg::Progress(id, p) if Some(id) == current_id => self.progress = Some(p),
                Msg::Done(id, out) if Some(id) == current_id => {
                    self.current = None;
                    self.progress = None;
                    return Some(out);
                }
                // A superseded request's late message.
                _ => {}
            }
        }
        let (work, budget_s, last_frame) = self.current.as_mut()?.here.as_mut()?;
        // One budget per frame, even when egui runs the frame in two passes.
        let frame = ctx.cumulative_frame_nr();
        if *last_frame == Some(frame) {
            return None;
        }
        *last_frame = Some(frame);
        let t0 = crate::platform::now_s();
        loop {
            match work.step() {
                Step::Running(p) => {
                    self.progress = Some(p);
                    if crate::platform::now_s() - t0 >= *budget_s {
                        ctx.request_repaint();
                        return None;
                    }
                }
                Step::Done(out) => {
                    self.current = None;
                    self.progress = None;
                    return Some(out);
                }
            }
        }
    }

    /// Run no piece of sliced work in this frame (the next poll of this frame collects only a
    /// worker's messages); it resumes in the next frame.
    pub fn hold(&mut self, ctx: &egui::Context) {
        if let Some((_, _, last_frame)) = self.current.as_mut().and_then(|c| c.here.as_mut()) {
            *last_frame = Some(ctx.cumulative_frame_nr());
            ctx.request_repaint();
        }
    }

    /// Change the per-frame budget of sliced work in progress (it runs at least one piece per
    /// frame whatever the budget); nothing for work on a thread.
    pub fn set_slice_budget(&mut self, budget_s: f64) {
        if let Some((_, b, _)) = self.current.as_mut().and_then(|c| c.here.as_mut()) {
            *b = budget_s;
        }
    }

    /// Whether a request is in progress.
    pub fn running(&self) -> bool {
        self.current.is_some()
    }

    /// How far the request in progress got, once it said.
    pub fn progress(&self) -> Option<&W::Progress> {
        self.progress.as_ref()
    }

    /// How many requests were stopped by a newer one (or a cancel) before they finished.
    pub fn cancelled(&self) -> usize {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// Hand `task` to this lane's worker thread, starting it on first use.
    fn send_to_worker(&mut self, task: Task<W>, ctx: &egui::Context) -> Result<(), Task<W>> {
        if self.worker.is_none() {
            let (tx, rx) = channel();
            let (out, ctx, cancelled) =
                (self.inbox_tx.clone(), ctx.clone(), self.cancelled.clone());
            let name = format!("resetlab-{}", self.name);
            if !crate::platform::spawn(&name, move || work_loop(&rx, &out, &ctx, &cancelled)) {
                return Err(task);
            }
            self.worker = Some(tx);
        }
        match &self.worker {
            Some(tx) => tx.send(task).map_err(|e| {
                // The worker is gone (it panicked): start a new one next time.
                self.worker = None;
                e.0
            }),
            None => Err(task),
        }
    }
}

impl<W: Work> Drop for Lane<W> {
    fn drop(&mut self) {
        // The worker finishes its piece, sees the flag, and ends when the queue closes.
        self.cancel();
    }
}

/// A worker thread: tasks in order, skipping cancelled ones, until the lane is dropped.
fn work_loop<W: Work>(
    tasks: &Receiver<Task<W>>,
    out: &Sender<Msg<W::Progress, W::Output>>,
    ctx: &egui::Context,
    cancelled: &AtomicUsize,
) {
    while let Ok(mut task) = tasks.recv() {
        loop {
            if task.cancel.load(Ordering::Relaxed) {
                cancelled.fetch_add(1, Ordering::Relaxed);
                break;
            }
            let msg = match task.work.step() {
                Step::Running(p) => Msg::Progress(task.id, p),
                Step::Done(o) => Msg::Done(task.id, o),
            };
            let done = matches!(msg, Msg::Done(..));
            if out.send(msg).is_err() {
                return;
            }
            ctx.request_repaint();
            if done {
                break;
            }
        }
    }
}
