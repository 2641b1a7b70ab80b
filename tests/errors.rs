//! One parameter-error shape (`jounce_mbd::ParamError`: key, value, reason, unit, where
//! it was read) for every input: a car config, a study file, a road file, a case, a
//! solver setting and a ride window give the same fields, so a front end reports them
//! one way (Python's exceptions carry them: python/tests `test_one_error_shape`).

use std::path::Path;

use jounce::mbd::ParamError;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Its fields, the file's name only (the folder is a temporary one).
fn fields(e: Option<ParamError>) -> (String, String, Option<String>, Option<u64>) {
    let e = e.expect("a parameter error");
    let at = e.at.as_ref();
    let file = at.map(|p| Path::new(&p.file).file_name().unwrap().to_string_lossy().into_owned());
    (e.key, e.value, file, at.and_then(|p| p.line))
}

#[test]
fn a_bad_key_or_value_has_the_same_fields_wherever_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let car = jounce::vehicles::REFERENCE_TOML;
    // A car config: an unknown key, with its dotted path, file and line.
    let text = jounce_testkit::edit::replaced(car, &[("[body]\n", "[body]\nmas = 1.0\n")]);
    let line = text.lines().position(|l| l == "mas = 1.0").unwrap() as u64 + 1;
    let e = jounce::vehicles::VehicleSpec::from_file(&write(dir.path(), "car.toml", &text)).unwrap_err();
    assert_eq!(fields(e.fields()), ("body.mas".into(), String::new(), Some("car.toml".into()), Some(line)), "{e}");
    // A value of the wrong type: its key and the value.
    let text = jounce_testkit::edit::replaced(car, &[("mass = ", "mass = \"heavy\" # ")]);
    let e = jounce::vehicles::VehicleSpec::from_file(&write(dir.path(), "car.toml", &text)).unwrap_err();
    let (key, value, file, _) = fields(e.fields());
    assert_eq!((key.as_str(), value.as_str(), file.as_deref()), ("body.mass", "\"heavy\"", Some("car.toml")), "{e}");
    // A value out of range: key, value and unit.
    let mut spec = jounce::vehicles::reference_case();
    spec.front.unsprung_mass = -1.0;
    let e = jounce::vehicles::build(&spec, jounce::vehicles::Layout::Bicycle).unwrap_err();
    let f = e.fields().unwrap();
    assert_eq!((f.key.as_str(), f.value.as_str(), f.unit), ("front.unsprung_mass", "-1", Some("kg")), "{e}");
    // A study file: an unknown key in a factor, its file and line.
    let study = "[case]\nt_end = 2.0\n[[factors]]\nkey = \"front.damper.c\"\nvaluez = [1.0]\n";
    let p = write(dir.path(), "study.toml", study);
    let e = jounce::study::Study::from_file(&p).unwrap_err();
    let (key, _, file, line) = fields(e.fields());
    assert!(key.ends_with("valuez") && file.as_deref() == Some("study.toml") && line == Some(5), "{key} {line:?}: {e}");
    // A study's value out of range: keyed by its place in the study.
    let study = "outputs = [\"wk_rms.nowhere\"]\n[case]\nt_end = 2.0\n[[factors]]\nkey = \"front.damper.c\"\n\
                 values = [1.0]\n[sampling]\ntype = \"grid\"\n";
    let e = jounce::study::Study::from_file(&write(dir.path(), "study.toml", study)).unwrap_err();
    assert_eq!(e.fields().unwrap().key, "outputs[0]", "{e}");
    // A road file: the column, the text, the file and the line.
    let p = write(dir.path(), "road.csv", "station [m],z [m]\n0,0\n1,abc\n");
    let e = jounce::roads::file::read(&p, None).unwrap_err();
    assert_eq!(fields(Some(e.clone())), ("z [m]".into(), "abc".into(), Some("road.csv".into()), Some(3)), "{e}");
    // A case (a dict from Python, a study's [case]): its field.
    let t: toml::Table = toml::from_str("moddel = \"full\"").unwrap();
    let e = jounce::case::CaseSpec::from_table(t).unwrap_err();
    assert_eq!(fields(e.fields()), ("moddel".into(), "\"full\"".into(), None, None), "{e}");
    // A solver setting, through the case, spelled as the CLI spells it.
    let t: toml::Table = toml::from_str("dt = -1e-3").unwrap();
    let e = jounce::case::CaseSpec::from_table(t)
        .unwrap()
        .case(jounce::vehicles::reference_case(), jounce::case::Record::All)
        .unwrap_err()
        .keyed(|k| format!("--{}", k.replace('_', "-")));
    assert_eq!(e.fields().unwrap().key, "--dt", "{e}");
    // The negative control: a good car has none of it.
    assert!(jounce::vehicles::VehicleSpec::from_file(&write(dir.path(), "car.toml", car)).is_ok());
}
