//! The `report` command(s).

use std::path::PathBuf;

use anyhow::Result;

use crate::args::*;
use crate::output;

/// `jounce report`: one self-contained HTML report.
pub(crate) fn report(args: RunArgs, output: PathBuf, no_validation: bool) -> Result<()> {
    let run_case = args.case(None, None)?;
    let model = RunArgs::model(&run_case)?;
    let mut run = args.start(&run_case, &model, None, true, model.channels().len())?;
    let (case, t_end, spec) = (&args.case, run_case.t_end, &run_case.car);
    let parameters = case.parameters()?;
    let trace = crate::solver::record(&mut run, &model, t_end)?;
    let validation =
        if no_validation { None } else { Some(jounce_validation::validate(spec, case.layout(), &case.case_name())?) };
    let (mut figures, mut skipped) = (vec![], vec![]);
    for &n in &jounce_figures::NUMBERS {
        match jounce_figures::figure(&model, &trace, i64::from(n)) {
            Ok(f) => {
                let f = f.with_caption(super::plot::caption(&args, &run_case));
                let svg = jounce_figures::render_svg(&f)?;
                figures.push((f, svg));
            }
            Err(e @ jounce_figures::FigureError::NotApplicable { .. }) => skipped.push(e.to_string()),
            Err(e) => return Err(e.into()),
        }
    }
    // A ride section on a road made for it (an ISO 8608 road, a road file), after the
    // first second (the start from rest), at the empty body's CG (the datum).
    let sampled = model.tracks().iter().any(|t| matches!(t.profile(), jounce_mbd::Profile::Sampled(_)));
    let ride = if sampled && t_end > 2.0 {
        let seat = [jounce_ride::Seat::floor("cg", 0.0, 0.0)];
        jounce_ride::ride_metrics(&model, &trace, &seat, 1.0).ok().map(|m| super::ride::table(&m))
    } else {
        None
    };
    let input = crate::report_html::ReportInput {
        case: case.case_name(),
        model: case.model_description().into(),
        parameters,
        statics: jounce_vehicles::info(&model),
        solver: run_case.settings.describe(),
        stats: trace.stats,
        validation: validation.as_ref(),
        figures: &figures,
        skipped: &skipped,
        ride,
    };
    let html = crate::report_html::html(&input);
    output::write_output(&output, |w| Ok(w.write_all(html.as_bytes())?))?;
    crate::output::note(&format!("wrote {}", output.display()));
    Ok(())
}
