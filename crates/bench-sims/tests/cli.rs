//! The `ftc` binary: subcommands, outputs and one-line errors.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use fracal::{Backend, Method, Operation, OperatorSpec, StreamingOperator};
use robodyn::models::Puma560AkbExplicit;
use robodyn::{Manipulator, Vector};
use serde_json::Value;

fn ftc(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ftc"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A child that rejects its arguments may exit before reading: a broken pipe is fine.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    child.wait_with_output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn dynamics_list_and_json() {
    let o = ftc(&["dynamics", "--list"], "");
    assert!(o.status.success());
    assert!(stdout(&o).lines().any(|l| l == "puma560-akb-explicit"));

    let o = ftc(
        &[
            "dynamics",
            "--model",
            "puma560-akb-explicit",
            "--q",
            "0.3,-0.7,1.1",
            "--qd",
            "0.5,-0.4,0.9",
            "--qdd",
            "-1,2,0.5",
            "--json",
        ],
        "",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let arm = Puma560AkbExplicit::new();
    let (q, qd, qdd) = (
        Vector::<3>::new(0.3, -0.7, 1.1),
        Vector::<3>::new(0.5, -0.4, 0.9),
        Vector::<3>::new(-1.0, 2.0, 0.5),
    );
    let m = arm.mass_matrix(&q);
    let c = arm.coriolis_matrix(&q, &qd);
    for i in 0..3 {
        for j in 0..3 {
            assert!((doc["M"][i][j].as_f64().unwrap() - m[(i, j)]).abs() < 1e-15);
            assert!((doc["C"][i][j].as_f64().unwrap() - c[(i, j)]).abs() < 1e-15);
        }
        let check = |key: &str, v: Vector<3>| assert!((doc[key][i].as_f64().unwrap() - v[i]).abs() < 1e-13, "{key}");
        check("Cqd", arm.coriolis_times_qd(&q, &qd));
        check("G", arm.gravity(&q));
        check("tau", arm.inverse_dynamics(&q, &qd, &qdd));
    }
    let text = ftc(
        &[
            "dynamics",
            "--model",
            "puma560-akb-explicit",
            "--q",
            "0,0,0",
            "--qd",
            "0,0,0",
            "--qdd",
            "0,0,0",
        ],
        "",
    );
    assert!(text.status.success() && stdout(&text).contains("G ="));
}

#[test]
fn fracop_matches_the_library() {
    let input: Vec<f64> = (0..300).map(|k| (0.1 * k as f64).sin()).collect();
    let text: String = input.iter().map(|x| format!("{x}\n")).collect();
    let cases: Vec<(Vec<&str>, Operation, Method, Backend)> = vec![
        (
            vec!["--op", "integral"],
            Operation::Integral(0.4),
            Method::GrunwaldLetnikov,
            Backend::Full,
        ),
        (
            vec!["--op", "derivative"],
            Operation::Derivative(0.4),
            Method::GrunwaldLetnikov,
            Backend::Full,
        ),
        (
            vec!["--op", "caputo", "--method", "trapezoid"],
            Operation::CaputoDerivative(0.4),
            Method::Trapezoid,
            Backend::Full,
        ),
        (
            vec!["--op", "integral", "--method", "quadratic", "--backend", "soe"],
            Operation::Integral(0.4),
            Method::Quadratic,
            Backend::SOE_DEFAULT,
        ),
        (
            vec![
                "--op",
                "integral",
                "--method",
                "rectangle",
                "--backend",
                "short",
                "--window",
                "20",
            ],
            Operation::Integral(0.4),
            Method::Rectangle,
            Backend::ShortMemory { window: 20 },
        ),
        (
            vec![
                "--op",
                "derivative",
                "--backend",
                "oustaloup",
                "--low",
                "0.1",
                "--high",
                "30",
                "--order",
                "4",
            ],
            Operation::Derivative(0.4),
            Method::GrunwaldLetnikov,
            Backend::Oustaloup {
                low: 0.1,
                high: 30.0,
                order: 4,
            },
        ),
    ];
    for (extra, operation, method, backend) in cases {
        let mut args = vec!["fracop", "--alpha", "0.4", "--h", "0.01"];
        args.extend(extra.iter().copied());
        let o = ftc(&args, &text);
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        let lines: Vec<f64> = stdout(&o).lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(lines.len(), input.len(), "one line out per line in");
        let mut op = OperatorSpec::new(operation, 0.01, 1)
            .with_backend(Backend::full(input.len()))
            .with_method(method)
            .with_backend(backend)
            .build()
            .unwrap();
        let mut y = [0.0];
        for (x, got) in input.iter().zip(&lines) {
            op.step(&[*x], &mut y).unwrap();
            assert!((got - y[0]).abs() <= 1e-15 * y[0].abs().max(1.0), "{args:?}");
        }
    }
}

#[test]
fn dynamics_reaches_every_model_and_urdf_files() {
    for info in robodyn::catalog::MODELS {
        let zeros = vec!["0"; info.dof].join(",");
        for rigid in [false, true] {
            let mut args = vec![
                "dynamics", "--model", info.name, "--q", &zeros, "--qd", &zeros, "--qdd", &zeros, "--json",
            ];
            if rigid {
                args.push("--rigid");
            }
            let o = ftc(&args, "");
            assert!(
                o.status.success(),
                "{}: {}",
                info.name,
                String::from_utf8_lossy(&o.stderr)
            );
            let doc: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
            assert_eq!(doc["M"].as_array().unwrap().len(), info.dof);
        }
    }
    // --rigid drops the armature: M11 of the consensus PUMA falls by G1² Jm1.
    let m11 = |rigid: bool| {
        let mut args = vec![
            "dynamics",
            "--model",
            "puma560-rtb-6dof",
            "--q",
            "0,0,0,0,0,0",
            "--qd",
            "0,0,0,0,0,0",
            "--qdd",
            "0,0,0,0,0,0",
            "--json",
        ];
        if rigid {
            args.push("--rigid");
        }
        let doc: Value = serde_json::from_str(stdout(&ftc(&args, "")).trim()).unwrap();
        doc["M"][0][0].as_f64().unwrap()
    };
    assert!((m11(false) - m11(true) - 62.6111f64.powi(2) * 200e-6).abs() < 1e-12);

    let dir = std::env::temp_dir().join(format!("ftc-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pendulum.urdf");
    std::fs::write(
        &path,
        r#"<robot name="pendulum"><link name="base"/><joint name="j" type="continuous"><parent link="base"/><child link="bob"/><axis xyz="1 0 0"/></joint>
        <link name="bob"><inertial><origin xyz="0 0 -1"/><mass value="2"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link></robot>"#,
    )
    .unwrap();
    let o = ftc(
        &[
            "dynamics",
            "--urdf",
            path.to_str().unwrap(),
            "--q",
            "0",
            "--qd",
            "0",
            "--qdd",
            "1",
            "--json",
        ],
        "",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    // A 2 kg point mass 1 m from the axis: M = 2, hanging straight down: no gravity torque.
    assert!((doc["M"][0][0].as_f64().unwrap() - 2.0).abs() < 1e-12);
    assert!(doc["G"][0].as_f64().unwrap().abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scenario_files_round_trip() {
    let example = ftc(&["run", "--example"], "");
    assert!(example.status.success());
    let mut scenario: Value = serde_json::from_str(&stdout(&example)).unwrap();
    assert_eq!(scenario["controller"], "fonftsm-ftc");
    scenario["horizon"] = serde_json::json!(0.5);
    let dir = std::env::temp_dir().join(format!("ftc-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.json");
    std::fs::write(&path, scenario.to_string()).unwrap();
    let csv = dir.join("t.csv");
    let o = ftc(
        &[
            "run",
            "--scenario",
            path.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ],
        "",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let metrics: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(metrics["diverged"], Value::Bool(false));
    assert!(metrics["rmse"][0].as_f64().unwrap() < 1e-3);
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 1 + 501);
    // The paper's initial state diverges, and the divergence is reported.
    scenario["q0"] = serde_json::json!([-0.19634954084936207, -0.19634954084936207, -0.19634954084936207]);
    std::fs::write(&path, scenario.to_string()).unwrap();
    let o = ftc(&["run", "--scenario", path.to_str().unwrap()], "");
    let metrics: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(metrics["diverged"], Value::Bool(true));
    assert!(metrics["divergence"]["reason"].as_str().unwrap().contains("rad/s"));
    std::fs::write(&path, "{\"controller\": \"nope\"}").unwrap();
    assert!(!ftc(&["run", "--scenario", path.to_str().unwrap()], "").status.success());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_give_one_line_errors() {
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "dynamics", "--model", "nope", "--q", "0,0,0", "--qd", "0,0,0", "--qdd", "0,0,0",
            ],
            "",
        ),
        (
            vec![
                "dynamics",
                "--model",
                "puma560-akb-explicit",
                "--q",
                "0,0",
                "--qd",
                "0,0,0",
                "--qdd",
                "0,0,0",
            ],
            "",
        ),
        (
            vec![
                "dynamics",
                "--model",
                "puma560-akb-explicit",
                "--q",
                "0,x,0",
                "--qd",
                "0,0,0",
                "--qdd",
                "0,0,0",
            ],
            "",
        ),
        (vec!["dynamics", "--model", "puma560-akb-explicit"], ""),
        (
            vec!["fracop", "--op", "integral", "--alpha", "-1", "--h", "0.01"],
            "1\n",
        ),
        (
            vec!["fracop", "--op", "sideways", "--alpha", "0.5", "--h", "0.01"],
            "1\n",
        ),
        (
            vec!["fracop", "--op", "integral", "--alpha", "0.5", "--h", "0.01"],
            "1\nnot-a-number\n",
        ),
        (vec!["reproduce", "--only", "nope", "--out", "/nonexistent/x"], ""),
        (vec!["frobnicate"], ""),
        (
            vec![
                "dynamics",
                "--urdf",
                "/nonexistent.urdf",
                "--q",
                "0",
                "--qd",
                "0",
                "--qdd",
                "0",
            ],
            "",
        ),
        (
            vec!["reproduce", "--model", "puma560-rtb-6dof", "--out", "/nonexistent/x"],
            "",
        ),
    ];
    for (args, input) in cases {
        let o = ftc(&args, input);
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("ftc: "), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
