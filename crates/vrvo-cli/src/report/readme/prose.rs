//! The READMEs' prose: [`wrap`] refills paragraphs and list items at [`WIDTH`], [`fill`] puts
//! the figures into a text.

use super::NOT_MEASURED;

/// The width the READMEs' prose is wrapped at (characters).
pub const WIDTH: usize = 100;

/// Words that [`wrap`] keeps on the line of the number before them.
const UNITS: [&str; 6] = ["%", "s", "ms", "µs", "m", "steps"];

/// `text` with each paragraph and each list item (`- `) wrapped at `width` characters, list
/// items continued with two spaces; tables and code are not wrapped. Ends with a newline.
pub(super) fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    // Paragraphs and items: their lines joined, then refilled.
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if para.is_empty() {
            return;
        }
        let joined = para.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ");
        let (first, rest, words) = match joined.strip_prefix("- ") {
            Some(item) => ("- ", "  ", item.to_owned()),
            None => ("", "", joined),
        };
        // A unit stays on the line of its number: `97.9 %`, `40 s`.
        let mut tokens: Vec<String> = Vec::new();
        for word in words.split_whitespace() {
            let unit = UNITS.contains(&word.trim_end_matches([',', ';', '.', ')']));
            match tokens.last_mut() {
                Some(last) if unit => {
                    last.push(' ');
                    last.push_str(word);
                }
                _ => tokens.push(word.to_owned()),
            }
        }
        let mut line = first.to_owned();
        let mut empty = true;
        for word in &tokens {
            if !empty && line.chars().count() + 1 + word.chars().count() > width {
                out.push_str(line.trim_end());
                out.push('\n');
                line = rest.to_owned();
                empty = true;
            }
            if !empty {
                line.push(' ');
            }
            line.push_str(word);
            empty = false;
        }
        out.push_str(&line);
        out.push('\n');
        para.clear();
    };
    let mut para: Vec<&str> = Vec::new();
    let mut code = false;
    for l in text.lines() {
        if l.starts_with("```") {
            flush(&mut para, &mut out);
            code = !code;
            out.push_str(l);
            out.push('\n');
        } else if code || l.starts_with('|') {
            flush(&mut para, &mut out);
            out.push_str(l);
            out.push('\n');
        } else if l.trim().is_empty() {
            flush(&mut para, &mut out);
            out.push('\n');
        } else {
            if l.starts_with("- ") {
                flush(&mut para, &mut out);
            }
            para.push(l);
        }
    }
    flush(&mut para, &mut out);
    out
}

/// `text` with every `{name}` of `values` replaced, a missing value by [`NOT_MEASURED`].
pub(super) fn fill(text: &str, values: &[(&str, Option<String>)]) -> String {
    let mut out = text.to_owned();
    for (name, value) in values {
        let value = value.clone().unwrap_or_else(|| NOT_MEASURED.to_owned());
        out = out.replace(&format!("{{{name}}}"), &value);
    }
    out
}
