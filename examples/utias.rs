//! The UTIAS MRCLAM real-data report.
//!
//! ```sh
//! cargo run --release --example utias -- ../shared/data/utias-mrclam          # table
//! cargo run --release --example utias -- ../shared/data/utias-mrclam --json   # JSON
//! ```
//!
//! Identifies the noise on the first 40 % of the run, replays the whole run with known
//! and with unknown correspondences, and (unless `--no-write`) writes `docs/utias.svg`,
//! the results block of `docs/utias.md` and the browser's compact export
//! `web/public/data/utias-compact.json`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use ekf_slam::filter::consistency::mean_chi2_band;
use ekf_slam::utias::diagnose::{landmark_lives, LandmarkLife};
use ekf_slam::utias::fit::{detection_rates, NoiseFit};
use ekf_slam::utias::*;

struct Run {
    summary: Summary,
    /// (truth, estimate) positions every half second.
    track: Vec<([f64; 2], [f64; 2], [f64; 2])>,
    /// (id, x, y, identity is a robot) at the end.
    landmarks: Vec<(u32, f64, f64, bool)>,
}

fn replay(tl: &Timeline, mode: Mode, cfg: &ReplayConfig) -> Result<Run, UtiasError> {
    replay_with(tl, mode, cfg, None)
}

fn replay_with(tl: &Timeline, mode: Mode, cfg: &ReplayConfig, c: Option<Confirmation>) -> Result<Run, UtiasError> {
    let mut r = Replayer::new(tl, mode, cfg)?;
    if let Some(c) = c {
        r = r.with_confirmation(c)?;
    }
    let mut track = Vec::new();
    let mut next = 0.0;
    while r.advance(tl)?.is_some() {
        if r.time() >= next {
            if let Some(g) = tl.truth_at(r.time()) {
                let p = r.filter().pose();
                let d = r.dead_reckoning();
                track.push(([g[0], g[1]], [p[0], p[1]], [d[0], d[1]]));
            }
            next += 0.5;
        }
    }
    let f = r.filter();
    let landmarks = f
        .landmark_ids()
        .iter()
        .enumerate()
        .map(|(j, &id)| {
            let m = f.landmark_mean(j).expect("slot from landmark_ids");
            (id, m[0], m[1], matches!(r.identity(id), Some(Subject::Robot(_))))
        })
        .collect();
    Ok(Run { summary: r.summary(tl), track, landmarks })
}

fn load(dir: &Path) -> Result<Dataset, String> {
    let texts: Vec<String> = Files::NAMES
        .iter()
        .map(|n| std::fs::read_to_string(dir.join(n)).map_err(|e| format!("{}: {e}", dir.join(n).display())))
        .collect::<Result<_, _>>()?;
    Dataset::parse(Files {
        odometry: &texts[0],
        measurement: &texts[1],
        groundtruth: &texts[2],
        landmark_groundtruth: &texts[3],
        barcodes: &texts[4],
    })
    .map_err(|e| e.to_string())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("utias: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let write = !args.iter().any(|a| a == "--no-write");
    let dir = PathBuf::from(
        args.iter().find(|a| !a.starts_with("--")).cloned().unwrap_or_else(|| "../shared/data/utias-mrclam".into()),
    );
    let start = Instant::now();
    let data = load(&dir)?;
    let tl = Timeline::from_dataset(&data, 0.0).map_err(|e| e.to_string())?;
    let fit = fit_noise(&tl, FitSplit::default());
    let selected = select_choices(&tl, &fit).map_err(|e| e.to_string())?;
    let choices = selected.choices;
    let cfg = replay_config(&fit, &choices);
    let known = replay(&tl, Mode::Known, &cfg).map_err(|e| e.to_string())?;
    let unknown = replay_with(&tl, Mode::Unknown, &cfg, selected.confirmation).map_err(|e| e.to_string())?;
    let runtime = start.elapsed().as_secs_f64();
    // Diagnostics and ablations, not results: what the robots cost the unknown mode,
    // and what two identified corrections buy the known mode.
    let no_robots = replay(&tl.without_robots(), Mode::Unknown, &cfg).map_err(|e| e.to_string())?.summary;
    let no_bias = replay(&tl, Mode::Known, &replay_config(&fit, &Choices { correct_bias: false, ..choices }))
        .map_err(|e| e.to_string())?
        .summary;
    let no_inflation =
        replay(&tl, Mode::Known, &replay_config(&fit, &Choices { inflate_for_correlation: false, ..choices }))
            .map_err(|e| e.to_string())?
            .summary;

    let report_json = to_json(&known.summary, &unknown.summary, &fit, &cfg, runtime);
    let table = results_table(&known.summary, &unknown.summary);
    let mut extra = diagnostics_table(&no_robots, &no_bias, &no_inflation);
    extra.push('\n');
    extra.push_str(&gate_table(&tl, &fit, &choices, &selected.gate_sweep)?);
    extra.push('\n');
    extra.push_str(&promote_table(&tl, &fit, &choices, &selected.promote_sweep)?);
    extra.push('\n');
    extra.push_str(&confirm_table(&tl, &cfg, &selected)?);
    extra.push('\n');
    extra.push_str(&miss_table(&tl, &fit, &choices)?);
    let lives = landmark_lives(&tl, &cfg, selected.confirmation).map_err(|e| e.to_string())?;
    let diagnosis = format!(
        "Robot-born landmarks alive at the end of the whole run (unknown correspondences; scored with the barcodes \
         and the true pose, which the filter never sees):\n\n{}\nEvery landmark alive at the end, for comparison:\n\n{}",
        lives_table(&lives),
        alive_table(&lives)
    );
    if json {
        println!("{report_json}");
    } else {
        println!("{}", identified_table(&fit, &cfg));
        println!("{table}");
        println!("{extra}");
        println!("{diagnosis}");
        println!("runtime {runtime:.2} s (parse, identification, both replays)");
    }
    if write {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        std::fs::create_dir_all(root.join("docs")).map_err(|e| e.to_string())?;
        std::fs::write(root.join("docs/utias.svg"), svg(&tl, &known, &unknown)).map_err(|e| e.to_string())?;
        let export_tl = Timeline::from_dataset(&data, 0.1).map_err(|e| e.to_string())?;
        let export = write_compact(&export_tl, &cfg);
        let out = root.join("web/public/data/utias-compact.json");
        std::fs::create_dir_all(out.parent().expect("has a parent")).map_err(|e| e.to_string())?;
        std::fs::write(&out, &export).map_err(|e| e.to_string())?;
        let doc = root.join("docs/utias.md");
        if let Ok(text) = std::fs::read_to_string(&doc) {
            let block = format!(
                "{}\n{}\n{}\nRuntime: {runtime:.2} s (parse, identification and both replays, release build). \
                 Compact export: {} bytes.\n\n```json\n{report_json}\n```\n\n\
                 Diagnostics and ablations (not results; same identification):\n\n{}\n{}",
                identified_table(&fit, &cfg),
                detection_table(&tl, &fit),
                table,
                export.len(),
                extra,
                diagnosis
            );
            std::fs::write(&doc, replace_block(&text, "utias-results", &block)).map_err(|e| e.to_string())?;
        }
        if !json {
            println!("wrote docs/utias.svg, docs/utias.md (results block), {} ({} bytes)", out.display(), export.len());
        }
    }
    Ok(())
}

fn replace_block(text: &str, name: &str, body: &str) -> String {
    let (b, e) = (format!("<!-- BEGIN {name} -->"), format!("<!-- END {name} -->"));
    match (text.find(&b), text.find(&e)) {
        (Some(i), Some(j)) if i < j => format!("{}{b}\n{body}{}", &text[..i], &text[j..]),
        _ => text.to_string(),
    }
}

fn f(v: f64, d: usize) -> String {
    if v.is_finite() {
        format!("{v:.d$}")
    } else {
        "n/a".into()
    }
}

fn identified_table(fit: &NoiseFit, cfg: &ReplayConfig) -> String {
    let o = &fit.odometry;
    let n = &cfg.filter.noise;
    let mut s = String::new();
    let _ = writeln!(s, "| identified on t < {:.1} s (first 40 %) | value |", fit.split_t);
    let _ = writeln!(s, "| --- | --- |");
    let rows: Vec<(String, String)> = vec![
        ("velocity scale k_v (driven / commanded)".into(), f(o.velocity_scale, 4)),
        ("turn-rate scale k_ω".into(), f(o.omega_scale, 4)),
        ("command delay (s)".into(), f(o.command_delay, 3)),
        (
            format!("odometry noise per step of ≤ {} s: along, cross (m/m)", cfg.step),
            format!("{}, {}", f(o.along_track, 4), f(o.cross_track, 6)),
        ),
        (
            "heading per metre (rad/m), per radian (rad/rad)".into(),
            format!("{}, {}", f(o.heading_per_metre, 4), f(o.heading_per_radian, 4)),
        ),
        (
            format!("{} s windows: mean NEES fit / held out, held-out inside 95 % band", fit.window_s),
            format!("{} / {}, {}", f(o.fit_mean_nees, 2), f(o.eval_mean_nees, 2), f(o.eval_inside_fraction, 3)),
        ),
        (
            "raw commands: along-track error per metre, heading error per radian".into(),
            format!("{}, {}", f(o.along_bias_per_metre, 4), f(o.heading_bias_per_radian, 4)),
        ),
        ("camera clock offset (s)".into(), f(fit.time_offset, 3)),
        (
            "range bias c₀ + c₁φ + c₂φ² + c₃r".into(),
            format!(
                "{} {:+.4}φ {:+.4}φ² {:+.4}r",
                f(fit.bias.range[0], 4),
                fit.bias.range[1],
                fit.bias.range[2],
                fit.bias.range[3]
            ),
        ),
        (
            "bearing bias d₀ + d₁φ + d₂φ²".into(),
            format!("{} {:+.4}φ {:+.4}φ²", f(fit.bias.bearing[0], 4), fit.bias.bearing[1], fit.bias.bearing[2]),
        ),
        (
            "range residual: raw std / corrected std / corrected robust σ (held out)".into(),
            format!(
                "{} / {} / {} ({})",
                f(fit.raw_range.std, 4),
                f(fit.range.std, 4),
                f(fit.range.robust_std, 4),
                f(fit.range_eval.robust_std, 4)
            ),
        ),
        (
            "bearing residual: raw std / corrected std / corrected robust σ (held out)".into(),
            format!(
                "{} / {} / {} ({})",
                f(fit.raw_bearing.std, 4),
                f(fit.bearing.std, 4),
                f(fit.bearing.robust_std, 4),
                f(fit.bearing_eval.robust_std, 4)
            ),
        ),
        (
            "fraction of residuals beyond 4 robust σ, range / bearing (fit part)".into(),
            format!("{} / {}", f(fit.range.outlier_fraction, 4), f(fit.bearing.outlier_fraction, 4)),
        ),
        (
            "lag-one correlation of successive residuals (range, bearing)".into(),
            format!("{}, {}", f(fit.correlation.0, 3), f(fit.correlation.1, 3)),
        ),
        (
            "filter σ_r (m), σ_φ (rad) = robust σ × √((1+ρ)/(1−ρ))".into(),
            format!("{}, {}", f(n.sigma_r, 4), f(n.sigma_phi, 4)),
        ),
        (
            "camera extents: max range (m), max abs bearing (rad)".into(),
            format!("{}, {}", f(fit.max_range, 3), f(fit.max_abs_bearing, 3)),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(s, "| {k} | {v} |");
    }
    s
}

fn detection_table(tl: &Timeline, fit: &NoiseFit) -> String {
    let rates = detection_rates(tl, fit.max_abs_bearing, 1.0, 8.0);
    let mut s = String::from("| true range (m) |");
    for r in &rates {
        let _ = write!(s, " {:.0}–{:.0} |", r.0, r.0 + 1.0);
    }
    s.push_str("\n| --- |");
    s.push_str(&" --- |".repeat(rates.len()));
    s.push_str("\n| detection rate in the field of view |");
    for r in &rates {
        let _ = write!(s, " {} |", if r.1 > 0 { f(r.2 as f64 / r.1 as f64, 2) } else { "–".into() });
    }
    s.push('\n');
    s
}

fn results_table(k: &Summary, u: &Summary) -> String {
    let band = mean_chi2_band(1, 3, 0.95);
    let mut s = String::new();
    let _ = writeln!(s, "| metric | known correspondences | unknown correspondences | target |");
    let _ = writeln!(s, "| --- | --- | --- | --- |");
    let row = |s: &mut String, name: &str, a: String, b: String, t: &str| {
        let _ = writeln!(s, "| {name} | {a} | {b} | {t} |");
    };
    row(&mut s, "pose RMSE (m)", f(k.pose_rmse_m, 3), f(u.pose_rmse_m, 3), "known ≤ 0.25 and ≤ DR/10");
    row(&mut s, "dead-reckoning RMSE (m)", f(k.dead_reckoning_rmse_m, 3), f(u.dead_reckoning_rmse_m, 3), "");
    row(&mut s, "landmark RMSE (m)", f(k.landmark_rmse_m, 3), f(u.landmark_rmse_m, 3), "known ≤ 0.25");
    row(
        &mut s,
        "true landmarks mapped / landmarks in the filter",
        format!("{} / {}", k.landmarks_mapped, k.landmarks_in_filter),
        format!("{} / {}", u.landmarks_mapped, u.landmarks_in_filter),
        "15",
    );
    row(&mut s, "mean pose NEES", f(k.mean_nees, 2), f(u.mean_nees, 2), "3");
    row(
        &mut s,
        &format!("NEES inside [{:.3}, {:.3}]", band.0, band.1),
        f(k.nees_inside_fraction, 3),
        f(u.nees_inside_fraction, 3),
        "0.95",
    );
    row(&mut s, "final position error (m)", f(k.final_position_error_m, 3), f(u.final_position_error_m, 3), "");
    row(&mut s, "precision", "–".into(), f(u.precision, 4), "≥ 0.98");
    row(&mut s, "strict precision (robot matches wrong)", "–".into(), f(u.strict_precision, 4), "");
    row(&mut s, "recall", f(k.recall, 4), f(u.recall, 4), "≥ 0.9");
    row(
        &mut s,
        "robot landmarks born / surviving",
        "–".into(),
        format!("{} / {}", u.robot_landmarks_born, u.robot_landmarks_surviving),
        "surviving 0",
    );
    row(&mut s, "duplicates alive at the end", k.duplicates.to_string(), u.duplicates.to_string(), "0");
    row(
        &mut s,
        "matches / born / retired / rejected",
        format!("{} / {} / {} / {}", k.matches, k.born, k.retired, k.rejected),
        format!("{} / {} / {} / {}", u.matches, u.born, u.retired, u.rejected),
        "",
    );
    row(
        &mut s,
        "readings: landmark / robot / outliers dropped",
        format!("{} / {} / {}", k.landmark_readings, k.robot_readings, k.outliers_dropped),
        format!("{} / {} / –", u.landmark_readings, u.robot_readings),
        "",
    );
    row(
        &mut s,
        "instants scored / frames",
        format!("{} / {}", k.instants, k.frames),
        format!("{} / {}", u.instants, u.frames),
        "",
    );
    s
}

/// The outlier-gate sweep: on the fit part (where it is chosen) and, for the record, on
/// the whole run.
fn gate_table(tl: &Timeline, fit: &NoiseFit, choices: &Choices, sweep: &[(f64, Summary)]) -> Result<String, String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| known-correspondence outlier gate χ²₂(p), p | fit part: pose RMSE / landmark RMSE / NEES | whole run: pose RMSE / landmark RMSE / NEES |"
    );
    let _ = writeln!(s, "| --- | --- | --- |");
    for (p, part) in sweep {
        let cfg = replay_config(fit, &Choices { known_outlier_probability: *p, ..*choices });
        let whole = replay(tl, Mode::Known, &cfg).map_err(|e| e.to_string())?.summary;
        let mark = if *p == choices.known_outlier_probability { " (chosen)" } else { "" };
        let _ = writeln!(
            s,
            "| {p}{mark} | {} / {} / {} | {} / {} / {} |",
            f(part.pose_rmse_m, 3),
            f(part.landmark_rmse_m, 3),
            f(part.mean_nees, 2),
            f(whole.pose_rmse_m, 3),
            f(whole.landmark_rmse_m, 3),
            f(whole.mean_nees, 2)
        );
    }
    Ok(s)
}

/// The `promote_after` sweep, unknown correspondences: fit part and whole run.
fn promote_table(tl: &Timeline, fit: &NoiseFit, choices: &Choices, sweep: &[(u32, Summary)]) -> Result<String, String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| unknown correspondences, promote_after | fit part: pose RMSE / landmark RMSE / precision / recall | whole run: pose RMSE / landmark RMSE / precision / recall / robot landmarks surviving |"
    );
    let _ = writeln!(s, "| --- | --- | --- |");
    for (k, part) in sweep {
        let cfg = replay_config(fit, &Choices { promote_after: *k, ..*choices });
        let w = replay(tl, Mode::Unknown, &cfg).map_err(|e| e.to_string())?.summary;
        let mark = if *k == choices.promote_after { " (chosen)" } else { "" };
        let _ = writeln!(
            s,
            "| {k}{mark} | {} / {} / {} / {} | {} / {} / {} / {} / {} |",
            f(part.pose_rmse_m, 3),
            f(part.landmark_rmse_m, 3),
            f(part.precision, 4),
            f(part.recall, 4),
            f(w.pose_rmse_m, 3),
            f(w.landmark_rmse_m, 3),
            f(w.precision, 4),
            f(w.recall, 4),
            w.robot_landmarks_surviving
        );
    }
    Ok(s)
}

fn diagnostics_table(no_robots: &Summary, no_bias: &Summary, no_inflation: &Summary) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| run | pose RMSE (m) | landmark RMSE (m) | mean NEES | precision | recall | mapped / in filter |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- |");
    for (name, r) in [
        ("unknown correspondences, robot readings removed (uses the barcodes)", no_robots),
        ("known correspondences, camera bias and clock offset not corrected", no_bias),
        ("known correspondences, σ not inflated for correlated readings", no_inflation),
    ] {
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} / {} |",
            f(r.pose_rmse_m, 3),
            f(r.landmark_rmse_m, 3),
            f(r.mean_nees, 2),
            f(r.precision, 4),
            f(r.recall, 4),
            r.landmarks_mapped,
            r.landmarks_in_filter
        );
    }
    s
}

/// The robot-born landmarks alive at the end: their lives.
fn lives_table(lives: &[LandmarkLife]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| id | robot | born (s) | matches / frames seen | span (frames) | last seen (s) | readings' true spread (m) | viewpoints spread (rad) | frames after: observed / expected in view (each −Δ⁻) | after: place truly in view / robot still read there | after: robot read elsewhere (frames) | existence at last sighting / min after / end |"
    );
    let _ = writeln!(s, "|{}", " --- |".repeat(12));
    for l in lives.iter().filter(|l| l.retired_t.is_none()) {
        let Some(Subject::Robot(robot)) = l.identity else { continue };
        let _ = writeln!(
            s,
            "| {} | {robot} | {} | {} / {} | {} | {} | {} | {} | {} / {} | {} / {} | {} | {} / {} / {} |",
            l.id,
            f(l.born_t, 1),
            l.matches,
            l.frames_seen,
            l.span_frames,
            f(l.last_seen_t, 1),
            f(l.spread_m, 2),
            f(l.viewpoint_spread_rad, 2),
            l.frames_after,
            l.misses_after,
            l.truly_in_view_after,
            l.still_there_after,
            l.sightings_of_subject_elsewhere_after,
            f(l.existence_at_last_seen, 2),
            f(l.existence_min_after, 2),
            f(l.existence_end, 2),
        );
    }
    s
}

/// Every landmark alive at the end: what the filter knows of each.
fn alive_table(lives: &[LandmarkLife]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| id | identity | born (s) | matches | span (frames) | last seen (s) | viewpoints spread (rad) | expected in view since last seen (frames) | existence at the end |"
    );
    let _ = writeln!(s, "|{}", " --- |".repeat(9));
    for l in lives.iter().filter(|l| l.retired_t.is_none()) {
        let who = match l.identity {
            Some(Subject::Robot(r)) => format!("robot {r}"),
            Some(Subject::Landmark(m)) => format!("landmark {m}"),
            None => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {who} | {} | {} | {} | {} | {} | {} | {} |",
            l.id,
            f(l.born_t, 1),
            l.matches,
            l.span_frames,
            f(l.last_seen_t, 1),
            f(l.viewpoint_spread_rad, 2),
            l.misses_after,
            f(l.existence_end, 2),
        );
    }
    s
}

/// Δ⁻, the existence miss decrement (a choice, not fitted): what a faster retirement
/// costs, fit part and whole run.
fn miss_table(tl: &Timeline, fit: &NoiseFit, choices: &Choices) -> Result<String, String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| unknown correspondences, existence Δ⁻ | fit part: pose RMSE / precision / recall / robot landmarks surviving | whole run: pose RMSE / landmark RMSE / precision / recall / robot landmarks surviving |"
    );
    let _ = writeln!(s, "| --- | --- | --- |");
    for miss in [0.1, 0.2, 0.3, 0.4, 0.5] {
        let cfg = replay_config(fit, &Choices { existence_miss: miss, ..*choices });
        let p = replay_summary(&tl.truncated(fit.split_t), Mode::Unknown, &cfg, None).map_err(|e| e.to_string())?;
        let w = replay_summary(tl, Mode::Unknown, &cfg, None).map_err(|e| e.to_string())?;
        let mark = if miss == choices.existence_miss { " (the choice)" } else { "" };
        let _ = writeln!(
            s,
            "| {miss}{mark} | {} / {} / {} / {} | {} / {} / {} / {} / {} |",
            f(p.pose_rmse_m, 3),
            f(p.precision, 4),
            f(p.recall, 4),
            p.robot_landmarks_surviving,
            f(w.pose_rmse_m, 3),
            f(w.landmark_rmse_m, 3),
            f(w.precision, 4),
            f(w.recall, 4),
            w.robot_landmarks_surviving
        );
    }
    Ok(s)
}

/// The confirmation-lifecycle sweep, unknown correspondences: fit part (where it is
/// chosen) and whole run.
fn confirm_table(tl: &Timeline, cfg: &ReplayConfig, sel: &Selected) -> Result<String, String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| unknown correspondences, confirmation: after / span / window (frames) | fit part: pose RMSE / precision / recall / robot landmarks surviving | whole run: pose RMSE / landmark RMSE / precision / recall / robot landmarks surviving |"
    );
    let _ = writeln!(s, "| --- | --- | --- |");
    let mut rows: Vec<(Option<Confirmation>, &Summary)> = vec![(None, &sel.confirm_base)];
    rows.extend(sel.confirm_sweep.iter().map(|(c, p)| (Some(*c), p)));
    for (c, part) in rows {
        let w = replay_summary(tl, Mode::Unknown, cfg, c).map_err(|e| e.to_string())?;
        let name =
            c.map_or("none".into(), |c| format!("{} / {} / {}", c.confirm_after, c.confirm_span, c.confirm_window));
        let mark = if c == sel.confirmation { " (chosen)" } else { "" };
        let _ = writeln!(
            s,
            "| {name}{mark} | {} / {} / {} / {} | {} / {} / {} / {} / {} |",
            f(part.pose_rmse_m, 3),
            f(part.precision, 4),
            f(part.recall, 4),
            part.robot_landmarks_surviving,
            f(w.pose_rmse_m, 3),
            f(w.landmark_rmse_m, 3),
            f(w.precision, 4),
            f(w.recall, 4),
            w.robot_landmarks_surviving
        );
    }
    Ok(s)
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "null".into()
    }
}

fn to_json(k: &Summary, u: &Summary, fit: &NoiseFit, cfg: &ReplayConfig, runtime: f64) -> String {
    let o = &fit.odometry;
    let n = &cfg.filter.noise;
    format!(
        "{{\"known\":{{\"pose_rmse_m\":{},\"dead_reckoning_rmse_m\":{},\"landmark_rmse_m\":{},\"mean_nees\":{},\"nees_inside_fraction\":{},\"landmarks_mapped\":{},\"outliers_dropped\":{}}},\n\
         \"unknown\":{{\"pose_rmse_m\":{},\"landmark_rmse_m\":{},\"precision\":{},\"strict_precision\":{},\"recall\":{},\"robot_landmarks_surviving\":{},\"robot_landmarks_born\":{},\"landmarks_mapped\":{},\"landmarks_in_filter\":{},\"duplicates\":{},\"mean_nees\":{}}},\n\
         \"identified\":{{\"velocity_scale\":{},\"omega_scale\":{},\"command_delay_s\":{},\"along_track\":{},\"cross_track\":{},\"heading_per_metre\":{},\"heading_per_radian\":{},\"step_s\":{},\"time_offset_s\":{},\"range_bias\":[{}],\"bearing_bias\":[{}],\"sigma_r\":{},\"sigma_phi\":{},\"max_range_m\":{},\"max_abs_bearing\":{}}},\n\
         \"runtime_s\":{}}}",
        num(k.pose_rmse_m), num(k.dead_reckoning_rmse_m), num(k.landmark_rmse_m), num(k.mean_nees), num(k.nees_inside_fraction), k.landmarks_mapped, k.outliers_dropped,
        num(u.pose_rmse_m), num(u.landmark_rmse_m), num(u.precision), num(u.strict_precision), num(u.recall), u.robot_landmarks_surviving, u.robot_landmarks_born, u.landmarks_mapped, u.landmarks_in_filter, u.duplicates, num(u.mean_nees),
        num(o.velocity_scale), num(o.omega_scale), num(o.command_delay), num(o.along_track), num(o.cross_track), num(o.heading_per_metre), num(o.heading_per_radian), num(cfg.step), num(fit.time_offset),
        fit.bias.range.iter().map(|v| num(*v)).collect::<Vec<_>>().join(","), fit.bias.bearing.iter().map(|v| num(*v)).collect::<Vec<_>>().join(","),
        num(n.sigma_r), num(n.sigma_phi), num(fit.max_range), num(fit.max_abs_bearing),
        (runtime * 1000.0).round() / 1000.0,
    )
}

fn svg(tl: &Timeline, known: &Run, unknown: &Run) -> String {
    // The view: the ground truth and the landmarks, plus a margin; dead reckoning is
    // clipped to it (it leaves the arena).
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let pts = tl.truth.iter().map(|q| [q.x, q.y]).chain(tl.legend.landmarks.iter().map(|l| [l.x, l.y]));
    for p in pts {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let m = 0.6;
    let (x0, y0, x1, y1) = (lo[0] - m, lo[1] - m, hi[0] + m, hi[1] + m);
    let scale = 90.0;
    let (w, h) = ((x1 - x0) * scale, (y1 - y0) * scale);
    let px = |x: f64| (x - x0) * scale;
    let py = |y: f64| (y1 - y) * scale;
    let path = |pts: &mut dyn Iterator<Item = [f64; 2]>| {
        let mut s = String::new();
        for (i, p) in pts.enumerate() {
            let _ = write!(s, "{}{:.1},{:.1}", if i == 0 { "M" } else { "L" }, px(p[0]), py(p[1]));
        }
        s
    };
    let legend_h = 120.0;
    // Wide enough for the legend's longest line.
    let page_w = w.max(820.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\" font-family=\"sans-serif\" font-size=\"13\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<defs><clipPath id=\"arena\"><rect width=\"{w:.0}\" height=\"{h:.0}\"/></clipPath></defs>\n<g clip-path=\"url(#arena)\">\n",
        page_w, h + legend_h, page_w, h + legend_h
    );
    let _ = writeln!(
        s,
        "<path d=\"{}\" fill=\"none\" stroke=\"#e08080\" stroke-width=\"1\" stroke-dasharray=\"4 3\"/>",
        path(&mut known.track.iter().map(|t| t.2))
    );
    let _ = writeln!(
        s,
        "<path d=\"{}\" fill=\"none\" stroke=\"#999\" stroke-width=\"2.5\"/>",
        path(&mut known.track.iter().map(|t| t.0))
    );
    let _ = writeln!(
        s,
        "<path d=\"{}\" fill=\"none\" stroke=\"#e69500\" stroke-width=\"1\" opacity=\"0.8\"/>",
        path(&mut unknown.track.iter().map(|t| t.1))
    );
    let _ = writeln!(
        s,
        "<path d=\"{}\" fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"1.2\"/>",
        path(&mut known.track.iter().map(|t| t.1))
    );
    for l in &tl.legend.landmarks {
        let (x, y) = (px(l.x), py(l.y));
        let _ = writeln!(s, "<path d=\"M{:.1},{:.1}l12,12m0,-12l-12,12\" stroke=\"black\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#333\">{}</text>", x - 6.0, y - 6.0, x + 9.0, y - 8.0, l.subject);
    }
    for &(_, x, y, robot) in &unknown.landmarks {
        let color = if robot { "#c00000" } else { "#e69500" };
        let _ = writeln!(s, "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"9\" height=\"9\" fill=\"none\" stroke=\"{color}\" stroke-width=\"2\"/>", px(x) - 4.5, py(y) - 4.5);
    }
    for &(_, x, y, _) in &known.landmarks {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"5\" fill=\"none\" stroke=\"#1f5fbf\" stroke-width=\"2\"/>",
            px(x),
            py(y)
        );
    }
    s.push_str("</g>\n");
    let (k, u) = (&known.summary, &unknown.summary);
    let items = [
        ("#999", format!("ground truth (motion capture), {:.0} s", tl.end)),
        (
            "#1f5fbf",
            format!(
                "known correspondences: pose RMSE {} m, landmarks (circles) RMSE {} m",
                f(k.pose_rmse_m, 3),
                f(k.landmark_rmse_m, 3)
            ),
        ),
        (
            "#e69500",
            format!(
                "unknown correspondences: pose RMSE {} m, landmarks (squares; red = a robot) RMSE {} m",
                f(u.pose_rmse_m, 3),
                f(u.landmark_rmse_m, 3)
            ),
        ),
        (
            "#e08080",
            format!(
                "dead reckoning on the identified odometry model: RMSE {} m (clipped)",
                f(k.dead_reckoning_rmse_m, 3)
            ),
        ),
        ("black", "true landmarks (crosses, subject numbers)".to_string()),
    ];
    for (i, (c, t)) in items.iter().enumerate() {
        let y = h + 20.0 + 20.0 * i as f64;
        let _ = writeln!(s, "<line x1=\"10\" y1=\"{:.0}\" x2=\"40\" y2=\"{:.0}\" stroke=\"{c}\" stroke-width=\"3\"/><text x=\"48\" y=\"{:.0}\">{t}</text>", y - 4.0, y - 4.0, y);
    }
    s.push_str("</svg>\n");
    s
}
