//! Reading the docs a block is made from: Markdown sections ([`Doc`]), their tables
//! ([`Table`]), and the figures written in their sentences.

/// A Markdown table: its header cells and its rows of cells, trimmed.
pub(super) struct Table {
    pub(super) header: Vec<String>,
    pub(super) rows: Vec<Vec<String>>,
}

fn cells(line: &str) -> Vec<String> {
    line.trim()
        .trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_owned())
        .collect()
}

impl Table {
    /// The index of the column headed `name`.
    pub(super) fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The first row whose cells in the named columns are the given ones.
    pub(super) fn row(&self, key: &[(&str, &str)]) -> Option<&[String]> {
        let key: Vec<(usize, &str)> = key
            .iter()
            .map(|(c, v)| self.column(c).map(|k| (k, *v)))
            .collect::<Option<_>>()?;
        self.rows
            .iter()
            .find(|r| {
                key.iter()
                    .all(|(k, v)| r.get(*k).map(String::as_str) == Some(v))
            })
            .map(Vec::as_slice)
    }

    /// The cell in column `name` of the row with `key`.
    pub(super) fn cell(&self, key: &[(&str, &str)], name: &str) -> Option<&str> {
        let k = self.column(name)?;
        self.row(key)?.get(k).map(String::as_str)
    }
}

/// A Markdown document: its sections (by `## ` heading) and their tables.
pub(super) struct Doc<'a> {
    text: &'a str,
}

impl<'a> Doc<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Self { text }
    }

    /// The section headed `## {heading}`, up to the next `## ` heading.
    pub(super) fn section(&self, heading: &str) -> Option<&'a str> {
        let start = self
            .text
            .match_indices(&format!("## {heading}\n"))
            .find(|(k, _)| *k == 0 || self.text.as_bytes()[k - 1] == b'\n')?
            .0;
        let body = &self.text[start..];
        let end = body[3..].find("\n## ").map_or(body.len(), |k| k + 4);
        Some(&body[..end])
    }

    /// Every table of the document, in order.
    pub(super) fn tables(&self) -> Vec<Table> {
        tables(self.text)
    }

    /// The first table of section `heading` whose header begins with the cells `columns`.
    pub(super) fn table(&self, heading: &str, columns: &[&str]) -> Option<Table> {
        tables(self.section(heading)?).into_iter().find(|t| {
            t.header.len() >= columns.len() && t.header.iter().zip(columns).all(|(h, c)| h == c)
        })
    }
}

fn tables(text: &str) -> Vec<Table> {
    let mut out = Vec::new();
    let lines: Vec<&str> = text.lines().collect();
    let mut k = 0;
    while k + 1 < lines.len() {
        let is_row = |l: &str| l.trim_start().starts_with('|');
        if is_row(lines[k]) && lines[k + 1].trim_start().starts_with("|---") {
            let header = cells(lines[k]);
            let mut rows = Vec::new();
            k += 2;
            while k < lines.len() && is_row(lines[k]) {
                rows.push(cells(lines[k]));
                k += 1;
            }
            out.push(Table { header, rows });
        } else {
            k += 1;
        }
    }
    out
}

/// The number that follows `prefix` in `text` (digits, `.`, `,`), as written.
pub(super) fn number_after<'a>(text: &'a str, prefix: &str) -> Option<&'a str> {
    let start = text.find(prefix)? + prefix.len();
    let rest = &text[start..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == ','))
        .unwrap_or(rest.len());
    let n = rest[..end].trim_end_matches(['.', ',']);
    (!n.is_empty()).then_some(n)
}

/// `n` with thousands separated by commas: `52991` → `52,991`.
pub(super) fn thousands(n: &str) -> String {
    let digits: Vec<char> = n.chars().collect();
    let mut out = String::new();
    for (k, c) in digits.iter().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(*c);
    }
    out
}
