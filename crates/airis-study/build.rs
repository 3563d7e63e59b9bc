//! Fixes the git commit of the code being built into the binary, as
//! `AIRIS_BUILD_COMMIT` (`runner::source_commit`): `HEAD` of the checkout that holds
//! this crate, with `-dirty` when a tracked file differs from it; empty outside a git
//! checkout (a build from crates.io). The script reruns when the checkout's sources or
//! its HEAD change, so the recorded commit is the one the binary was built from, not
//! that of the folder a run is started in.

use std::path::Path;
use std::process::Command;

fn git(root: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git").arg("-C").arg(root).args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let crate_dir = Path::new(&manifest);
    let commit = git(crate_dir, &["rev-parse", "--show-toplevel"]).and_then(|top| {
        let top = Path::new(&top).to_path_buf();
        // Rerun when HEAD moves (a commit, a checkout) or any workspace source changes.
        for p in ["crates", "src", "examples", "configs", "Cargo.toml", "Cargo.lock", ".git/HEAD"] {
            let p = top.join(p);
            if p.exists() {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
        if let Some(head_ref) = git(&top, &["symbolic-ref", "-q", "HEAD"]) {
            let p = top.join(".git").join(head_ref);
            if p.exists() {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
        let head = git(&top, &["rev-parse", "HEAD"])?;
        let dirty = git(&top, &["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
        Some(if dirty { format!("{head}-dirty") } else { head })
    });
    if commit.is_none() {
        println!("cargo:rerun-if-changed=build.rs");
    }
    println!("cargo:rustc-env=AIRIS_BUILD_COMMIT={}", commit.unwrap_or_default());
}
