//! The published numbers are what the commands print. The experiment rows
//! of the README's short Results table and of docs/RESULTS.md's full one
//! (rows starting with "| `experiment ") each equal what `experiment`
//! prints, rounded to the decimals shown; docs/RESULTS.md's identification
//! tables are what `identify --family` prints.

use std::collections::HashMap;
use std::process::Command;

/// The files with experiment rows, and how many rows each has at least (so
/// that a table the filter no longer finds fails instead of passing empty).
const EXPERIMENT_TABLES: [(&str, usize); 2] = [("README.md", 4), ("docs/RESULTS.md", 7)];

/// The file holding the identification family's tables.
const FAMILY_TABLES: &str = "docs/RESULTS.md";

/// The text of `path`, relative to the repository root.
fn doc(path: &str) -> String {
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{full}: {e}"))
}

/// The numbers in `text`, each with its count of decimals.
fn numbers(text: &str) -> Vec<(f64, usize)> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for c in text.chars().chain(std::iter::once(' ')) {
        if c.is_ascii_digit() || (c == '.' && !cur.is_empty() && !cur.contains('.')) {
            cur.push(c);
        } else {
            let t = cur.trim_end_matches('.');
            if let Ok(v) = t.parse::<f64>() {
                let decimals = t.split_once('.').map_or(0, |(_, d)| d.len());
                out.push((v, decimals));
            }
            cur.clear();
        }
    }
    out
}

/// The printed numbers of `experiment ARGS` that the table shows: the two
/// stiffness errors (%), the two force errors (N), the model range.
fn printed(args: &[&str]) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_compliance-display"))
        .arg("experiment")
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    // 0, or 4 (EXIT_AXIS_NOT_RENDERED: a valid run whose numbers still
    // describe it, e.g. fig7-mismatch's 23 %).
    assert!(
        matches!(o.status.code(), Some(0 | 4)),
        "{args:?}: {stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let line = |prefix: &str| -> Vec<f64> {
        let l = stdout
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no '{prefix}' line in {stdout}"));
        numbers(&l[prefix.len()..])
            .into_iter()
            .map(|(v, _)| v)
            .collect()
    };
    let mut v = line("stiffness RMS error");
    v.extend(line("force estimate RMS"));
    v.extend(line("K_"));
    v
}

#[test]
fn results_tables_match_what_experiment_prints() {
    // Each command is run once, however many files show it.
    let mut runs: HashMap<String, Vec<f64>> = HashMap::new();
    for (file, min_rows) in EXPERIMENT_TABLES {
        let text = doc(file);
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("| `experiment "))
            .collect();
        assert!(rows.len() >= min_rows, "{file}: {rows:?}");
        for row in rows {
            check_row(file, row, &mut runs);
        }
    }
}

/// One experiment row of `file` against what its command prints.
fn check_row(file: &str, row: &str, runs: &mut HashMap<String, Vec<f64>>) {
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let command = cells[1].trim_matches('`');
    let args: Vec<&str> = command.split_whitespace().skip(1).collect();
    // Cells: stiffness errors (2 numbers), force errors (2 numbers and a
    // "3-D"), model range (2 numbers).
    let mut shown: Vec<(f64, usize)> = numbers(cells[2]);
    shown.extend(
        numbers(cells[3])
            .into_iter()
            .filter(|(v, d)| !(*v == 3.0 && *d == 0)),
    );
    shown.extend(numbers(cells[4]));
    let actual = runs
        .entry(command.to_string())
        .or_insert_with(|| printed(&args))
        .clone();
    assert_eq!(shown.len(), 6, "{file}: {row}: {shown:?}");
    // printed: 2 stiffness, 2 force, then the range's 2 values.
    let actual: Vec<f64> = actual
        .iter()
        .take(4)
        .chain(actual.iter().skip(4).take(2))
        .copied()
        .collect();
    for ((v, d), a) in shown.iter().zip(&actual) {
        let scale = 10f64.powi(*d as i32);
        assert!(
            ((a * scale).round() - v * scale).abs() < 0.5,
            "{file}: {command}: the table says {v}, experiment prints {a}"
        );
    }
}

/// The `|`-rows of the table in `text` whose header starts with `header`.
fn table<'a>(text: &'a str, header: &str) -> Vec<&'a str> {
    let mut rows = text.lines().skip_while(|l| !l.starts_with(header));
    let mut out = Vec::new();
    for l in rows.by_ref() {
        if !l.starts_with('|') {
            break;
        }
        out.push(l.trim_end());
    }
    out
}

#[test]
fn family_tables_are_what_identify_family_prints() {
    // docs/RESULTS.md's identification tables (fitted / true per variant,
    // errors before and after, with the feed-forward) are pasted from
    // `identify --family`; they must not drift from what the code prints.
    let results = doc(FAMILY_TABLES);
    let o = Command::new(env!("CARGO_BIN_EXE_compliance-display"))
        .args(["identify", "--family"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{stdout}");
    for header in [
        "| variant | mass m",
        "| variant | friction law",
        "| variant | force estimate RMS, identified (true model): Eq. 5",
    ] {
        let printed = table(&stdout, header);
        assert!(printed.len() >= 11, "{header}: {printed:?}");
        assert_eq!(
            table(&results, header),
            printed,
            "{FAMILY_TABLES}: {header}"
        );
    }
}
