//! The filter through the wasm layer, run by `wasm-pack test --node`: the chapter's worked
//! example, bad inputs (each throws and leaves the state bit-identical), strict configs,
//! the exact state round trip, and the covariance view's lifetime across memory growth.

use ekf_slam_wasm::slam::WasmEkfSlam;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

/// A JS value from a JSON literal (plain objects and arrays, as a page would pass them).
fn js(json: &str) -> JsValue {
    js_sys::JSON::parse(json).expect("test JSON")
}

fn filter(config_json: &str) -> WasmEkfSlam {
    WasmEkfSlam::new(Some(js(config_json).unchecked_into())).map_err(message).expect("valid config")
}

fn observe(f: &mut WasmEkfSlam, features_json: &str) -> Result<Vec<JsValue>, String> {
    f.observe(js(features_json).unchecked_into()).map(|e| js_sys::Array::from(&e).to_vec()).map_err(message)
}

/// The message of a thrown JS `Error`.
fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    v.dyn_into::<js_sys::Error>().map(|e| String::from(e.message())).unwrap_or_else(|v| format!("{v:?}"))
}

fn get(obj: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(obj, &JsValue::from_str(key)).unwrap()
}

fn keys(obj: &JsValue) -> Vec<String> {
    let mut k: Vec<String> =
        js_sys::Object::keys(obj.unchecked_ref::<js_sys::Object>()).iter().map(|k| k.as_string().unwrap()).collect();
    k.sort();
    k
}

/// Asserts that `call` throws with a message containing `needle` and leaves `f`'s
/// exported state exactly as it was, then that the filter still works.
fn throws_unchanged(f: &mut WasmEkfSlam, needle: &str, call: impl FnOnce(&mut WasmEkfSlam) -> Result<(), String>) {
    let before = f.export_state();
    let err = call(f).expect_err("the call should throw");
    assert!(err.contains(needle), "message {err:?} should contain {needle:?}");
    assert_eq!(f.export_state(), before, "state changed by a failed call ({needle})");
}

const WORKED: &str = r#"{ "sigmaR": 0.1, "sigmaPhi": 0.05, "initialCovariance": [0,0,0, 0,0,0, 0,0,0] }"#;

#[wasm_bindgen_test]
fn worked_example_through_wasm() {
    // Σxx = 0, a beacon at r = 2, φ = 0: birth gives Σjj = diag(σ_r², r²σ_φ²) = diag(0.01, 0.01).
    let mut f = filter(WORKED);
    let ev = observe(&mut f, r#"[{ "r": 2, "phi": 0, "id": 7 }]"#).unwrap();
    assert_eq!(ev.len(), 1);
    assert_eq!(get(&ev[0], "kind").as_string().as_deref(), Some("born"));
    assert_eq!(get(&ev[0], "landmark").as_f64(), Some(7.0));
    assert_eq!(keys(&ev[0]), ["kind", "landmark"]);
    assert_eq!(f.dim(), 5);
    assert_eq!(f.landmark_ids(), [7]);
    assert_eq!(f.landmark_mean(0).unwrap(), [2.0, 0.0]);
    let born = f.landmark_covariance(0).unwrap();
    let (r, sr, sp) = (2.0f64, 0.1f64, 0.05f64);
    for (got, want) in born.iter().zip([sr * sr, 0.0, 0.0, r * r * sp * sp]) {
        assert!((got - want).abs() < 1e-15, "birth Σjj {born:?}");
    }
    // A second identical observation halves it: diag(0.005, 0.005); ν = 0, so nis = 0.
    let ev = observe(&mut f, r#"[{ "r": 2, "phi": 0, "id": 7 }]"#).unwrap();
    assert_eq!(get(&ev[0], "kind").as_string().as_deref(), Some("matched"));
    assert_eq!(get(&ev[0], "landmark").as_f64(), Some(7.0));
    assert_eq!(get(&ev[0], "nis").as_f64(), Some(0.0));
    let after = f.landmark_covariance(0).unwrap();
    for (got, want) in after.iter().zip(born.iter().map(|v| v / 2.0)) {
        assert!((got - want).abs() < 1e-15, "updated Σjj {after:?}");
    }
    assert!((after[0] - 0.005).abs() < 1e-15 && (after[3] - 0.005).abs() < 1e-15);
    // The dense copy is row-major dim × dim and agrees with the block reads.
    let cov = f.covariance();
    assert_eq!(cov.len(), 25);
    assert_eq!([cov[3 * 5 + 3], cov[3 * 5 + 4], cov[4 * 5 + 3], cov[4 * 5 + 4]], after[..]);
}

#[wasm_bindgen_test]
fn bad_inputs_throw_and_change_nothing() {
    let mut f = filter(r#"{ "maxLandmarks": 2 }"#);
    f.predict(0.5, 0.2, 0.1).unwrap();
    observe(&mut f, r#"[{ "r": 1.5, "phi": 0.3, "id": 1 }]"#).unwrap();
    let p = |v: f64, w: f64, dt: f64| move |f: &mut WasmEkfSlam| f.predict(v, w, dt).map_err(message);
    throws_unchanged(&mut f, "v must be a finite number, got NaN", p(f64::NAN, 0.0, 0.1));
    throws_unchanged(&mut f, "omega must be a finite number, got inf", p(0.1, f64::INFINITY, 0.1));
    throws_unchanged(&mut f, "dt must be a finite number, got -inf", p(0.1, 0.0, f64::NEG_INFINITY));
    throws_unchanged(&mut f, "dt must be positive", p(0.1, 0.0, -0.1));
    throws_unchanged(&mut f, "dt must be positive", p(0.1, 0.0, 0.0));
    // Plausibility limits name the input and the limit by its JS key.
    throws_unchanged(
        &mut f,
        "ω = 1000000000 rad/s is implausible: its magnitude must be at most maxTurnRate = 50 rad/s",
        p(0.126, 1e9, 0.094),
    );
    throws_unchanged(
        &mut f,
        "v = -51 m/s is implausible: its magnitude must be at most maxSpeed = 50 m/s",
        p(-51.0, 0.0, 0.1),
    );

    // Features with NaN / ±∞ cannot be written in JSON: build them.
    for (r, phi, needle) in [
        (f64::NAN, 0.0, "range must be a finite number, got NaN"),
        (1.0, f64::INFINITY, "bearing must be a finite number, got inf"),
        (f64::NEG_INFINITY, 0.0, "range must be a finite number, got -inf"),
        (0.0, 0.1, "range must be positive, got 0"),
        (-1.0, 0.1, "range must be positive, got -1"),
    ] {
        throws_unchanged(&mut f, needle, |f| {
            let feat = js_sys::Object::new();
            js_sys::Reflect::set(&feat, &"r".into(), &r.into()).unwrap();
            js_sys::Reflect::set(&feat, &"phi".into(), &phi.into()).unwrap();
            let good = js(r#"{ "r": 1.5, "phi": 0.3, "id": 1 }"#);
            // A valid feature first: validation must refuse the whole frame before any update.
            let arr = js_sys::Array::of2(&good, &feat);
            f.observe(arr.unchecked_into()).map(|_| ()).map_err(message)
        });
    }
    // Malformed features name the offending one.
    let o = |json: &'static str| move |f: &mut WasmEkfSlam| observe(f, json).map(|_| ());
    throws_unchanged(&mut f, "features[1]: unknown field `idd`", o(r#"[{"r":1,"phi":0},{"r":1,"phi":0,"idd":3}]"#));
    throws_unchanged(&mut f, "features[0] field `id`", o(r#"[{"r":1,"phi":0,"id":-1}]"#));
    throws_unchanged(&mut f, "features[0] field `id`", o(r#"[{"r":1,"phi":0,"id":2.5}]"#));
    throws_unchanged(&mut f, "features[0] field `r`", o(r#"[{"r":"far","phi":0}]"#));
    throws_unchanged(&mut f, "missing field `phi`", o(r#"[{"r":1}]"#));
    throws_unchanged(&mut f, "features must be an array", o(r#"{"r":1,"phi":0}"#));
    // Unknown ids and slots.
    throws_unchanged(&mut f, "no landmark has id 99", |f| f.retire_landmark(99).map_err(message));
    throws_unchanged(&mut f, "landmark index 1 is out of range", |f| f.landmark_mean(1).map(|_| ()).map_err(message));
    throws_unchanged(&mut f, "landmark index 5 is out of range", |f| {
        f.cross_covariance(5).map(|_| ()).map_err(message)
    });
    throws_unchanged(&mut f, "truePose must have 3 entries", |f| f.nees(&[0.0, 0.0]).map(|_| ()).map_err(message));
    throws_unchanged(&mut f, "true pose must be a finite number", |f| {
        f.nees(&[0.0, f64::NAN, 0.0]).map(|_| ()).map_err(message)
    });
    // Capacity: one landmark plus two new ids would make three > 2. (Bare features do not
    // count: in a full map their births are skipped with a `mapFull` event.)
    throws_unchanged(
        &mut f,
        "capacity exceeded",
        o(r#"[{"r":1.5,"phi":0.3,"id":1},{"r":2,"phi":-0.5,"id":2},{"r":1,"phi":1,"id":3}]"#),
    );
    // After all of that the filter still works, from the state it had.
    let ev = observe(&mut f, r#"[{"r":1.5,"phi":0.3,"id":1},{"r":2,"phi":-0.5,"id":2}]"#).unwrap();
    assert_eq!(get(&ev[1], "kind").as_string().as_deref(), Some("born"));
    assert_eq!(f.landmark_count(), 2);
}

#[wasm_bindgen_test]
fn configs_are_strict_and_name_the_field() {
    let err = |json: &str| match WasmEkfSlam::new(Some(js(json).unchecked_into())) {
        Ok(_) => panic!("{json} should be refused"),
        Err(e) => message(e),
    };
    let e = err(r#"{ "sigma_r": 0.2 }"#);
    assert!(e.contains("unknown field `sigma_r`") && e.contains("sigmaR"), "{e}");
    let e = err(r#"{ "sigmaR": "0.2" }"#);
    assert!(e.starts_with("config field `sigmaR`: invalid type"), "{e}");
    let e = err(r#"{ "initialPose": [0, 0] }"#);
    assert!(e.starts_with("config field `initialPose`"), "{e}");
    let e = err(r#"{ "metric": "euclidean" }"#);
    assert!(e.starts_with("config field `metric`") && e.contains("mahalanobis"), "{e}");
    let e = err(r#"{ "maxLandmarks": 1.5 }"#);
    assert!(e.starts_with("config field `maxLandmarks`"), "{e}");
    // Domain errors come from the core's validation, field renamed to its JS key.
    let e = err(r#"{ "sigmaR": -0.1 }"#);
    assert!(e.starts_with("invalid config field `sigmaR`: must be a positive"), "{e}");
    let e = err(r#"{ "initialCovariance": [1,2,0, 0,1,0, 0,0,1] }"#);
    assert!(e.starts_with("invalid config field `initialCovariance`"), "{e}");
    let e = err("[1, 2]");
    assert!(e.contains("config must be a plain object"), "{e}");
    // No config, null and {} are the defaults; a given field is honoured.
    let d = WasmEkfSlam::new(None).unwrap().export_state();
    assert_eq!(WasmEkfSlam::new(Some(JsValue::NULL.unchecked_into())).unwrap().export_state(), d);
    assert_eq!(filter("{}").export_state(), d);
    let c = filter(r#"{ "sigmaR": 0.25, "metric": "mahalanobis", "updateMode": "joint" }"#).config();
    assert_eq!(get(&c, "sigmaR").as_f64(), Some(0.25));
    assert_eq!(get(&c, "metric").as_string().as_deref(), Some("mahalanobis"));
    assert_eq!(get(&c, "updateMode").as_string().as_deref(), Some("joint"));
    // config() returns every field the constructor accepts, so it can be fed back.
    let fields = ekf_slam_wasm_shared::convert::struct_fields::<ekf_slam::Config>();
    let mut fields: Vec<String> = fields.iter().map(|s| s.to_string()).collect();
    fields.sort();
    assert_eq!(keys(&c), fields);
    let again = WasmEkfSlam::new(Some(c.unchecked_into())).unwrap();
    assert_eq!(get(&again.config(), "sigmaR").as_f64(), Some(0.25));
}

/// A filter with a map, candidates, a −0.0 and values that need all 17 digits.
fn busy_filter() -> WasmEkfSlam {
    busy_filter_with("standard")
}

fn busy_filter_with(linearization: &str) -> WasmEkfSlam {
    let mut f = filter(&format!(
        r#"{{ "initialPose": [-0.0, 0.1, 0.3], "maxLandmarks": 50, "linearization": "{linearization}" }}"#
    ));
    for k in 0..12 {
        f.predict(0.4, 0.15, 0.1).unwrap();
        let phi = 0.1 * k as f64;
        let feats = format!(
            r#"[{{"r":1.7,"phi":{}, "id":3}},{{"r":2.2,"phi":-0.4}},{{"r":1.1,"phi":{}}}]"#,
            0.2 - 0.02 * phi,
            0.9 - phi
        );
        observe(&mut f, &feats).unwrap();
    }
    // A feature where nothing is: it goes to the provisional list.
    let ev = observe(&mut f, r#"[{"r":2.6,"phi":1.5}]"#).unwrap();
    assert_eq!(get(&ev[0], "kind").as_string().as_deref(), Some("candidate"), "{:?}", ev[0]);
    f
}

#[wasm_bindgen_test]
fn export_import_is_bit_exact() {
    let f = busy_filter();
    let json = f.export_state();
    let g = WasmEkfSlam::import_state(&json).map_err(message).unwrap();
    assert_eq!(g.export_state(), json);
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    assert_eq!(bits(g.mean()), bits(f.mean()));
    assert_eq!(bits(g.covariance()), bits(f.covariance()));
    assert_eq!(g.landmark_ids(), f.landmark_ids());
    assert!(f.landmark_count() >= 2, "the busy filter should have a map");
    assert!(js_sys::Array::from(&f.candidates()).length() > 0, "and candidates");
    // Continuing both with the same inputs keeps them identical (nothing was lost).
    let (mut f, mut g) = (f, g);
    for h in [&mut f, &mut g] {
        h.predict(0.3, -0.1, 0.1).unwrap();
        observe(h, r#"[{"r":1.6,"phi":0.1,"id":3},{"r":2.0,"phi":-0.3}]"#).unwrap();
    }
    assert_eq!(g.export_state(), f.export_state());
    // The sign of −0.0 survives (JSON.stringify would print it as 0).
    let z = filter(r#"{ "initialPose": [0, 0, 0] }"#);
    let mut state: serde_json::Value = serde_json::from_str(&z.export_state()).unwrap();
    state["mean"][0] = serde_json::json!(-0.0);
    let z = WasmEkfSlam::import_state(&state.to_string()).unwrap();
    assert_eq!(z.mean()[0].to_bits(), (-0.0f64).to_bits());
    assert_eq!(WasmEkfSlam::import_state(&z.export_state()).unwrap().mean()[0].to_bits(), (-0.0f64).to_bits());
    // Broken states are refused with a message.
    let bad = json.replacen("\"frame\"", "\"frames\"", 1);
    let e = message(WasmEkfSlam::import_state(&bad).err().unwrap());
    assert!(e.contains("unknown field `frames`"), "{e}");
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["mean"].as_array_mut().unwrap().pop();
    let e = message(WasmEkfSlam::import_state(&v.to_string()).err().unwrap());
    assert!(e.starts_with("invalid state: mean has"), "{e}");
    let e = message(WasmEkfSlam::import_state("{").err().unwrap());
    assert!(e.starts_with("invalid state JSON"), "{e}");
}

#[wasm_bindgen_test]
fn covariance_view_is_invalid_after_memory_growth() {
    let f = busy_filter();
    let packed = |f: &WasmEkfSlam| {
        let (n, c) = (f.dim() as usize, f.covariance());
        (0..n).flat_map(|i| (0..=i).map(move |j| (i, j))).map(|(i, j)| c[i * n + j]).collect::<Vec<_>>()
    };
    let view = f.covariance_view();
    assert_eq!(view.to_vec(), packed(&f), "the view is the packed lower triangle, index(i,j) = i(i+1)/2 + j");
    let memory = wasm_bindgen::memory().unchecked_into::<js_sys::WebAssembly::Memory>();
    let before = memory.buffer().unchecked_into::<js_sys::ArrayBuffer>().byte_length();
    // Grow wasm memory: a 64 MiB allocation cannot fit in what the tests have used.
    let big = std::hint::black_box(vec![1u8; 64 << 20]);
    let after = memory.buffer().unchecked_into::<js_sys::ArrayBuffer>().byte_length();
    assert!(after > before, "memory should have grown ({before} → {after})");
    assert_eq!(view.length(), 0, "a view taken before growth is detached");
    let fresh = f.covariance_view();
    assert_eq!(fresh.to_vec(), packed(&f), "a re-acquired view is right");
    drop(big);
}

#[wasm_bindgen_test]
fn every_linearization_round_trips_exactly() {
    for lin in ["standard", "firstEstimates", "rightInvariant"] {
        let mut f = busy_filter_with(lin);
        let json = f.export_state();
        let mut g = WasmEkfSlam::import_state(&json).map_err(message).unwrap();
        assert_eq!(get(&g.config(), "linearization").as_string().as_deref(), Some(lin));
        assert_eq!(g.export_state(), json, "{lin}");
        for h in [&mut f, &mut g] {
            h.predict(0.3, -0.1, 0.1).unwrap();
            observe(h, r#"[{"r":1.6,"phi":0.1,"id":3},{"r":2.0,"phi":-0.3}]"#).unwrap();
        }
        assert_eq!(g.export_state(), f.export_state(), "{lin}: the copies diverged");
    }
    // The three really are different filters on the same inputs.
    let h: Vec<String> =
        ["standard", "firstEstimates", "rightInvariant"].iter().map(|l| busy_filter_with(l).state_hash()).collect();
    assert!(h[0] != h[1] && h[1] != h[2] && h[0] != h[2], "{h:?}");
}
