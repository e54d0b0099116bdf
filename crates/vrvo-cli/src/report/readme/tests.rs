//! Tests of the READMEs' blocks: splicing, reading tables and figures, wrapping.

use super::*;

fn blocks() -> BTreeMap<&'static str, String> {
    BTreeMap::from([("a", "new\n".to_owned())])
}

#[test]
fn splice_replaces_the_content_between_markers_and_keeps_the_rest() {
    let text = "intro\n<!-- vrvo report: a -->\nold\nlines\n<!-- /vrvo report -->\noutro\n";
    let out = splice(text, &blocks(), Path::new("R.md")).unwrap_or_default();
    assert_eq!(
        out,
        "intro\n<!-- vrvo report: a -->\nnew\n<!-- /vrvo report -->\noutro\n"
    );
    // Splicing again changes nothing.
    assert_eq!(splice(&out, &blocks(), Path::new("R.md")).ok(), Some(out));
}

#[test]
fn splice_names_the_line_of_a_bad_marker() {
    for (text, line, message) in [
        ("x\n<!-- vrvo report: a -->\nold\n", 2, "not closed"),
        ("<!-- /vrvo report -->\n", 1, "without its opening"),
        (
            "<!-- vrvo report: b -->\n<!-- /vrvo report -->\n",
            1,
            "no block `b`",
        ),
        (
            "<!-- vrvo report: a -->\n<!-- vrvo report: a -->\n",
            2,
            "inside the block",
        ),
    ] {
        let e = splice(text, &blocks(), Path::new("R.md"))
            .err()
            .map(|e| e.to_string());
        let e = e.unwrap_or_default();
        assert!(
            e.starts_with(&format!("R.md:{line}: ")) && e.contains(message),
            "{e}"
        );
    }
}

#[test]
fn tables_are_read_by_column_name() {
    let doc = Doc::new("# T\n\n## S\n\ntext\n\n| a | b |\n|---|---|\n| 1 | x |\n| 2 | y |\n\n## U\n\n| a | b |\n|---|---|\n| 1 | z |\n");
    let t = doc.table("S", &["a"]);
    assert_eq!(
        t.as_ref().and_then(|t| t.cell(&[("a", "2")], "b")),
        Some("y")
    );
    let u = doc.table("U", &["a"]);
    assert_eq!(
        u.as_ref().and_then(|t| t.cell(&[("a", "1")], "b")),
        Some("z")
    );
    assert!(doc.table("V", &["a"]).is_none());
}

#[test]
fn wrap_refills_paragraphs_and_items_and_leaves_tables() {
    let text = "one two\nthree four five\n- six seven\n  eight nine\n\n| a | b |\n";
    assert_eq!(
        wrap(text, 10),
        "one two\nthree four\nfive\n- six\n  seven\n  eight\n  nine\n\n| a | b |\n"
    );
    // A unit is not wrapped away from its number.
    assert_eq!(wrap("aaaaa 99.5 %, b", 8), "aaaaa\n99.5 %,\nb\n");
}

#[test]
fn numbers_are_read_after_their_words_and_grouped_by_thousands() {
    assert_eq!(number_after("takes 42.4 ms.", "takes "), Some("42.4"));
    assert_eq!(number_after("is 1.12× its", "is "), Some("1.12"));
    assert_eq!(number_after("ends 7.", "ends "), Some("7"));
    assert_eq!(number_after("none", "takes "), None);
    assert_eq!(thousands("52991"), "52,991");
    assert_eq!(thousands("1000"), "1,000");
    assert_eq!(thousands("999"), "999");
}
