//! Crash-consistent writes (docs/architecture.md, "Crash consistency"): a file or a
//! folder is written beside its place, flushed to the disk, then renamed into it, so
//! that after a crash or a power loss the path holds the old content or the new,
//! whole, never a mix.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Flushes a folder's entries (a rename into it, a new file) to the disk, so that an
/// atomic write's rename survives a power loss; a no-op where the platform cannot open
/// a folder (Windows).
///
/// ```
/// airis_validate::sync_dir(&std::env::temp_dir()).unwrap();
/// ```
pub fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    std::fs::File::open(dir)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Syncs the parent folder of `path`, if it has one.
fn sync_parent(path: &Path) -> std::io::Result<()> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(parent) => sync_dir(parent),
        None => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder
/// (`<path>.tmp-write`), then a rename. Whatever stood at the temporary path (a file,
/// or a link planted there) is removed first, and the file is created new
/// (`O_EXCL`), so the write never follows a link out of the folder. The file is
/// synced before the rename and the folder after it.
///
/// ```
/// let p = std::env::temp_dir().join(format!("airis-atomic-doc-{}", std::process::id()));
/// airis_validate::write_file_atomic(&p, b"one").unwrap();
/// airis_validate::write_file_atomic(&p, b"two").unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"two");
/// std::fs::remove_file(&p).unwrap();
/// ```
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp-write");
    if std::fs::symlink_metadata(&tmp).is_ok() {
        std::fs::remove_file(&tmp)?;
    }
    let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path)?;
    sync_parent(path)
}

/// Whether `a` and `b` are the same file or folder: the same device and inode (on
/// Unix; elsewhere, the same canonical path). A hard link, a symlink or another
/// spelling of one path are the same file; `false` when either does not exist.
///
/// ```
/// let d = std::env::temp_dir().join(format!("airis-same-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&d).unwrap();
/// std::fs::write(d.join("a"), "x").unwrap();
/// std::fs::hard_link(d.join("a"), d.join("b")).unwrap();
/// std::fs::write(d.join("c"), "x").unwrap();
/// assert!(airis_validate::same_file(&d.join("a"), &d.join("b")));
/// assert!(!airis_validate::same_file(&d.join("a"), &d.join("c")));
/// assert!(!airis_validate::same_file(&d.join("a"), &d.join("missing")));
/// std::fs::remove_dir_all(&d).unwrap();
/// ```
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        matches!((std::fs::metadata(a), std::fs::metadata(b)),
            (Ok(x), Ok(y)) if x.dev() == y.dev() && x.ino() == y.ino())
    }
    #[cfg(not(unix))]
    {
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

/// `dir` with `suffix` appended to its last component (`ckpt` -> `ckpt.old`).
fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    PathBuf::from(format!("{}{suffix}", dir.display()))
}

/// The folder to read for `dir` when a folder is written by [`write_dir_atomic`]:
/// `dir` itself, or `<dir>.old` when `dir` lacks the file `marker` and the old copy
/// has it (a write cut between its two renames).
pub fn latest_dir(dir: &Path, marker: &str) -> PathBuf {
    let old = sibling(dir, ".old");
    if !dir.join(marker).exists() && old.join(marker).exists() { old } else { dir.to_path_buf() }
}

/// Writes the folder `dir` atomically: `write` fills `<dir>.tmp`, which then replaces
/// `dir` by two renames (the old copy is `<dir>.old` in between), so one complete
/// copy always exists; `marker` names the file whose presence makes a copy complete
/// (see [`latest_dir`]). Every regular file of the new copy and the folder itself are
/// synced before the renames, and the parent folder after them. Errors of `write`
/// are returned as they are; the others are wrapped by `io_err` with the path.
pub fn write_dir_atomic<E>(
    dir: &Path,
    marker: &str,
    write: impl FnOnce(&Path) -> Result<(), E>,
    io_err: impl Fn(&Path, std::io::Error) -> E,
) -> Result<(), E> {
    let (tmp, old) = (sibling(dir, ".tmp"), sibling(dir, ".old"));
    // A write cut between its two renames left the good copy in `.old`: put it back.
    if latest_dir(dir, marker) == old {
        let _ = std::fs::remove_dir_all(dir);
        std::fs::rename(&old, dir).map_err(|e| io_err(dir, e))?;
    }
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| io_err(&tmp, e))?;
    write(&tmp)?;
    sync_tree(&tmp).map_err(|e| io_err(&tmp, e))?;
    let _ = std::fs::remove_dir_all(&old);
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| io_err(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| io_err(dir, e))?;
    let _ = std::fs::remove_dir_all(&old);
    sync_parent(dir).map_err(|e| io_err(dir, e))
}

/// Flushes every regular file directly in `dir`, then `dir` itself, to the disk.
fn sync_tree(dir: &Path) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_file() {
            std::fs::File::open(entry.path())?.sync_all()?;
        }
    }
    sync_dir(dir)
}
