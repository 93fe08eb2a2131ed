//! The compact export the browser replays: the run as the filter consumes it
//! ([`Timeline`], ground truth decimated) plus the identified replay configuration, as
//! one JSON object of flat number arrays.
//!
//! Everything the filter reads is written exactly: times as integer milliseconds since
//! `t0` (the recording's grid), every other number in Rust's shortest round-trip form.
//! So a replay of the export feeds the filter bit-identical inputs to a replay of the
//! CSV files; only the decimated, 0.1 mm-rounded ground truth (used for display and
//! scoring) differs.
//!
//! ```text
//! { "format": "ekf-slam/utias-compact/1", "t0": …, "end_ms": …,
//!   "initial_pose": [x, y, θ], "config": { … },
//!   "barcodes": [subject, barcode, …], "landmarks": [subject, x, y, …],
//!   "truth": [t_ms, x, y, θ, …], "commands": [t_ms, v, ω, …],
//!   "frames": [t_ms, n, barcode₁, r₁, φ₁, …, barcodeₙ, rₙ, φₙ, …] }
//! ```

use core::fmt::Write;

use nalgebra::{Matrix3, Vector3};

use super::data::{err, LandmarkTruth, Legend, Result, TruthPose};
use super::fit::SensorBias;
use super::json::Json;
use super::replay::ReplayConfig;
use super::timeline::{Command, Frame, Reading, Timeline};
use crate::filter::{AssociationConfig, Config, NoiseConfig, SensorConfig, UpdateMode};

pub const FORMAT: &str = "ekf-slam/utias-compact/1";
const FILE: &str = "compact export";

fn ms(t: f64) -> i64 {
    (t * 1000.0).round() as i64
}

fn push_list(out: &mut String, key: &str, values: impl Iterator<Item = String>) {
    let _ = write!(out, ",\n\"{key}\":[");
    for (i, v) in values.enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&v);
    }
    out.push(']');
}

/// Rounds to 0.1 mm / 0.1 mrad for display data, dropping trailing zeros.
fn short(v: f64) -> String {
    let r = (v * 1e4).round() / 1e4;
    if r == 0.0 {
        "0".into()
    } else {
        format!("{r}")
    }
}

/// Writes the export of a timeline (decimate its truth first, see
/// [`Timeline::from_dataset`]) and the replay configuration.
pub fn write_compact(tl: &Timeline, cfg: &ReplayConfig) -> String {
    let mut out = String::new();
    let _ = write!(out, "{{\"format\":\"{FORMAT}\",\n\"t0\":{},\n\"end_ms\":{}", tl.t0, ms(tl.end));
    let p = tl.initial_pose;
    let _ = write!(out, ",\n\"initial_pose\":[{},{},{}]", p[0], p[1], p[2]);
    out.push_str(",\n\"config\":");
    out.push_str(&config_json(cfg));
    push_list(&mut out, "barcodes", tl.legend.barcodes.iter().flat_map(|&(s, b)| [s.to_string(), b.to_string()]));
    push_list(
        &mut out,
        "landmarks",
        tl.legend.landmarks.iter().flat_map(|l| [l.subject.to_string(), format!("{}", l.x), format!("{}", l.y)]),
    );
    push_list(
        &mut out,
        "truth",
        tl.truth.iter().flat_map(|q| [ms(q.t).to_string(), short(q.x), short(q.y), short(q.theta)]),
    );
    push_list(
        &mut out,
        "commands",
        tl.commands.iter().flat_map(|c| [ms(c.t).to_string(), format!("{}", c.v), format!("{}", c.omega)]),
    );
    push_list(
        &mut out,
        "frames",
        tl.frames.iter().flat_map(|f| {
            let head = [ms(f.t).to_string(), f.readings.len().to_string()];
            let body: Vec<String> = f
                .readings
                .iter()
                .flat_map(|r| [r.barcode.to_string(), format!("{}", r.range), format!("{}", r.bearing)])
                .collect();
            head.into_iter().chain(body)
        }),
    );
    out.push_str("}\n");
    out
}

fn config_json(cfg: &ReplayConfig) -> String {
    let f = &cfg.filter;
    let (n, s, a) = (&f.noise, &f.sensor, &f.association);
    let c = &f.initial_covariance;
    let list = |v: &[f64]| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(",");
    let mut o = String::from("{");
    let mut field = |k: &str, v: String| {
        if o.len() > 1 {
            o.push(',');
        }
        let _ = write!(o, "\"{k}\":{v}");
    };
    for (k, v) in [
        ("along_track", n.along_track),
        ("cross_track", n.cross_track),
        ("heading_per_metre", n.heading_per_metre),
        ("heading_per_radian", n.heading_per_radian),
        ("sigma_r", n.sigma_r),
        ("sigma_phi", n.sigma_phi),
        ("max_range", s.max_range),
        ("field_of_view", s.field_of_view),
        ("gate_probability", a.gate_probability),
        ("new_probability", a.new_probability),
        ("existence_initial", a.existence_initial),
        ("existence_hit", a.existence_hit),
        ("existence_miss", a.existence_miss),
        ("existence_max", a.existence_max),
        ("existence_floor", a.existence_floor),
        ("view_margin_range", a.view_margin_range),
        ("view_margin_angle", a.view_margin_angle),
        ("max_dt", f.max_dt),
        ("step", cfg.step),
        ("velocity_scale", cfg.velocity_scale),
        ("omega_scale", cfg.omega_scale),
        ("command_delay", cfg.command_delay),
        ("time_offset", cfg.time_offset),
        ("known_outlier_nis", cfg.known_outlier_nis),
    ] {
        field(k, format!("{v}"));
    }
    field("promote_after", a.promote_after.to_string());
    field("candidate_window", a.candidate_window.to_string());
    field("use_log_det", a.use_log_det.to_string());
    field("provisional", a.provisional.to_string());
    field("max_landmarks", f.max_landmarks.to_string());
    field("joint_update", (f.update_mode == UpdateMode::Joint).to_string());
    field("initial_covariance", format!("[{}]", list(c.as_slice())));
    field("range_bias", format!("[{}]", list(&cfg.bias.range)));
    field("bearing_bias", format!("[{}]", list(&cfg.bias.bearing)));
    o.push('}');
    o
}

fn numbers(root: &Json, key: &str) -> Result<Vec<f64>> {
    let Some(a) = root.get(key).and_then(Json::as_array) else {
        return err(FILE, 0, format!("`{key}` is missing or not an array"));
    };
    a.iter()
        .map(|v| v.as_f64().ok_or(()))
        .collect::<core::result::Result<Vec<f64>, ()>>()
        .or_else(|_| err(FILE, 0, format!("`{key}` must hold only numbers")))
}

fn number(obj: &Json, key: &str) -> Result<f64> {
    match obj.get(key).and_then(Json::as_f64) {
        Some(v) => Ok(v),
        None => err(FILE, 0, format!("`{key}` is missing or not a number")),
    }
}

fn boolean(obj: &Json, key: &str) -> Result<bool> {
    match obj.get(key) {
        Some(Json::Bool(b)) => Ok(*b),
        _ => err(FILE, 0, format!("`{key}` is missing or not a boolean")),
    }
}

fn id(v: f64, what: &str) -> Result<u32> {
    if v >= 0.0 && v <= u32::MAX as f64 && v.fract() == 0.0 {
        Ok(v as u32)
    } else {
        err(FILE, 0, format!("{what} `{v}` is not a non-negative integer"))
    }
}

fn chunks(v: &[f64], k: usize, key: &str) -> Result<Vec<Vec<f64>>> {
    if v.len() % k != 0 {
        return err(FILE, 0, format!("`{key}` must hold groups of {k} numbers, got {}", v.len()));
    }
    Ok(v.chunks(k).map(<[f64]>::to_vec).collect())
}

fn sorted(times: impl Iterator<Item = f64>, key: &str) -> Result<()> {
    let mut last = f64::NEG_INFINITY;
    for t in times {
        if t < last {
            return err(FILE, 0, format!("`{key}` is not in time order"));
        }
        last = t;
    }
    Ok(())
}

/// Reads an export back: the timeline and the replay configuration. Every field is
/// checked (types, group sizes, integer ids, time order, positive ranges, known
/// barcodes, a valid filter configuration).
pub fn read_compact(text: &str) -> Result<(Timeline, ReplayConfig)> {
    let root = Json::parse(text)?;
    if root.get("format").and_then(Json::as_str) != Some(FORMAT) {
        return err(FILE, 0, format!("not a `{FORMAT}` export"));
    }
    let t0 = number(&root, "t0")?;
    let end = number(&root, "end_ms")? / 1000.0;
    let p = numbers(&root, "initial_pose")?;
    if p.len() != 3 {
        return err(FILE, 0, "`initial_pose` must hold 3 numbers");
    }
    let Some(c) = root.get("config") else { return err(FILE, 0, "`config` is missing") };
    let cfg = read_config(c)?;

    let mut legend = Legend::default();
    for g in chunks(&numbers(&root, "barcodes")?, 2, "barcodes")? {
        legend.barcodes.push((id(g[0], "subject")?, id(g[1], "barcode")?));
    }
    for g in chunks(&numbers(&root, "landmarks")?, 3, "landmarks")? {
        legend.landmarks.push(LandmarkTruth { subject: id(g[0], "subject")?, x: g[1], y: g[2] });
    }
    legend.validate()?;
    let truth: Vec<TruthPose> = chunks(&numbers(&root, "truth")?, 4, "truth")?
        .into_iter()
        .map(|g| TruthPose { t: g[0] / 1000.0, x: g[1], y: g[2], theta: g[3] })
        .collect();
    sorted(truth.iter().map(|q| q.t), "truth")?;
    let commands: Vec<Command> = chunks(&numbers(&root, "commands")?, 3, "commands")?
        .into_iter()
        .map(|g| Command { t: g[0] / 1000.0, v: g[1], omega: g[2] })
        .collect();
    sorted(commands.iter().map(|c| c.t), "commands")?;
    let raw = numbers(&root, "frames")?;
    let mut frames = Vec::new();
    let mut i = 0;
    while i < raw.len() {
        if i + 2 > raw.len() {
            return err(FILE, 0, "`frames` ends inside a frame header");
        }
        let t = raw[i] / 1000.0;
        let n = id(raw[i + 1], "reading count")? as usize;
        let body = i + 2;
        if raw.len() - body < 3 * n {
            return err(FILE, 0, "`frames` ends inside a frame");
        }
        let mut readings = Vec::with_capacity(n);
        for g in raw[body..body + 3 * n].chunks(3) {
            let barcode = id(g[0], "barcode")?;
            if legend.subject_of(barcode).is_none() {
                return err(FILE, 0, format!("barcode {barcode} is not in `barcodes`"));
            }
            if g[1].is_nan() || g[1] <= 0.0 {
                return err(FILE, 0, format!("a range must be positive, got {}", g[1]));
            }
            readings.push(Reading { barcode, range: g[1], bearing: g[2] });
        }
        frames.push(Frame { t, readings });
        i = body + 3 * n;
    }
    sorted(frames.iter().map(|f| f.t), "frames")?;
    let tl = Timeline { t0, initial_pose: Vector3::new(p[0], p[1], p[2]), commands, frames, truth, legend, end };
    Ok((tl, cfg))
}

fn read_config(c: &Json) -> Result<ReplayConfig> {
    let noise = NoiseConfig {
        along_track: number(c, "along_track")?,
        cross_track: number(c, "cross_track")?,
        heading_per_metre: number(c, "heading_per_metre")?,
        heading_per_radian: number(c, "heading_per_radian")?,
        sigma_r: number(c, "sigma_r")?,
        sigma_phi: number(c, "sigma_phi")?,
    };
    let sensor = SensorConfig { max_range: number(c, "max_range")?, field_of_view: number(c, "field_of_view")? };
    let association = AssociationConfig {
        gate_probability: number(c, "gate_probability")?,
        new_probability: number(c, "new_probability")?,
        use_log_det: boolean(c, "use_log_det")?,
        provisional: boolean(c, "provisional")?,
        promote_after: id(number(c, "promote_after")?, "promote_after")?,
        candidate_window: id(number(c, "candidate_window")?, "candidate_window")?,
        existence_initial: number(c, "existence_initial")?,
        existence_hit: number(c, "existence_hit")?,
        existence_miss: number(c, "existence_miss")?,
        existence_max: number(c, "existence_max")?,
        existence_floor: number(c, "existence_floor")?,
        view_margin_range: number(c, "view_margin_range")?,
        view_margin_angle: number(c, "view_margin_angle")?,
    };
    let cov = numbers(c, "initial_covariance")?;
    let rb = numbers(c, "range_bias")?;
    let bb = numbers(c, "bearing_bias")?;
    if cov.len() != 9 || rb.len() != 4 || bb.len() != 3 {
        return err(FILE, 0, "`initial_covariance`, `range_bias`, `bearing_bias` must hold 9, 4 and 3 numbers");
    }
    let filter = Config {
        noise,
        sensor,
        association,
        initial_covariance: Matrix3::from_column_slice(&cov),
        max_landmarks: id(number(c, "max_landmarks")?, "max_landmarks")? as usize,
        max_dt: number(c, "max_dt")?,
        update_mode: if boolean(c, "joint_update")? { UpdateMode::Joint } else { UpdateMode::Sequential },
        ..Config::default()
    };
    filter.validate().map_err(|e| super::data::UtiasError { file: FILE, line: 0, reason: e.to_string() })?;
    Ok(ReplayConfig {
        filter,
        step: number(c, "step")?,
        velocity_scale: number(c, "velocity_scale")?,
        omega_scale: number(c, "omega_scale")?,
        command_delay: number(c, "command_delay")?,
        time_offset: number(c, "time_offset")?,
        bias: SensorBias { range: [rb[0], rb[1], rb[2], rb[3]], bearing: [bb[0], bb[1], bb[2]] },
        known_outlier_nis: number(c, "known_outlier_nis")?,
    })
}
