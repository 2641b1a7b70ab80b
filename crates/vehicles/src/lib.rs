//! # jounce-vehicles — vehicle descriptions and the three cars
//!
//! A [`VehicleSpec`] (read from TOML, every value checked) describes one car:
//! body, one front and one rear corner, speed and road. [`build`] assembles it
//! as a quarter car, the bicycle (half car) or the full car with one corner
//! builder; the models themselves come from `jounce-mbd`. The reference case of
//! the seed paper is the preset [`reference_case`].

mod assembly;
pub mod error;
mod info;
pub mod seat;
pub mod spec;

pub use assembly::{
    assemble, assemble_design, build, build_design, Assembly, Axle, CarModel, CornerHandles, Handles, Layout,
    SeatHandles,
};
pub use info::{info, load_case_info, load_case_statics, static_warnings, CornerStatics, LoadCaseStatics};
pub use spec::{ConfigError, VehicleSpec};

/// The reference case as a commented TOML config (what `jounce example-config` prints).
pub const REFERENCE_TOML: &str = include_str!("../presets/reference.toml");

/// The stiff variant: the reference car with a 1 kg strut top mount on a 3e8 N/m,
/// 3e4 N·s/m bushing at every corner (a 2.8 kHz mode that RK4 at 1 ms cannot carry).
pub const STIFF_TOML: &str = include_str!("../presets/stiff.toml");

/// The named presets: `(name, TOML)`.
pub const PRESETS: [(&str, &str); 2] = [("reference", REFERENCE_TOML), ("stiff", STIFF_TOML)];

/// A named preset's TOML text (one of [`PRESETS`]).
pub fn preset_text(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// A named preset (`reference`, `stiff`).
pub fn preset(name: &str) -> Option<VehicleSpec> {
    preset_text(name)
        .map(|text| VehicleSpec::from_toml(text, &format!("{name} preset")).expect("the presets are valid"))
}

/// The reference case of `reference-case.md`: the paper's C-Class hatchback on a
/// 3 cm, 3 Hz sine at 60 km/h. Parsed from [`REFERENCE_TOML`], so the preset and
/// the example config cannot disagree.
pub fn reference_case() -> VehicleSpec {
    VehicleSpec::from_toml(REFERENCE_TOML, "reference preset").expect("the reference preset is valid")
}
