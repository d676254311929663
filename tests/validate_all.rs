//! `pcsph validate all`: the preview suite writes every report with finite numbers, and the
//! README's and the docs' validation tables quote docs/results/summary.json.

use std::path::Path;
use std::process::Command;

use pcsph::validate::all::{format_value, Item};
use serde_json::Value;

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The fields of each report that a run always measures (a NaN would be written as null).
fn key_fields(item: &str) -> &'static [&'static str] {
    match item {
        "divergence_a" | "divergence_b" => &["/kappa_max", "/max_div/0", "/max_div/3"],
        "hydrostatic_2d" | "hydrostatic_3d" => &[
            "/runs/0/pressure_rel_error",
            "/runs/1/pressure_rel_error",
            "/runs/0/drift_dx",
        ],
        "dambreak" => &["/runs/0/front_rms_error", "/runs/1/pressure_noise"],
        "drop" => &["/laplace_rel_error", "/volume_change", "/sphericity"],
        "variants" => &[
            "/rows/0/dambreak/front_rms_error",
            "/rows/0/hydrostatic_2d/drift_dx",
        ],
        "spheric2" => &["/levels/H1/rms_m", "/pressures/P1/rms_pa", "/volume_change"],
        other => panic!("no key fields for {other}"),
    }
}

// Measured 2026-12-17 on 2 cores under a load of ~10: 66-96 s wall, most of it the variants'
// seven rows (their wet-bed boundary comes from the cache after the first).
#[test]
fn preview_suite_writes_every_report_with_finite_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pcsph"))
        .args(["validate", "all", "--preview", "--out"])
        .arg(dir.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "validate all --preview failed:\n{stderr}"
    );
    for (k, item) in Item::ALL.iter().enumerate() {
        let line = format!("[{}/{}] {} done in", k + 1, Item::ALL.len(), item.name());
        assert!(
            stderr.contains(&line),
            "no progress line '{line}' in:\n{stderr}"
        );
    }

    let summary = read_json(&dir.path().join("summary.json"));
    let items = summary["items"].as_object().expect("summary has items");
    let mut names: Vec<&str> = items.keys().map(String::as_str).collect();
    let mut expected: Vec<&str> = Item::ALL.iter().map(|i| i.name()).collect();
    names.sort();
    expected.sort();
    assert_eq!(names, expected);

    for (name, entry) in items {
        assert_eq!(entry["preview"], Value::Bool(true), "{name}");
        assert!(entry["failed"].is_null(), "{name}: {}", entry["failed"]);
        let metrics = entry["metrics"].as_object().unwrap();
        assert!(!metrics.is_empty(), "{name} has no metrics");
        for (key, v) in metrics {
            let x = v.as_f64();
            assert!(x.is_some_and(f64::is_finite), "{name}.{key} = {v}");
        }
        let files: Vec<&str> = entry["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert_eq!(files[0], format!("{name}.json"), "the report comes first");
        let report = read_json(&dir.path().join(files[0]));
        for field in key_fields(name) {
            let v = report.pointer(field);
            assert!(
                v.and_then(Value::as_f64).is_some_and(f64::is_finite),
                "{name}.json{field} = {v:?}"
            );
        }
        for f in &files[1..] {
            let bytes = std::fs::read(dir.path().join(f)).unwrap();
            if f.ends_with(".png") {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f} is not a PNG");
                assert!(
                    bytes.len() > 10_000,
                    "{f}: {} bytes, an empty plot",
                    bytes.len()
                );
            } else {
                assert!(!bytes.is_empty(), "{f} is empty");
            }
        }
    }

    // The divergence test runs at its one size in the preview too: the loop must take max
    // ∣∇·v∣ down by 20 iterations as the paper's Table 1 does (paper: 0.035 and 0.030).
    for ex in ["divergence_a", "divergence_b"] {
        let r = items[ex]["metrics"]["max_div_ratio_20"].as_f64().unwrap();
        assert!((0.02..0.04).contains(&r), "{ex}: max div ratio {r}");
    }
    // One row per metric in summary.md.
    let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    let rows = md.lines().filter(|l| l.contains("` |")).count();
    let metrics: usize = items
        .values()
        .map(|e| e["metrics"].as_object().unwrap().len())
        .sum();
    assert_eq!(rows, metrics, "{md}");
}

/// `(item.key, value)` for every table row of `text` with a `` `item.key` `` cell: the value is
/// the next cell.
fn quoted_values(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for line in text.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        for (k, c) in cells.iter().enumerate() {
            let key = c.strip_prefix('`').and_then(|c| c.strip_suffix('`'));
            if let Some(key) = key.filter(|k| k.contains('.') && !k.contains(' ')) {
                let item = key.split('.').next().unwrap();
                if Item::from_name(item).is_some() {
                    out.push((key.to_string(), cells[k + 1].to_string()));
                }
            }
        }
    }
    out
}

fn check_quotes(doc: &str, min_rows: usize) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let summary = read_json(&root.join("docs/results/summary.json"));
    let text = std::fs::read_to_string(root.join(doc)).unwrap();
    let quotes = quoted_values(&text);
    assert!(
        quotes.len() >= min_rows,
        "{doc}: {} quoted values, expected at least {min_rows}",
        quotes.len()
    );
    for (key, shown) in &quotes {
        let (item, metric) = key.split_once('.').unwrap();
        let entry = &summary["items"][item];
        assert_eq!(
            entry["preview"],
            Value::Bool(false),
            "{doc} quotes {key} from a preview run"
        );
        let value = entry["metrics"][metric]
            .as_f64()
            .unwrap_or_else(|| panic!("{doc}: {key} is not in docs/results/summary.json"));
        assert_eq!(
            shown,
            &format_value(value),
            "{doc}: {key} shows {shown}, docs/results/summary.json has {value}"
        );
    }
}

#[test]
fn readme_validation_table_quotes_the_committed_summary() {
    check_quotes("README.md", 12);
}

#[test]
fn validation_doc_quotes_the_committed_summary() {
    check_quotes("docs/validation.md", 30);
}

#[test]
fn dambreak_and_probes_docs_quote_the_committed_summary() {
    check_quotes("docs/dambreak.md", 6);
    check_quotes("docs/probes.md", 4);
}
