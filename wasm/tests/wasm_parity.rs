//! The wasm half of the native/wasm parity check: the fixed-seed lab runs of
//! `tests/fixtures/lab_state_hashes.txt` (recorded by the native `tests/lab_state_hashes.rs`)
//! rerun through the JS classes compiled to wasm32 must hash to the same bits.

use ekf_slam_wasm::labs::{LoopLabJs, PoisonedWebJs};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

const FIXTURE: &str = include_str!("../../tests/fixtures/lab_state_hashes.txt");

fn runs() -> Vec<(String, u64, u32, String)> {
    FIXTURE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f[0].to_string(), f[1].parse().unwrap(), f[2].parse().unwrap(), f[3].to_string())
        })
        .collect()
}

fn config(json: &str) -> wasm_bindgen::JsValue {
    js_sys::JSON::parse(json).unwrap()
}

#[wasm_bindgen_test]
fn lab_runs_are_bit_identical_to_native() {
    let runs = runs();
    assert_eq!(runs.len(), 4, "the fixture should list the loop, ablated loop and poisoned runs (individual, JCBB)");
    for (name, seed, frames, want) in runs {
        let got = match name.as_str() {
            "loop" | "loop_diagonal" => {
                let c = config(&format!(r#"{{ "seed": {seed}, "diagonalOnly": {} }}"#, name == "loop_diagonal"));
                let mut lab = LoopLabJs::new(Some(c.unchecked_into())).map_err(|_| "config").unwrap();
                // In uneven chunks: the snapshot calls between them must not perturb the run.
                let mut done = 0;
                for k in [1, 99, 400, 500] {
                    lab.step(k);
                    done += k;
                }
                assert_eq!(done, frames);
                lab.state_hash()
            }
            "poisoned" | "poisoned_jcbb" => {
                let association = if name == "poisoned_jcbb" { "jcbb" } else { "individual" };
                let c = config(&format!(r#"{{ "seed": {seed}, "association": "{association}" }}"#));
                let mut lab = PoisonedWebJs::new(Some(c.unchecked_into())).map_err(|_| "config").unwrap();
                lab.step(frames);
                lab.state_hash()
            }
            other => panic!("unknown run {other}"),
        };
        assert_eq!(got, want, "{name}: the wasm run differs from the native one");
    }
}
