//! Golden logs: every shipped variant config (`configs/*.toml`), and the open-city
//! scenario, run at a tiny budget with a fixed seed, must write exactly the
//! `episodes.csv` and `trajectory.csv` recorded in `tests/golden/`.
//!
//! The files were recorded before the extension-seams refactor, so the test says that
//! the refactor (and any later change) kept every learner's behaviour bit for bit.
//! Re-record deliberately with `AIRIS_BLESS=1 cargo test -p airis-study --test golden`
//! (every case), or name the cases to re-record, `AIRIS_BLESS=ppo,eppo` (file stems):
//! the others are still compared. Name the change in the commit.
//!
//! Matrix products dispatch on the CPU's vector units at run time (gemm), and their
//! inner dimension is summed in blocks that do not depend on the machine
//! (`airis_rl::nn::dense::K_BLOCK`): so every machine whose kernels run on the same
//! gemm kernel (`gemm-fma`: AVX2 and FMA, without the `avx512` feature) computes
//! the same bits. `tests/golden/cpu.txt` names that set for the recording; the logs
//! must match bit for bit, and on a machine of another set the test fails, saying so.

use airis_env::UavIrsConfig;
use airis_study::{RunSpec, Variant};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};

const EPISODES: usize = 30;
const HORIZON: usize = 50;
const SEED: u64 = 7;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The arithmetic the logs depend on: the architecture and the instruction set the
/// gemm kernels run on ([`airis_rl::nn::dense::kernel_isa`]).
fn cpu_features() -> String {
    format!("{} {}", std::env::consts::ARCH, airis_rl::nn::dense::kernel_isa())
}

/// A teacher at the golden budget: 2 demonstrated episodes, no DAgger (the planner's
/// search is the variant's).
fn tiny_teacher(variant: &mut Variant) {
    if let Some(t) = &mut variant.teacher {
        (t.episodes, t.dagger_rounds) = (2, 0);
    }
}

/// `(file stem, spec)` for every golden case.
fn cases() -> Vec<(String, RunSpec)> {
    let short = UavIrsConfig { horizon: HORIZON, ..UavIrsConfig::single_user() };
    let mut out = Vec::new();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("configs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    for p in paths {
        let mut variant = Variant::from_file(&p).unwrap();
        tiny_teacher(&mut variant);
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let spec = RunSpec {
            variant,
            scenario_name: "golden".into(),
            scenario: short.clone(),
            seed: SEED,
            episodes: EPISODES,
            eval: Default::default(),
        };
        out.push((stem, spec));
    }
    let open = UavIrsConfig::from_file(root().join("configs/scenarios/open_city.toml")).unwrap();
    let variant = Variant::from_file(root().join("configs/ppo_pc.toml")).unwrap();
    let scenario = UavIrsConfig { horizon: HORIZON, ..open };
    out.push((
        "open_city_ppo_pc".into(),
        RunSpec {
            variant,
            scenario_name: "open".into(),
            scenario,
            seed: SEED,
            episodes: EPISODES,
            eval: Default::default(),
        },
    ));
    out
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn every_shipped_config_reproduces_its_golden_log() {
    let bless_var = std::env::var("AIRIS_BLESS").unwrap_or_default();
    let bless_all = bless_var == "1";
    let bless_some: Vec<&str> =
        if bless_all { Vec::new() } else { bless_var.split(',').filter(|s| !s.is_empty()).collect() };
    let known: Vec<String> = cases().into_iter().map(|(stem, _)| stem).collect();
    if let Some(bad) = bless_some.iter().find(|s| !known.iter().any(|k| k == *s)) {
        panic!("AIRIS_BLESS names `{bad}`, which is no golden case (cases: {known:?})");
    }
    let gdir = golden_dir();
    let cpu = cpu_features();
    if bless_all {
        std::fs::create_dir_all(&gdir).unwrap();
        std::fs::write(gdir.join("cpu.txt"), format!("{cpu}\n")).unwrap();
    }
    let recorded = read(&gdir.join("cpu.txt")).trim().to_string();
    assert_eq!(
        recorded, cpu,
        "the golden logs were recorded with the kernels on `{recorded}`, this machine runs them on `{cpu}`: \
         they cannot be compared bit for bit here (run the test on such a machine, or re-record them)"
    );
    let tmp = std::env::temp_dir().join(format!("airis-golden-{}", std::process::id()));
    let mut failures = Vec::new();
    for (stem, spec) in cases() {
        let bless = bless_all || bless_some.contains(&stem.as_str());
        let dir = tmp.join(&stem);
        let _ = std::fs::remove_dir_all(&dir);
        airis_study::run_one(&spec, &dir, &ProgressBar::hidden(), None, Default::default()).unwrap();
        for file in ["episodes.csv", "trajectory.csv"] {
            let got = read(&dir.join(file));
            let path = gdir.join(format!("{stem}.{file}"));
            if bless {
                std::fs::write(&path, &got).unwrap();
                continue;
            }
            if got != read(&path) {
                failures.push(format!("{stem}.{file}"));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "logs differ from tests/golden: {failures:?}");
}

#[test]
fn the_sequential_fading_stream_reproduces_the_logs_of_before_issue_45() {
    // `fading_stream = "sequential"` is the stream of every result committed before
    // issue 45: PPO+PC and SAC at the golden budget write exactly the logs recorded
    // then (`tests/golden/sequential/`, the golden logs of that commit).
    let recorded = read(&golden_dir().join("cpu.txt")).trim().to_string();
    assert_eq!(recorded, cpu_features(), "recorded on `{recorded}`: not comparable bit for bit here");
    let tmp = std::env::temp_dir().join(format!("airis-golden-seq-{}", std::process::id()));
    for (stem, mut spec) in cases().into_iter().filter(|(s, _)| s == "ppo_pc" || s == "sac") {
        spec.scenario.fading_stream = airis_env::FadingStream::Sequential;
        let dir = tmp.join(&stem);
        let _ = std::fs::remove_dir_all(&dir);
        airis_study::run_one(&spec, &dir, &ProgressBar::hidden(), None, Default::default()).unwrap();
        for file in ["episodes.csv", "trajectory.csv"] {
            let want = read(&golden_dir().join("sequential").join(format!("{stem}.{file}")));
            assert!(read(&dir.join(file)) == want, "{stem}.{file} differs from the log of before issue 45");
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
