//! The browser's map workers: a web worker per core but one (`navigator.hardwareConcurrency`), each
//! with its own copy of the core (`crates/resetlab-worker`, built by Trunk beside the app), so a
//! map's cells are computed off the page's thread and its frames stay free. The pool hands idle
//! workers batches of cells in the job's refinement order (`MapJob::claim`) as JSON and puts
//! their replies into the job (`MapJob::insert`); a reply to an older map is dropped. Where
//! workers cannot start (or natively, where the map runs on every core with rayon) there is no
//! pool and the map runs in the page's own slices: the same cells, the same numbers
//! (`map::CellBatch`: the worker rebuilds the plan from the same request and design).

#[cfg(not(target_arch = "wasm32"))]
use resetlab_core::design::Design;
#[cfg(not(target_arch = "wasm32"))]
use resetlab_core::map::{MapJob, MapRequest};

/// Cells per batch: a few tens of milliseconds of work in the browser, so the coarse map comes
/// back early and a worker never holds much when a newer map cancels it.
pub const BATCH: usize = 8;

#[cfg(target_arch = "wasm32")]
mod web {
    use std::cell::RefCell;
    use std::rc::Rc;

    use resetlab_core::design::Design;
    use resetlab_core::map::{CellBatch, CellResults, MapJob, MapRequest};
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;

    /// The worker's first message (`resetlab-worker`'s `READY`), and what its error handler
    /// files in the inbox (never a worker's message: those are JSON or `READY`).
    const READY: &str = "ready";
    const FAILED: &str = "\u{0}failed";

    struct Slot {
        worker: web_sys::Worker,
        /// It said it is ready (its module loaded and its handler installed: a message before
        /// that would be lost).
        ready: bool,
        /// The batch it holds (the map's id, its cells).
        busy: Option<(u64, Vec<usize>)>,
    }

    /// The workers and the replies they posted (worker index, JSON text).
    pub struct Pool {
        slots: Vec<Slot>,
        inbox: Rc<RefCell<Vec<(usize, String)>>>,
        _handlers: Vec<Closure<dyn FnMut(web_sys::MessageEvent)>>,
    }

    impl Drop for Pool {
        /// The workers stop and their handlers go before the closures they call are dropped.
        fn drop(&mut self) {
            for s in &self.slots {
                s.worker.set_onmessage(None);
                s.worker.set_onerror(None);
                s.worker.terminate();
            }
        }
    }

    impl Pool {
        /// One worker per core but one (`navigator.hardwareConcurrency` − 1, at least one):
        /// the page's own thread and the compositor keep a core, or its frames are starved
        /// (2 workers on 2 cores: frames p95 18 ms, animation frames every 67 ms); `None`
        /// where none can start (the page then slices).
        pub fn new() -> Option<Pool> {
            let n = web_sys::window()
                .map(|w| w.navigator().hardware_concurrency())
                .filter(|n| n.is_finite() && *n >= 1.0)
                .map_or(1, |n| (n as usize).saturating_sub(1).clamp(1, 16));
            let inbox = Rc::new(RefCell::new(Vec::new()));
            let (mut slots, mut handlers) = (Vec::new(), Vec::new());
            for i in 0..n {
                let Ok(worker) = web_sys::Worker::new("./resetlab-worker_loader.js") else {
                    break;
                };
                let inbox_msg = inbox.clone();
                let h = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(
                    move |e: web_sys::MessageEvent| {
                        if let Some(text) = e.data().as_string() {
                            inbox_msg.borrow_mut().push((i, text));
                        }
                    },
                );
                worker.set_onmessage(Some(h.as_ref().unchecked_ref()));
                handlers.push(h);
                // A worker that fails (its module does not load, a trap) is dropped: what it
                // held goes out again.
                let inbox_err = inbox.clone();
                let on_error = Closure::<dyn FnMut(web_sys::MessageEvent)>::new(
                    move |_e: web_sys::MessageEvent| {
                        inbox_err.borrow_mut().push((i, FAILED.to_string()));
                    },
                );
                worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
                handlers.push(on_error);
                slots.push(Slot {
                    worker,
                    ready: false,
                    busy: None,
                });
            }
            (!slots.is_empty()).then(|| Pool {
                slots,
                inbox,
                _handlers: handlers,
            })
        }

        pub fn size(&self) -> usize {
            self.slots.len()
        }

        /// Put the replies into `job` (map `id`) and hand idle workers new batches; whether any
        /// cell arrived.
        pub fn pump(
            &mut self,
            job: &mut MapJob,
            id: u64,
            design: &Design,
            req: &MapRequest,
        ) -> bool {
            let mut arrived = false;
            for (i, text) in self.inbox.borrow_mut().drain(..) {
                if text == READY || text == FAILED {
                    if let Some(s) = self.slots.get_mut(i) {
                        s.ready = text == READY;
                        if text == FAILED {
                            log::warn!("map worker {i} failed: its cells go to the others");
                            if s.busy.take().is_some() {
                                job.unclaim();
                            }
                        }
                    }
                    continue;
                }
                let held = self.slots.get_mut(i).and_then(|s| s.busy.take());
                match serde_json::from_str::<CellResults>(&text) {
                    Ok(r) if r.id == id => {
                        if let Some(e) = &r.error {
                            log::warn!("map worker {i}: {e}");
                            // Its cells go back to the page's own path.
                            if let Some((_, ks)) = held {
                                for k in ks {
                                    job.insert(k, Err(e.clone()));
                                }
                            }
                        }
                        for c in r.cells {
                            job.insert(c.k, c.cell());
                            arrived = true;
                        }
                    }
                    // A reply to an older map; or a message that was not a batch: its cells (if it
                    // held any of this map) go out again.
                    Ok(r) => {
                        if let (Some(e), Some((b, _))) = (&r.error, &held) {
                            log::warn!("map worker {i}: {e}");
                            if *b == id {
                                job.unclaim();
                            }
                        }
                    }
                    Err(e) => log::warn!("map worker {i} replied with something else: {e}"),
                }
            }
            for slot in &mut self.slots {
                if !slot.ready || slot.busy.is_some() {
                    continue;
                }
                let ks = job.claim(super::BATCH);
                if ks.is_empty() {
                    break;
                }
                let batch = CellBatch {
                    id,
                    design: design.clone(),
                    map: req.clone(),
                    cells: ks.clone(),
                };
                match serde_json::to_string(&batch) {
                    Ok(text) if slot.worker.post_message(&JsValue::from_str(&text)).is_ok() => {
                        slot.busy = Some((id, ks));
                    }
                    _ => {
                        // Not sent: the cells go back to the job (computed by the next pump or
                        // the page).
                        job.unclaim();
                        break;
                    }
                }
            }
            arrived
        }
    }
}

#[cfg(target_arch = "wasm32")]
pub use web::Pool;

/// Natively there is no pool: the map runs on every core with rayon.
#[cfg(not(target_arch = "wasm32"))]
pub struct Pool;

#[cfg(not(target_arch = "wasm32"))]
impl Pool {
    pub fn new() -> Option<Pool> {
        None
    }

    pub fn size(&self) -> usize {
        0
    }

    pub fn pump(&mut self, _: &mut MapJob, _: u64, _: &Design, _: &MapRequest) -> bool {
        false
    }
}
