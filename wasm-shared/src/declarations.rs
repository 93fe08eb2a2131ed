//! The TypeScript declarations of each module's plain objects, generated from the Rust
//! types by ts-rs (their serde forms, with their doc comments), for the modules' build
//! scripts: each writes its module's into the `.d.ts` wasm-bindgen emits. Only with the
//! `typescript` feature, which only those build scripts turn on.

use std::collections::BTreeMap;

use ts_rs::{Config, TypeVisitor, TS};

use crate::lab_config::{
    ClutterSweepConfigJs, FigureTableConfigJs, GateSweepConfigJs, LoopConfigJs, LoopLengthSweepConfigJs, NeesConfigJs,
    PoisonedConfigJs, ScalingConfigJs, SeedPoolConfigJs, WorldConfigJs,
};
use crate::shapes::{CovarianceCheckJs, FigureRowJs, RunDefaultsJs, SnapshotJs, SummaryJs, WorldJs};

/// Every declaration a set of types needs: each type's, then every type it names, each
/// once, by name.
struct Declarations {
    cfg: Config,
    by_name: BTreeMap<String, String>,
}

impl TypeVisitor for Declarations {
    fn visit<T: TS + 'static + ?Sized>(&mut self) {
        // Types of their own (structs, enums, aliases) are declared; the rest (numbers,
        // arrays, options) only lead to the types they hold.
        if T::output_path().is_some() {
            let name = T::ident(&self.cfg);
            if self.by_name.contains_key(&name) {
                // Declared once, but each use of a generic type names its own arguments
                // (`ShareResult<LoopRun>`, `ShareResult<WebRun>`): those are declared too.
                T::visit_generics(self);
                return;
            }
            let docs = T::docs().unwrap_or_default();
            // ts-rs closes an object type on its last field's line; wasm-bindgen indents the
            // `.d.ts` by lines that open and close braces, so the brace gets its own line.
            let decl = T::decl(&self.cfg).replace(", }", ",\n}");
            self.by_name.insert(name, format!("{docs}export {decl}"));
        }
        T::visit_dependencies(self);
        T::visit_generics(self);
    }
}

impl Declarations {
    fn new() -> Self {
        // Every integer the modules pass is below 2⁵³: a JS number, not a bigint.
        Declarations { cfg: Config::new().with_large_int("number"), by_name: BTreeMap::new() }
    }

    /// `export type $alias = $T;` for a share's partial result (`ShareResult<…>`, declared
    /// with what it names).
    fn alias<T: TS + 'static>(&mut self, alias: &str, docs: &str) {
        self.visit::<T>();
        let decl = format!("/**\n * {docs}\n */\nexport type {alias} = {};", T::name(&self.cfg));
        self.by_name.insert(alias.to_string(), decl);
    }

    fn text(self) -> String {
        let mut out = String::from("\n");
        for decl in self.by_name.into_values() {
            out.push_str(&decl);
            out.push_str("\n\n");
        }
        out
    }
}

/// The main module's declarations: the filter's config, features, events, candidates and
/// innovation, the covariance check, the four labs' configs, snapshots and worlds, the
/// widgets' defaults and the numbers the chapter prints about a lap.
pub fn main_module() -> String {
    use ekf_slam::filter::Innovation;
    use ekf_slam::labs::{LandmarkStatus, LoopSnapshot, NeesSnapshot, PoisonedSnapshot, ScalingFit, ScalingPoint};
    let mut d = Declarations::new();
    d.visit::<ekf_slam::Config>();
    d.visit::<ekf_slam::Feature>();
    d.visit::<ekf_slam::Event>();
    d.visit::<ekf_slam::Candidate>();
    d.visit::<Innovation>();
    d.visit::<CovarianceCheckJs>();
    d.visit::<WorldConfigJs>();
    d.visit::<WorldJs>();
    d.visit::<LoopConfigJs>();
    d.visit::<LoopSnapshot>();
    d.visit::<NeesConfigJs>();
    d.visit::<NeesSnapshot>();
    d.visit::<ScalingConfigJs>();
    d.visit::<ScalingPoint>();
    d.visit::<ScalingFit>();
    d.visit::<PoisonedConfigJs>();
    d.visit::<PoisonedSnapshot>();
    d.visit::<LandmarkStatus>();
    d.visit::<RunDefaultsJs>();
    d.visit::<ekf_slam::labs::chapter::LapNumbers>();
    // The spread over seeds, which the runs module's results hold: declared here too, as
    // the package always has, for a page that types them before it loads that module.
    d.visit::<ekf_slam::labs::Spread>();
    d.text()
}

/// The runs module's declarations: the seed pool's, the sweeps' and the figure table's
/// configs and results, and the real-data replay's snapshot and scores (with what they
/// name: the world's config, the spread over seeds, the filter's events).
pub fn runs_module() -> String {
    use ekf_slam::labs::{ClutterSweepResult, GateSweepResult, LoopLengthSweepResult, SeedPoolResult};
    let mut d = Declarations::new();
    d.visit::<WorldConfigJs>();
    d.visit::<WorldJs>();
    d.visit::<PoisonedConfigJs>();
    d.visit::<SeedPoolConfigJs>();
    d.visit::<SeedPoolResult>();
    d.visit::<LoopLengthSweepConfigJs>();
    d.visit::<LoopLengthSweepResult>();
    d.visit::<GateSweepConfigJs>();
    d.visit::<GateSweepResult>();
    d.visit::<ClutterSweepConfigJs>();
    d.visit::<ClutterSweepResult>();
    d.visit::<FigureTableConfigJs>();
    d.visit::<FigureRowJs>();
    d.visit::<ekf_slam::labs::Share>();
    d.visit::<NeesConfigJs>();
    d.visit::<ekf_slam::labs::NeesMonteCarloResult>();
    let what = |share: &str, merge: &str| format!("What a `{share}` gives (its `result()`), for a `{merge}`'s `add`.");
    d.alias::<ekf_slam::labs::NeesMonteCarloPartial>(
        "NeesMonteCarloPartial",
        &what("NeesMonteCarloShare", "NeesMonteCarloMerge"),
    );
    d.alias::<ekf_slam::labs::SeedPoolPartial>("SeedPoolPartial", &what("SeedPoolShare", "SeedPoolMerge"));
    d.alias::<ekf_slam::labs::LoopLengthSweepPartial>(
        "LoopLengthSweepPartial",
        &what("LoopLengthSweepShare", "LoopLengthSweepMerge"),
    );
    d.alias::<ekf_slam::labs::GateSweepPartial>("GateSweepPartial", &what("GateSweepShare", "GateSweepMerge"));
    d.alias::<ekf_slam::labs::ClutterSweepPartial>(
        "ClutterSweepPartial",
        &what("ClutterSweepShare", "ClutterSweepMerge"),
    );
    d.alias::<ekf_slam::labs::figures::FigureTablePartial>(
        "FigureTablePartial",
        &what("FigureTableShare", "FigureTableMerge"),
    );
    d.visit::<SnapshotJs>();
    d.visit::<SummaryJs>();
    d.text()
}
