//! Bad input: malformed case files and `--set` values give exit status 2 and a message that
//! names the key; no mutation of a case file makes the parser panic.

use std::process::Command;

use swarf_tests::binary::{root, swarf_binary};

use proptest::prelude::*;
use swarf::case::Case;

fn main_case() -> String {
    std::fs::read_to_string(root().join("cases/ti6al4v-318.toml")).expect("the shipped case")
}

/// `text` with the line that starts with `key =` replaced by `line` (removed when empty).
fn with_line(text: &str, key: &str, line: &str) -> String {
    let mut found = false;
    let out: Vec<String> = text
        .lines()
        .filter_map(|l| {
            if l.split('=').next().map(str::trim) == Some(key) && !found {
                found = true;
                (!line.is_empty()).then(|| line.to_string())
            } else {
                Some(l.to_string())
            }
        })
        .collect();
    assert!(found, "no line for {key}");
    out.join("\n")
}

/// What is wrong, the file contents (None: the shipped case), the --set values, and words
/// the message must contain.
type Row = (&'static str, Option<Vec<u8>>, Vec<&'static str>, Vec<&'static str>);

fn table() -> Vec<Row> {
    let c = main_case();
    let file = |s: String| Some(s.into_bytes());
    vec![
        ("empty file", Some(Vec::new()), vec![], vec!["missing section"]),
        ("binary garbage", Some(vec![0xff, 0xfe, 0x00, 0x9c, 0x01, 0xc3]), vec![], vec!["case.toml"]),
        ("not TOML", file("this is not = = toml".into()), vec![], vec!["case.toml"]),
        ("missing section", file(c.replace("[cut]", "[cutx]")), vec![], vec!["cutx", "did you mean 'cut'"]),
        ("missing key", file(with_line(&c, "distance", "")), vec![], vec!["cut.distance"]),
        ("unknown key", file(c.replace("friction = ", "fricton = ")), vec![], vec!["contact.fricton", "friction"]),
        ("string for number", file(with_line(&c, "young", "young = \"stiff\"")), vec![], vec!["young"]),
        ("bool for number", file(with_line(&c, "density", "density = true")), vec![], vec!["density"]),
        ("float for count", file(with_line(&c, "frames", "frames = 2.5")), vec![], vec!["output.frames"]),
        ("negative count", file(with_line(&c, "frames", "frames = -3")), vec![], vec!["output.frames"]),
        ("zero density", file(with_line(&c, "density", "density = 0.0")), vec![], vec!["workpiece.material.density"]),
        ("poisson 0.5", file(with_line(&c, "poisson", "poisson = 0.5")), vec![], vec!["poisson"]),
        ("poisson -1", file(with_line(&c, "poisson", "poisson = -1.0")), vec![], vec!["poisson"]),
        (
            "T_r above T_m",
            file(with_line(&c, "melting_temperature", "melting_temperature = 200.0")),
            vec![],
            vec!["reference_temperature"],
        ),
        ("huge number", file(with_line(&c, "length", "length = 1e300")), vec![], vec!["workpiece"]),
        (
            "huge integer",
            file(with_line(&c, "particles_over_height", "particles_over_height = 99999999999999999999")),
            vec![],
            vec!["case.toml"],
        ),
        (
            "set: unknown key",
            None,
            vec!["contact.fricton=0.2"],
            vec!["contact.fricton", "did you mean 'contact.friction'"],
        ),
        ("set: unknown section", None, vec!["thermall.model=reference"], vec!["thermall", "did you mean 'thermal'"]),
        ("set: not KEY=VALUE", None, vec!["contact.friction"], vec!["KEY=VALUE"]),
        ("set: string for number", None, vec!["contact.friction=high"], vec!["contact.friction", "--set"]),
        ("set: negative friction", None, vec!["contact.friction=-0.1"], vec!["contact.friction", "-0.1"]),
        (
            "set: too few particles",
            None,
            vec!["workpiece.particles_over_height=4"],
            vec!["particles_over_height", "at least 5"],
        ),
        ("set: bad model", None, vec!["thermal.model=hot"], vec!["thermal.model", "reference"]),
        ("set: rake angle", None, vec!["tool.rake_angle_deg=60"], vec!["tool.rake_angle_deg"]),
        ("set: clearance angle", None, vec!["tool.clearance_angle_deg=0"], vec!["tool.clearance_angle_deg"]),
        ("set: negative edge radius", None, vec!["tool.edge_radius=-1e-6"], vec!["tool.edge_radius"]),
        (
            "set: chip thicker than workpiece",
            None,
            vec!["workpiece.uncut_chip_thickness=0.5e-3"],
            vec!["uncut_chip_thickness"],
        ),
        ("set: cut longer than workpiece", None, vec!["cut.distance=5e-3"], vec!["cut.distance"]),
        ("set: emissivity above 1", None, vec!["thermal.emissivity=1.5"], vec!["thermal.emissivity"]),
        ("set: heat fraction", None, vec!["contact.heat_fraction=2"], vec!["contact.heat_fraction"]),
        ("set: infinite speed", None, vec!["tool.speed=inf"], vec!["tool.speed"]),
        ("set: NaN conductivity", None, vec!["tool.conductivity=nan"], vec!["tool.conductivity"]),
        (
            "set: too many particles",
            None,
            vec!["workpiece.particles_over_height=100000"],
            vec!["particles_over_height"],
        ),
        ("set: a section as a key", None, vec!["workpiece=3"], vec!["workpiece"]),
    ]
}

#[test]
fn malformed_cases_exit_2_naming_the_key() {
    let exe = swarf_binary();
    let dir = std::env::temp_dir().join(format!("swarf-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rows = table();
    assert!(rows.len() >= 25);
    for (what, contents, sets, words) in rows {
        let path = dir.join("case.toml");
        match &contents {
            Some(bytes) => std::fs::write(&path, bytes).unwrap(),
            None => std::fs::write(&path, main_case()).unwrap(),
        }
        let mut cmd = Command::new(&exe);
        cmd.arg("run").arg(&path).arg("--out").arg(dir.join("out"));
        for s in &sets {
            cmd.args(["--set", s]);
        }
        let out = cmd.output().expect("the binary runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: exit {:?}, stderr: {err}", out.status.code());
        for w in words {
            assert!(err.contains(w), "{what}: '{w}' not in: {err}");
        }
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(!dir.join("out").exists(), "{what}: an output directory was made for a bad case");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_sweep_value_exits_2() {
    let out = Command::new(swarf_binary())
        .args(["sweep", "default", "--vary", "contact.friction=0.3,-2", "--out"])
        .arg(std::env::temp_dir().join(format!("swarf-badsweep-{}", std::process::id())))
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("contact.friction") && err.contains("-2"), "{err}");
}

/// One edit of a case file's text.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    ReplaceValue(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), "[ -~\\n]{0,12}").prop_map(|(a, s)| Edit::Insert(a, s)),
        any::<usize>().prop_map(Edit::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        (
            any::<usize>(),
            prop_oneof![
                Just("-1".to_string()),
                Just("1e308".into()),
                Just("0".into()),
                Just("nan".into()),
                Just("\"x\"".into()),
                Just("[1, 2]".into()),
                Just("{a = 1}".into()),
                Just("18446744073709551615".into()),
                "[0-9.e+-]{1,10}"
            ]
        )
            .prop_map(|(a, s)| Edit::ReplaceValue(a, s)),
    ]
}

fn apply(text: &str, e: &Edit) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    match e {
        Edit::Delete(a, n) => {
            let a = a % chars.len().max(1);
            chars[..a].iter().chain(chars[(a + n).min(chars.len())..].iter()).collect()
        }
        Edit::Insert(a, s) => {
            let a = a % (chars.len() + 1);
            chars[..a].iter().collect::<String>() + s + &chars[a..].iter().collect::<String>()
        }
        Edit::DuplicateLine(a) => {
            let a = a % lines.len();
            let l = lines[a].clone();
            lines.insert(a, l);
            lines.join("\n")
        }
        Edit::SwapLines(a, b) => {
            let n = lines.len();
            lines.swap(a % n, b % n);
            lines.join("\n")
        }
        Edit::ReplaceValue(a, v) => {
            let a = a % lines.len();
            if let Some((k, _)) = lines[a].split_once('=') {
                lines[a] = format!("{k}= {v}");
            }
            lines.join("\n")
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_case_files_never_panic(edits in proptest::collection::vec(edit(), 1..5)) {
        let mut text = main_case();
        for e in &edits {
            text = apply(&text, e);
        }
        // Either a case that passed every check, or an error that names the file.
        match Case::parse("mutated.toml", &text, &[]) {
            Ok(case) => prop_assert!(case.check().is_ok()),
            Err(e) => prop_assert!(e.to_string().starts_with("mutated.toml")),
        }
    }
}
