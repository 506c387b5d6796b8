//! A value set with `--set` is validated exactly as the same value written in the file. The
//! overrides once went through a JSON tree: NaN and ±inf became `null` ("`controller`:
//! invalid type: null"), `variable = [1, 2]` was read as a table and `basis = [0, 5]` as
//! `power`, p = 5, where the same file without `--set` was refused.

use ftc_scenario::Scenario;
use ftc_scenario::document::{Format, parse, table};
use ftc_scenario::keypath::{self, Override};
use ftc_scenario::paper::{LossReading, paper_faults, paper_q0};

/// The §6.4 scenario (faults with additive terms) as a TOML file.
fn file() -> String {
    let mut s = Scenario::paper(0.1, paper_q0(), 1.0);
    s.faults = paper_faults(LossReading::Loss);
    s.to_toml().unwrap()
}

/// The message of reading the file with `KEY=VALUE` as an override, and of reading it with the
/// value written at KEY in the file; each with the build's checks.
fn both(set: &str) -> (Result<(), String>, Result<(), String>) {
    let text = file();
    let o = Override::parse(set).unwrap();
    let check = |text: &str, overrides: &[Override]| {
        parse(text, Format::Toml, "s.toml", overrides).and_then(|d| d.build()).map(drop).map_err(|e| e.to_string())
    };
    let by_override = check(&text, std::slice::from_ref(&o));
    let mut tree = table(&text, Format::Toml, "s.toml").unwrap();
    keypath::set(&mut tree, &o.path, o.value.clone()).unwrap();
    let in_file = check(&toml::to_string(&tree).unwrap(), &[]);
    (by_override, in_file)
}

/// The message without what only the override route says, and without the location.
fn reason(message: &str) -> String {
    let m = message.split(" (set by the override").next().unwrap_or(message);
    // `s.toml:24:9: ` or `s.toml: `: drop the location.
    m.split_once(": `").map_or(m.to_owned(), |(_, rest)| format!("`{rest}"))
}

#[test]
fn non_finite_values_reach_the_range_checks_and_are_named() {
    for value in ["nan", "inf", "-inf"] {
        let (a, b) = both(&format!("controller.alpha={value}"));
        let (a, b) = (a.unwrap_err(), b.unwrap_err());
        assert!(a.contains("`controller.alpha`") && a.contains("must be in (0, 1)"), "{a}");
        assert!(!a.contains("null"), "{a}");
        assert_eq!(reason(&a), reason(&b));
        assert!(a.contains("set by the override `controller.alpha="), "{a}");
    }
}

#[test]
fn wrong_types_are_refused_as_in_the_file() {
    for set in [
        "faults[0].effect.terms[0].variable=[1, 2]",
        "faults[0].effect.terms[0].basis=[0, 5]",
        "controller.k1=[1.0, 2.0]",
        "controller.reaching_law=\"bogus\"",
        "simulation.ts=\"1e-3\"",
    ] {
        let (a, b) = both(set);
        let (a, b) = (a.expect_err(set), b.expect_err(set));
        assert_eq!(reason(&a), reason(&b), "{set}");
    }
    // An unknown variant names the key, not its table.
    let (a, _) = both("controller.reaching_law=\"bogus\"");
    assert!(a.unwrap_err().contains("`controller.reaching_law`: unknown variant `bogus`"));
}

#[test]
fn valid_values_read_as_the_same_run() {
    for set in ["controller.alpha=0.3", "faults[0].joint=0", "simulation.ts=5e-4", "initial_state.q=[0.0, 0.1, 0.2]"] {
        let (a, b) = both(set);
        assert_eq!(a, Ok(()), "{set}");
        assert_eq!(b, Ok(()), "{set}");
    }
}
