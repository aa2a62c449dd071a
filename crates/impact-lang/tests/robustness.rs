//! `check` on hostile input never panics, overflows the stack or hangs, and points at the
//! problem: the cases listed in issue 2, plus property tests over random tokens and bytes.
#![allow(clippy::result_large_err)]

mod common;

use impact_lang::{Diagnostic, check_bytes};
use proptest::prelude::*;
use std::time::{Duration, Instant};

fn check(bytes: &[u8]) -> Vec<Diagnostic> {
    check_bytes(&common::registry(), "input.impact", bytes)
}

/// Check and assert at least one located diagnostic with the given code, in bounded time.
fn located(bytes: &[u8], code: &str) -> Vec<Diagnostic> {
    let t = Instant::now();
    let d = check(bytes);
    // Generous bound (debug builds on a loaded 2-core machine); release takes milliseconds.
    let limit = Duration::from_secs(if cfg!(debug_assertions) { 60 } else { 5 });
    assert!(t.elapsed() < limit, "took {:?}", t.elapsed());
    assert!(!d.is_empty(), "no diagnostic");
    assert!(d.iter().any(|x| x.code == code), "codes: {:?}", d.iter().map(|x| x.code).collect::<Vec<_>>());
    assert!(d.iter().all(|x| x.line >= 1 && x.column >= 1));
    // Rendering must not panic either.
    for x in &d {
        let _ = x.render_plain(80);
    }
    d
}

#[test]
fn empty_file_is_clean() {
    assert!(check(b"").is_empty());
    assert!(check(b"\n\n  ; only a comment\n").is_empty());
}

#[test]
fn binary_noise() {
    // A deterministic pseudo-random byte stream (xorshift64), not valid UTF-8.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let bytes: Vec<u8> = (0..20_000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    let d = located(&bytes, "impact::parse::encoding");
    assert_eq!(d[0].line, 1);
}

#[test]
fn nul_bytes() {
    let d = located(b"x = 1\n\0\0\0\nprint x\n", "impact::parse::syntax");
    assert_eq!(d[0].line, 2);
}

#[test]
fn unterminated_strings() {
    let d = located(b"print \"abc\nprint 'def\nx = 1\n", "impact::parse::unclosed");
    assert_eq!(d.iter().map(|x| x.line).collect::<Vec<_>>(), [1, 2]);
}

#[test]
fn unbalanced_loops() {
    let d = located(
        b"loop i (1, 3)\n  loop j (1, 3)\n    print i\nendloop\nendloop\nendloop\nendif\n",
        "impact::parse::block",
    );
    assert!(d.iter().any(|x| x.line == 6), "the third endloop closes nothing");
    located(b"loop while true\nif true\n", "impact::parse::block");
}

#[test]
fn ten_thousand_unclosed_parentheses() {
    let src = format!("x = {}1\n", "(".repeat(10_000));
    let d = located(src.as_bytes(), "impact::parse::nesting");
    assert_eq!(d[0].line, 1);
}

#[test]
fn ten_thousand_balanced_parentheses_get_a_nesting_limit() {
    let src = format!("x = {}1{}\n", "(".repeat(10_000), ")".repeat(10_000));
    let d = located(src.as_bytes(), "impact::parse::nesting");
    assert_eq!((d[0].line, d[0].column), (1, 5 + impact_lang::parser::MAX_BRACKET_DEPTH));
}

#[test]
fn deep_but_allowed_nesting_is_fine() {
    let n = impact_lang::parser::MAX_BRACKET_DEPTH;
    let src = format!("x = {}1{}\nprint [{}1{}]\n", "(".repeat(n), ")".repeat(n), "[".repeat(n - 1), "]".repeat(n - 1));
    assert!(check(src.as_bytes()).is_empty());
}

#[test]
fn error_on_last_line_of_twenty_thousand() {
    let mut src = String::new();
    for i in 0..19_999 {
        src.push_str(&format!("x{} = {} mm + 1 m\n", i % 50, i));
    }
    src.push_str("print x1 +\n");
    let d = located(src.as_bytes(), "impact::parse::syntax");
    assert_eq!(d.len(), 1);
    assert_eq!((d[0].line, d[0].column), (20_000, 11));
}

#[test]
fn long_operator_chains_and_prefix_runs() {
    let chain = format!("x = 1{}\n", " + 1".repeat(100_000));
    located(chain.as_bytes(), "impact::parse::nesting");
    let ok = format!("x = 1{}\n", " + 1".repeat(100));
    assert!(check(ok.as_bytes()).is_empty());
}

#[test]
fn long_prefix_runs() {
    let prefixes = format!("x = {}1\n", "-".repeat(10_000));
    located(prefixes.as_bytes(), "impact::parse::nesting");
}

#[test]
fn deeply_nested_blocks() {
    let src = format!("{}{}", "if true\n".repeat(10_000), "endif\n".repeat(10_000));
    located(src.as_bytes(), "impact::parse::nesting");
    let src = "loop while true\n".repeat(10_000);
    located(src.as_bytes(), "impact::parse::nesting");
}

#[test]
fn long_line_and_continuations() {
    let src = format!("print {}\n", "1, ".repeat(50_000) + "1");
    assert!(check(src.as_bytes()).is_empty());
    let src = format!("print 1 {}2\n", "...\n".repeat(5_000));
    assert!(check(src.as_bytes()).is_empty());
}

const TOKENS: &[&str] = &[
    "x",
    "y",
    "h_d",
    "material",
    "wall",
    "plane",
    "cylinder",
    "print",
    "assert",
    "on",
    "cycle",
    "call",
    "fun",
    "endfun",
    "return",
    "if",
    "else",
    "endif",
    "loop",
    "while",
    "endloop",
    "break",
    "include",
    "global",
    "define",
    "(",
    ")",
    "[",
    "]",
    ",",
    "=",
    "==",
    "+",
    "-",
    "*",
    "/",
    "^",
    "<",
    ">=",
    "and",
    "not",
    "1",
    "2.5e3",
    "150",
    "mm",
    "kg/m^3",
    "N/m",
    "deg",
    "\"s\"",
    "'t",
    "\n",
    "\n",
    "...\n",
    ";c\n",
    " ",
    "sqrt",
    "f(",
    "mech.time",
    "\\",
    "true",
    "none",
    "\0",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Random token sequences: never panics; every diagnostic is located inside the input.
    #[test]
    fn random_tokens(idx in proptest::collection::vec(0..TOKENS.len(), 0..200), sep in proptest::bool::ANY) {
        let src: String = idx.iter().map(|&i| TOKENS[i]).collect::<Vec<_>>().join(if sep { " " } else { "" });
        for d in check(src.as_bytes()) {
            prop_assert!(d.line >= 1 && d.line <= src.lines().count().max(1) + 1);
            let _ = d.render_plain(60);
        }
    }

    /// Random bytes: never panics.
    #[test]
    fn random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let _ = check(&bytes);
    }

    /// Random valid-ish scripts also run without panicking (bounded: no while loops).
    #[test]
    fn random_runs(idx in proptest::collection::vec(0..TOKENS.len(), 0..60)) {
        let src: String = idx.iter().map(|&i| TOKENS[i]).filter(|t| !t.contains("while") && !t.contains("include")).collect::<Vec<_>>().join(" ");
        let _ = common::run("random.impact", &src);
    }
}
