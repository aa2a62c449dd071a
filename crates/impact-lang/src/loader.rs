//! Loading a script and, transitively, the files it includes (relative to the including
//! file), detecting include cycles. Shared by the static check and the interpreter.

use crate::ast::{Program, StmtKind};
use crate::block::parse_program;
use crate::diagnostics::Diag;
use crate::span::{FileId, SourceMap, Span};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Every program reachable from a root, by file id.
pub(crate) type Programs = BTreeMap<FileId, Program>;

/// Decode file bytes; invalid UTF-8 is reported at its first bad byte and replaced.
pub(crate) fn decode(bytes: &[u8], file: FileId, diags: &mut Vec<Diag>) -> String {
    match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(e) => {
            let at = e.valid_up_to();
            diags.push(
                Diag::new(
                    "impact::parse::encoding",
                    Span::new(file, at, at + 1),
                    format!("the file is not valid UTF-8 (byte {at})"),
                )
                .label("invalid byte here")
                .help("save the script as UTF-8 text; is this a binary file?"),
            );
            String::from_utf8_lossy(bytes).into_owned()
        }
    }
}

/// Load a root source and its includes into `sources`/`programs`; returns the root's id.
pub(crate) fn load_root(
    sources: &mut SourceMap,
    programs: &mut Programs,
    name: &str,
    path: Option<&Path>,
    bytes: &[u8],
    diags: &mut Vec<Diag>,
) -> FileId {
    let canon = path.map(|p| p.canonicalize().unwrap_or_else(|_| p.to_path_buf()));
    let id = sources.add(name.to_string(), canon.clone(), Arc::from(""));
    let text = decode(bytes, id, diags);
    sources.set_text(id, &text);
    let mut stack = vec![id];
    load_program(sources, programs, id, &mut stack, diags);
    id
}

fn load_program(
    sources: &mut SourceMap,
    programs: &mut Programs,
    id: FileId,
    stack: &mut Vec<FileId>,
    diags: &mut Vec<Diag>,
) {
    let text = sources.get(id).text.clone();
    let mut prog = parse_program(id, &text, diags);
    let base_dir = sources
        .get(id)
        .path
        .as_ref()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."));
    for st in prog.stmts.iter_mut() {
        let StmtKind::Include { path, path_span, file } = &mut st.kind else { continue };
        let target = base_dir.join(&*path);
        let canon = match target.canonicalize() {
            Ok(c) => c,
            Err(e) => {
                diags.push(
                    Diag::new("impact::include::not_found", *path_span, format!("cannot read included file `{path}`"))
                        .label(format!("looked for {}", target.display()))
                        .help(format!("{e}; include paths are relative to the including file")),
                );
                continue;
            }
        };
        if let Some(existing) = sources.find_path(&canon) {
            if let Some(pos) = stack.iter().position(|&f| f == existing) {
                let chain: Vec<String> = stack[pos..]
                    .iter()
                    .map(|&f| sources.get(f).name.clone())
                    .chain([sources.get(existing).name.clone()])
                    .collect();
                diags.push(
                    Diag::new(
                        "impact::include::cycle",
                        *path_span,
                        format!("`{path}` is already being included: the includes form a cycle"),
                    )
                    .label("this include closes the cycle")
                    .help(chain.join(" -> ")),
                );
                continue;
            }
            *file = Some(existing);
            continue;
        }
        let bytes = match std::fs::read(&canon) {
            Ok(b) => b,
            Err(e) => {
                diags.push(
                    Diag::new("impact::include::not_found", *path_span, format!("cannot read included file `{path}`"))
                        .label("cannot be read")
                        .help(e.to_string()),
                );
                continue;
            }
        };
        let name = Path::new(&sources.get(id).name)
            .parent()
            .map(|p| p.join(&*path).display().to_string())
            .unwrap_or_else(|| path.clone());
        let new_id = sources.add(name.clone(), Some(canon.clone()), Arc::from(""));
        let text = decode(&bytes, new_id, diags);
        sources.set_text(new_id, &text);
        *file = Some(new_id);
        stack.push(new_id);
        load_program(sources, programs, new_id, stack, diags);
        stack.pop();
    }
    programs.insert(id, prog);
}
