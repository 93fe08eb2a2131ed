//! The UTIAS MRCLAM real-data run: loader, noise identification, replay and scoring,
//! and the compact export the browser replays.
//!
//! Nothing here reads files: the loader parses text, so the wasm build can use every
//! part of it. `examples/utias.rs` reads the CSV files and writes the report.

pub mod compact;
pub mod data;
pub mod diagnose;
pub mod fit;
pub mod mode;
pub mod player;
pub mod replay;
pub mod score;
pub mod setup;
pub mod timeline;

pub use compact::{read_compact, write_compact};
pub use data::{Dataset, Files, Legend, Subject, UtiasError};
pub use fit::{fit_noise, FitSplit, NoiseFit, RangeBearing};
pub use mode::Mode;
pub use player::{LandmarkSnapshot, Snapshot, UtiasReplay};
pub use replay::{Confirmation, ReplayConfig, Replayer};
pub use score::{Owner, Summary};
pub use setup::{
    confirmation_candidates, replay_config, replay_summary, select_choices, select_confirmation, select_outlier_gate,
    select_promote_after, Candidate, Choices, Selected, Sweep, OUTLIER_GATE_CANDIDATES, PROMOTE_AFTER_CANDIDATES,
};
pub use timeline::Timeline;
