//! Source files and byte spans: where every token, value and diagnostic comes from.

use std::path::PathBuf;
use std::sync::Arc;

/// Index of a loaded source file in a [`SourceMap`].
pub type FileId = u32;

/// A byte range `[start, end)` in one source file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Span {
    pub file: FileId,
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Self {
        Span { file, start, end: end.max(start) }
    }
    /// The smallest span covering both (same file assumed).
    pub fn join(self, other: Span) -> Span {
        Span::new(self.file, self.start.min(other.start), self.end.max(other.end))
    }
    pub fn len(&self) -> usize {
        self.end - self.start
    }
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
}

/// One loaded script.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// Name shown in diagnostics (the path as given, or a label like `<test>`).
    pub name: String,
    /// Canonical path on disk, when the script came from a file (used for includes and cycles).
    pub path: Option<PathBuf>,
    pub text: Arc<str>,
}

/// All sources seen by a check or a run; spans index into it. File 0 is `<builtin>` (the
/// text of registry defaults), so script files start at 1.
#[derive(Debug, Clone)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl Default for SourceMap {
    fn default() -> Self {
        SourceMap { files: vec![SourceFile { name: "<builtin>".into(), path: None, text: Arc::from("") }] }
    }
}

impl SourceMap {
    pub fn add(&mut self, name: String, path: Option<PathBuf>, text: Arc<str>) -> FileId {
        self.files.push(SourceFile { name, path, text });
        (self.files.len() - 1) as FileId
    }
    /// Replace a file's text (its id exists before decoding so decode errors can point in it).
    pub(crate) fn set_text(&mut self, id: FileId, text: &str) {
        if let Some(f) = self.files.get_mut(id as usize) {
            f.text = Arc::from(text);
        }
    }
    pub fn get(&self, id: FileId) -> &SourceFile {
        self.files.get(id as usize).unwrap_or(&self.files[0])
    }
    pub fn find_path(&self, path: &std::path::Path) -> Option<FileId> {
        self.files.iter().position(|f| f.path.as_deref() == Some(path)).map(|i| i as FileId)
    }
    /// Text of a span (empty if out of range, never panics).
    pub fn snippet(&self, span: Span) -> &str {
        let t = &self.get(span.file).text;
        t.get(span.start..span.end).unwrap_or("")
    }
    /// 1-based line number of a span start.
    pub fn line_of(&self, span: Span) -> usize {
        let t = &self.get(span.file).text;
        t.as_bytes()[..span.start.min(t.len())].iter().filter(|&&b| b == b'\n').count() + 1
    }
}
