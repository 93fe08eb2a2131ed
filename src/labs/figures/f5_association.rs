//! F5, association (D5): the χ² gate fails both ways — a narrow gate breeds
//! duplicates, a wide one wrong associations — and the provisional list keeps clutter
//! out of the map (exercise 7), until so much clutter recurs that it stops helping.
//! The same gate sweep with joint compatibility (JCBB) beside it, and how often JCBB's
//! node cap bound. Computed by the exercises' own sweeps
//! ([`GateSweep`](crate::labs::GateSweep), [`ClutterSweep`](crate::labs::ClutterSweep)).

use serde::Serialize;

use super::table::{fixed, num, Measured, Row, Target};
use crate::filter::Association;
use crate::labs::association_sweeps::{ClutterSweepPlan, GateSweepPlan};
use crate::labs::chunked::{Chain, Stepper};
use crate::labs::{
    list_stops_helping_at, ClutterSweepConfig, GateSweepConfig, PoisonedConfig, CHAPTER_GATE, CLUTTER_SWEEP_RATES,
    LIST_HELPS_FACTOR,
};
use crate::sim::WorldConfig;
use crate::SlamError;

/// The gates (χ²(2) values) F5 sweeps, smallest first.
pub const F5_GATES: [f64; 4] = [3.0, 5.99, CHAPTER_GATE, 20.0];

/// F5: duplicates and wrong associations per gate, and false landmarks with and
/// without the provisional list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F5 {
    /// Seeds averaged.
    pub seeds: usize,
    /// Laps of the gate sweep.
    pub laps: f64,
    /// The gates swept (χ²(2) values).
    pub gates: Vec<f64>,
    /// χ²_new / γ_gate of every run (the poisoned web's default).
    pub new_over_gate: f64,
    /// Mean over seeds of the live duplicates after the laps, per gate.
    pub duplicates_by_gate: Vec<f64>,
    /// Mean over seeds of the wrong associations during the laps, per gate.
    pub wrong_associations_by_gate: Vec<f64>,
    /// The beacons of the world.
    pub beacons: usize,
    /// Mean over seeds of the live landmarks after the laps, per gate.
    pub landmarks_by_gate: Vec<f64>,
    /// Mean over seeds of the beacons detected but unmapped after the laps, per gate.
    pub unmapped_beacons_by_gate: Vec<f64>,
    /// Expected false detections per frame of the clutter runs.
    pub clutter_rate: f64,
    /// Frames of each clutter run.
    pub clutter_steps: usize,
    /// Mean over seeds of the false landmarks after the clutter run, with the list.
    pub false_landmarks_with_provisional: f64,
    /// The same without the list.
    pub false_landmarks_without_provisional: f64,
    /// Seeds of exercise 7's clutter sweep.
    pub clutter_sweep_seeds: usize,
    /// The sweep's clutter rates (false detections per frame).
    pub clutter_sweep_rates: Vec<f64>,
    /// Per rate: mean over the sweep's seeds of the false landmarks with the list…
    pub false_landmarks_with_by_rate: Vec<f64>,
    /// …and without it.
    pub false_landmarks_without_by_rate: Vec<f64>,
    /// The first rate above 0 at which the list stops helping (`LIST_HELPS_FACTOR`);
    /// NaN if it helps at every rate of the sweep.
    pub list_stops_helping_at: f64,
    /// The gate sweep again with [`Association::Jcbb`], same seeds and worlds.
    pub jcbb: F5Jcbb,
}

/// F5's gate sweep with joint compatibility (JCBB), and its search's work over every
/// JCBB run of F5 (the gate sweep and the clutter runs, with and without the provisional
/// list).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct F5Jcbb {
    /// Mean over seeds of the live duplicates after the laps, per gate.
    pub duplicates_by_gate: Vec<f64>,
    /// Mean over seeds of the wrong associations during the laps, per gate.
    pub wrong_associations_by_gate: Vec<f64>,
    /// Mean over seeds of the false landmarks after the clutter run (with the list).
    pub false_landmarks_with_provisional: f64,
    /// At the smallest gate, the mean over seeds of JCBB's duplicates minus individual
    /// ML's on the same seed (a paired difference: both runs share the seed's world and
    /// noise).
    pub duplicates_paired_difference: f64,
    /// The standard error of that mean, s/√n over the seeds' differences.
    pub duplicates_paired_standard_error: f64,
    /// Frames JCBB associated (with at least one bare feature), over every JCBB run.
    pub frames: u64,
    /// Of those, the frames whose search reached the node cap.
    pub capped_frames: u64,
    /// The most nodes one frame explored.
    pub max_nodes: u32,
    /// Mean nodes per frame.
    pub mean_nodes: f64,
    /// The node cap (`AssociationConfig::jcbb_max_nodes`, the default).
    pub node_cap: u32,
}

/// `x` to two decimals, or as many more (up to six) as it takes for a value below `bound`
/// not to print as `bound` itself (1.996 below 2 prints 1.996, not 2.00).
fn below_to_digits(x: f64, bound: f64) -> String {
    let mut digits = 2;
    while digits < 6 && x < bound && format!("{x:.digits$}").parse::<f64>().is_ok_and(|v| v >= bound) {
        digits += 1;
    }
    format!("{x:.digits$}")
}

fn fmt_list(v: &[f64], digits: usize) -> String {
    v.iter().map(|x| format!("{x:.digits$}")).collect::<Vec<_>>().join(", ")
}

impl F5 {
    /// How many times more false landmarks the filter keeps without the provisional
    /// list than with it.
    pub fn provisional_ratio(&self) -> f64 {
        self.false_landmarks_without_provisional / self.false_landmarks_with_provisional.max(f64::MIN_POSITIVE)
    }

    /// F5's rows of the figure table.
    pub fn rows(&self) -> Vec<Row> {
        let gates = fmt_list(&self.gates, 2);
        let gate = |i: usize| self.gates.get(i).map_or_else(String::new, |g| format!("γ = {g:.2}"));
        let last = self.gates.len().saturating_sub(1);
        vec![
            Row::new(
                "F5",
                &format!("duplicates after {} laps, gates {gates}", self.laps),
                "highest at the smallest gate",
                fmt_list(&self.duplicates_by_gate, 2),
                Measured::Values(self.duplicates_by_gate.clone()),
                Target::MaximumAt { index: 0, label: gate(0) },
            ),
            self.extra_landmarks_row(),
            self.swaps_row(),
            Row::new(
                "F5",
                &format!("wrong associations in {} laps, gates {gates}", self.laps),
                "highest at the largest gate",
                fmt_list(&self.wrong_associations_by_gate, 1),
                Measured::Values(self.wrong_associations_by_gate.clone()),
                Target::MaximumAt { index: last, label: gate(last) },
            ),
            Row::new(
                "F5",
                &format!(
                    "false landmarks after {} steps at clutter {}: with / without provisional list",
                    self.clutter_steps, self.clutter_rate
                ),
                "exercise 7",
                format!(
                    "{:.2} / {:.2} ({:.1}× fewer)",
                    self.false_landmarks_with_provisional,
                    self.false_landmarks_without_provisional,
                    self.provisional_ratio()
                ),
                Measured::Value(self.provisional_ratio()),
                Target::AtLeast(num(5.0)),
            )
            .named("without / with"),
            self.clutter_sweep_row(),
        ]
        .into_iter()
        .chain(self.jcbb_rows())
        .collect()
    }

    /// The JCBB rows: its sweep against individual ML's at the two ends of the gates, and
    /// its node cap.
    fn jcbb_rows(&self) -> Vec<Row> {
        let j = &self.jcbb;
        let gates = fmt_list(&self.gates, 2);
        let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        let last = self.gates.len().saturating_sub(1);
        let gate = |i: usize| self.gates.get(i).map_or(f64::NAN, |g| *g);
        vec![
            Row::new(
                "F5",
                &format!("JCBB: duplicates after {} laps, gates {gates}", self.laps),
                &format!("no more than individual ML's at γ = {:.2} (same seeds; within 2 standard errors)", gate(0)),
                format!(
                    "{} (individual ML {:.2} at γ = {:.2}; JCBB − individual per seed {:+.3}, standard error {:.3})",
                    fmt_list(&j.duplicates_by_gate, 2),
                    at(&self.duplicates_by_gate, 0),
                    gate(0),
                    j.duplicates_paired_difference,
                    j.duplicates_paired_standard_error
                ),
                Measured::Value(j.duplicates_paired_difference),
                Target::AtMost(fixed(2.0 * j.duplicates_paired_standard_error, 3)),
            )
            .named("JCBB − individual per seed at the smallest gate"),
            Row::new(
                "F5",
                &format!("JCBB: wrong associations in {} laps, gates {gates}", self.laps),
                &format!("fewer than individual ML's at γ = {:.2}", gate(last)),
                fmt_list(&j.wrong_associations_by_gate, 1),
                Measured::Value(at(&j.wrong_associations_by_gate, last)),
                Target::Below(fixed(at(&self.wrong_associations_by_gate, last), 3)),
            )
            .named("largest gate"),
            Row::new(
                "F5",
                "JCBB: frames whose search reached the node cap, in every JCBB run of F5",
                "never",
                format!(
                    "{} of {} (nodes per frame: mean {:.1}, most {}; cap {})",
                    j.capped_frames, j.frames, j.mean_nodes, j.max_nodes, j.node_cap
                ),
                Measured::Value(j.capped_frames as f64),
                Target::AtMost(num(0.0)),
            ),
        ]
    }

    /// Live landmarks beyond the world's beacons, per gate (no clutter, so none is false).
    pub fn extra_landmarks_by_gate(&self) -> Vec<f64> {
        self.landmarks_by_gate.iter().map(|n| n - self.beacons as f64).collect()
    }

    /// At the largest gate, the unmapped beacons per duplicate: 1 when every duplicate is
    /// half of a swap (a beacon taken for its neighbour, the neighbour mapped twice); NaN
    /// without duplicates there.
    pub fn swaps_per_duplicate_at_largest_gate(&self) -> f64 {
        match (self.unmapped_beacons_by_gate.last(), self.duplicates_by_gate.last()) {
            (Some(u), Some(d)) if *d > 0.0 => u / d,
            _ => f64::NAN,
        }
    }

    /// The left arm of exercise 6's U: a gate too small maps beacons again, so the map
    /// holds more landmarks than beacons, most at the smallest gate.
    fn extra_landmarks_row(&self) -> Row {
        let extra = self.extra_landmarks_by_gate();
        let gate = self.gates.first().map_or_else(String::new, |g| format!("γ = {g:.2}"));
        Row::new(
            "F5",
            &format!(
                "landmarks beyond the {} beacons after {} laps, gates {}",
                self.beacons,
                self.laps,
                fmt_list(&self.gates, 2)
            ),
            "exercise 6: a gate too small maps a beacon again",
            fmt_list(&extra, 2),
            Measured::Values(extra),
            Target::MaximumAt { index: 0, label: gate },
        )
    }

    /// The right arm: at the largest gate the duplicates come with as many unmapped
    /// beacons, the map as large as the world but a beacon taken for its neighbour.
    fn swaps_row(&self) -> Row {
        let at = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
        Row::new(
            "F5",
            &format!(
                "unmapped beacons per duplicate after {} laps at γ = {:.2}",
                self.laps,
                self.gates.last().copied().unwrap_or(f64::NAN)
            ),
            "exercise 6: a gate too large takes a beacon for its neighbour (a swap)",
            format!(
                "{:.2} ({:.2} unmapped, {:.2} duplicates, {:.2} landmarks for {} beacons)",
                self.swaps_per_duplicate_at_largest_gate(),
                at(&self.unmapped_beacons_by_gate),
                at(&self.duplicates_by_gate),
                at(&self.landmarks_by_gate),
                self.beacons
            ),
            Measured::Value(self.swaps_per_duplicate_at_largest_gate()),
            Target::AtLeast(fixed(0.8, 1)),
        )
        .named("unmapped / duplicates")
    }

    /// The row of exercise 7's sweep: the list below no list at every rate above 0, and
    /// where it stops helping.
    fn clutter_sweep_row(&self) -> Row {
        let rates = &self.clutter_sweep_rates;
        let above: Vec<usize> = (0..rates.len()).filter(|&i| rates[i] > 0.0).collect();
        let gaps: Vec<f64> = above
            .iter()
            .map(|&i| self.false_landmarks_without_by_rate[i] - self.false_landmarks_with_by_rate[i])
            .collect();
        let below = gaps.iter().filter(|&&g| g > 0.0).count();
        let last = rates.last().copied().unwrap_or(f64::NAN);
        let stop = match rates.iter().position(|&r| r == self.list_stops_helping_at) {
            Some(i) => format!(
                "it stops helping at {} ({}× fewer, below {LIST_HELPS_FACTOR})",
                rates[i],
                below_to_digits(
                    self.false_landmarks_without_by_rate[i] / self.false_landmarks_with_by_rate[i],
                    LIST_HELPS_FACTOR
                )
            ),
            None => format!("it still helps at {last}"),
        };
        Row::new(
            "F5",
            &format!(
                "false landmarks after {} steps against clutter {} … {last} per frame ({} seeds): with / without provisional list",
                self.clutter_steps,
                rates.first().copied().unwrap_or(f64::NAN),
                self.clutter_sweep_seeds
            ),
            "exercise 7: where the list stops helping",
            format!("list below at {below} of {} rates > 0; {stop}", above.len()),
            Measured::Values(gaps),
            Target::EachAbove(num(0.0)),
        )
        .named("without − with")
    }
}

/// F5's cells: the gate sweep without clutter, the clutter comparison at one rate,
/// exercise 7's clutter sweep, then the gate sweep and the clutter comparison again with
/// JCBB (same seeds and worlds).
pub(crate) type F5Plan =
    Chain<GateSweepPlan, Chain<ClutterSweepPlan, Chain<ClutterSweepPlan, Chain<GateSweepPlan, ClutterSweepPlan>>>>;

/// F5's plan; see [`f5`].
///
/// # Errors
/// Returns the poisoned web's [`SlamError`] for a setup it refuses.
pub(crate) fn f5_plan(
    world: &WorldConfig,
    seeds: usize,
    gates: &[f64],
    clutter_rate: f64,
    clutter_steps: usize,
    clutter_sweep_seeds: usize,
) -> Result<F5Plan, SlamError> {
    let base = PoisonedConfig { world: world.clone(), ..PoisonedConfig::default() };
    let gate_sweep = GateSweepConfig {
        base: PoisonedConfig { world: WorldConfig { clutter_rate: 0.0, ..world.clone() }, ..base.clone() },
        gates: gates.to_vec(),
        seeds,
        first_seed: 1,
        laps: 3,
    };
    let comparison = ClutterSweepConfig {
        base: base.clone(),
        rates: vec![clutter_rate],
        seeds,
        first_seed: 1,
        steps: clutter_steps,
        stop_when_list_stops_helping: false,
    };
    let jcbb = |c: PoisonedConfig| PoisonedConfig { association: Association::Jcbb, ..c };
    let jcbb_gate_sweep = GateSweepConfig { base: jcbb(gate_sweep.base.clone()), ..gate_sweep.clone() };
    let jcbb_comparison = ClutterSweepConfig { base: jcbb(comparison.base.clone()), ..comparison.clone() };
    let sweep = ClutterSweepConfig {
        base,
        rates: CLUTTER_SWEEP_RATES.to_vec(),
        seeds: clutter_sweep_seeds,
        first_seed: 1,
        steps: clutter_steps,
        stop_when_list_stops_helping: true,
    };
    Ok(Chain::new(
        GateSweepPlan::new(gate_sweep)?,
        Chain::new(
            ClutterSweepPlan::new(comparison)?,
            Chain::new(
                ClutterSweepPlan::new(sweep)?,
                Chain::new(GateSweepPlan::new(jcbb_gate_sweep)?, ClutterSweepPlan::new(jcbb_comparison)?),
            ),
        ),
    ))
}

impl F5 {
    /// F5 from its finished plan.
    pub(crate) fn from_plan(plan: &F5Plan) -> F5 {
        let gates = plan.first.result();
        let comparison = plan.second.first.result();
        let sweep = plan.second.second.first.result();
        let (jcbb_gates, jcbb_comparison) = (&plan.second.second.second.first, &plan.second.second.second.second);
        let at = comparison.points.first();
        F5 {
            seeds: gates.seeds,
            laps: gates.laps as f64,
            gates: gates.points.iter().map(|p| p.gate).collect(),
            new_over_gate: PoisonedConfig::default().new_over_gate,
            duplicates_by_gate: gates.points.iter().map(|p| p.duplicates.mean).collect(),
            wrong_associations_by_gate: gates.points.iter().map(|p| p.wrong.mean).collect(),
            beacons: plan.first.beacons(),
            landmarks_by_gate: gates.points.iter().map(|p| p.landmarks.mean).collect(),
            unmapped_beacons_by_gate: gates.points.iter().map(|p| p.unmapped_beacons.mean).collect(),
            clutter_rate: at.map_or(f64::NAN, |p| p.clutter_rate),
            clutter_steps: comparison.steps,
            false_landmarks_with_provisional: at.map_or(f64::NAN, |p| p.with.mean),
            false_landmarks_without_provisional: at.map_or(f64::NAN, |p| p.without.mean),
            clutter_sweep_seeds: sweep.seeds,
            clutter_sweep_rates: sweep.points.iter().map(|p| p.clutter_rate).collect(),
            false_landmarks_with_by_rate: sweep.points.iter().map(|p| p.with.mean).collect(),
            false_landmarks_without_by_rate: sweep.points.iter().map(|p| p.without.mean).collect(),
            list_stops_helping_at: list_stops_helping_at(plan.second.second.first.points()).unwrap_or(f64::NAN),
            jcbb: F5Jcbb::of(&plan.first, jcbb_gates, jcbb_comparison),
        }
    }
}

/// F5 on `world` over seeds `1..=seeds`: the gate sweep over 3 laps without clutter, then
/// `clutter_steps` frames at `clutter_rate` with and without the provisional list, then
/// exercise 7's sweep over [`CLUTTER_SWEEP_RATES`] (seeds `1..=clutter_sweep_seeds`).
///
/// # Errors
/// Returns the poisoned web's [`SlamError`] for an invalid world, gate or seed count.
pub fn f5(
    world: &WorldConfig,
    seeds: usize,
    gates: &[f64],
    clutter_rate: f64,
    clutter_steps: usize,
    clutter_sweep_seeds: usize,
) -> Result<F5, SlamError> {
    let plan =
        Stepper::new(f5_plan(world, seeds, gates, clutter_rate, clutter_steps, clutter_sweep_seeds)?).run_to_end()?;
    Ok(F5::from_plan(&plan))
}

impl F5Jcbb {
    /// The JCBB half of F5 from its finished gate sweep and clutter comparison.
    fn of(individual: &GateSweepPlan, gates: &GateSweepPlan, comparison: &ClutterSweepPlan) -> F5Jcbb {
        let g = gates.result();
        let paired: Vec<f64> = match (g.points.first(), individual.result().points.first()) {
            (Some(j), Some(i)) => j.duplicates.values.iter().zip(&i.duplicates.values).map(|(a, b)| a - b).collect(),
            _ => Vec::new(),
        };
        let (difference, standard_error) = paired_mean_and_standard_error(&paired);
        let c = comparison.result();
        let mut search = gates.search();
        search.merge(&comparison.search());
        F5Jcbb {
            duplicates_by_gate: g.points.iter().map(|p| p.duplicates.mean).collect(),
            wrong_associations_by_gate: g.points.iter().map(|p| p.wrong.mean).collect(),
            false_landmarks_with_provisional: c.points.first().map_or(f64::NAN, |p| p.with.mean),
            duplicates_paired_difference: difference,
            duplicates_paired_standard_error: standard_error,
            frames: search.frames,
            capped_frames: search.capped_frames,
            max_nodes: search.max_nodes,
            mean_nodes: search.nodes as f64 / search.frames.max(1) as f64,
            node_cap: crate::filter::AssociationConfig::default().jcbb_max_nodes,
        }
    }
}

/// The mean of `d` and its standard error s/√n (s with n − 1); NaN for fewer than two.
fn paired_mean_and_standard_error(d: &[f64]) -> (f64, f64) {
    if d.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    let n = d.len() as f64;
    let mean = crate::stats::mean(d);
    let var = d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[cfg(test)]
mod tests {
    use super::below_to_digits;

    #[test]
    fn a_ratio_just_below_the_rule_never_prints_as_the_rule() {
        assert_eq!(below_to_digits(1.5, 2.0), "1.50");
        assert_eq!(below_to_digits(1.996, 2.0), "1.996");
        assert_eq!(below_to_digits(1.99951, 2.0), "1.9995");
        assert_eq!(below_to_digits(1.9999999, 2.0), "2.000000");
        // At or above the bound, two decimals as usual.
        assert_eq!(below_to_digits(2.0, 2.0), "2.00");
        assert_eq!(below_to_digits(2.004, 2.0), "2.00");
    }
}
