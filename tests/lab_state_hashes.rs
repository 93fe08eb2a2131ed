//! The lab state hashes: fixed-seed lab runs hashed with `labs::state_hash` (FNV-1a over
//! the bits of μ and packed Σ), natively. The hashes live in ONE place,
//! `tests/fixtures/lab_state_hashes.txt`; this test checks them here, `tests/wasm_parity.rs`
//! (wasm-bindgen-test) and `tests/node/labs.test.mjs` (the built package) check the same
//! file, so a number that differs in wasm by one bit fails there.
//!
//! The fixture is committed and never written by a plain test run: a missing or different
//! file fails. After a deliberate change of the world, the simulator or the filter, rewrite
//! it with
//!
//! ```sh
//! EKF_SLAM_UPDATE_FIXTURES=1 cargo test --release --test lab_state_hashes
//! ```
//!
//! and commit it with the change that moved the hashes.

use ekf_slam::filter::Association;
use ekf_slam::labs::{self, LoopConfig, LoopLab, PoisonedConfig, PoisonedWeb};

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/lab_state_hashes.txt");

/// The runs: name, seed, frames. Kept in the fixture too, so the wasm side runs exactly these.
const RUNS: [(&str, u64, usize); 4] =
    [("loop", 7, 1000), ("loop_diagonal", 7, 1000), ("poisoned", 11, 600), ("poisoned_jcbb", 11, 600)];

fn hash(name: &str, seed: u64, frames: usize) -> u64 {
    match name {
        "loop" | "loop_diagonal" => {
            let config = LoopConfig { seed, diagonal_only: name == "loop_diagonal", ..LoopConfig::default() };
            let mut lab = LoopLab::new(config).unwrap();
            let snap = lab.step(frames);
            assert_eq!(snap.step, frames);
            assert_eq!(snap.rejected_frames, 0);
            assert_eq!(snap.landmark_count, lab.world().beacons().len(), "two laps see every beacon");
            labs::state_hash(lab.filter())
        }
        "poisoned" | "poisoned_jcbb" => {
            let association = if name == "poisoned_jcbb" { Association::Jcbb } else { Association::Individual };
            let mut lab = PoisonedWeb::new(PoisonedConfig { seed, association, ..PoisonedConfig::default() }).unwrap();
            let snap = lab.step(frames);
            assert!(snap.births > 0 && snap.matches > 0, "the run should exercise association");
            labs::state_hash(lab.filter())
        }
        _ => unreachable!(),
    }
}

fn render() -> String {
    let mut out = String::from(
        "# Fixed-seed lab runs, hashed with labs::state_hash (FNV-1a over the bits of mu and packed Sigma).\n\
         # Written by tests/lab_state_hashes.rs under EKF_SLAM_UPDATE_FIXTURES=1; checked there, in wasm\n\
         # (tests/wasm_parity.rs) and in the built package (tests/node/labs.test.mjs).\n\
         # Format: name seed frames hash (16 hex digits).\n",
    );
    for (name, seed, frames) in RUNS {
        out += &format!("{name} {seed} {frames} {:016x}\n", hash(name, seed, frames));
    }
    out
}

#[test]
fn lab_state_hashes_match_the_fixture() {
    let fresh = render();
    if std::env::var("EKF_SLAM_UPDATE_FIXTURES").is_ok_and(|v| v == "1") {
        std::fs::write(FIXTURE, &fresh).unwrap_or_else(|e| panic!("cannot write {FIXTURE}: {e}"));
        eprintln!("wrote {FIXTURE}");
        return;
    }
    let recorded = std::fs::read_to_string(FIXTURE).unwrap_or_else(|e| {
        panic!(
            "{FIXTURE} cannot be read ({e}): it is committed with the repository (restore it with \
             `git checkout -- tests/fixtures/lab_state_hashes.txt`); to record new hashes on purpose, \
             run with EKF_SLAM_UPDATE_FIXTURES=1"
        )
    });
    assert_eq!(
        recorded, fresh,
        "native lab hashes differ from {FIXTURE}; if the change is intended, rerun with EKF_SLAM_UPDATE_FIXTURES=1 \
         and commit the fixture"
    );
}

#[test]
fn the_hash_sees_a_single_bit() {
    // The parity check is only as good as the hash: one ulp anywhere in μ must change it.
    let mut lab = LoopLab::new(LoopConfig { seed: 7, ..LoopConfig::default() }).unwrap();
    lab.step(50);
    let f = lab.filter();
    let h = labs::state_hash(f);
    let mut state = f.export_state();
    let last = state.mean.len() - 1;
    state.mean[last] = f64::from_bits(state.mean[last].to_bits() ^ 1);
    let g = ekf_slam::EkfSlam::from_state(state).unwrap();
    assert_ne!(labs::state_hash(&g), h);
}

#[test]
fn another_seed_gives_another_hash() {
    // The fixture's runs are not a constant the hash would give anyway.
    let hash_of = |seed| {
        let mut lab = LoopLab::new(LoopConfig { seed, ..LoopConfig::default() }).unwrap();
        lab.step(1000);
        labs::state_hash(lab.filter())
    };
    assert_ne!(hash_of(7), hash_of(8));
}
