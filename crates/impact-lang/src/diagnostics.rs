//! Diagnostics: located errors with a stable code, label and help, rendered by miette.

use crate::span::{SourceMap, Span};
use miette::{LabeledSpan, NamedSource, SourceSpan};
use std::fmt;
use std::sync::Arc;

/// A diagnostic before its source is attached (spans only). Built by the parser, the checker
/// and the interpreter; resolved into a [`Diagnostic`] against a [`SourceMap`].
#[derive(Debug, Clone, PartialEq)]
pub struct Diag {
    pub code: &'static str,
    pub message: String,
    pub span: Span,
    pub label: String,
    pub help: Option<String>,
    /// Further labelled spans in the same file.
    pub notes: Vec<(Span, String)>,
    /// Call sites, innermost first ("called from here").
    pub chain: Vec<Span>,
}

impl Diag {
    pub fn new(code: &'static str, span: Span, message: impl Into<String>) -> Self {
        Diag {
            code,
            message: message.into(),
            span,
            label: String::new(),
            help: None,
            notes: Vec::new(),
            chain: Vec::new(),
        }
    }
    pub fn label(mut self, l: impl Into<String>) -> Self {
        self.label = l.into();
        self
    }
    pub fn help(mut self, h: impl Into<String>) -> Self {
        self.help = Some(h.into());
        self
    }
    pub fn note(mut self, span: Span, text: impl Into<String>) -> Self {
        self.notes.push((span, text.into()));
        self
    }
    /// Attach the sources: the result is self-contained and renderable.
    pub fn resolve(&self, sources: &SourceMap) -> Diagnostic {
        let file = sources.get(self.span.file);
        let (line, column) = line_col(&file.text, self.span.start);
        let mut labels = vec![(to_source_span(self.span, &file.text), self.label.clone())];
        for (s, t) in &self.notes {
            if s.file == self.span.file {
                labels.push((to_source_span(*s, &file.text), t.clone()));
            }
        }
        // Consecutive identical call sites (recursion) are shown once with a count.
        let mut groups: Vec<(Span, usize)> = Vec::new();
        for site in &self.chain {
            match groups.last_mut() {
                Some((s, n)) if s == site => *n += 1,
                _ => groups.push((*site, 1)),
            }
        }
        let related = groups
            .iter()
            .map(|(site, n)| {
                let msg = if *n == 1 {
                    "called from here".to_string()
                } else {
                    format!("called from here ({n} times, recursively)")
                };
                Diag::new(self.code, *site, msg).label("in this call").resolve(sources)
            })
            .collect();
        Diagnostic {
            code: self.code,
            message: self.message.clone(),
            file: file.name.clone(),
            line,
            column,
            help: self.help.clone(),
            labels,
            source: NamedSource::new(file.name.clone(), file.text.clone()).with_language("impact"),
            related,
        }
    }
}

fn to_source_span(span: Span, text: &str) -> SourceSpan {
    let start = span.start.min(text.len());
    let end = span.end.min(text.len()).max(start);
    SourceSpan::new(start.into(), end - start)
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let mut line = 1;
    let mut col = 1;
    for (i, c) in text.char_indices() {
        if i >= offset {
            break;
        }
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    (line, col)
}

/// A located, self-contained diagnostic (implements [`miette::Diagnostic`]).
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// Stable code, e.g. `impact::unit::mismatch` (listed in docs/language.md).
    pub code: &'static str,
    pub message: String,
    /// File name as shown, 1-based line and column of the primary span.
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub help: Option<String>,
    labels: Vec<(SourceSpan, String)>,
    source: NamedSource<Arc<str>>,
    related: Vec<Diagnostic>,
}

impl Diagnostic {
    /// Render with miette's graphical handler, unicode without colour, at a fixed width.
    pub fn render_plain(&self, width: usize) -> String {
        let handler = miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
            .with_width(width)
            .with_links(false);
        let mut out = String::new();
        if handler.render_report(&mut out, self).is_err() {
            out = format!("{}: {}", self.code, self.message);
        }
        out
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Diagnostic {}

impl miette::Diagnostic for Diagnostic {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help.as_ref().map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.source)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().enumerate().map(|(i, (s, l))| {
            let text = if l.is_empty() { None } else { Some(l.clone()) };
            if i == 0 { LabeledSpan::new_primary_with_span(text, *s) } else { LabeledSpan::new_with_span(text, *s) }
        })))
    }
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn miette::Diagnostic> + 'a>> {
        if self.related.is_empty() {
            return None;
        }
        Some(Box::new(self.related.iter().map(|d| d as &dyn miette::Diagnostic)))
    }
}

/// Edit distance (Levenshtein, on chars) for did-you-mean suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The closest candidate within a distance that scales with the word's length.
pub fn did_you_mean<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, c)| *d <= limit && *c != word)
        .min()
        .map(|(_, c)| c)
}

/// Every diagnostic code with its one-line meaning (the table in docs/language.md).
pub const CODES: &[(&str, &str)] = &[
    ("impact::parse::syntax", "a line is not valid syntax"),
    ("impact::parse::unclosed", "a string, `(` or `[` is never closed"),
    ("impact::parse::unmatched", "a `)` or `]` closes nothing"),
    ("impact::parse::nesting", "brackets nested deeper than the limit (100)"),
    ("impact::parse::encoding", "the file is not valid UTF-8"),
    ("impact::parse::block", "`if`/`loop`/`fun` and their `end...` do not match"),
    ("impact::parse::misplaced", "a statement where it cannot be (e.g. `return` outside a function)"),
    ("impact::parse::vector", "a parenthesised tuple that is not a 3-vector"),
    ("impact::name::unknown_command", "no registered command has this keyword"),
    ("impact::name::unknown_argument", "the command has no argument of this name"),
    ("impact::name::unknown_variable", "a variable that is never assigned"),
    ("impact::name::unknown_function", "a call to a function that does not exist"),
    ("impact::name::unknown_event", "`on EVENT` with an event the engine does not fire"),
    ("impact::name::duplicate", "a function or parameter defined twice"),
    ("impact::arg::missing", "a required command argument is not given"),
    ("impact::arg::count", "too many arguments, or a call with the wrong number of arguments"),
    ("impact::arg::repeated", "the same keyed argument given twice"),
    ("impact::arg::choice", "a value that is not one of the allowed words"),
    ("impact::arg::kind", "an argument of the wrong kind (e.g. a string where a number is expected)"),
    ("impact::arg::integer", "a number that must be a whole number is not"),
    ("impact::unit::mismatch", "dimensions that do not agree (adding m to s, a pressure given for a stiffness)"),
    ("impact::unit::twice", "a unit after parentheses whose contents already carry a unit: `(1 m, 0, 0) m`"),
    ("impact::unit::odd_root", "the square root of a dimension with an odd exponent"),
    ("impact::unit::not_dimensionless", "a function or exponent that needs a pure number got a dimension"),
    ("impact::type::mismatch", "an operation on values of the wrong type (e.g. `true + 1`)"),
    ("impact::math::division_by_zero", "division or remainder by zero"),
    ("impact::math::domain", "a math function outside its domain (sqrt of a negative number, ...)"),
    ("impact::index::out_of_range", "a list index outside 1..=len"),
    ("impact::include::not_found", "an included file cannot be read"),
    ("impact::include::cycle", "files include each other in a cycle"),
    (
        "impact::param::unknown",
        "`impact run --set NAME=...` names a parameter the script does not declare with `param`",
    ),
    ("impact::param::units", "a value given with `--set` is not in the unit of the `param` default's dimension"),
    ("impact::runtime::assert", "an `assert` condition was false"),
    ("impact::runtime::unassigned", "a variable read before any value was assigned to it"),
    ("impact::runtime::recursion", "user functions nested deeper than the limit (64 calls)"),
    ("impact::runtime::host", "an error raised by the engine in a command or host function"),
    ("impact::check::limit", "more diagnostics than the limit (50) were found; says how many were not shown"),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Levenshtein distances from the textbook examples (kitten/sitting = 3).
    #[test]
    fn distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(did_you_mean("materail", ["material", "wall", "ball"]), Some("material"));
        assert_eq!(did_you_mean("zzz", ["material", "wall"]), None);
    }
}
