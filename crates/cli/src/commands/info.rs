//! The `info` command(s).

use std::io::{self, Write};

use anyhow::Result;

use crate::args::*;

/// `jounce example-config`: a preset's commented TOML on stdout.
pub(crate) fn example_config(preset: PresetArg) -> Result<()> {
    let text = jounce_vehicles::preset_text(preset.name()).expect("known preset");
    io::stdout().lock().write_all(text.as_bytes())?;
    Ok(())
}

/// `jounce info`: the static summary.
pub(crate) fn info(case: CaseArgs) -> Result<()> {
    let model = case.model()?;
    let mut out = io::stdout().lock();
    writeln!(out, "{}, {}", case.case_name(), case.model_description())?;
    out.write_all(jounce_vehicles::info(&model).as_bytes())?;
    out.write_all(jounce_vehicles::load_case_info(&case.spec()?, case.layout())?.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// `jounce channels`: every output channel with unit and meaning.
pub(crate) fn channels(case: CaseArgs) -> Result<()> {
    let model = case.model()?;
    let mut out = io::stdout().lock();
    writeln!(out, "{:<32} {:<8} meaning", "channel", "unit")?;
    for c in model.channels() {
        writeln!(out, "{:<32} {:<8} {}", c.name, c.unit, c.description)?;
    }
    Ok(())
}
