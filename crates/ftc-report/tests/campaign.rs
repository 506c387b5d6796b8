//! A campaign's summary: the same files from the merged shards as from one machine, the
//! survival table of a fault campaign, and the statistics named by their metric.

use std::path::PathBuf;

use ftc_report::campaign::{STATISTICS, csv, groups, survival, write};
use ftc_runner::{Runner, Shard};
use ftc_scenario::Scenario;
use ftc_scenario::campaign::{Axis, Campaign, CampaignSpec, Distribution, Draw, MonteCarlo};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ftc-report-campaign-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn campaign() -> Campaign {
    let spec = CampaignSpec {
        name: Some("test".into()),
        vary: vec![Axis::parse("controller.alpha=0.1,0.6").unwrap()],
        monte_carlo: Some(MonteCarlo {
            runs: 3,
            seed: 2026,
            draws: vec![Draw {
                keys: vec!["model.plant.inertia_scale".into()],
                distribution: Distribution::Uniform { low: 0.8, high: 1.2 },
                array: Some(3),
            }],
        }),
    };
    Campaign::new(Scenario::paper(0.1, vec![0.0; 3], 0.3), spec).unwrap()
}

#[test]
fn merged_shards_summarise_as_one_machine() {
    let c = campaign();
    let whole = temp("whole");
    let out = ftc_runner::campaign::run(Runner::new(2).unwrap(), &c, Some(&whole), Shard::WHOLE).unwrap();
    write(&whole, &c, &out.results).unwrap();
    let mut shards = Vec::new();
    for k in 0..2 {
        let d = temp(&format!("shard{k}"));
        let shard = Shard { index: k, count: 2 };
        ftc_runner::campaign::run(Runner::new(1).unwrap(), &c, Some(&d), shard).unwrap();
        shards.push(d);
    }
    let merged = temp("merged");
    let (manifest, results) = ftc_runner::campaign::merge(&shards, &merged).unwrap();
    write(&merged, &manifest.campaign, &results).unwrap();
    for file in ["summary.csv", "summary.md"] {
        assert_eq!(
            std::fs::read_to_string(merged.join(file)).unwrap(),
            std::fs::read_to_string(whole.join(file)).unwrap(),
            "{file}"
        );
    }
    // The CSV names each statistic by its metric and reduction.
    let table = csv(&groups(&c, &out.results));
    for s in STATISTICS {
        assert!(table.contains(&format!(",{},", s.name())), "{} in\n{table}", s.name());
    }
    assert!(table.contains(",rmse.mean,") && table.contains(",control_tv.max_per_s,"));
    for d in shards.iter().chain([&whole, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn the_survival_table_counts_bounded_and_recovered_runs() {
    let mut base = Scenario::paper(0.1, vec![0.0; 3], 0.4);
    base.faults = ftc_scenario::paper::paper_faults(ftc_scenario::paper::LossReading::Loss)[1..].to_vec();
    base.faults[0].profile = faults::TimeProfile::Abrupt { onset: 0.1 };
    let spec = CampaignSpec {
        name: None,
        vary: vec![
            Axis::parse("controller.k1=1800.0,900.0").unwrap(),
            Axis::parse(r#"faults[0].effect={ kind = "bias", bias = 0.01 },{ kind = "float" }"#).unwrap(),
        ],
        monte_carlo: None,
    };
    let c = Campaign::new(base, spec).unwrap();
    let out = ftc_runner::campaign::run(Runner::new(2).unwrap(), &c, None, Shard::WHOLE).unwrap();
    let table = survival(&c, &out.results).expect("faults and two axes");
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 4, "{table}");
    assert!(rows[0].contains("faults[0].effect (rows), controller.k1 (columns)"), "{table}");
    for (row, r) in rows[2..].iter().zip(["bias", "float"]) {
        let cells: Vec<&str> = row.split('|').map(str::trim).filter(|c| !c.is_empty()).collect();
        assert_eq!(cells.len(), 3, "{row}");
        assert!(cells[0].contains(r), "{row}");
        for cell in &cells[1..] {
            let parts: Vec<&str> = cell.split(" · ").collect();
            let bounded: usize = parts[0].split('/').next().unwrap().parse().unwrap();
            let recovered: usize = parts[1].split('/').next().unwrap().parse().unwrap();
            assert!(recovered <= bounded && bounded <= 1, "{cell}");
        }
    }
    // A 0.01 N·m bias leaves FONFTSM-FTC on the reference: bounded and recovered at once.
    assert!(rows[2].contains("1/1 · 1/1 · 0.00 s"), "{table}");
    // Without faults there is no survival table.
    let plain = Campaign::new(
        Scenario::paper(0.1, vec![0.0; 3], 0.1),
        CampaignSpec {
            name: None,
            vary: vec![
                Axis::parse("controller.k1=1800.0,900.0").unwrap(),
                Axis::parse("controller.k2=200.0,100.0").unwrap(),
            ],
            monte_carlo: None,
        },
    )
    .unwrap();
    let r = ftc_runner::campaign::run(Runner::new(2).unwrap(), &plain, None, Shard::WHOLE).unwrap();
    assert!(survival(&plain, &r.results).is_none());
}
