//! The chapter's figures, reproduced: `cargo run --release --example chapter_figures`
//! prints the table (figure, chapter's value, ours, target, pass/fail); `-- --json`
//! prints one JSON object with keys F1…F6 (and the table as `rows`), which
//! `scripts/readme-figures.py` turns into the README's figures section.
//!
//! The exit status is non-zero if any row fails.

use std::time::Instant;

use ekf_slam::labs::figures::{self, FigureSetup};
use ekf_slam::sim::WorldConfig;

fn main() {
    let json = std::env::args().skip(1).any(|a| a == "--json");
    let start = Instant::now();
    let mut clock = move || start.elapsed().as_secs_f64() * 1e3;
    let figs = match figures::compute(&WorldConfig::default(), &FigureSetup::default(), &mut clock) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("chapter_figures: {e}");
            std::process::exit(2);
        }
    };
    if json {
        println!("{}", figs.to_json());
    } else {
        let rows = figs.rows();
        let w = [
            4,
            rows.iter().map(|r| r.quantity.chars().count()).max().unwrap_or(0),
            rows.iter().map(|r| r.chapter.chars().count()).max().unwrap_or(0),
            rows.iter().map(|r| r.ours.chars().count()).max().unwrap_or(0),
            rows.iter().map(|r| r.target.chars().count()).max().unwrap_or(0),
        ];
        let pad = |s: &str, n: usize| format!("{s}{}", " ".repeat(n.saturating_sub(s.chars().count())));
        println!(
            "{} | {} | {} | {} | {} | result",
            pad("fig", w[0]),
            pad("quantity", w[1]),
            pad("chapter", w[2]),
            pad("ours", w[3]),
            pad("target", w[4])
        );
        for r in &rows {
            println!(
                "{} | {} | {} | {} | {} | {}",
                pad(r.figure, w[0]),
                pad(&r.quantity, w[1]),
                pad(&r.chapter, w[2]),
                pad(&r.ours, w[3]),
                pad(&r.target, w[4]),
                if r.pass { "pass" } else { "FAIL" }
            );
        }
        println!("computed in {:.1} s", start.elapsed().as_secs_f64());
    }
    if !figs.all_pass() {
        std::process::exit(1);
    }
}
