//! `scripts/unpack.sh`, the full reproduction's copy of committed runs into a run
//! folder: a cut unpack never passes for a finished run.

use std::path::Path;
use std::process::Command;

fn unpack(src: &Path, dst: &Path) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/unpack.sh");
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(". '{}' && unpack \"$0\" \"$1\"", script.display()))
        .arg(src)
        .arg(dst)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_cut_unpack_is_redone_and_a_new_one_lands_whole() {
    let root = std::env::temp_dir().join(format!("airis-unpack-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let (src, dst) = (root.join("results/s"), root.join("runs/s"));
    let run = src.join("ppo__single_user__s1");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("done.json"), "{}").unwrap();
    let log = "episode,return\n0,1\n1,2\n2,3\n3,4\n";
    let gz = Command::new("sh")
        .arg("-c")
        .arg(format!("printf '{}' | gzip -c > '{}'", log.replace('\n', "\\n"), run.join("episodes.csv.gz").display()))
        .status()
        .unwrap();
    assert!(gz.success());
    // An older unpack cut at a line boundary: 2 of 4 episodes, the .gz still beside.
    let cut = dst.join("ppo__single_user__s1");
    std::fs::create_dir_all(&cut).unwrap();
    std::fs::copy(run.join("done.json"), cut.join("done.json")).unwrap();
    std::fs::copy(run.join("episodes.csv.gz"), cut.join("episodes.csv.gz")).unwrap();
    std::fs::write(cut.join("episodes.csv"), "episode,return\n0,1\n1,2\n").unwrap();
    // And a cut new-style unpack beside its place.
    std::fs::create_dir_all(dst.join(".unpack-other")).unwrap();
    unpack(&src, &dst);
    assert_eq!(std::fs::read_to_string(cut.join("episodes.csv")).unwrap(), log, "the cut folder was unpacked again");
    assert!(!cut.join("episodes.csv.gz").exists());
    assert!(!dst.join(".unpack-other").exists(), "a cut unpack's temporary folder is removed");
    // A finished unpack is kept as it is.
    std::fs::write(cut.join("marker"), "kept").unwrap();
    unpack(&src, &dst);
    assert!(cut.join("marker").exists());
    let _ = std::fs::remove_dir_all(&root);
}
