//! The book's reference of output columns, `docs/book/src/reference/columns.md`, is generated
//! from the code's own column tables (the ones the writers take their headers from): this
//! test fails when the page and the code differ. `POLYDEM_WRITE_BOOK=1 cargo test --release
//! book` writes the page anew.

use std::path::Path;

/// A Markdown table of `(name, unit or meaning)` rows; `what` heads the first column.
fn table(what: &str, rows: &[(&str, &str)]) -> String {
    let mut t = format!("| {what} | unit and meaning |\n|---|---|\n");
    for (name, unit) in rows {
        t.push_str(&format!("| `{name}` | {} |\n", unit.replace('|', "\\|")));
    }
    t
}

/// The page, from the code.
fn page() -> String {
    use polydem::measure::energy::ENERGY_COLUMNS;
    use polydem::record::contacts::CONTACT_COLUMNS;
    use polydem::shear::layers::LAYER_COLUMNS;
    use polydem::shear::series::COLUMNS;
    use polydem::shear::tracks::TRACK_COLUMNS;
    let mut energy = COLUMNS[..3].to_vec();
    energy.extend(ENERGY_COLUMNS);
    let mut p = String::from(
        "# Every output column\n\n\
         <!-- Generated from the code's column tables by tests/book.rs; do not edit by hand:\n     \
         POLYDEM_WRITE_BOOK=1 cargo test --release book -->\n\n\
         The columns of the CSV files a shear run writes, in order, with their units (SI; angles\n\
         in degrees in [0, 180) unless given in rad), and the keys of its `summary.json`. Each\n\
         table is the one the file's writer takes its header from (for `summary.json`, the one a\n\
         test holds a written summary to). Definitions: [Input checks and outputs](../outputs.md).\n",
    );
    for (file, about, rows) in [
        ("series.csv", "one row per sample (`src/shear/series.rs`, `COLUMNS`)", COLUMNS.to_vec()),
        ("layers.csv", "one row per sample and layer (`src/shear/layers.rs`, `LAYER_COLUMNS`)", LAYER_COLUMNS.to_vec()),
        ("energy.csv", "with `--energy`, one row per sample (`src/measure/energy.rs`, `ENERGY_COLUMNS`)", energy),
        (
            "tracks.csv",
            "with `--track N`, one row per sample and tracked grain (`src/shear/tracks.rs`)",
            TRACK_COLUMNS.to_vec(),
        ),
        (
            "contacts_start.csv, contacts_end.csv",
            "one row per contact (`src/record/contacts.rs`, `CONTACT_COLUMNS`)",
            CONTACT_COLUMNS.to_vec(),
        ),
    ] {
        p.push_str(&format!(
            "\n## `{}`\n\n{}.\n\n{}",
            file.replace(", ", "`, `"),
            capitalise(about),
            table("column", &rows)
        ));
    }
    p.push_str(&format!(
        "\n## `summary.json`\n\nOne object per run (`src/shear/outcome.rs`, `SUMMARY_KEYS`), nested keys joined by `.`.\n\n{}",
        table("key", polydem::shear::outcome::SUMMARY_KEYS)
    ));
    p
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or_else(String::new, |f| f.to_uppercase().collect::<String>() + c.as_str())
}

#[test]
fn the_column_reference_is_the_codes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/book/src/reference/columns.md");
    let want = page();
    if std::env::var_os("POLYDEM_WRITE_BOOK").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "{} differs from the code's column tables; write it anew with POLYDEM_WRITE_BOOK=1 cargo test --release book",
        path.display()
    );
}

/// The Rust code shown in the README is the real code of an example that CI runs: every
/// ```` ```rust ```` block of `README.md` appears verbatim in one of `examples/`.
#[test]
fn the_readmes_code_is_an_examples_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let examples: Vec<String> = ["examples/cohesion.rs", "examples/biaxial.rs", "examples/user-crate/src/main.rs"]
        .iter()
        .map(|f| std::fs::read_to_string(root.join(f)).unwrap())
        .collect();
    let mut blocks = 0;
    for block in readme.split("```rust\n").skip(1) {
        let code = block.split("```").next().unwrap();
        assert!(examples.iter().any(|e| e.contains(code)), "README code not found in examples/:\n{code}");
        blocks += 1;
    }
    assert!(blocks >= 1, "the README shows the code of an example");
}
