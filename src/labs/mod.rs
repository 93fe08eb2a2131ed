//! One pure-Rust driver per widget: loop lab, NEES, scaling meter, poisoned web.
