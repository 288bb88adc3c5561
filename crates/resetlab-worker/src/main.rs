//! The map worker of the browser (docs/app.md, "Map"): a web worker with its own copy of the core
//! that receives a [`CellBatch`] as JSON text, computes its cells with the plan the request
//! makes (`MapPlan::cells`, the same calls as the page's own path) and posts the
//! [`CellResults`] back as JSON text. Natively it is only [`reply`] (tests use it).

use resetlab_core::map::{CellBatch, CellResults};

/// The worker's first message: its handler is installed, batches may come.
pub const READY: &str = "ready";

/// The answer to one message: the batch's cells, or a reply that says why the message was not a
/// batch (id 0: the page ignores it beyond logging it).
pub fn reply(text: &str) -> String {
    let out = match serde_json::from_str::<CellBatch>(text) {
        Ok(batch) => batch.compute(),
        Err(e) => CellResults {
            id: 0,
            cells: Vec::new(),
            error: Some(format!(
                "the map worker got a message that is not a batch: {e}"
            )),
        },
    };
    serde_json::to_string(&out).unwrap_or_else(|e| {
        format!(
            "{{\"id\":0,\"cells\":[],\"error\":\"the map worker could not write its reply: {e}\"}}"
        )
    })
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;
    let scope: web_sys::DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
    let post = scope.clone();
    let on_message =
        Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
            let text = e.data().as_string().unwrap_or_default();
            // A failed post leaves the page waiting for this batch; it re-issues it when the worker
            // is dropped, so there is nothing better to do here.
            let _ = post.post_message(&JsValue::from_str(&reply(&text)));
        });
    scope.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    // The handler lives as long as the worker.
    on_message.into_js_value();
    // Messages that arrive before the handler exists (the module loads asynchronously, after
    // the loader script has returned) are dropped: the page sends nothing before this.
    let _ = scope.post_message(&JsValue::from_str(READY));
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("resetlab-worker is the browser's map worker (a wasm32 web worker); natively the app computes maps on every core itself");
}

#[cfg(test)]
mod tests {
    use super::*;
    use resetlab_core::map::{AxisRequest, MapJob, MapRequest};

    #[test]
    fn a_reply_is_the_plans_cells_and_a_bad_message_says_so() {
        let design = resetlab_core::presets::preset("set1-fosre").unwrap();
        let map = MapRequest {
            x: AxisRequest {
                param: "gamma".into(),
                lo: 0.0,
                hi: 0.5,
                n: 3,
                log: false,
            },
            y: AxisRequest {
                param: "lambda".into(),
                lo: -0.6,
                hi: -0.2,
                n: 2,
                log: false,
            },
            metric: "phase_margin_deg".into(),
            at_hz: None,
            band_hz: None,
            points: 200,
            max_harmonic: 15,
            law: "exact".into(),
        };
        let whole = MapJob::new(map.plan(&design).unwrap()).finish();
        let batch = CellBatch {
            id: 3,
            design,
            map,
            cells: vec![5, 0, 2],
        };
        let out: CellResults =
            serde_json::from_str(&reply(&serde_json::to_string(&batch).unwrap())).unwrap();
        assert_eq!(out.id, 3);
        for c in &out.cells {
            let want = whole.get(c.k % 3, c.k / 3).cloned().unwrap().unwrap();
            assert_eq!(c.value.map(f64::to_bits), Some(want.to_bits()));
        }
        let bad: CellResults = serde_json::from_str(&reply("not json")).unwrap();
        assert!(bad.error.is_some() && bad.id == 0);
    }
}
