//! A map in plain data gives the plan's own cells: batches computed from a JSON round trip of
//! the request (as a web worker receives it), their results through JSON again (as the page
//! receives them), equal the map the job computes to the last bit.

use super::*;
use crate::presets::preset;

fn request() -> MapRequest {
    MapRequest {
        x: AxisRequest {
            param: "gamma".into(),
            lo: -0.4,
            hi: 0.6,
            n: 5,
            log: false,
        },
        y: AxisRequest {
            param: "w_ra_hz".into(),
            lo: 1.0,
            hi: 8.0,
            n: 4,
            log: true,
        },
        metric: "pseudo_sensitivity".into(),
        at_hz: Some(10.0),
        band_hz: None,
        points: 200,
        max_harmonic: 15,
        law: "exact".into(),
    }
}

#[test]
fn batches_through_json_are_the_jobs_cells_bit_for_bit() {
    let design = preset("set1-fosre").unwrap();
    let req = request();
    let whole = MapJob::new(req.plan(&design).unwrap()).finish();
    // Two "workers", each with every other cell, through JSON both ways.
    let n = 20;
    let mut got: Vec<Option<Cell>> = vec![None; n];
    for part in [0, 1] {
        let batch = CellBatch {
            id: 7,
            design: design.clone(),
            map: req.clone(),
            cells: (part..n).step_by(2).collect(),
        };
        let sent: CellBatch =
            serde_json::from_str(&serde_json::to_string(&batch).unwrap()).unwrap();
        let reply = sent.compute();
        assert_eq!(reply.id, 7);
        assert!(reply.error.is_none());
        let back: CellResults =
            serde_json::from_str(&serde_json::to_string(&reply).unwrap()).unwrap();
        for c in back.cells {
            got[c.k] = Some(c.cell());
        }
    }
    for (k, have) in got.into_iter().enumerate() {
        let (i, j) = (k % 5, k / 5);
        let want = whole.get(i, j).cloned().expect("computed");
        let have = have.expect("sent back");
        match (want, have) {
            (Ok(a), Ok(b)) => assert_eq!(a.to_bits(), b.to_bits(), "cell {k}"),
            (Err(a), Err(b)) => assert_eq!(a, b),
            other => panic!("cell {k}: {other:?}"),
        }
    }
}

#[test]
fn a_bad_request_or_cell_is_an_error_not_a_panic() {
    let design = preset("set1-fosre").unwrap();
    let mut req = request();
    req.metric = "no_such_metric".into();
    let r = CellBatch {
        id: 1,
        design: design.clone(),
        map: req,
        cells: vec![0],
    }
    .compute();
    assert!(r.error.is_some() && r.cells.is_empty());
    let r = CellBatch {
        id: 2,
        design,
        map: request(),
        cells: vec![10_000],
    }
    .compute();
    assert!(r.cells[0].cell().is_err());
}

#[test]
fn the_plain_form_of_a_spec_is_that_spec() {
    for req in [
        request(),
        MapRequest {
            at_hz: None,
            band_hz: Some([2.0, 50.0]),
            points: 40,
            ..request()
        },
    ] {
        let spec = req.spec().unwrap();
        assert_eq!(MapRequest::of(&spec), req);
        assert_eq!(MapRequest::of(&spec).spec().unwrap(), spec);
    }
}
