//! docs/cli.md against the commands: the file is their rendering, and every example prints
//! exactly the documented keys.

use super::*;
use crate::docs::markdown;

fn cli_md_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli.md")
}

#[test]
fn docs_cli_md_is_the_rendering_of_the_definitions() {
    let want = markdown(Cli::command(), DOCS);
    let have = std::fs::read_to_string(cli_md_path()).unwrap_or_default();
    assert!(
        have == want,
        "docs/cli.md is stale: run `cargo run -q -p resetlab-cli -- help-markdown > docs/cli.md`"
    );
    // Every subcommand is documented, and nothing links outside the repository.
    for sub in Cli::command()
        .get_subcommands()
        .filter(|s| !s.is_hide_set())
    {
        assert!(want.contains(&format!("## `resetlab {}`", sub.get_name())));
    }
    assert!(!want.contains("](http") && !want.contains("](../"));
}

/// Every key path of `value`, array indices written `[]`, sorted and each once. Walked on its
/// `serde_json::Value`, where a non-finite number is `null`: harmless for the keys.
fn key_paths<T: Serialize + ?Sized>(value: &T) -> Vec<String> {
    fn walk(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    out.push(p.clone());
                    walk(v, &p, out);
                }
            }
            serde_json::Value::Array(a) => {
                for v in a {
                    walk(v, &format!("{path}[]"), out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(&serde_json::to_value(value).unwrap(), "", &mut out);
    out.sort();
    out.dedup();
    out
}

#[test]
fn key_paths_list_every_key_once() {
    #[derive(Serialize)]
    struct Inner {
        re: Vec<f64>,
    }
    #[derive(Serialize)]
    struct Outer {
        n: usize,
        gap: Option<f64>,
        harmonics: Vec<Inner>,
    }
    let v = Outer {
        n: 1,
        gap: None,
        harmonics: vec![Inner { re: vec![1.0] }, Inner { re: vec![] }],
    };
    assert_eq!(key_paths(&v), ["gap", "harmonics", "harmonics[].re", "n"]);
}

#[test]
fn docs_catalogue_md_is_the_rendering_of_the_catalogue() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/catalogue.md");
    let have = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        have == resetlab_core::catalogue::markdown(),
        "docs/catalogue.md is stale: run `cargo run -q -p resetlab-cli -- catalogue-markdown > docs/catalogue.md`"
    );
}

#[test]
fn every_override_flag_names_a_catalogue_parameter() {
    use resetlab_core::catalogue::param;
    use resetlab_core::design::OVERRIDE_PARAMS;
    // The design's flags of a command that takes a design, in their order, after the choice.
    let mut cmd = Cli::command();
    cmd.build();
    let hosidf = cmd.find_subcommand("hosidf").expect("the hosidf command");
    let flags: Vec<String> = hosidf
        .get_arguments()
        .filter_map(|a| a.get_long())
        .skip_while(|l| *l != "design")
        .skip(1)
        .take(OVERRIDE_PARAMS.len())
        .map(String::from)
        .collect();
    let want: Vec<String> = OVERRIDE_PARAMS
        .iter()
        .map(|n| n.replace('_', "-"))
        .collect();
    assert_eq!(flags, want);
    for name in OVERRIDE_PARAMS {
        let p = param(name).unwrap_or_else(|| panic!("{name} is not in the catalogue"));
        // The flag's help names the parameter's symbol (or, for the CRONE order, its CRONE).
        let arg = hosidf
            .get_arguments()
            .find(|a| a.get_long() == Some(&name.replace('_', "-")))
            .expect("the flag");
        let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
        let symbol = p.label.split(' ').next().unwrap_or(p.label);
        assert!(
            help.contains(symbol),
            "--{name}: {help:?} does not name {symbol}"
        );
    }
}

struct Keys(Vec<String>);

impl Sink for Keys {
    fn emit<T: Serialize>(&mut self, value: &T) -> Result<(), Fail> {
        self.0 = key_paths(value);
        Ok(())
    }
}

/// A key path is documented exactly, or under a documented `prefix.*`.
fn documented(keys: &[(&str, &str)], path: &str) -> bool {
    keys.iter().any(|(k, _)| {
        *k == path
            || k.strip_suffix(".*").is_some_and(|p| {
                path.strip_prefix(p)
                    .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
            })
    })
}

#[test]
fn every_example_runs_and_prints_exactly_the_documented_keys() {
    let tmp = std::env::temp_dir().join(format!("resetlab-doc-figs-{}", std::process::id()));
    for (name, doc) in DOCS {
        let mut argv: Vec<String> = std::iter::once("resetlab".to_string())
            .chain(doc.example.split_whitespace().map(String::from))
            .collect();
        if *name == "figures" {
            let i = argv.iter().position(|a| a == "--out").unwrap() + 1;
            argv[i] = tmp.to_string_lossy().into_owned();
        }
        if *name == "frf" {
            // CSV, not JSON: its rows are checked in tests/own_loop.rs.
            continue;
        }
        // Examples name files from the repository's root; the tests run in the crate's.
        for a in argv.iter_mut().filter(|a| a.starts_with("crates/")) {
            *a = format!("{}/../../{a}", env!("CARGO_MANIFEST_DIR"));
        }
        let cli = Cli::try_parse_from(&argv).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut keys = Keys(Vec::new());
        dispatch(cli.command, &mut keys).unwrap_or_else(|e| panic!("{name}: {e:?}"));
        for path in &keys.0 {
            assert!(
                documented(doc.keys, path),
                "{name}: `{path}` is not documented"
            );
        }
        for (k, _) in doc.keys.iter().filter(|(k, _)| !k.ends_with(".*")) {
            // Keys present only in other cases (a PID, a step input) are allowed to be absent
            // from the example when their meaning says when they appear.
            let conditional = [
                "lemma1.note",
                "step",
                "h_beta.certificate_at_high_frequency_limit",
                "h_beta.lmi_certificate",
                "base_linear_note",
                "truncated_from",
            ]
            .iter()
            .any(|c| k == c || k.starts_with(&format!("{c}.")));
            assert!(
                conditional || keys.0.iter().any(|p| p == k),
                "{name}: documented `{k}` is not in the example's output"
            );
        }
    }
    std::fs::remove_dir_all(tmp).ok();
}
