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

/// `jounce outputs`: every ride metric of [`jounce_ride::METRICS`], the names a study's
/// outputs and `ride --json` use.
pub(crate) fn outputs() -> Result<()> {
    let mut text = format!("{:<36} {:<9} meaning\n", "output (NAME.WHAT)", "unit");
    for m in jounce_ride::METRICS {
        text += &format!(
            "{:<36} {:<9} {} ({} of the {})\n",
            format!("{}.{}", m.name, m.of.what()),
            m.unit,
            m.description,
            m.name,
            m.of.plural()
        );
    }
    text += &format!(
        "{:<36} {:<9} the largest |value| of a channel over the window (`jounce channels`)\n",
        "peak.<channel>", "channel's"
    );
    text += &format!("{:<36} {:<9} the r.m.s. of a channel over the window\n", "rms.<channel>", "channel's");
    crate::output::stdout(&text)
}
