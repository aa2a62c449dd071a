//! Snapshot tests of rendered diagnostics: one bad script per distinct error, rendered with
//! miette's unicode no-colour theme at 80 columns (what users see, minus colour).
#![allow(clippy::result_large_err)]

mod common;

use impact_lang::Diagnostic;

fn render(diags: &[Diagnostic]) -> String {
    diags.iter().map(|d| d.render_plain(80)).collect::<Vec<_>>().join("\n")
}

/// Statically check `src`; assert the first diagnostic's code; snapshot all of them.
macro_rules! bad {
    ($name:ident, $code:expr, $src:expr) => {
        #[test]
        fn $name() {
            let diags = common::check(concat!(stringify!($name), ".impact"), $src);
            assert!(!diags.is_empty(), "no diagnostic for {}", stringify!($name));
            assert_eq!(diags[0].code, $code, "{}", render(&diags));
            insta::assert_snapshot!(stringify!($name), render(&diags));
        }
    };
}

/// A script that passes the check but fails while running.
macro_rules! bad_run {
    ($name:ident, $code:expr, $src:expr) => {
        #[test]
        fn $name() {
            let name = concat!(stringify!($name), ".impact");
            let diags = common::check(name, $src);
            assert!(diags.is_empty(), "static check should pass: {}", render(&diags));
            let mut it = impact_lang::Interpreter::new(common::registry(), common::TestHost::default());
            it.set_output(Box::new(impact_lang::SharedBuffer::new()));
            let err = it.run_source(name, $src).expect_err("must fail at run time");
            assert_eq!(err.diagnostics[0].code, $code, "{}", err.render_plain(80));
            insta::assert_snapshot!(stringify!($name), err.render_plain(80));
        }
    };
}

// ---- syntax ----------------------------------------------------------------------------------
bad!(syntax_missing_operand, "impact::parse::syntax", "x = 1 +\n");
bad!(syntax_single_equals_in_if, "impact::parse::syntax", "x = 1\nif x = 1\n  print x\nendif\n");
bad!(syntax_line_starts_with_number, "impact::parse::syntax", "x = 1\n5 m\n");
bad!(syntax_minus_spacing, "impact::parse::syntax", "x = 2\nwall cylinder radius x- 1 m height 1 m\n");
bad!(unterminated_string, "impact::parse::unclosed", "print \"hello world\nprint 2\n");
bad!(unclosed_paren, "impact::parse::unclosed", "x = (1 + 2 * (3\nprint x\n");
bad!(unmatched_close, "impact::parse::unmatched", "x = 1 + 2)\n");
bad!(nesting_limit, "impact::parse::nesting", &format!("x = {}1{}\n", "(".repeat(150), ")".repeat(150)));
bad!(vector_two_components, "impact::parse::vector", "p = (1 m, 2 m)\n");
bad!(nul_and_control_bytes, "impact::parse::syntax", "x = 1\nprint x\u{0}\u{1}\n");

// ---- blocks ----------------------------------------------------------------------------------
bad!(block_loop_never_closed, "impact::parse::block", "loop i (1, 3)\n  print i\n");
bad!(block_stray_endif, "impact::parse::block", "x = 1\nendif\n");
bad!(block_mismatched_end, "impact::parse::block", "loop i (1, 3)\n  if i > 1\n    print i\n  endloop\nendif\n");
bad!(block_else_without_if, "impact::parse::block", "loop i (1, 2)\n  else\nendloop\n");
bad!(return_outside_function, "impact::parse::misplaced", "x = 1\nreturn x\n");
bad!(break_outside_loop, "impact::parse::misplaced", "if true\n  break\nendif\n");
bad!(function_inside_block, "impact::parse::misplaced", "if true\n  fun f()\n    return 1\n  endfun\nendif\n");

// ---- names -----------------------------------------------------------------------------------
bad!(unknown_command_typo, "impact::name::unknown_command", "materail ballast density 2500 kg/m^3\n");
bad!(unknown_subcommand, "impact::name::unknown_command", "wall plan origin (0, 0, 0) normal (0, 0, 1)\n");
bad!(unknown_argument, "impact::name::unknown_argument", "material ballast densty 2500 kg/m^3\n");
bad!(unknown_variable_typo, "impact::name::unknown_variable", "h_d = 150 mm\nprint h_dd\n");
bad!(unknown_variable_unit_hint, "impact::name::unknown_variable", "rho = 2500 kg/m3\n");
bad!(unknown_function, "impact::name::unknown_function", "x = sqr(4)\n");
bad!(command_called_like_function, "impact::name::unknown_function", "print(\"hello\")\n");
bad!(unknown_event, "impact::name::unknown_event", "fun report()\n  print mech.time\nendfun\non cycel call report\n");
bad!(callback_not_defined, "impact::name::unknown_function", "fun report()\n  print 1\nendfun\non cycle call reprot\n");
bad!(duplicate_function, "impact::name::duplicate", "fun f(a)\n  return a\nendfun\nfun f(b)\n  return b\nendfun\n");
bad!(duplicate_parameter, "impact::name::duplicate", "fun f(a, a)\n  return a\nendfun\n");
bad!(shadows_builtin, "impact::name::duplicate", "fun sqrt(a)\n  return a\nendfun\n");

// ---- arguments -------------------------------------------------------------------------------
bad!(arg_stiffness_given_as_pressure, "impact::unit::mismatch", "material ballast density 2500 kg/m^3 kn 52 kPa\n");
bad!(arg_missing_per_metre, "impact::unit::mismatch", "bond parallel kn 4.84e8 kPa\n");
bad!(arg_unit_forgotten, "impact::unit::mismatch", "wall cylinder radius 0.15 height 0.3 m\n");
bad!(arg_number_for_vector, "impact::arg::kind", "wall plane origin 1 m normal (0, 0, 1)\n");
bad!(arg_missing_required, "impact::arg::missing", "material ballast kn 1e8 N/m\n");
bad!(arg_key_without_value, "impact::arg::missing", "material ballast density\n");
bad!(arg_repeated, "impact::arg::repeated", "material b density 1 kg/m^3 density 2 kg/m^3\n");
bad!(arg_too_many_values, "impact::arg::count", "cycle 10 20\n");
bad!(arg_not_integer, "impact::arg::integer", "cycle 2.5\n");
bad!(arg_bad_choice, "impact::arg::choice", "set orientation randon\n");
bad!(function_wrong_arity, "impact::arg::count", "fun f(a)\n  return a\nendfun\nx = f(1, 2)\n");
bad!(builtin_wrong_arity, "impact::arg::count", "x = atan2(1)\n");
bad!(host_function_wrong_kind, "impact::arg::kind", "p = body.pos(3)\n");

// ---- units and types -------------------------------------------------------------------------
bad!(unit_add_length_time, "impact::unit::mismatch", "x = 1 m + 2 s\n");
bad!(
    unit_inferred_through_variables,
    "impact::unit::mismatch",
    "h = 150 mm\nt = 2 ms\nv = h / t\nwall cylinder radius v height 1 m\n"
);
bad!(unit_odd_root, "impact::unit::odd_root", "x = sqrt(2 m)\n");
bad!(unit_sin_of_length, "impact::unit::not_dimensionless", "x = sin(2 m)\n");
bad!(unit_vector_components, "impact::unit::mismatch", "p = (1 m, 2 s, 3 m)\n");
bad!(loop_bounds_dimensions, "impact::unit::mismatch", "loop i (1, 5 m, 1)\n  print i\nendloop\n");
bad!(loop_needs_step, "impact::unit::mismatch", "loop h (0 m, 1 m)\n  print h\nendloop\n");
bad!(division_by_zero_static, "impact::math::division_by_zero", "x = 2 m / (1 - 1)\n");
bad!(condition_not_boolean, "impact::type::mismatch", "if 1 m\n  print 1\nendif\n");
bad!(string_times_number, "impact::type::mismatch", "x = \"a\" * 2\n");
bad!(index_out_of_range_static, "impact::index::out_of_range", "print [1, 2][3]\n");

// ---- a unit after parentheses, bare zeros -----------------------------------------------------
bad!(unit_after_parens_literal_inside, "impact::unit::twice", "g = (0, 0, -9.81 m/s^2) m/s^2\n");
bad!(unit_after_group_literal_inside, "impact::unit::twice", "d = (2 mm * 3) mm\n");
bad!(
    unit_after_parens_variable_inside,
    "impact::unit::twice",
    "h = 150 mm\nwall plane origin (h, 0, 0) m normal (0, 0, 1)\n"
);
bad!(unit_after_parens_string_inside, "impact::type::mismatch", "p = (\"a\", 0, 0) m\n");
bad_run!(unit_after_parens_runtime, "impact::unit::twice", "fun lift()\n  return 2 m\nendfun\np = (0, 0, lift()) m\n");
bad!(zero_computed_keeps_check, "impact::unit::mismatch", "z = 0\nwall cylinder radius z height 1 m\n");
bad!(zero_with_unit_keeps_check, "impact::unit::mismatch", "wall cylinder radius 0 rad height 1 m\n");
bad!(zero_signed_keeps_check, "impact::unit::mismatch", "wall cylinder radius -0 height 1 m\n");
bad!(
    zero_vector_partial_keeps_check,
    "impact::unit::mismatch",
    "z = 0\nwall plane origin (0, 0, z) normal (0, 0, 1)\n"
);
bad!(zero_in_arithmetic_keeps_check, "impact::unit::mismatch", "wall cylinder radius 1 m + 0 height 1 m\n");
bad!(zero_scalar_for_vector_is_kind_error, "impact::arg::kind", "wall plane origin 0 normal (0, 0, 1)\n");
bad!(
    blocks_never_closed_nested,
    "impact::parse::block",
    "if true\n  loop i (1, 2)\n    loop while false\n      print i\n"
);

// ---- a unit word that is also a key (`friction 0.5 ks 5e7 N/m`) ------------------------------
// Split only when the key binds; otherwise the unit reading stays and the help says why.
bad!(unit_key_without_value, "impact::unit::mismatch", "material b density 1 kg/m^3 friction 0.5 ks\n");
bad!(unit_key_followed_by_key, "impact::unit::mismatch", "material b density 1 kg/m^3 friction 0.5 ks kn 1e8 N/m\n");
// Split: the errors are located on the number alone and on the key's value.
bad!(unit_key_value_wrong_dimension, "impact::unit::mismatch", "material b density 1 kg/m^3 friction 0.5 ks 5e7 Pa\n");
bad!(unit_key_repeated, "impact::arg::repeated", "material b density 1 kg/m^3 ks 1 N/m friction 0.5 ks 2 N/m\n");
bad!(unit_key_leaves_vector_bare, "impact::unit::mismatch", "probe max (1, 1, 1) min (0, 0, 0) m\n");
bad!(unit_key_flag_after_non_integer, "impact::arg::integer", "probe steps 2.5 s\n");

// ---- files -----------------------------------------------------------------------------------
#[test]
fn include_not_found() {
    let diags =
        impact_lang::check_file(&common::registry(), std::path::Path::new("tests/fixtures/include_missing.impact"));
    assert_eq!(diags[0].code, "impact::include::not_found");
    // The OS error text differs between systems: snapshot the message and location only.
    let d = &diags[0];
    insta::assert_snapshot!(
        "include_not_found",
        format!("{} {}:{}:{} {}", d.code, d.file, d.line, d.column, d.message)
    );
}

#[test]
fn include_cycle() {
    let diags =
        impact_lang::check_file(&common::registry(), std::path::Path::new("tests/fixtures/include_cycle_a.impact"));
    assert_eq!(diags[0].code, "impact::include::cycle");
    insta::assert_snapshot!("include_cycle", render(&diags));
}

#[test]
fn invalid_utf8() {
    let diags = impact_lang::check_bytes(&common::registry(), "binary.impact", b"x = 1\nprint \xff\xfe x\n");
    assert_eq!(diags[0].code, "impact::parse::encoding");
    insta::assert_snapshot!("invalid_utf8", render(&diags));
}

/// `check` reports every problem of a file in one pass, in file order.
#[test]
fn many_errors_in_one_pass() {
    let src = "x = 1 +\nmaterail b\nprint y_unknown\nz = 1 m + 1 s\nloop i (1, 2)\n";
    let diags = common::check("many.impact", src);
    let codes: Vec<&str> = diags.iter().map(|d| d.code).collect();
    assert_eq!(
        codes,
        [
            "impact::parse::syntax",
            "impact::name::unknown_command",
            "impact::name::unknown_variable",
            "impact::unit::mismatch",
            "impact::parse::block"
        ]
    );
    insta::assert_snapshot!("many_errors_in_one_pass", render(&diags));
}

// ---- run time --------------------------------------------------------------------------------
bad_run!(
    runtime_error_with_call_chain,
    "impact::math::division_by_zero",
    "fun inner(x)\n  return 1 m / x\nendfun\nfun outer(y)\n  return inner(y - y)\nendfun\nprint outer(3)\n"
);
bad_run!(runtime_assert, "impact::runtime::assert", "n = 3\nassert n == 4 \"n should be 4\"\n");
bad_run!(
    runtime_recursion_limit,
    "impact::runtime::recursion",
    "fun down(n)\n  return down(n + 1)\nendfun\nprint down(0)\n"
);
bad_run!(runtime_host_error, "impact::runtime::host", "x = 1\nfail\n");
bad_run!(
    runtime_host_error_in_callback,
    "impact::runtime::host",
    "fun report(k)\n  if k == 2\n    fail\n  endif\nendfun\non cycle call report\ncycle 5\n"
);
bad_run!(
    runtime_index_out_of_range,
    "impact::index::out_of_range",
    "xs = [1, 2, 3]\nloop i (1, 4)\n  print xs[i]\nendloop\n"
);
bad_run!(runtime_read_before_assignment, "impact::runtime::unassigned", "print later\nlater = 1\n");
bad_run!(runtime_sqrt_negative, "impact::math::domain", "fun f(a)\n  return sqrt(a)\nendfun\nprint f(-4)\n");
bad_run!(
    runtime_callback_arity,
    "impact::arg::count",
    "fun report(a, b)\n  print a\nendfun\non cycle call report\ncycle 1\n"
);
bad_run!(runtime_unknown_body, "impact::runtime::host", "p = body.pos(\"anvil\")\n");

/// A syntax error in a block header or an assignment does not cascade: the block still pairs
/// with its end, and the assigned name is not later reported as unknown.
#[test]
fn syntax_errors_do_not_cascade() {
    let src = "x = (1 +\nprint x\nloop i (1,\n  print i\nendloop\nif x ==\nelse\nendif\n";
    let diags = common::check("cascade.impact", src);
    let codes: Vec<(&str, usize)> = diags.iter().map(|d| (d.code, d.line)).collect();
    assert_eq!(codes, [("impact::parse::unclosed", 1), ("impact::parse::unclosed", 3), ("impact::parse::syntax", 6)]);
}

/// At most MAX_DIAGNOSTICS (50) are returned; a 51st, `impact::check::limit`, says how many
/// more were found and sits at the first one left out (here 60 unknown variables: 10 more,
/// the first hidden on line 51).
#[test]
fn diagnostics_are_capped() {
    let src: String = (1..=60).map(|i| format!("print unknown_{i}\n")).collect();
    let diags = common::check("flood.impact", &src);
    assert_eq!(diags.len(), impact_lang::MAX_DIAGNOSTICS + 1);
    assert!(diags[..50].iter().all(|d| d.code == "impact::name::unknown_variable"));
    let last = &diags[50];
    assert_eq!((last.code, last.line), ("impact::check::limit", 51));
    assert!(last.message.starts_with("10 more diagnostics not shown"), "{}", last.message);
    insta::assert_snapshot!("diagnostics_are_capped", last.render_plain(80));
}

/// Exactly 50 diagnostics: all shown, no limit note; 51: one hidden, singular wording.
#[test]
fn diagnostics_cap_boundary() {
    let src = |n: usize| (1..=n).map(|i| format!("print unknown_{i}\n")).collect::<String>();
    let d50 = common::check("fifty.impact", &src(50));
    assert_eq!(d50.len(), 50);
    assert!(d50.iter().all(|d| d.code != "impact::check::limit"));
    let d51 = common::check("fiftyone.impact", &src(51));
    assert_eq!(d51.len(), 51);
    assert_eq!(d51[50].code, "impact::check::limit");
    assert!(d51[50].message.starts_with("1 more diagnostic not shown"), "{}", d51[50].message);
}

/// The interpreter's check before a run is capped the same way.
#[test]
fn run_diagnostics_are_capped() {
    let src: String = (1..=70).map(|i| format!("print unknown_{i}\n")).collect();
    let mut it = impact_lang::Interpreter::new(common::registry(), common::TestHost::default());
    it.set_output(Box::new(impact_lang::SharedBuffer::new()));
    let err = it.run_source("flood.impact", &src).expect_err("unknown variables");
    assert_eq!(err.diagnostics.len(), 51);
    assert_eq!(err.diagnostics[50].code, "impact::check::limit");
    assert!(err.diagnostics[50].message.starts_with("20 more"), "{}", err.diagnostics[50].message);
}

/// A script run with parameters given from outside (`impact run --set NAME=VALUE`).
fn run_with_param(name: &str, src: &str, param: &str, value: &str) -> String {
    let mut it = impact_lang::Interpreter::new(common::registry(), common::TestHost::default());
    it.set_output(Box::new(impact_lang::SharedBuffer::new()));
    let v = it.eval_text(value).unwrap();
    it.set_param(param, v);
    it.run_source(name, src).expect_err("must fail").render_plain(80)
}

#[test]
fn param_given_in_another_unit() {
    let text = run_with_param("param_units.impact", "param h_d = 150 mm\nprint h_d\n", "h_d", "0.2 s");
    assert!(text.contains("impact::param::units"), "{text}");
    insta::assert_snapshot!("param_given_in_another_unit", text);
}

#[test]
fn param_not_declared() {
    let text = run_with_param("param_unknown.impact", "param h_d = 150 mm\nparam n_drops = 15\n", "hd", "0.2 m");
    assert!(text.contains("impact::param::unknown"), "{text}");
    insta::assert_snapshot!("param_not_declared", text);
}

bad!(param_inside_function, "impact::parse::misplaced", "fun f()\n  param x = 1\nendfun\n");
