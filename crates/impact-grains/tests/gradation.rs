//! Gradation: sieve tables, the AS 2758.7 envelope by name, seeded sampling of sizes from a
//! grading curve, achieved percent passing, envelope checks.

use impact_grains::gradation::AS_2758_7;
use impact_grains::{Envelope, SieveTable, percent_passing, sample_sizes};

/// The AS 2758.7 envelope is available by name in the usual spellings, with its eight sieves
/// (63 to 0.075 mm) in metres and limits in percent as tabulated.
#[test]
fn as2758_envelope_by_name() {
    for name in ["AS 2758.7", "as2758.7", "AS2758", "as_2758-7"] {
        let e = Envelope::by_name(name).unwrap_or_else(|| panic!("{name}"));
        assert_eq!(e.sizes().len(), AS_2758_7.len());
    }
    assert!(Envelope::by_name("en13450").is_none());
    let e = Envelope::as2758_7();
    assert_eq!(e.sizes()[0], 0.075e-3);
    assert_eq!(*e.sizes().last().unwrap(), 0.063);
    let k = e.sizes().iter().position(|&s| s == 0.0375).unwrap();
    assert_eq!((e.lower()[k], e.upper()[k]), (20.0, 65.0));
}

/// Log-linear interpolation between sieves (semi-log grading chart): halfway in log size
/// between 26.5 and 37.5 mm is halfway in percent.
#[test]
fn passing_interpolates_in_log_size() {
    let t = SieveTable::new(&[0.0375, 0.0265], &[40.0, 10.0]).unwrap();
    assert_eq!(t.sizes(), &[0.0265, 0.0375]);
    let mid = (0.0265f64 * 0.0375).sqrt();
    assert!((t.passing_at(mid) - 25.0).abs() < 1e-12);
    assert_eq!(t.passing_at(0.01), 10.0);
    assert_eq!(t.passing_at(0.1), 40.0);
}

/// Malformed tables are refused, naming the problem.
#[test]
fn bad_tables_are_refused() {
    let cases: [(&[f64], &[f64], &str); 4] = [
        (&[0.01, 0.02], &[50.0], "sizes but"),
        (&[0.01, 0.02], &[60.0, 50.0], "only 50"),
        (&[0.01, -0.02], &[0.0, 50.0], "not positive"),
        (&[0.01, 0.02], &[0.0, 150.0], "outside 0-100"),
    ];
    for (s, p, word) in cases {
        let e = SieveTable::new(s, p).unwrap_err().to_string();
        assert!(e.contains(word), "{e}");
    }
    let e = Envelope::new("x", &[0.01, 0.02], &[50.0, 100.0], &[40.0, 100.0]).unwrap_err();
    assert!(e.to_string().contains("exceeds"));
}

/// Achieved percent passing by mass: a grain passes when its size is at most the aperture
/// (hand-computed example: masses 1, 2, 3, 4 kg at 20, 30, 40, 50 mm).
#[test]
fn achieved_percent_passing() {
    let sizes = [0.020, 0.030, 0.040, 0.050];
    let masses = [1.0, 2.0, 3.0, 4.0];
    let t = percent_passing(&sizes, &masses, &[0.019, 0.030, 0.045, 0.063]).unwrap();
    assert_eq!(t.passing(), &[0.0, 30.0, 60.0, 100.0]);
    assert!(percent_passing(&sizes, &masses[..3], &[0.02, 0.03]).is_err());
}

/// Sampling: 3000 grain sizes drawn from the AS 2758.7 mid-line without fines (nothing below
/// 19 mm) give, with mass proportional to size cubed, a grading within 3 percentage points of
/// the target at every sieve and inside the envelope; every size lies between 19 and 63 mm;
/// the same seed gives the same sizes, another seed others.
#[test]
fn sampled_sizes_follow_the_curve_and_the_envelope() {
    let env = Envelope::as2758_7();
    let curve = env.mid_curve(0.019);
    let sizes = sample_sizes(&curve, 3000, 7).unwrap();
    assert!(sizes.iter().all(|&d| (0.019..=0.063).contains(&d)));
    let masses: Vec<f64> = sizes.iter().map(|d| d * d * d).collect();
    let achieved = percent_passing(&sizes, &masses, env.sizes()).unwrap();
    for (s, p) in curve.sizes().iter().zip(curve.passing()) {
        let a = achieved.passing_at(*s);
        assert!((a - p).abs() < 3.0, "at {s} m: achieved {a} %, target {p} %");
    }
    let check = env.check(&achieved);
    for r in &check.rows {
        println!("{:>7.3} mm: {:6.2} % (limits {} - {})", r.size * 1e3, r.achieved, r.lower, r.upper);
    }
    assert!(check.inside());
    assert_eq!(sample_sizes(&curve, 50, 7).unwrap(), sizes[..50].to_vec());
    assert_ne!(sample_sizes(&curve, 50, 8).unwrap(), sizes[..50].to_vec());
}

/// A grading outside the envelope is reported at the failing sieve only (all grains 30 mm:
/// 100 % pass 37.5 mm, above its 65 % limit; 0 % pass 26.5 mm, within 0-20).
#[test]
fn grading_outside_envelope_is_flagged() {
    let env = Envelope::as2758_7();
    let sizes = vec![0.030; 20];
    let masses = vec![1.0; 20];
    let achieved = percent_passing(&sizes, &masses, env.sizes()).unwrap();
    let check = env.check(&achieved);
    assert!(!check.inside());
    let bad: Vec<f64> = check.rows.iter().filter(|r| !r.ok()).map(|r| r.size).collect();
    assert_eq!(bad, vec![0.0375]);
    // A curve that does not start at 0 % cannot be sampled.
    let t = SieveTable::new(&[0.02, 0.06], &[10.0, 100.0]).unwrap();
    assert!(sample_sizes(&t, 10, 1).is_err());
}
