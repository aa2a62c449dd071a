//! Interpreter behaviour through the public API: commands get SI values, callbacks, deferred
//! expressions, scopes, loops, includes, host functions. Expected numbers are worked by hand
//! in each test's comment.
#![allow(clippy::result_large_err)]

mod common;

use common::{TestHost, run};
use impact_lang::*;

fn out(src: &str) -> String {
    match run("t.impact", src) {
        Ok((o, _)) => o,
        Err(e) => panic!("{e}"),
    }
}

fn log(src: &str) -> Vec<String> {
    match run("t.impact", src) {
        Ok((_, l)) => l,
        Err(e) => panic!("{e}"),
    }
}

/// 2500 kg/m^3 and 52 kN/mm = 5.2e7 N/m reach the handler in SI; defaults fill the rest.
#[test]
fn commands_receive_si_values_and_defaults() {
    let l = log("material ballast density 2.5 g/cm^3 kn 52 kN/mm\n");
    assert_eq!(l, ["material ballast density=2500 kn=52000000 ks=NaN friction=0.5"]);
    let l = log("k = 0.52e8 N/m\nmaterial b density 2500 kg/m^3 kn k ks k/2 friction 0.85\n");
    assert_eq!(l, ["material b density=2500 kn=52000000 ks=26000000 friction=0.85"]);
}

/// Longest keyword path wins; vectors, flags, integers, choices and names.
#[test]
fn keyword_paths_and_argument_kinds() {
    let l = log(
        "wall plane origin (0 m, 0 m, 10 mm) normal (0, 0, 1) material steel\nball generate number 3 fixed\nset orientation random seed 7\nmaterial (\"bal\" + \"last\") density 1 kg/m^3\n",
    );
    assert_eq!(
        l,
        [
            "wall plane [0.0, 0.0, 0.01] [0.0, 0.0, 1.0] steel",
            "ball generate n=3 r=0.005 fixed=true",
            "set seed=Some(7) orientation=Some(\"random\")",
            "material ballast density=1 kn=100000000 ks=NaN friction=0.5",
        ]
    );
}

/// `cycle 3` fires `cycle` three times; the callback reads a host function and runs a command.
#[test]
fn callbacks_fire_and_may_run_commands() {
    let src = "fun report(k)\n  print \"step\", k, mech.time\n  if k == 2\n    ball generate number 5\n  endif\nendfun\non cycle call report\ncycle 3\nprint ball.count()\n";
    assert_eq!(out(src), "step 1 0.001 s\nstep 2 0.002 s\nstep 3 0.003 s\n5\n");
}

/// A deferred `Expr` argument is evaluated by the handler when it wants (after 2 steps: 2 ms).
#[test]
fn deferred_expressions() {
    let l = log("cycle 2\nhistory mech.time * 1000\n");
    assert_eq!(l, ["history mech.time * 1000 = 2 s"]);
}

/// Function parameters and assignments are local; `global` writes the global.
#[test]
fn scopes() {
    let src = "a = 1\nfun f(a)\n  b = a * 10\n  return b\nendfun\nfun g()\n  global a\n  a = a + 1\nendfun\nprint f(5), a\ng()\nprint a\n";
    assert_eq!(out(src), "50 1\n2\n");
    // `b` was local to f: reading it at top level fails at run time (it is never assigned there).
    let e = run("t.impact", "fun f()\n  b = 1\nendfun\nf()\nprint b\n").unwrap_err();
    assert!(e.contains("impact::name::unknown_variable"), "{e}");
}

/// Loops: bounds inclusive (FISH), zero iterations when empty, fractional steps, nested break.
#[test]
fn loops() {
    assert_eq!(out("loop i (1, 0)\n  print i\nendloop\nprint \"done\"\n"), "done\n");
    assert_eq!(out("loop i (1, 2, 0.5)\n  print i\nendloop\nprint i\n"), "1\n1.5\n2\n2\n");
    let src =
        "loop i (1, 2)\n  loop j (1, 5)\n    if j > 2\n      break\n    endif\n    print i, j\n  endloop\nendloop\n";
    assert_eq!(out(src), "1 1\n1 2\n2 1\n2 2\n");
}

/// Precedence at run time: 2 + 3 * 4^2 = 50; -2^2 = -4; `and` short-circuits.
#[test]
fn expressions() {
    assert_eq!(out("print 2 + 3 * 4 ^ 2, -2^2, 7 % 3, 2^-1\n"), "50 -4 1 0.5\n");
    assert_eq!(out("z = 0\nprint false and 1 / z > 1\n"), "false\n");
    assert_eq!(out("print \"a\\tb\", 'single' + \"!\"\n"), "a\tb single!\n");
    assert_eq!(out("print 1 + ...\n  2 + \\\n  3\n"), "6\n");
}

/// Includes are relative to the including file, nested includes too, each file loaded once.
#[test]
fn includes_relative_to_the_file() {
    let dir = std::env::temp_dir().join(format!("impact-lang-inc-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(
        dir.join("main.impact"),
        "include \"sub/a.impact\"\ninclude \"sub/a.impact\"\nprint total, twice(2)\n",
    )
    .unwrap();
    std::fs::write(dir.join("sub/a.impact"), "include \"b.impact\"\ntotal = total + 1\n").unwrap();
    std::fs::write(dir.join("sub/b.impact"), "fun twice(x)\n  return 2 * x\nendfun\nif total == none\nendif\n")
        .unwrap();
    // `total` must exist before the first include adds to it.
    std::fs::write(
        dir.join("main.impact"),
        "total = 0\ninclude \"sub/a.impact\"\ninclude \"sub/a.impact\"\nprint total, twice(2)\n",
    )
    .unwrap();
    let mut it = Interpreter::new(common::registry(), TestHost::default());
    let buf = SharedBuffer::new();
    it.set_output(Box::new(buf.clone()));
    it.run_file(&dir.join("main.impact")).unwrap_or_else(|e| panic!("{}", e.render_plain(80)));
    assert_eq!(buf.contents(), "2 4\n");
    std::fs::remove_dir_all(&dir).ok();
}

/// The host sets globals before a run, reads them after, and fires events itself.
#[test]
fn host_api() {
    let mut it = Interpreter::new(common::registry(), TestHost::default());
    let buf = SharedBuffer::new();
    it.set_output(Box::new(buf.clone()));
    it.set_global("h_d", Value::num(0.15, Dim::LENGTH));
    it.run_source("t.impact", "v = sqrt(2 * 9.81 m/s^2 * h_d)\nfun settled(n)\n  print \"drop\", n, \"settled\"\nendfun\non drop_end call settled\n").unwrap();
    // v = sqrt(2 * 9.81 * 0.15) = 1.7155174...
    let Some(Value::Num(v, d)) = it.global("v") else { panic!("v missing") };
    assert!((v - 1.715_517_4).abs() < 1e-6 && *d == Dim::VELOCITY);
    it.fire("drop_end", &[Value::scalar(1.0)]).unwrap();
    assert_eq!(buf.contents(), "drop 1 settled\n");
    // An error raised during fire() renders with its location.
    it.run_source("u.impact", "fun bad()\n  fail\nendfun\non bond_break call bad\n").unwrap();
    let e = it.fire("bond_break", &[]).unwrap_err();
    let rendered = it.to_script_error(&e).render_plain(80);
    assert!(rendered.contains("u.impact:2:3") && rendered.contains("solver diverged"), "{rendered}");
}

/// `param name = default` assigns its default unless the host gave the value (`--set`), which
/// must have the default's dimension; a given name that no `param` declares is an error.
#[test]
fn params_take_their_default_or_the_given_value() {
    let src = "param h_d = 150 mm\nparam n = 2\nif n > 1\n  param label = \"two\"\nendif\nprint h_d, n, label\n";
    assert_eq!(out(src), "0.15 m 2 two\n");
    let given = |name: &str, text: &str| {
        let mut it = Interpreter::new(common::registry(), TestHost::default());
        let buf = SharedBuffer::new();
        it.set_output(Box::new(buf.clone()));
        let v = it.eval_text(text).unwrap();
        it.set_param(name, v);
        it.run_source("t.impact", src).map(|_| buf.contents()).map_err(|e| e.render_plain(100))
    };
    assert_eq!(given("h_d", "200 mm").unwrap(), "0.2 m 2 two\n");
    assert_eq!(given("label", "\"three\"").unwrap(), "0.15 m 2 three\n");
    let e = given("h_d", "0.2").unwrap_err();
    assert!(e.contains("impact::param::units") && e.contains("its default here is a length"), "{e}");
    let e = given("hd", "200 mm").unwrap_err();
    assert!(e.contains("impact::param::unknown") && e.contains("its parameters: h_d, label, n"), "{e}");
    // Only outside functions; and `param` stays a plain name elsewhere.
    let e = run("t.impact", "fun f()\n  param x = 1\nendfun\n").unwrap_err();
    assert!(e.contains("impact::parse::misplaced") && e.contains("outside functions"), "{e}");
    assert_eq!(out("param = 3\nprint param\n"), "3\n");
}

/// The registry lists commands (with argument kinds and defaults), functions and events.
#[test]
fn registry_reference() {
    let r = common::registry();
    let text = r.reference();
    assert!(text.contains("material\n    Define a contact material."), "{text}");
    assert!(text.contains("kn <value>") && text.contains("a stiffness [N/m = kg·s⁻²] (default 1e8 N/m)"), "{text}");
    assert!(text.contains("mech.time()"));
    assert!(text.contains("cycle ") && text.contains("end "));
    assert!(r.commands().any(|c| c.path == "wall plane"));
    assert_eq!(r.functions().count(), 3);
    assert_eq!(r.events().count(), 4);
}

/// Registration mistakes are programming errors and panic at start-up.
#[test]
#[should_panic(expected = "registered twice")]
fn duplicate_command_panics() {
    let mut r = common::registry();
    r.add_command(CommandSpec {
        path: "material",
        doc: "",
        args: vec![],
        run: |_: &mut Interpreter<TestHost>, _: &Args| Ok(()),
    });
}

/// Every code used in the sources is listed in CODES (and so in docs/language.md).
#[test]
fn codes_are_documented() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut used = std::collections::BTreeSet::new();
    for f in std::fs::read_dir(dir).unwrap() {
        let text = std::fs::read_to_string(f.unwrap().path()).unwrap();
        for (i, _) in text.match_indices("\"impact::") {
            let rest = &text[i + 1..];
            let end = rest.find('"').unwrap();
            used.insert(rest[..end].to_string());
        }
    }
    let listed: std::collections::BTreeSet<String> = CODES.iter().map(|c| c.0.to_string()).collect();
    let missing: Vec<_> =
        used.iter().filter(|c| !listed.contains(*c) && c.matches("::").count() == 2 && !c.ends_with("::")).collect();
    assert!(missing.is_empty(), "codes used but not in CODES: {missing:?}");
    let doc = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/language.md"))
        .unwrap();
    for (c, _) in CODES {
        assert!(doc.contains(&format!("`{c}`")), "{c} not in docs/language.md");
    }
}

/// Successive runs share globals, functions and callbacks; a later script may redefine a
/// function; an unreadable file is a located diagnostic naming it.
#[test]
fn successive_runs_share_state() {
    let mut it = Interpreter::new(common::registry(), TestHost::default());
    let buf = SharedBuffer::new();
    it.set_output(Box::new(buf.clone()));
    it.run_source("a.impact", "k = 3\nfun f(x)\n  return x * k\nendfun\n").unwrap();
    it.run_source("b.impact", "print f(2)\n").unwrap_or_else(|e| panic!("{}", e.render_plain(80)));
    it.run_source("c.impact", "fun f(x)\n  return x + k\nendfun\nprint f(2)\n")
        .unwrap_or_else(|e| panic!("{}", e.render_plain(80)));
    assert_eq!(buf.contents(), "6\n5\n");
    let e = it.run_file(std::path::Path::new("no/such/file.impact")).unwrap_err();
    assert_eq!(e.diagnostics[0].code, "impact::include::not_found");
    assert_eq!(e.diagnostics[0].file, "no/such/file.impact");
}

/// Runs `src` after asserting that `impact check` finds nothing: the static pass and execution
/// must read a command line the same way.
fn checked_log(src: &str) -> Vec<String> {
    let d = common::check("t.impact", src);
    assert!(d.is_empty(), "{src}: {}", d.iter().map(|d| d.render_plain(80)).collect::<String>());
    log(src)
}

/// `probe`'s log line with only the given fields set (the rest `None`/`false`).
fn probe_line(fields: &[(&str, &str)]) -> String {
    let names = ["ratio", "time", "ks", "m", "min", "max", "steps", "s"];
    let parts: Vec<String> = names
        .iter()
        .map(|n| {
            let v = fields.iter().find(|f| f.0 == *n).map(|f| f.1.to_string());
            let v = match (*n, v) {
                ("s", v) => v.unwrap_or_else(|| "false".into()),
                (_, Some(v)) => format!("Some({v})"),
                (_, None) => "None".into(),
            };
            format!("{n}={v}")
        })
        .collect();
    format!("probe {}", parts.join(" "))
}

/// The PFC way of writing a material, `friction 0.85 ks 0.26e8 N/m`: `ks` after the pure
/// number 0.85 is the next key, not kiloseconds (0.85 ks would be 850 s).
#[test]
fn unit_word_that_is_a_key_starts_the_next_argument() {
    let l = checked_log("material ballast density 2650 kg/m^3 kn 0.52e8 N/m friction 0.85 ks 0.26e8 N/m\n");
    assert_eq!(l, ["material ballast density=2650 kn=52000000 ks=26000000 friction=0.85"]);
    let l = checked_log("probe ratio 0.5 ks 5e7 N/m\n");
    assert_eq!(l, [probe_line(&[("ratio", "0.5"), ("ks", "50000000.0")])]);
    // `m` (metres) as a key after an integer, `min` (minutes) after a pure number.
    let l = checked_log("probe steps 10 m 2 kg\n");
    assert_eq!(l, [probe_line(&[("steps", "10"), ("m", "2.0")])]);
    let l = checked_log("probe ratio 0.85 min (0, 0, 0) max (1, 1, 1) m\n");
    assert_eq!(l, [probe_line(&[("ratio", "0.85"), ("min", "[0.0, 0.0, 0.0]"), ("max", "[1.0, 1.0, 1.0]")])]);
    // Signed literals, a parenthesised value, a variable as the key's value.
    let l = checked_log("k = 5e7 N/m\nprobe ratio -0.5 ks k\nprobe ratio (0.25) ks k\n");
    assert_eq!(
        l,
        [
            probe_line(&[("ratio", "-0.5"), ("ks", "50000000.0")]),
            probe_line(&[("ratio", "0.25"), ("ks", "50000000.0")])
        ]
    );
    // `0 ks` splits into a bare zero, which fits a mass.
    let l = checked_log("probe m 0 ks 1 N/m\n");
    assert_eq!(l, [probe_line(&[("ks", "1.0"), ("m", "0.0")])]);
    // The same inside a loop and a function (the run-time path, several times).
    let l = checked_log(
        "fun f(r)\n  probe ratio r ks 2 N/m\nendfun\nloop i (1, 2)\n  probe ratio 0.5 ks i * 1 N/m\nendloop\nf(0.1)\n",
    );
    assert_eq!(
        l,
        [
            probe_line(&[("ratio", "0.5"), ("ks", "1.0")]),
            probe_line(&[("ratio", "0.5"), ("ks", "2.0")]),
            probe_line(&[("ratio", "0.1"), ("ks", "2.0")])
        ]
    );
}

/// A flag spelt like a unit: `ratio 0.5 s` sets the flag `s`; `time 2 s` stays two seconds
/// because the unit fits `time` (a flag needs no value, so only the dimension decides).
#[test]
fn unit_word_that_is_a_flag() {
    assert_eq!(checked_log("probe ratio 0.5 s\n"), [probe_line(&[("ratio", "0.5"), ("s", "true")])]);
    assert_eq!(
        checked_log("probe ratio 0.5 s ks 1 N/m\n"),
        [probe_line(&[("ratio", "0.5"), ("ks", "1.0"), ("s", "true")])]
    );
    assert_eq!(checked_log("probe time 2 s\n"), [probe_line(&[("time", "2.0")])]);
    assert_eq!(checked_log("probe time 2 s s\n"), [probe_line(&[("time", "2.0"), ("s", "true")])]);
}

/// The unit reading stays when the word is not a key of the command, when no value follows
/// the key, when another key follows it, and when the unit fits the argument anyway:
/// `time 0.5 ks` is 500 s, `max (1, 1, 1) m` at the end of the line is metres.
#[test]
fn unit_reading_stays_when_the_key_would_not_bind() {
    assert_eq!(checked_log("probe time 0.5 ms ks 1 N/m\n"), [probe_line(&[("time", "0.0005"), ("ks", "1.0")])]);
    assert_eq!(checked_log("probe time 0.5 ks\n"), [probe_line(&[("time", "500.0")])]);
    assert_eq!(checked_log("probe time 0.5 ks ks 1 N/m\n"), [probe_line(&[("time", "500.0"), ("ks", "1.0")])]);
    assert_eq!(
        checked_log("probe max (1, 1, 1) m min (0, 0, 0) m m 3 kg\n"),
        [probe_line(&[("m", "3.0"), ("min", "[0.0, 0.0, 0.0]"), ("max", "[1.0, 1.0, 1.0]")])]
    );
    assert_eq!(
        checked_log("probe min (0, 0, 0) m max (1, 2, 3) mm\n"),
        [probe_line(&[("min", "[0.0, 0.0, 0.0]"), ("max", "[0.001, 0.002, 0.003]")])]
    );
    // Only literals split: in `1/2 ks` the unit stays (a frequency for `ratio`, then a value
    // too many); `(1/2) ks` splits.
    let d = common::check("t.impact", "probe ratio 1/2 ks 5e7 N/m\n");
    assert_eq!(d.iter().map(|d| d.code).collect::<Vec<_>>(), ["impact::arg::count", "impact::unit::mismatch"]);
    assert_eq!(checked_log("probe ratio (1/2) ks 5e7 N/m\n"), [probe_line(&[("ratio", "0.5"), ("ks", "50000000.0")])]);
}

/// Execution reports what the static check reports, at the same place: `friction 0.5 ks`
/// with nothing after `ks` is 500 s for a dimensionless friction (line 1, column 38).
#[test]
fn unit_key_errors_match_at_run_time() {
    let src = "material b density 1 kg/m^3 friction 0.5 ks\n";
    let d = common::check("t.impact", src);
    assert_eq!(d.iter().map(|d| (d.code, d.line, d.column)).collect::<Vec<_>>(), [("impact::unit::mismatch", 1, 38)]);
    let mut it = Interpreter::new(common::registry(), TestHost::default());
    it.set_output(Box::new(SharedBuffer::new()));
    let e = it.run_source("t.impact", src).unwrap_err();
    let r = &e.diagnostics[0];
    assert_eq!((r.code, r.line, r.column), ("impact::unit::mismatch", 1, 38));
    assert_eq!(r.help, d[0].help);
    assert!(r.help.as_deref().unwrap_or("").contains("`ks <value>`"), "{:?}", r.help);
}

/// A top-level `global` names variables that come from outside the program (those a
/// `model restore` brings back): the static check accepts reading them; reading one that
/// nothing set is the run-time `impact::runtime::unassigned`, and one the host set reads as
/// set (0.15 m x 2 = 0.3 m).
#[test]
fn a_top_level_global_is_a_variable_from_outside_the_program() {
    let src = "global h_d, n\nprint h_d * 2\n";
    assert!(common::check("t.impact", src).is_empty());
    let without = "print h_d * 2\n";
    assert_eq!(common::check("t.impact", without)[0].code, "impact::name::unknown_variable");
    let e = run("t.impact", src).unwrap_err();
    assert!(e.contains("impact::runtime::unassigned") && e.contains("h_d"), "{e}");
    let mut it = Interpreter::new(common::registry(), TestHost::default());
    let buf = SharedBuffer::new();
    it.set_output(Box::new(buf.clone()));
    it.set_global("h_d", Value::num(0.15, Dim::LENGTH));
    it.run_source("t.impact", src).unwrap();
    assert_eq!(buf.contents(), "0.3 m\n");
}
