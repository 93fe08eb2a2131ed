//! The JS classes that split a long run across workers, written once as a macro each
//! module's crate calls for its runners (an export defined in this rlib would land in
//! every module that links it): a *share* class, which runs some of a runner's cells in a
//! worker and hands back their partial result, and a *merge* class, which takes partial
//! results as they come and holds the runner's result, bit for bit the one-worker run's
//! (see `ekf_slam::labs`' `Share` and the runners' `merge`).

use wasm_bindgen::prelude::*;

use crate::convert::{error, serde_message};

/// Reads a share (`{ shard: { k, of } }` or `{ cells: [...] }`) from JS.
///
/// # Errors
/// A JS `Error` saying what is wrong with it.
pub fn read_share(value: JsValue) -> Result<ekf_slam::labs::Share, JsError> {
    serde_wasm_bindgen::from_value(value).map_err(|e| {
        error(format!("share must be {{ shard: {{ k, of }} }} or {{ cells: [index, …] }}: {}", serde_message(e)))
    })
}

/// Reads a partial result, as a share's `result()` gave it, from JS.
///
/// # Errors
/// A JS `Error` saying what is wrong with it.
pub fn read_partial<T: serde::de::DeserializeOwned>(value: JsValue) -> Result<T, JsError> {
    serde_wasm_bindgen::from_value(value)
        .map_err(|e| error(format!("partial is not a partial result of this computation: {}", serde_message(e))))
}

/// The methods every share class has past its constructor and `advance` (which differ:
/// the figure table's takes a clock): `isDone`, `progress`, `unitsDone`, `indices` and
/// `result()` (a `$partial_obj`), in a `#[wasm_bindgen]` impl block of their own over the
/// struct's field `inner` (a core share: `is_done`, `progress`, `units_done`, `indices`,
/// `result`).
#[macro_export]
macro_rules! share_accessors {
    ($share_js:ident as $share_name:literal, partial: $partial_obj:ty) => {
        #[::wasm_bindgen::prelude::wasm_bindgen(js_class = $share_name)]
        impl $share_js {
            /// Every cell of the share is done.
            #[wasm_bindgen(getter, js_name = isDone)]
            pub fn is_done(&self) -> bool {
                self.inner.is_done()
            }
            /// Work units done over the estimate of the share's, never decreasing.
            #[wasm_bindgen(getter)]
            pub fn progress(&self) -> f64 {
                self.inner.progress()
            }
            /// Work units done so far.
            #[wasm_bindgen(getter, js_name = unitsDone)]
            pub fn units_done(&self) -> f64 {
                self.inner.units_done() as f64
            }
            /// The share's cells, in the order they run.
            pub fn indices(&self) -> Vec<u32> {
                self.inner.indices().iter().map(|&i| i as u32).collect()
            }
            /// The cells finished so far, for the merge (a plain object, to post as it is).
            pub fn result(&self) -> $partial_obj {
                $crate::convert::to_js(&self.inner.result()).into()
            }
        }
    };
}

/// The methods every merge class has past its constructor and `add`, for a pool to
/// drive it: `isDone`, `wanted`, `cells`, `setRunning` and `progress`, in a
/// `#[wasm_bindgen]` impl block of their own over the struct's field `inner` (a core
/// merge).
#[macro_export]
macro_rules! merge_accessors {
    ($merge_js:ident as $merge_name:literal) => {
        #[::wasm_bindgen::prelude::wasm_bindgen(js_class = $merge_name)]
        impl $merge_js {
            /// Every cell the computation needs is in.
            #[wasm_bindgen(getter, js_name = isDone)]
            pub fn is_done(&self) -> bool {
                self.inner.is_done()
            }
            /// The cells it may still need that no partial has brought, in the order a pool
            /// of workers should start them: the slowest first among cells needed
            /// together, cells the others wait for (the figure table's F4, whose loop F7's
            /// cells are built for) before those, and cells the run may stop before after
            /// the ones before them.
            pub fn wanted(&self) -> Vec<u32> {
                self.inner.wanted().into_iter().map(|i| i as u32).collect()
            }
            /// The cells of `wanted()` it needs whatever the partials still to come (none
            /// of a sweep's point where it may stop first), in the same order: a pool hands
            /// these out first, and the rest only to a worker that would wait otherwise.
            pub fn needed(&self) -> Vec<u32> {
                self.inner.needed().into_iter().map(|i| i as u32).collect()
            }
            /// How many candidate cells are known (the figure table knows F7's once F4 is
            /// in).
            #[wasm_bindgen(getter)]
            pub fn cells(&self) -> u32 {
                self.inner.cells() as u32
            }
            /// Records that cell `index` is under way in a worker with `units` work units
            /// done there (undefined: no longer), for `progress`.
            #[wasm_bindgen(js_name = setRunning)]
            pub fn set_running(&mut self, index: u32, units: Option<f64>) {
                self.inner.set_running(index as usize, units.map(|u| u.max(0.0) as u64))
            }
            /// Work in (and under way) over that and the estimate of the rest, in [0, 1],
            /// never decreasing, 1 exactly when done.
            #[wasm_bindgen(getter)]
            pub fn progress(&self) -> f64 {
                self.inner.progress()
            }
        }
    };
}

/// Defines, in the calling crate (which must depend on `wasm-bindgen`), the JS classes
/// `$share_name` and `$merge_name` over the core runner `$runner`'s `share` and its merge
/// `$merge_core`: the share built from the runner's config (read by `$read` from a
/// `$config_arg`) and a `Share`, advanced in chunks, its `result()` a `$partial_obj`; the
/// merge built from the same config, taking partials by `add`, its `result()` a
/// `$result_obj`.
#[macro_export]
macro_rules! share_classes {
    (
        $what:literal;
        share $share_js:ident as $share_name:literal, merge $merge_js:ident as $merge_name:literal;
        runner: $runner:path, core share: $share_core:ty, core merge: $merge_core:path, core partial: $partial_core:ty;
        config: $config_arg:ty, read: $read:path;
        partial: $partial_obj:ty, result: $result_obj:ty;
    ) => {
        #[doc = concat!("Some of ", $what, "'s cells, for one of several workers: built from the same config and a share (`{ shard: { k, of } }`: every `of`-th candidate from `k`; `{ cells: [i, …] }`: these), advanced in chunks like the one-worker class, its `result()` the partial to hand to a `", $merge_name, "`.")]
        #[::wasm_bindgen::prelude::wasm_bindgen(js_name = $share_name)]
        pub struct $share_js {
            inner: $share_core,
        }

        #[::wasm_bindgen::prelude::wasm_bindgen(js_class = $share_name)]
        impl $share_js {
            /// Nothing run yet. Throws as the one-worker class does on its config, and on a
            /// share with an index of no candidate, an index twice, or `k ≥ of`.
            #[wasm_bindgen(constructor)]
            pub fn new(
                config: Option<$config_arg>,
                share: $crate::types::ShareArg,
            ) -> Result<$share_js, ::wasm_bindgen::JsError> {
                let config = $read(config)?;
                let share = $crate::shares::read_share(share.into())?;
                let inner = <$runner>::share(config, &share).map_err($crate::convert::slam_error)?;
                Ok($share_js { inner })
            }
            /// Does about `budget` work units (the one-worker class's) and returns the
            /// share's progress in [0, 1], 1 exactly when every cell of it is done.
            pub fn advance(&mut self, budget: u32) -> Result<f64, ::wasm_bindgen::JsError> {
                self.inner.advance(budget as usize).map_err($crate::convert::slam_error)
            }
        }
        $crate::share_accessors!($share_js as $share_name, partial: $partial_obj);

        #[doc = concat!("The merge of ", $what, " from partial results as they come (each a `", $share_name, "`'s `result()`, in any order): every cell's output is taken in the one-worker run's order as soon as the cells before it are in, so `result()` grows as that run's would and ends as its bits; cells that run does not need are dropped.")]
        #[::wasm_bindgen::prelude::wasm_bindgen(js_name = $merge_name)]
        pub struct $merge_js {
            inner: $merge_core,
        }

        #[::wasm_bindgen::prelude::wasm_bindgen(js_class = $merge_name)]
        impl $merge_js {
            /// A merge that has taken nothing. Throws as the one-worker class does on its
            /// config.
            #[wasm_bindgen(constructor)]
            pub fn new(config: Option<$config_arg>) -> Result<$merge_js, ::wasm_bindgen::JsError> {
                let inner = <$merge_core>::new($read(config)?).map_err($crate::convert::slam_error)?;
                Ok($merge_js { inner })
            }
            /// Takes a partial result (a share's, in full or so far) and every output it can
            /// take now. Throws, taking nothing, on a partial of another computation or
            /// config, an index of no cell, or an output that differs from the one already
            /// in for its cell.
            pub fn add(&mut self, partial: $partial_obj) -> Result<(), ::wasm_bindgen::JsError> {
                let p: $partial_core = $crate::shares::read_partial(partial.into())?;
                self.inner.add(&p).map_err($crate::convert::slam_error)
            }
            /// The result so far: the one-worker class's `result()` at the same point.
            pub fn result(&self) -> $result_obj {
                $crate::convert::to_js(&self.inner.result()).into()
            }
            /// The first cell it waits for; undefined once done.
            #[wasm_bindgen(getter, js_name = waitingFor)]
            pub fn waiting_for(&self) -> Option<u32> {
                self.inner.waiting_for().map(|i| i as u32)
            }
        }
        $crate::merge_accessors!($merge_js as $merge_name);
    };
}
