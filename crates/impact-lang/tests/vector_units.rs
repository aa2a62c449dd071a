//! A unit written after parentheses (`gravity (0, 0, -9.81) m/s^2`) and bare literal zeros for
//! dimensioned command arguments, through the public API. Expected values are the SI
//! conversions of the literals (docs/language.md, "Units"), compared bit for bit with the same
//! quantity written component by component.
#![allow(clippy::result_large_err)]

mod common;

use common::run;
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

fn clean(src: &str) {
    let d = common::check("t.impact", src);
    assert!(d.is_empty(), "{}", d.iter().map(|d| d.render_plain(80)).collect::<String>());
}

/// `(0.1, 0, 0.2) m` is the vector (0.1 m, 0 m, 0.2 m) for a command argument.
#[test]
fn vector_unit_in_command_arguments() {
    let src = "wall plane origin (0.1, 0, 0.2) m normal (0, 0, 1)\n";
    clean(src);
    assert_eq!(log(src), ["wall plane [0.1, 0.0, 0.2] [0.0, 0.0, 1.0] -"]);
    // Tight, with a tab, and followed by further keys.
    assert_eq!(
        log("wall plane origin (150, 0, 25)mm normal (0, 0, 1)\n"),
        ["wall plane [0.15, 0.0, 0.025] [0.0, 0.0, 1.0] -"]
    );
    assert_eq!(
        log("wall plane origin (1, 2, 3)\tcm normal (0, 1, 0) material steel\n"),
        ["wall plane [0.01, 0.02, 0.03] [0.0, 1.0, 0.0] steel"]
    );
}

/// In expressions: the conversion is the literal's, so `(150, 0, 25) mm` equals
/// `(150 mm, 0 mm, 25 mm)` exactly, and `(0, 0, -9.81) m/s^2` is an acceleration.
#[test]
fn vector_unit_in_expressions() {
    let o = out(concat!(
        "v = (1, 2, 3) mm\n",
        "g = (0, 0, -9.81) m/s^2\n",
        "u = (0, 0, -1.7) m/s\n",
        "print v\nprint g\nprint u\n",
        "assert (150, 0, 25) mm == (150 mm, 0 mm, 25 mm) \"same as per component\"\n",
        "assert z(g) == -9.81 m/s^2 \"acceleration\"\n",
        "n = 4\n",
        "print (n, 2 * n, -n) m\n",
        "print (1, 2, 3) km[2]\n",
    ));
    assert_eq!(o, "(0.001, 0.002, 0.003) m\n(0, 0, -9.81) m/s^2\n(0, 0, -1.7) m/s\n(4, 8, -4) m\n2000 m\n");
}

/// `(2 + 3) mm` is 5 mm (0.005 m); a grouped pure-number variable gets the unit too.
#[test]
fn unit_after_grouped_scalar() {
    let o = out(
        "h_mm = 150\nh = (h_mm) mm\nprint (2 + 3) mm, h, (2 + 3) mm * 2\nwall cylinder radius (h_mm / 2) mm height (0.3) m\n",
    );
    assert_eq!(o, "0.005 m 0.15 m 0.01 m\n");
    assert_eq!(log("wall cylinder radius (75) mm height (0.3) m\n"), ["wall cylinder r=0.075 h=0.3"]);
}

/// A comma ends the item (so `m` is a separate value), `(` after the word means a call, and
/// a parenthesised value without a unit is unchanged.
#[test]
fn unit_is_not_taken_across_a_comma_or_before_a_call() {
    assert_eq!(out("m = 5\nprint (1, 2, 3), m\n"), "(1, 2, 3) 5\n");
    assert_eq!(out("print (2) min(3, 4)\n"), "2 3\n");
    assert_eq!(out("print (2 + 3) * 2\n"), "10\n");
}

/// Parse-level refusal: a literal with its own unit inside `(...) unit`.
#[test]
fn literal_unit_inside_is_refused() {
    for src in ["p = (1 m, 0, 0) m\n", "p = (0, -2 mm, 0) m\n", "p = (3 s) s\n"] {
        let d = common::check("t.impact", src);
        assert_eq!(d.iter().map(|d| d.code).collect::<Vec<_>>(), ["impact::unit::twice"], "{src}");
    }
}

/// Zero is zero in every unit: bare literal zeros fit any dimension in command arguments.
#[test]
fn bare_zero_fits_any_dimension() {
    let src = "material b ks 0 density 0 kn 0.0\nwall cylinder radius 0 height 1 m\nwall plane origin (0, 0, 0) normal (0, 0, 1)\n";
    clean(src);
    assert_eq!(
        log(src),
        [
            "material b density=0 kn=0 ks=0 friction=0.5",
            "wall cylinder r=0 h=1",
            "wall plane [0.0, 0.0, 0.0] [0.0, 0.0, 1.0] -"
        ]
    );
}

/// Everything that is not a bare literal zero keeps the strict check, statically.
#[test]
fn only_bare_literal_zeros_qualify() {
    for src in [
        "z = 0\nwall cylinder radius z height 1 m\n",
        "wall cylinder radius 0 * 1 height 1 m\n",
        "wall cylinder radius 0 - 0 height 1 m\n",
        "wall cylinder radius 0 rad height 1 m\n",
        "wall cylinder radius 0 deg height 1 m\n",
        "wall cylinder radius -0 height 1 m\n",
        "wall plane origin (0, 0, 0 * 1) normal (0, 0, 1)\n",
        "wall plane origin (0, 0, 0) rad normal (0, 0, 1)\n",
    ] {
        let d = common::check("t.impact", src);
        assert_eq!(d.iter().map(|d| d.code).collect::<Vec<_>>(), ["impact::unit::mismatch"], "{src}");
    }
    // Arithmetic with a bare zero is still checked: 1 m + 0 mixes a length and a number.
    let d = common::check("t.impact", "x = 1 m + 0\n");
    assert_eq!(d[0].code, "impact::unit::mismatch");
    // Host function parameters are not command arguments: no zero rule there.
    let d = common::check("t.impact", "p = body.pos(0)\n");
    assert_eq!(d[0].code, "impact::arg::kind");
}

/// A registry default written "0" also fits a dimensioned argument.
#[test]
fn zero_default_fits() {
    fn run_gap(it: &mut Interpreter<Vec<f64>>, a: &Args) -> Result<(), RuntimeError> {
        it.host.push(a.f64("gap"));
        it.host.extend(a.vec3("shift"));
        Ok(())
    }
    let mut reg: Registry<Vec<f64>> = Registry::new();
    reg.add_command(CommandSpec {
        path: "gap",
        doc: "test",
        args: vec![
            ArgSpec::key("gap", ArgKind::Number(Dim::LENGTH), "Gap [m]").default("0"),
            ArgSpec::key("shift", ArgKind::Vec3(Dim::LENGTH), "Shift [m]").default("(0, 0, 0)"),
        ],
        run: run_gap,
    });
    assert!(check_source(&reg, "t.impact", "gap\ngap gap 2 mm\n").is_empty());
    let mut it = Interpreter::new(reg, Vec::new());
    it.set_output(Box::new(SharedBuffer::new()));
    it.run_source("t.impact", "gap\ngap gap 2 mm shift (1, 0, 0) m\n").map_err(|e| e.render_plain(80)).unwrap();
    assert_eq!(it.host, [0.0, 0.0, 0.0, 0.0, 0.002, 1.0, 0.0, 0.0]);
}

/// The unit is an optional tail after a parsed tuple, never a second parse of it: 99 nested
/// groups (just under the bracket limit) with units parse in linear time.
#[test]
fn nested_groups_with_units_parse_fast() {
    let src = format!("x = {}1{}\nprint x\n", "(".repeat(99), ")".repeat(99) + " mm");
    let t = std::time::Instant::now();
    clean(&src);
    assert!(t.elapsed() < std::time::Duration::from_secs(5), "took {:?}", t.elapsed());
    assert_eq!(out(&src), "0.001 m\n");
}

/// docs/language.md: a unit word after a pure number that is also a key of the command starts
/// that key when a value follows (`0.5 ks 5e7 N/m` is friction 0.5 and ks 5e7 N/m); a comma
/// still ends an item.
#[test]
fn unit_words_that_are_keys_start_the_next_argument() {
    for src in [
        "material b density 1 kg/m^3 friction 0.5 ks 5e7 N/m\n",
        "material b density 1 kg/m^3 friction 0.5, ks 5e7 N/m\n",
    ] {
        clean(src);
        assert_eq!(log(src), ["material b density=1 kn=100000000 ks=50000000 friction=0.5"]);
    }
}
