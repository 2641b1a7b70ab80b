//! `jounce fmu`: the archive it writes (description, binary, resources, the road files
//! the config names), the FMU's instance on those resources running as `jounce simulate`
//! runs, and its refusals. (The shared library itself is driven by fmpy in
//! python/tests/test_fmu.py; here a stand-in is packed and the instance is the crate's.)

use std::io::Read;
use std::path::Path;
use std::process::{Command, Output};

fn jounce(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const STAND_IN: &[u8] = b"\x7fELF\x02\x01\x01 a stand-in for libjounce_fmu.so";

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    (head, lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect())
}

/// The archive's files by name.
fn unzip(path: &Path) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            let mut bytes = vec![];
            f.read_to_end(&mut bytes).unwrap();
            (f.name().unwrap().to_string(), bytes)
        })
        .collect()
}

#[test]
fn an_fmu_carries_its_road_files_and_runs_as_simulate_does() {
    // The full car on an OpenCRG surface (jounce's own, from an ISO 8608 road): the FMU
    // carries the .crg under resources/roads/, its config pointing there, and an instance
    // on the unpacked resources is `jounce simulate` on the original config, bit for bit.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let example = String::from_utf8(jounce(&["example-config"]).stdout).unwrap();
    let iso = jounce_testkit::edit::with(
        &example,
        "road.left",
        "{ type = \"iso8608\", class = \"C\", length = 100.0, seed = 3 }",
    );
    std::fs::write(d.join("iso.toml"), iso).unwrap();
    let crg = d.join("surface.crg");
    let o = jounce(&[
        "road",
        "--model",
        "full",
        "--config",
        d.join("iso.toml").to_str().unwrap(),
        "-o",
        crg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let half = 0.5 * 1.539; // the example config's track_front [m]
    let track = |v: f64| format!("{{ type = \"crg\", path = \"surface.crg\", v = {v} }}");
    let on_crg = jounce_testkit::edit::with(
        &jounce_testkit::edit::with(&example, "road.left", &track(half)),
        "road.right",
        &track(-half),
    );
    let cfg = d.join("crg.toml");
    std::fs::write(&cfg, &on_crg).unwrap();
    std::fs::write(d.join("lib.so"), STAND_IN).unwrap();
    let fmu = d.join("car.fmu");
    let outputs = "body.z,body.roll,tire.rear_right.load";
    let o = jounce(&[
        "fmu",
        "--model",
        "full",
        "--config",
        cfg.to_str().unwrap(),
        "--t-end",
        "3",
        "--outputs",
        outputs,
        "--library",
        d.join("lib.so").to_str().unwrap(),
        "-o",
        fmu.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let files = unzip(&fmu);
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "binaries/x86_64-linux/jounce.so",
            "resources/jounce-fmu.toml",
            "resources/roads/surface.crg",
        ],
        "one file for the two tracks that read it"
    );
    assert_eq!(files[1].1, STAND_IN, "the library packed as given");
    assert_eq!(files[3].1, std::fs::read(&crg).unwrap());
    let xml = String::from_utf8(files[0].1.clone()).unwrap();
    assert!(xml.contains(r#"fixedInternalStepSize="1e-3""#) && xml.contains(r#"stopTime="3""#), "{xml}");
    // Unpacked elsewhere (the config's folder gone from view), the instance runs.
    let unpacked = tempfile::tempdir().unwrap();
    for (name, bytes) in &files {
        let p = unpacked.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }
    let token = xml.split("instantiationToken=\"").nth(1).unwrap().split('"').next().unwrap();
    let mut fmu = jounce_fmu::Instance::new(&unpacked.path().join("resources"), Some(token)).unwrap();
    fmu.enter_initialization(0.0, Some(3.0)).unwrap();
    fmu.exit_initialization().unwrap();
    let sim = d.join("sim.csv");
    let o = jounce(&[
        "simulate",
        "--model",
        "full",
        "--config",
        cfg.to_str().unwrap(),
        "--t-end",
        "3",
        "--record",
        outputs,
        "-o",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (head, rows) = csv(&sim);
    let vrs: Vec<u32> =
        head[1..].iter().map(|n| fmu.variables().list.iter().find(|v| &v.name == n).unwrap().vr).collect();
    for (k, row) in rows.iter().enumerate().skip(1) {
        fmu.do_step((k - 1) as f64 * 1e-3, 1e-3).unwrap();
        for (j, &vr) in vrs.iter().enumerate() {
            assert_eq!(fmu.get_f64(vr).unwrap().to_bits(), row[j + 1].to_bits(), "{} at row {k}", head[j + 1]);
        }
    }
    assert_eq!(rows.len(), 3001);
}

#[test]
fn refusals_name_the_value_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("lib.so"), STAND_IN).unwrap();
    std::fs::write(d.join("text.so"), "not a library").unwrap();
    let out = d.join("x.fmu");
    let lib = d.join("lib.so");
    for (args, want) in [
        (vec!["--outputs", "body.zz"], "body.zz"),
        (vec!["--dt", "0.05"], "stability bound"),
        (vec!["--dt", "-1"], "dt"),
        (vec!["--library", d.join("text.so").to_str().unwrap()], "not a shared library"),
        (vec!["--library", d.join("none.so").to_str().unwrap()], "none.so"),
        (vec!["--load-case", "roof"], "roof"),
    ] {
        let mut a = vec!["fmu", "-o", out.to_str().unwrap()];
        if !args.contains(&"--library") {
            a.extend(["--library", lib.to_str().unwrap()]);
        }
        a.extend(&args);
        let o = jounce(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote a file");
    }
    // The negative control: the same command with good values writes the FMU.
    let o = jounce(&["fmu", "-o", out.to_str().unwrap(), "--library", lib.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.exists());
}
