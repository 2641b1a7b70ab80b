//! # jounce-vehicles — vehicle descriptions and the three cars
//!
//! A [`VehicleSpec`] (read from TOML, every value checked) describes one car:
//! body, one front and one rear corner, speed and road. [`build`] assembles it
//! as a quarter car, the bicycle (half car) or the full car with one corner
//! builder; the models themselves come from `jounce-mbd`. The reference case of
//! the seed paper is the preset [`reference_case`].

mod assembly;
mod info;
pub mod spec;

pub use assembly::{assemble, build, Assembly, Axle, CornerHandles, Layout};
pub use info::info;
pub use spec::{ConfigError, VehicleSpec};

/// The reference case as a commented TOML config (what `jounce example-config` prints).
pub const REFERENCE_TOML: &str = include_str!("../presets/reference.toml");

/// The reference case of `reference-case.md`: the paper's C-Class hatchback on a
/// 3 cm, 3 Hz sine at 60 km/h. Parsed from [`REFERENCE_TOML`], so the preset and
/// the example config cannot disagree.
pub fn reference_case() -> VehicleSpec {
    VehicleSpec::from_toml(REFERENCE_TOML, "reference preset").expect("the reference preset is valid")
}
